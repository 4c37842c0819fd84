#include "dsavoid/perception/cloud_filter.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/shared_data.h"
#include "dsavoid/core/timer.h"
#include "dsavoid/io/pcd_reader.h"
#include "perception/outlier_removal.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;

// A 10 x 10 x 10 grid with 1 cm spacing from (0.5, 0.5, 0.5) cm (half a
// spacing off the 2 cm voxel boundaries, so float rounding cannot move a
// point across one).
Eigen::Matrix3Xd Grid() {
  Eigen::Matrix3Xd points(3, 1000);
  int k = 0;
  for (int i = 0; i < 10; ++i) {
    for (int j = 0; j < 10; ++j) {
      for (int l = 0; l < 10; ++l) {
        points.col(k++) = 0.01 * Eigen::Vector3d(i + 0.5, j + 0.5, l + 0.5);
      }
    }
  }
  return points;
}

FilterConfig NoFilters() {
  FilterConfig config;
  config.voxel_size = 0.0;
  config.outlier_removal = false;
  return config;
}

TEST(CloudFilterTest, NoFiltersKeepsEveryPointAsFloat) {
  Eigen::Matrix3Xd points(3, 2);
  points << 0.1, 1, 0.2, 2, 0.3, 3;
  const FilterResult r = FilterCloud(points, NoFilters());
  ASSERT_EQ(r.status, FilterStatus::kOk);
  ASSERT_EQ(r.points.cols(), 2);
  EXPECT_EQ(r.points(0, 0), static_cast<double>(0.1f));
  EXPECT_EQ(r.counts.input, 2);
  EXPECT_EQ(r.counts.after_outliers, 2);
}

// time_ms is the wall time of the call, in milliseconds: positive for a
// cloud that takes work, and within the time measured around the call.
TEST(CloudFilterTest, TimeIsTheWallTimeOfTheCall) {
  FilterConfig config;
  config.voxel_size = 0.02;
  config.outlier_removal = true;
  const Eigen::Matrix3Xd points = Grid();
  const Timer outer;
  const FilterResult r = FilterCloud(points, config);
  const double outer_ms = outer.ElapsedMs();
  ASSERT_EQ(r.status, FilterStatus::kOk) << r.message;
  EXPECT_TRUE(std::isfinite(r.time_ms));
  EXPECT_GT(r.time_ms, 0.0);
  EXPECT_LE(r.time_ms, outer_ms);
}

TEST(CloudFilterTest, CropBoxIsInclusive) {
  FilterConfig config = NoFilters();
  config.crop_box =
      CropBox{Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(0.03, 0.1, 0.05)};
  const FilterResult r = FilterCloud(Grid(), config);
  // x in {0.5, 1.5, 2.5} cm, y all 10, z in {0.5 .. 4.5} cm.
  EXPECT_EQ(r.counts.after_crop, 3 * 10 * 5);
  EXPECT_EQ(r.points.cols(), 150);
  EXPECT_LE(r.points.row(2).maxCoeff(), 0.05);
}

TEST(CloudFilterTest, VoxelGridAveragesEachCell) {
  FilterConfig config = NoFilters();
  config.voxel_size = 0.02;
  const FilterResult r = FilterCloud(Grid(), config);
  // 2 x 2 x 2 points per 2 cm cell: 125 cells.
  EXPECT_EQ(r.counts.after_voxel, 125);
  EXPECT_EQ(r.points.cols(), 125);
  // Each centroid is a cell centre: (1 + 2 m) cm.
  for (Eigen::Index i = 0; i < r.points.cols(); ++i) {
    for (int k = 0; k < 3; ++k) {
      const double m = (r.points(k, i) - 0.01) / 0.02;
      EXPECT_NEAR(m, std::round(m), 1e-4);
    }
  }
}

TEST(CloudFilterTest, OutlierRemovalDropsIsolatedPoints) {
  Eigen::Matrix3Xd points(3, 1003);
  points.leftCols(1000) = Grid();
  points.col(1000) = Eigen::Vector3d(1, 1, 1);
  points.col(1001) = Eigen::Vector3d(-1, 0.5, 0);
  points.col(1002) = Eigen::Vector3d(0.5, -2, 0.3);
  FilterConfig config = NoFilters();
  config.outlier_removal = true;
  const FilterResult r = FilterCloud(points, config);
  EXPECT_EQ(r.counts.after_outliers, 1000);
  EXPECT_LT(r.points.cwiseAbs().maxCoeff(), 0.1);
}

TEST(CloudFilterTest, TooFewPointsForOutlierRemovalAreKept) {
  FilterConfig config = NoFilters();
  config.outlier_removal = true;
  config.outlier_neighbours = 5;
  const Eigen::Matrix3Xd points = Eigen::Matrix3Xd::Random(3, 5);
  EXPECT_EQ(FilterCloud(points, config).points.cols(), 5);
}

