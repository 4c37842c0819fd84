#include "dsavoid/perception/convex_hull.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "synthetic_shapes.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;
using ::testing::ThrowsMessage;

// Points on the surface of the box |x_i| <= half_i, plus its 8 corners,
// shifted by `offset`.
Eigen::Matrix3Xd BoxPoints(const Eigen::Vector3d& half,
                           const Eigen::Vector3d& offset, int n,
                           std::mt19937* rng) {
  testing::TrueShape box;
  box.kind = testing::TrueShape::kBox;
  box.half = half;
  const testing::Sample s = testing::SampleSurface(box, n, rng);
  Eigen::Matrix3Xd points(3, n + 8);
  points.leftCols(n) = s.points;
  for (int v = 0; v < 8; ++v) {
    points.col(n + v) = Eigen::Vector3d((v & 1) ? half[0] : -half[0],
                                        (v & 2) ? half[1] : -half[1],
                                        (v & 4) ? half[2] : -half[2]);
  }
  return points.colwise() + offset;
}

TEST(ConvexHullTest, BoxHasSixMergedPlanesAndExactVolume) {
  std::mt19937 rng(201);
  const Eigen::Vector3d half(0.1, 0.2, 0.3);
  const Eigen::Vector3d offset(5.0, -3.0, 100.0);  // far from the origin
  const ConvexHull hull = ComputeConvexHull(BoxPoints(half, offset, 500, &rng));
  ASSERT_TRUE(hull.ok()) << hull.message;
  EXPECT_EQ(hull.vertices_C.cols(), 8);
  EXPECT_EQ(hull.triangles.cols(), 12);
  EXPECT_NEAR(hull.volume, 8 * half.prod(), 1e-12);
  EXPECT_NEAR(hull.area, 8 * (0.02 + 0.03 + 0.06), 1e-12);
  ASSERT_EQ(hull.normals_C.cols(), 6);
  for (int j = 0; j < 6; ++j) {
    const Eigen::Vector3d n = hull.normals_C.col(j);
    int axis;
    n.cwiseAbs().maxCoeff(&axis);
    EXPECT_NEAR(std::abs(n[axis]), 1.0, 1e-12);
    EXPECT_NEAR(hull.offsets_C[j], n.dot(offset) + half[axis], 1e-12);
  }
  EXPECT_LE((hull.interior_point_C - offset).norm(), 1e-12);
}

TEST(ConvexHullTest, PlanesContainEveryPointAndMergingStaysOutside) {
  std::mt19937 rng(203);
  testing::TrueShape ellipsoid;
  ellipsoid.kind = testing::TrueShape::kSuperquadric;
  ellipsoid.half = Eigen::Vector3d(0.05, 0.08, 0.1);
  testing::Sample s = testing::SampleSurface(ellipsoid, 2000, &rng);
  std::normal_distribution<double> noise(0.0, 0.001);
  for (int i = 0; i < s.points.cols(); ++i) {
    s.points.col(i) += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  }
  const double true_volume = ellipsoid.Volume();
  int previous_planes = 1 << 30;
  for (double angle : {0.0, 3.0, 10.0, 30.0}) {
    ConvexHullOptions options;
    options.merge_angle_deg = angle;
    options.max_planes = 0;
    const ConvexHull hull = ComputeConvexHull(s.points, options);
    ASSERT_TRUE(hull.ok());
    for (int i = 0; i < s.points.cols(); ++i) {
      const Eigen::VectorXd slack =
          hull.offsets_C - hull.normals_C.transpose() * s.points.col(i);
      ASSERT_GE(slack.minCoeff(), -1e-12) << "angle " << angle;
    }
    EXPECT_LE(hull.normals_C.cols(), previous_planes);
    previous_planes = static_cast<int>(hull.normals_C.cols());
    EXPECT_NEAR(hull.volume / true_volume, 1.0, 0.08);
    std::printf("[ hull     ] merge %4.1f deg: %4d triangles, %4d planes\n",
                angle, static_cast<int>(hull.triangles.cols()),
                previous_planes);
  }
}

TEST(ConvexHullTest, MaxPlanesWidensTheMergeAngle) {
  std::mt19937 rng(204);
  testing::TrueShape ellipsoid;
  ellipsoid.kind = testing::TrueShape::kSuperquadric;
  ellipsoid.half = Eigen::Vector3d(0.05, 0.08, 0.1);
  const testing::Sample s = testing::SampleSurface(ellipsoid, 2000, &rng);
  for (int max_planes : {100, 20}) {
    ConvexHullOptions options;
    options.max_planes = max_planes;
    const ConvexHull hull = ComputeConvexHull(s.points, options);
    ASSERT_TRUE(hull.ok());
    EXPECT_LE(hull.normals_C.cols(), max_planes);
    EXPECT_GT(hull.merge_angle_deg, options.merge_angle_deg);
    for (int i = 0; i < s.points.cols(); ++i) {
      const Eigen::VectorXd slack =
          hull.offsets_C - hull.normals_C.transpose() * s.points.col(i);
      ASSERT_GE(slack.minCoeff(), -1e-12);
    }
    std::printf("[ hull     ] max_planes %3d: %3d planes at %.1f deg\n",
                max_planes, static_cast<int>(hull.normals_C.cols()),
                hull.merge_angle_deg);
  }
}

