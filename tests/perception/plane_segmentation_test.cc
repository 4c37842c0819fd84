#include "dsavoid/perception/plane_segmentation.h"

#include <cmath>
#include <random>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "dsavoid/core/constants.h"
#include "dsavoid/core/superellipsoid.h"

namespace dsavoid {
namespace {

Eigen::Matrix3Xd ToMatrix(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Matrix3Xd m(3, static_cast<Eigen::Index>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) {
    m.col(static_cast<Eigen::Index>(i)) = points[i];
  }
  return m;
}

// A tilted table (0.8 x 0.5 m, 3000 points, 2 mm noise) with a 200-point
// object on it, one point far outside its footprint above it and one below
// it. Table frame: origin `origin`, normal `up`.
struct TableCloud {
  Eigen::Matrix3Xd points;
  Eigen::Vector3d up;
  Eigen::Vector3d origin{0.1, -0.2, 0.9};
  int table_points = 3000;
  int object_first = 3000, object_count = 200;
  int far_above = 3200, below = 3201;
};

TableCloud MakeTable(unsigned seed) {
  TableCloud t;
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.6, Eigen::Vector3d(1, 0.3, 0).normalized())
          .toRotationMatrix();
  t.up = R.col(2);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(-0.4, 0.4), uy(-0.25, 0.25);
  std::normal_distribution<double> noise(0.0, 0.002);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < t.table_points; ++i) {
    points.push_back(t.origin +
                     R * Eigen::Vector3d(ux(rng), uy(rng), noise(rng)));
  }
  std::uniform_real_distribution<double> u(-0.03, 0.03), h(0.03, 0.12);
  for (int i = 0; i < t.object_count; ++i) {
    points.push_back(t.origin + R * Eigen::Vector3d(u(rng), u(rng), h(rng)));
  }
  points.push_back(t.origin + R * Eigen::Vector3d(2.0, 0.0, 0.1));
  points.push_back(t.origin + R * Eigen::Vector3d(0.0, 0.1, -0.2));
  t.points = ToMatrix(points);
  return t;
}

TEST(PlaneSegmentationTest, FindsTheTableOrientedTowardsTheSensor) {
  const TableCloud t = MakeTable(1);
  const Eigen::Vector3d viewpoint = t.origin + 1.0 * t.up;
  const PlaneSegmentationResult r =
      SegmentSupportingPlane(t.points, viewpoint, PlaneConfig{});
  ASSERT_EQ(r.status, PlaneStatus::kFound) << r.message;
  ASSERT_TRUE(r.plane.has_value());
  const SupportingPlane& p = *r.plane;
  EXPECT_GT(p.normal_C.dot(t.up), 0.9999);
  EXPECT_NEAR(p.Height(t.origin), 0.0, 1e-3);
  EXPECT_NEAR(p.rms_distance, 0.002, 5e-4);
  EXPECT_NEAR(p.half_extents.x(), 0.4, 0.01);
  EXPECT_NEAR(p.half_extents.y(), 0.25, 0.01);
  EXPECT_NEAR(std::abs(p.R_CP.determinant() - 1.0), 0.0, 1e-12);
  // All table points are inliers (noise 2 mm, threshold 1 cm).
  EXPECT_EQ(p.num_inliers, t.table_points);
  EXPECT_EQ(static_cast<int>(r.inliers.size()), t.table_points);
  EXPECT_EQ(p.points_in_front, t.object_count);
  EXPECT_EQ(p.points_behind, 1);
  // Objects: above and over the footprint (not the far point, not below).
  ASSERT_EQ(static_cast<int>(r.object_indices.size()), t.object_count);
  EXPECT_EQ(r.object_indices.front(), t.object_first);
  EXPECT_EQ(r.object_indices.back(), t.object_first + t.object_count - 1);
  EXPECT_EQ(r.candidate_inliers, std::vector<int>{t.table_points});

  // Seen from below, the objects are behind the table: not a support.
  const PlaneSegmentationResult below =
      SegmentSupportingPlane(t.points, t.origin - t.up, PlaneConfig{});
  EXPECT_FALSE(below.plane.has_value());
  EXPECT_THAT(below.message,
              ::testing::StartsWith("plane of 3000 inliers has 200 points "
                                    "behind it and 1 in front"));
}

TEST(PlaneSegmentationTest, ObjectRegions) {
  const TableCloud t = MakeTable(2);
  const Eigen::Vector3d viewpoint = t.origin + t.up;
  PlaneConfig config;
  config.objects = ObjectRegion::kAbove;
  EXPECT_EQ(static_cast<int>(SegmentSupportingPlane(t.points, viewpoint, config)
                                 .object_indices.size()),
            t.object_count + 1);
  config.objects = ObjectRegion::kAll;
  EXPECT_EQ(static_cast<int>(SegmentSupportingPlane(t.points, viewpoint, config)
                                 .object_indices.size()),
            t.object_count + 2);
}