TEST(CloudFilterTest, EmptyCloud) {
  const FilterResult r = FilterCloud(Eigen::Matrix3Xd(3, 0), FilterConfig{});
  EXPECT_EQ(r.status, FilterStatus::kOk);
  EXPECT_EQ(r.points.cols(), 0);
  EXPECT_EQ(r.counts.after_outliers, 0);
}

TEST(CloudFilterTest, PointsBeyondFloatRangeAreDroppedAndCounted) {
  Eigen::Matrix3Xd points = Eigen::Matrix3Xd::Zero(3, 3);
  points(1, 1) = 1e39;
  const FilterResult r = FilterCloud(points, NoFilters());
  EXPECT_EQ(r.counts.out_of_range, 1);
  EXPECT_EQ(r.points.cols(), 2);
}

// PCL would log a warning and return the cloud unfiltered.
TEST(CloudFilterTest, VoxelGridOverflowIsAFailureNamingTheField) {
  Eigen::Matrix3Xd points(3, 2);
  points << 0, 100, 0, 100, 0, 100;
  FilterConfig config = NoFilters();
  config.voxel_size = 0.001;
  const FilterResult r = FilterCloud(points, config);
  EXPECT_EQ(r.status, FilterStatus::kFailed);
  EXPECT_EQ(r.message,
            "filter.voxel_size: 0.001 m is too small for a cloud of extent "
            "100 x 100 x 100 m (more than 2^31 - 1 voxels); use a larger "
            "voxel or a crop box");
}

TEST(CloudFilterTest, RejectsBadArguments) {
  FilterConfig config;
  config.voxel_size = -1;
  EXPECT_THAT([&] { FilterCloud(Grid(), config); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  "FilterCloud: filter.voxel_size: must be >= 0, got -1"));
  Eigen::Matrix3Xd points = Grid();
  points(2, 7) = std::nan("");
  EXPECT_THAT([&] { FilterCloud(points, FilterConfig{}); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  "FilterCloud: a point is not finite"));
}

// Our outlier removal keeps exactly the points pcl::StatisticalOutlierRemoval
// keeps: surfaces with noise and outliers, a dense blob, duplicates, a
// cloud smaller than the grid's cell target, different k.
TEST(StatisticalInliersTest, SameDecisionsAsPcl) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::normal_distribution<float> noise(0.0f, 0.002f);
  for (int trial = 0; trial < 6; ++trial) {
    std::vector<Eigen::Vector3f> points;
    const int n = trial == 5 ? 30 : 3000 + 1500 * trial;
    for (int i = 0; i < n; ++i) {
      // A sheet, a blob, or a line, by trial.
      if (trial % 3 == 0) {
        points.emplace_back(u(rng), 0.5f * u(rng), noise(rng));
      } else if (trial % 3 == 1) {
        points.emplace_back(0.05f * u(rng), 0.05f * u(rng), 0.05f * u(rng));
      } else {
        points.emplace_back(u(rng), noise(rng), noise(rng));
      }
    }
    for (int i = 0; i < n / 20; ++i) {
      points.emplace_back(2.0f * u(rng), 2.0f * u(rng), 2.0f * u(rng));
    }
    points.push_back(points[3]);  // a duplicate
    for (int k : {1, 8, 20}) {
      if (static_cast<int>(points.size()) <= k) continue;
      const std::vector<char> ours =
          internal::StatisticalInliers(points, k, 1.5);
      const std::vector<char> pcl =
          internal::PclStatisticalInliers(points, k, 1.5);
      ASSERT_EQ(ours.size(), pcl.size());
      int differ = 0;
      for (std::size_t i = 0; i < ours.size(); ++i) differ += ours[i] != pcl[i];
      EXPECT_EQ(differ, 0) << "trial " << trial << " k " << k;
      EXPECT_GT(std::count(ours.begin(), ours.end(), 1), 0);
    }
  }
}

// The same on the voxelized table scene (32,921 points), if present.
TEST(StatisticalInliersTest, SameDecisionsAsPclOnTheTableScene) {
  const std::string path =
      testing_data::SharedData("pcd/table_scene_mug_stereo_textured.pcd");
  DSAVOID_REQUIRE_SHARED(path);
  FilterConfig voxel_only;
  voxel_only.outlier_removal = false;
  const FilterResult voxels = FilterCloud(ReadPcd(path).points, voxel_only);
  std::vector<Eigen::Vector3f> points;
  for (Eigen::Index i = 0; i < voxels.points.cols(); ++i) {
    points.push_back(voxels.points.col(i).cast<float>());
  }
  const FilterConfig defaults;
  const std::vector<char> ours = internal::StatisticalInliers(
      points, defaults.outlier_neighbours, defaults.outlier_std_ratio);
  const std::vector<char> pcl = internal::PclStatisticalInliers(
      points, defaults.outlier_neighbours, defaults.outlier_std_ratio);
  EXPECT_TRUE(ours == pcl);
  EXPECT_EQ(std::count(ours.begin(), ours.end(), 1), 31733);
}

}  // namespace
}  // namespace dsavoid