// CGAL's output order depends on the input order and on memory addresses;
// the hull does not: the same points in another order (the first, the
// reference for accuracy, kept) give a bit-identical hull and planes.
TEST(ConvexHullTest, OutputIsCanonicalWhateverTheInputOrder) {
  std::mt19937 rng(209);
  testing::TrueShape ellipsoid;
  ellipsoid.kind = testing::TrueShape::kSuperquadric;
  ellipsoid.half = Eigen::Vector3d(0.05, 0.08, 0.1);
  const Eigen::Matrix3Xd points =
      testing::SampleSurface(ellipsoid, 1500, &rng).points;
  std::vector<int> order(points.cols());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::shuffle(order.begin() + 1, order.end(), rng);
  Eigen::Matrix3Xd shuffled(3, points.cols());
  for (size_t i = 0; i < order.size(); ++i) {
    shuffled.col(i) = points.col(order[i]);
  }
  ConvexHullOptions options;
  options.max_planes = 40;
  const ConvexHull a = ComputeConvexHull(points, options);
  const ConvexHull b = ComputeConvexHull(shuffled, options);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a.vertices_C, b.vertices_C);
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_EQ(a.normals_C, b.normals_C);
  EXPECT_EQ(a.offsets_C, b.offsets_C);
  EXPECT_EQ(a.volume, b.volume);
  EXPECT_EQ(a.interior_point_C, b.interior_point_C);
}

// Coplanar and collinear points (a box's faces, points on its edges): CGAL
// triangulates each face, and keeps or drops the points on the edges, in
// an order that depends on the input order and memory addresses. The hull
// is the box's 8 corners with each face fanned from its smallest corner,
// whatever the order.
TEST(ConvexHullTest, FlatFacesAreCanonicalWhateverTheInputOrder) {
  std::mt19937 rng(211);
  const Eigen::Vector3d half(0.1, 0.2, 0.3);
  const Eigen::Matrix3Xd box =
      BoxPoints(half, Eigen::Vector3d(0.5, -0.25, 1.0), 400, &rng);
  // Points on the 12 edges (the middle of each, and a quarter along).
  Eigen::Matrix3Xd points(3, box.cols() + 24);
  points.leftCols(box.cols()) = box;
  Eigen::Index k = box.cols();
  for (int axis = 0; axis < 3; ++axis) {
    for (int corner = 0; corner < 4; ++corner) {
      for (double t : {0.0, 0.5}) {
        Eigen::Vector3d p;
        p[axis] = t * half[axis];
        p[(axis + 1) % 3] = (corner & 1) ? half[(axis + 1) % 3]
                                         : -half[(axis + 1) % 3];
        p[(axis + 2) % 3] = (corner & 2) ? half[(axis + 2) % 3]
                                         : -half[(axis + 2) % 3];
        points.col(k++) = p + Eigen::Vector3d(0.5, -0.25, 1.0);
      }
    }
  }
  const ConvexHull a = ComputeConvexHull(points);
  ASSERT_TRUE(a.ok()) << a.message;
  EXPECT_EQ(a.vertices_C.cols(), 8);
  EXPECT_EQ(a.triangles.cols(), 12);
  EXPECT_EQ(a.normals_C.cols(), 6);
  std::vector<int> order(points.cols());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  for (int trial = 0; trial < 8; ++trial) {
    std::shuffle(order.begin() + 1, order.end(), rng);
    Eigen::Matrix3Xd shuffled(3, points.cols());
    for (size_t i = 0; i < order.size(); ++i) {
      shuffled.col(i) = points.col(order[i]);
    }
    const ConvexHull b = ComputeConvexHull(shuffled);
    ASSERT_TRUE(b.ok());
    EXPECT_EQ(a.vertices_C, b.vertices_C) << trial;
    EXPECT_EQ(a.triangles, b.triangles) << trial;
    EXPECT_EQ(a.normals_C, b.normals_C) << trial;
    EXPECT_EQ(a.offsets_C, b.offsets_C) << trial;
    EXPECT_EQ(a.volume, b.volume) << trial;
    EXPECT_EQ(a.area, b.area) << trial;
  }
}

