#include "dsavoid/perception/view_mode.h"

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "superquadric_sampling.h"
#include "synthetic_shapes.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// A box sampled all around, posed 1 m in front of the origin.
Eigen::Matrix3Xd BoxAllAround(std::mt19937* rng) {
  const Superquadric box(Eigen::Vector3d(0.06, 0.08, 0.1), 0.2, 0.2);
  return (testing::RandomRotation3(rng) *
          testing::SampleSuperquadric(box, 2000,
                                      testing::Sampling::kAreaUniform, rng))
             .colwise() +
         Eigen::Vector3d(0.0, 0.1, 1.0);
}

TEST(DecideViewModeTest, RuleOneViewpointInsideOrAmongThePoints) {
  std::mt19937 rng(1201);
  const Eigen::Matrix3Xd points = BoxAllAround(&rng);
  const ViewDecision inside =
      DecideViewMode(points, Eigen::Vector3d(0.0, 0.1, 1.0));
  EXPECT_EQ(inside.mode, ViewMode::kFullView);
  EXPECT_TRUE(inside.viewpoint_inside);
  EXPECT_EQ(inside.reason, "viewpoint inside the points' convex hull");
  // A flat ring around the viewpoint: no hull, points on both sides.
  Eigen::Matrix3Xd ring(3, 50);
  for (int i = 0; i < 50; ++i) {
    ring.col(i) = Eigen::Vector3d(std::cos(0.1 * i), std::sin(0.1 * i), 0.0);
  }
  const ViewDecision around = DecideViewMode(ring, Eigen::Vector3d::Zero());
  EXPECT_EQ(around.mode, ViewMode::kFullView);
}

TEST(DecideViewModeTest, RuleTwoOccludedFraction) {
  std::mt19937 rng(1203);
  const Eigen::Matrix3Xd points = BoxAllAround(&rng);
  const ViewDecision full = DecideViewMode(points, Eigen::Vector3d::Zero());
  EXPECT_EQ(full.mode, ViewMode::kFullView);
  EXPECT_GT(full.occluded_fraction, 0.25);
  EXPECT_GT(full.margin, 0.0);
  EXPECT_THAT(full.reason, HasSubstr(">= 0.12"));
  // The near half only (roughly what the origin sees; the side faces
  // turned away are cut at the centre): a single view.
  std::vector<Eigen::Index> front;
  const Eigen::Vector3d c = points.rowwise().mean();
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    // Nearer than the box centre along the view: the visible faces of a
    // box seen from 1 m are the ones facing the origin.
    if (points.col(i).norm() < c.norm() - 0.02) front.push_back(i);
  }
  Eigen::Matrix3Xd visible(3, static_cast<Eigen::Index>(front.size()));
  for (std::size_t k = 0; k < front.size(); ++k) {
    visible.col(static_cast<Eigen::Index>(k)) = points.col(front[k]);
  }
  const ViewDecision single = DecideViewMode(visible, Eigen::Vector3d::Zero());
  EXPECT_EQ(single.mode, ViewMode::kSingleView) << single.reason;
  EXPECT_LT(single.occluded_fraction, 0.12);
  // Three points: nothing behind anything.
  const ViewDecision few =
      DecideViewMode(points.leftCols(3), Eigen::Vector3d::Zero());
  EXPECT_EQ(few.mode, ViewMode::kSingleView);
  EXPECT_EQ(few.reason, "fewer than 4 points: no back to see");
}

TEST(DecideViewModeTest, RejectsBadInput) {
  const Eigen::Matrix3Xd points = Eigen::Matrix3Xd::Random(3, 20);
  EXPECT_THAT(
      [&] {
        DecideViewMode(Eigen::Matrix3Xd(3, 0), {0, 0, 0});
      },
      ThrowsMessage<std::invalid_argument>(
          HasSubstr("DecideViewMode: no points")));
  EXPECT_THAT(
      [&] {
        DecideViewMode(points,
                       {0, std::numeric_limits<double>::quiet_NaN(), 0});
      },
      ThrowsMessage<std::invalid_argument>(
          HasSubstr("DecideViewMode: the viewpoint is not finite")));
  ViewModeOptions o;
  o.points_per_cell = 0;
  EXPECT_THAT(
      [&] {
        DecideViewMode(points, {0, 0, 0}, o);
      },
      ThrowsMessage<std::invalid_argument>(
          HasSubstr("DecideViewMode: options: points_per_cell must be >= 1")));
  o = {};
  o.occlusion_margin_ratio = -1;
  EXPECT_THAT(
      [&] {
        DecideViewMode(points, {0, 0, 0}, o);
      },
      ThrowsMessage<std::invalid_argument>(
          HasSubstr("occlusion_margin_ratio")));
  o = {};
  o.full_view_fraction = 0.0;
  EXPECT_THAT(
      [&] {
        DecideViewMode(points, {0, 0, 0}, o);
      },
      ThrowsMessage<std::invalid_argument>(
          HasSubstr("full_view_fraction must be in (0, 1)")));
}

}  // namespace
}  // namespace dsavoid