// Two faces of a box seen at an angle: each face has the other one behind
// it, so neither is a support.
TEST(PlaneSegmentationTest, RejectsTheFacesOfABox) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 0.2), w(0.0, 0.3);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 2000; ++i) points.emplace_back(u(rng), 0.0, w(rng));
  for (int i = 0; i < 1500; ++i) points.emplace_back(0.0, u(rng), w(rng));
  const Eigen::Vector3d viewpoint(-1.0, -1.0, 0.15);
  PlaneConfig config;
  config.max_attempts = 1;
  const PlaneSegmentationResult once =
      SegmentSupportingPlane(ToMatrix(points), viewpoint, config);
  EXPECT_EQ(once.status, PlaneStatus::kBehind);
  EXPECT_FALSE(once.plane.has_value());
  EXPECT_TRUE(once.inliers.empty());
  EXPECT_EQ(once.object_indices.size(), points.size());
  EXPECT_THAT(once.message, ::testing::HasSubstr("(not a support)"));
  config.max_attempts = 3;
  const PlaneSegmentationResult again =
      SegmentSupportingPlane(ToMatrix(points), viewpoint, config);
  EXPECT_FALSE(again.plane.has_value());
  EXPECT_EQ(again.candidate_inliers.size(), 2u);
  EXPECT_EQ(again.object_indices.size(), points.size());
}

// A wall beyond the table, larger than it, seen head-on, with the table
// in front of it: without an up direction the support test cannot tell it
// from a table (it has points in front and none behind); with plane.up the
// wall is rejected as tilted and the second attempt finds the table.
TEST(PlaneSegmentationTest, UpDirectionRejectsAWall) {
  TableCloud t = MakeTable(6);
  std::vector<Eigen::Vector3d> points;
  for (Eigen::Index i = 0; i < t.points.cols(); ++i) {
    points.push_back(t.points.col(i));
  }
  const Eigen::Vector3d across = t.up.unitOrthogonal();
  const Eigen::Vector3d along = t.up.cross(across);
  // Sensor 0.6 m above the table, 1 m in front of it; the wall 1 m behind
  // the table, spanned by `across` and `up`.
  const Eigen::Vector3d viewpoint = t.origin + 0.6 * t.up - 1.0 * along;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> s(-1.0, 1.0), h(-0.5, 1.0);
  for (int i = 0; i < 5000; ++i) {
    points.push_back(t.origin + 1.0 * along + s(rng) * across + h(rng) * t.up);
  }
  const Eigen::Matrix3Xd cloud = ToMatrix(points);
  const PlaneSegmentationResult any =
      SegmentSupportingPlane(cloud, viewpoint, PlaneConfig{});
  ASSERT_TRUE(any.plane.has_value());
  EXPECT_LT(std::abs(any.plane->normal_C.dot(t.up)), 0.01);  // the wall
  PlaneConfig config;
  config.up = 3.0 * t.up;
  const PlaneSegmentationResult r =
      SegmentSupportingPlane(cloud, viewpoint, config);
  ASSERT_EQ(r.status, PlaneStatus::kFound) << r.message;
  EXPECT_GT(r.plane->normal_C.dot(t.up), 0.999);
  EXPECT_EQ(r.candidate_inliers.size(), 2u);
  EXPECT_EQ(r.plane->num_inliers, t.table_points);
  // Only one attempt: the tilted wall is all there is.
  config.max_attempts = 1;
  const PlaneSegmentationResult once =
      SegmentSupportingPlane(cloud, viewpoint, config);
  EXPECT_EQ(once.status, PlaneStatus::kTilted);
  EXPECT_THAT(once.message, ::testing::HasSubstr("inliers is tilted 90"));
}

TEST(PlaneSegmentationTest, NoPlaneOutcomes) {
  PlaneConfig config;
  config.enabled = false;
  const Eigen::Matrix3Xd few = Eigen::Matrix3Xd::Random(3, 100);
  const PlaneSegmentationResult disabled =
      SegmentSupportingPlane(few, Eigen::Vector3d::Zero(), config);
  EXPECT_EQ(disabled.status, PlaneStatus::kDisabled);
  EXPECT_EQ(disabled.object_indices.size(), 100u);
  const PlaneSegmentationResult too_few =
      SegmentSupportingPlane(few, Eigen::Vector3d::Zero(), PlaneConfig{});
  EXPECT_EQ(too_few.status, PlaneStatus::kTooFewPoints);
  EXPECT_EQ(too_few.message, "100 points, fewer than plane.min_inliers = 500");
  // A random ball: the best plane holds far fewer than 500 points.
  std::mt19937 rng(8);
  std::normal_distribution<double> g;
  std::vector<Eigen::Vector3d> ball;
  for (int i = 0; i < 2000; ++i) ball.emplace_back(g(rng), g(rng), g(rng));
  const PlaneSegmentationResult none = SegmentSupportingPlane(
      ToMatrix(ball), Eigen::Vector3d(10, 0, 0), PlaneConfig{});
  EXPECT_EQ(none.status, PlaneStatus::kTooFewInliers);
  EXPECT_THAT(none.message, ::testing::StartsWith("best plane has "));
  EXPECT_EQ(none.object_indices.size(), 2000u);
}