TEST(ConvexHullTest, DegenerateInputsSayWhy) {
  EXPECT_EQ(ComputeConvexHull(Eigen::Matrix3Xd::Random(3, 3)).message,
            "fewer than 4 points (3)");
  Eigen::Matrix3Xd flat = Eigen::Matrix3Xd::Random(3, 50);
  flat.row(2).setConstant(0.5);
  const ConvexHull flat_hull = ComputeConvexHull(flat);
  EXPECT_EQ(flat_hull.status, ConvexHullStatus::kDegenerate);
  EXPECT_FALSE(flat_hull.ok());
  EXPECT_THAT(flat_hull.message, HasSubstr("coplanar"));
  Eigen::Matrix3Xd line(3, 20);
  for (int i = 0; i < 20; ++i) line.col(i) = Eigen::Vector3d(1, 2, 3) * i;
  EXPECT_THAT(ComputeConvexHull(line).message, HasSubstr("collinear"));
  EXPECT_THAT(ComputeConvexHull(Eigen::Matrix3Xd::Ones(3, 10)).message,
              HasSubstr("collinear"));
  // Nearly coplanar: a sheet 1e-14 thick, 1 wide.
  std::mt19937 rng(205);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  Eigen::Matrix3Xd sheet(3, 200);
  for (int i = 0; i < 200; ++i)
    sheet.col(i) = Eigen::Vector3d(u(rng), u(rng), 1e-14 * u(rng));
  EXPECT_THAT(ComputeConvexHull(sheet).message, HasSubstr("nearly coplanar"));
}

TEST(ConvexHullTest, HullPolytopeContainsTheHullWithTheMargin) {
  std::mt19937 rng(207);
  const Eigen::Vector3d half(0.05, 0.1, 0.02);
  const Eigen::Matrix3Xd points =
      BoxPoints(half, Eigen::Vector3d(0.3, 0.2, 1.0), 400, &rng);
  const ConvexHull hull = ComputeConvexHull(points);
  ASSERT_TRUE(hull.ok());
  const double margin = 0.003;
  const double r = 0.05;
  const Polytope envelope = HullPolytope(hull, margin, r);
  EXPECT_EQ(envelope.num_planes(), 6);
  for (int i = 0; i < points.cols(); ++i) {
    const Eigen::Vector3d x = points.col(i) - hull.interior_point_C;
    EXPECT_LE(envelope.Gamma(x), 1.0);
    // The points pushed out by the margin along every axis stay inside.
    const Eigen::Vector3d pushed =
        x + margin * x.cwiseSign().cwiseProduct(Eigen::Vector3d::Ones());
    EXPECT_LE(envelope.PlaneGauge(pushed), 1.0 + 1e-9);
  }
  // Tight: along +x the envelope ends at (half + margin)(1 + r).
  const Eigen::VectorXd tip = envelope.SurfacePoint(Eigen::Vector3d::UnitX());
  EXPECT_NEAR(tip[0], (half[0] + margin) * (1 + r), 1e-9);
}

TEST(ConvexHullTest, RejectsBadArguments) {
  ConvexHullOptions options;
  options.merge_angle_deg = 45;
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_EQ(why, "merge_angle_deg must be in [0, 30], got 45");
  EXPECT_FALSE(options.IsValid(nullptr));
  EXPECT_THAT(
      [&] { ComputeConvexHull(Eigen::Matrix3Xd::Random(3, 10), options); },
      ThrowsMessage<std::invalid_argument>(
          "ComputeConvexHull: options: merge_angle_deg must be in [0, "
          "30], got 45"));
  options.merge_angle_deg = NAN;
  EXPECT_FALSE(options.IsValid(nullptr));
  options = {};
  options.max_planes = 3;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_EQ(why, "max_planes must be 0 (no limit) or >= 4, got 3");
  Eigen::Matrix3Xd bad = Eigen::Matrix3Xd::Random(3, 10);
  bad(0, 4) = INFINITY;
  EXPECT_THAT([&] { ComputeConvexHull(bad); },
              ThrowsMessage<std::invalid_argument>(
                  StartsWith("ComputeConvexHull: point 4 is not finite (inf")));
  const ConvexHull degenerate = ComputeConvexHull(Eigen::Matrix3Xd::Ones(3, 2));
  EXPECT_THAT([&] { HullPolytope(degenerate, 0.0); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("hull.ok() failed (hull.message = fewer than 4")));
  std::mt19937 rng(209);
  const ConvexHull hull = ComputeConvexHull(
      BoxPoints(Eigen::Vector3d::Ones(), Eigen::Vector3d::Zero(), 50, &rng));
  EXPECT_THAT([&] { HullPolytope(hull, -1.0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("margin = -1")));
  EXPECT_THAT([&] { HullPolytope(hull, 0.0, 2.0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("smoothing = 2")));
}

}  // namespace
}  // namespace dsavoid
