#include "dsavoid/perception/view_mode.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <Eigen/Geometry>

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

// An open object, a table (top 0.4 x 0.3 x 0.02 m on four legs 0.03 m
// square, 0.3 m long), 1 m in front of the origin, as boxes (lo, hi).
std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> OpenTable() {
  const Eigen::Vector3d at(0.0, 0.0, 1.0);
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> boxes;
  boxes.emplace_back(at + Eigen::Vector3d(-0.2, 0.13, -0.15),
                     at + Eigen::Vector3d(0.2, 0.15, 0.15));
  for (const double x : {-0.18, 0.15}) {
    for (const double z : {-0.13, 0.10}) {
      boxes.emplace_back(at + Eigen::Vector3d(x, -0.17, z),
                         at + Eigen::Vector3d(x + 0.03, 0.13, z + 0.03));
    }
  }
  return boxes;
}

// What a depth camera at the origin sees of `boxes`: the nearest hit of
// each ray of a grid (slab test), looking along +z, turned down by `tilt`.
Eigen::Matrix3Xd SingleView(
    const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& boxes,
    double tilt) {
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()).toRotationMatrix();
  std::vector<Eigen::Vector3d> hits;
  for (int i = 0; i < 160; ++i) {
    for (int j = 0; j < 160; ++j) {
      const Eigen::Vector3d d =
          R * Eigen::Vector3d(-0.3 + 0.6 * i / 159, -0.3 + 0.6 * j / 159, 1.0)
                  .normalized();
      double best = std::numeric_limits<double>::infinity();
      for (const auto& [lo, hi] : boxes) {
        double t0 = 0.0, t1 = best;
        for (int k = 0; k < 3; ++k) {
          const double a = lo[k] / d[k], b = hi[k] / d[k];
          t0 = std::max(t0, std::min(a, b));
          t1 = std::min(t1, std::max(a, b));
        }
        if (t0 <= t1) best = t0;
      }
      if (std::isfinite(best)) hits.push_back(best * d);
    }
  }
  Eigen::Matrix3Xd points(3, static_cast<Eigen::Index>(hits.size()));
  for (std::size_t k = 0; k < hits.size(); ++k) {
    points.col(static_cast<Eigen::Index>(k)) = hits[k];
  }
  return points;
}

// Area-uniform samples of the surfaces of `boxes` (all around).
Eigen::Matrix3Xd AllAround(
    const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& boxes,
    int n, std::mt19937* rng) {
  std::vector<double> areas;
  for (const auto& [lo, hi] : boxes) {
    const Eigen::Vector3d e = hi - lo;
    for (int k = 0; k < 3; ++k) {
      areas.push_back(e[(k + 1) % 3] * e[(k + 2) % 3]);
      areas.push_back(areas.back());
    }
  }
  std::discrete_distribution<int> face(areas.begin(), areas.end());
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::Matrix3Xd points(3, n);
  for (int i = 0; i < n; ++i) {
    const int f = face(*rng);
    const auto& [lo, hi] = boxes[static_cast<std::size_t>(f / 6)];
    const int k = (f % 6) / 2;
    Eigen::Vector3d p;
    for (int a = 0; a < 3; ++a) p[a] = lo[a] + u(*rng) * (hi[a] - lo[a]);
    p[k] = f % 2 == 0 ? lo[k] : hi[k];
    points.col(i) = p;
  }
  return points;
}

TEST(DecideViewModeTest, OpenObjectSeenThroughIsASingleView) {
  // The back legs are seen between the front ones, behind the depth of
  // the front legs: that is not occlusion (no point is behind another on
  // its own ray), so the view is a single view and gets completed.
  const auto table = OpenTable();
  for (const double tilt : {0.0, 0.15, -0.2}) {
    const Eigen::Matrix3Xd view = SingleView(table, tilt);
    ASSERT_GT(view.cols(), 1000);
    const ViewDecision d = DecideViewMode(view, Eigen::Vector3d::Zero());
    EXPECT_EQ(d.mode, ViewMode::kSingleView)
        << "tilt " << tilt << ": " << d.reason;
    EXPECT_LT(d.occluded_fraction, 0.1) << "tilt " << tilt;
  }
  // The same table sampled all around is still a full view.
  std::mt19937 rng(1207);
  const Eigen::Matrix3Xd around = AllAround(table, 4000, &rng);
  for (const Eigen::Vector3d& o :
       {Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(0.8, 0.5, 1.2),
        Eigen::Vector3d(0.0, 1.0, 1.0)}) {
    const ViewDecision d = DecideViewMode(around, o);
    EXPECT_EQ(d.mode, ViewMode::kFullView) << o.transpose() << ": " << d.reason;
  }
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