TEST(PlaneSegmentationTest, RejectsBadArguments) {
  PlaneConfig config;
  config.distance_threshold = 0;
  EXPECT_THAT(
      [&] {
        SegmentSupportingPlane(Eigen::Matrix3Xd::Zero(3, 3),
                               Eigen::Vector3d::Zero(), config);
      },
      ::testing::ThrowsMessage<std::invalid_argument>(
          "SegmentSupportingPlane: plane.distance_threshold: must be > 0, "
          "got 0"));
  EXPECT_THAT(
      [&] {
        SegmentSupportingPlane(Eigen::Matrix3Xd::Zero(3, 3),
                               Eigen::Vector3d(0, std::nan(""), 0),
                               PlaneConfig{});
      },
      ::testing::ThrowsMessage<std::invalid_argument>(
          "SegmentSupportingPlane: a point or the viewpoint is not finite"));
}

TEST(PlaneEnvelopeTest, ContainsEveryInlierWithItsTopAboveThem) {
  const TableCloud t = MakeTable(3);
  const PlaneSegmentationResult r =
      SegmentSupportingPlane(t.points, t.origin + t.up, PlaneConfig{});
  ASSERT_TRUE(r.plane.has_value());
  Eigen::Matrix3Xd inliers(3, static_cast<Eigen::Index>(r.inliers.size()));
  for (std::size_t k = 0; k < r.inliers.size(); ++k) {
    inliers.col(static_cast<Eigen::Index>(k)) = t.points.col(r.inliers[k]);
  }
  const PlaneConfig config;
  const PlaneEnvelope e = MakePlaneEnvelope(*r.plane, inliers, config);
  EXPECT_EQ(e.coverage, 1.0);
  const Obstacle<Eigen::Dynamic> obstacle = e.ToObstacle("table");
  EXPECT_EQ(obstacle.name(), "table");
  EXPECT_EQ(obstacle.shape().type_name(), "superellipsoid");
  double h_max = -1.0;
  for (Eigen::Index i = 0; i < inliers.cols(); ++i) {
    EXPECT_LE(obstacle.Gamma(Vec<Eigen::Dynamic>(inliers.col(i))), 1.0);
    h_max = std::max(h_max, r.plane->Height(inliers.col(i)));
  }
  // The top face: margin above the highest inlier, on the normal through
  // the envelope centre.
  const double top = r.plane->Height(e.center_C) + e.axes.z();
  EXPECT_NEAR(top, h_max + config.envelope.margin, 1e-9);
  EXPECT_NEAR(2.0 * e.axes.z(), config.envelope.thickness, 1e-12);
  EXPECT_EQ(e.powers, Eigen::Vector3d(3, 3, 2));
  // In-plane axes reach the footprint's corners: at least the half
  // extents, and not much more (2^(1/6) = 1.12 for the corners of a
  // rectangle, more for inliers near the slab's top face).
  EXPECT_GE(e.axes.x(), r.plane->half_extents.x());
  EXPECT_LE(e.axes.x(),
            1.25 * r.plane->half_extents.x() + config.envelope.margin);
}

TEST(PlaneEnvelopeTest, VolumeFormula) {
  PlaneEnvelope e;
  e.axes = Eigen::Vector3d(1, 2, 3);
  e.powers = Eigen::Vector3d(1, 1, 1);
  EXPECT_NEAR(e.Volume(), 4.0 / 3.0 * kPi * 6.0, 1e-12);
  e.powers = Eigen::Vector3d(1e6, 1e6, 1e6);  // a box
  EXPECT_NEAR(e.Volume(), 8.0 * 6.0, 1e-3);
}

TEST(PlaneEnvelopeTest, ThinSlabGrowsToHoldTheInliers) {
  SupportingPlane plane;
  plane.half_extents = Eigen::Vector2d(1.0, 1.0);
  Eigen::Matrix3Xd inliers(3, 3);
  inliers << 0, 0.5, -1, 0, 0.5, 1, -0.05, 0.05, 0;
  PlaneConfig config;
  config.envelope.thickness = 0.01;
  config.envelope.margin = 0.0;
  const PlaneEnvelope e = MakePlaneEnvelope(plane, inliers, config);
  EXPECT_EQ(e.coverage, 1.0);
  EXPECT_GE(2.0 * e.axes.z(), 0.1);
}

TEST(PlaneEnvelopeTest, RejectsBadArguments) {
  EXPECT_THAT(
      [] {
        MakePlaneEnvelope(SupportingPlane{}, Eigen::Matrix3Xd(3, 0),
                          PlaneConfig{});
      },
      ::testing::ThrowsMessage<std::invalid_argument>(
          "MakePlaneEnvelope: needs at least one inlier, all finite"));
  PlaneConfig config;
  config.envelope.across_power = 0.25;
  EXPECT_THAT(
      [&] {
        MakePlaneEnvelope(SupportingPlane{}, Eigen::Matrix3Xd::Zero(3, 1),
                          config);
      },
      ::testing::ThrowsMessage<std::invalid_argument>(
          "MakePlaneEnvelope: plane.envelope.across_power: must be > 0.5, "
          "got 0.25"));
}

}  // namespace
}  // namespace dsavoid
