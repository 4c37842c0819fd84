#include "dsavoid/perception/clustering.h"

#include <random>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace dsavoid {
namespace {

// `n` points uniform in a cube of side 2 cm around `center` (dense: one
// cluster for a 2 cm tolerance), appended to `points`.
void AddBlob(const Eigen::Vector3d& center, int n, std::mt19937* rng,
             std::vector<Eigen::Vector3d>* points) {
  std::uniform_real_distribution<double> u(-0.01, 0.01);
  for (int i = 0; i < n; ++i) {
    points->push_back(center + Eigen::Vector3d(u(*rng), u(*rng), u(*rng)));
  }
}

Eigen::Matrix3Xd ToMatrix(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Matrix3Xd m(3, static_cast<Eigen::Index>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) {
    m.col(static_cast<Eigen::Index>(i)) = points[i];
  }
  return m;
}

TEST(ClusteringTest, SplitsSortsAndCountsWhatIsDropped) {
  std::mt19937 rng(3);
  std::vector<Eigen::Vector3d> points;
  AddBlob({0, 0, 0}, 300, &rng, &points);   // kept
  AddBlob({1, 0, 0}, 500, &rng, &points);   // kept, largest
  AddBlob({0, 1, 0}, 40, &rng, &points);    // too small
  AddBlob({0, 0, 1}, 2000, &rng, &points);  // too large
  AddBlob({1, 1, 1}, 200, &rng, &points);   // beyond max_clusters
  ClusteringConfig config;
  config.tolerance = 0.02;
  config.min_points = 50;
  config.max_points = 1000;
  config.max_clusters = 2;
  const ClusteringResult r = ExtractClusters(ToMatrix(points), config);
  EXPECT_EQ(r.num_components, 5);
  ASSERT_EQ(r.clusters.size(), 2u);
  EXPECT_EQ(r.clusters[0].size(), 500u);
  EXPECT_EQ(r.clusters[1].size(), 300u);
  // Indices ascending within a cluster; the 500-point blob is 300..799.
  EXPECT_EQ(r.clusters[0].front(), 300);
  EXPECT_EQ(r.clusters[0].back(), 799);
  EXPECT_TRUE(std::is_sorted(r.clusters[1].begin(), r.clusters[1].end()));
  EXPECT_EQ(r.small_clusters, 1);
  EXPECT_EQ(r.small_points, 40);
  ASSERT_EQ(r.small_components.size(), 1u);
  EXPECT_EQ(r.small_components[0].size(), 40u);
  EXPECT_EQ(r.large_clusters, 1);
  EXPECT_EQ(r.large_points, 2000);
  EXPECT_EQ(r.extra_clusters, 1);
  EXPECT_EQ(r.extra_points, 200);
}

TEST(ClusteringTest, EqualSizesAreOrderedByFirstIndex) {
  std::mt19937 rng(4);
  std::vector<Eigen::Vector3d> points;
  AddBlob({2, 0, 0}, 150, &rng, &points);
  AddBlob({0, 0, 0}, 150, &rng, &points);
  ClusteringConfig config;
  const ClusteringResult r = ExtractClusters(ToMatrix(points), config);
  ASSERT_EQ(r.clusters.size(), 2u);
  EXPECT_EQ(r.clusters[0].front(), 0);
  EXPECT_EQ(r.clusters[1].front(), 150);
}

TEST(ClusteringTest, EmptyInput) {
  const ClusteringResult r =
      ExtractClusters(Eigen::Matrix3Xd(3, 0), ClusteringConfig{});
  EXPECT_TRUE(r.clusters.empty());
  EXPECT_EQ(r.num_components, 0);
}

TEST(ClusteringTest, RejectsBadArguments) {
  ClusteringConfig config;
  config.max_points = config.min_points - 1;
  EXPECT_THAT(
      [&] { ExtractClusters(Eigen::Matrix3Xd::Zero(3, 1), config); },
      ::testing::ThrowsMessage<std::invalid_argument>(::testing::StartsWith(
          "ExtractClusters: clustering.max_points: must be >= "
          "clustering.min_points")));
  Eigen::Matrix3Xd points = Eigen::Matrix3Xd::Zero(3, 2);
  points(0, 1) = HUGE_VAL;
  EXPECT_THAT([&] { ExtractClusters(points, ClusteringConfig{}); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  "ExtractClusters: a point is not finite"));
}

}  // namespace
}  // namespace dsavoid
