#include "dsavoid/perception/envelope_fit.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/shared_data.h"
#include "dsavoid/io/pcd_reader.h"
#include "dsavoid/perception/pipeline.h"
#include "envelope_coverage.h"
#include "synthetic_shapes.h"

namespace dsavoid {
namespace {

using testing::ClusterSpec;
using ::testing::HasSubstr;
using ::testing::StartsWith;
using ::testing::ThrowsMessage;
using testing::TrueShape;

using testing::Coverage;

// Points on the whole true surface, posed.
Eigen::Matrix3Xd TrueSurface(const TrueShape& shape, const Eigen::Vector3d& c,
                             const Eigen::Matrix3d& R, std::mt19937* rng) {
  const testing::Sample s = testing::SampleSurface(shape, 3000, rng);
  return (R * s.points).colwise() + c;
}

TrueShape Box(double x, double y, double z) {
  TrueShape s;
  s.kind = TrueShape::kBox;
  s.half = Eigen::Vector3d(x, y, z);
  return s;
}

TrueShape Cylinder(double radius, double half_height) {
  TrueShape s;
  s.kind = TrueShape::kCylinder;
  s.half = Eigen::Vector3d(radius, radius, half_height);
  return s;
}

TrueShape Ellipsoid(double a, double b, double c) {
  TrueShape s;
  s.kind = TrueShape::kSuperquadric;
  s.half = Eigen::Vector3d(a, b, c);
  return s;
}

TEST(EnvelopeFitTest, FullViewGivesATightSuperquadric) {
  std::mt19937 rng(301);
  for (const TrueShape& shape : {Box(0.04, 0.07, 0.10), Cylinder(0.033, 0.06),
                                 Ellipsoid(0.05, 0.07, 0.09)}) {
    ClusterSpec spec;
    spec.shape = shape;
    spec.noise_sigma = 0.001;
    const Eigen::Vector3d c(0.1, 0.0, 1.0);
    const Eigen::Matrix3d R = testing::RandomRotation3(&rng);
    const testing::Cluster cluster = MakeCluster(spec, c, R, &rng);
    const EnvelopeResult r = FitEnvelope(cluster.points_C);
    EXPECT_EQ(r.type, EnvelopeType::kSuperquadric) << r.fallback_reason;
    EXPECT_EQ(r.fallback_reason, "");
    EXPECT_EQ(r.coverage, 1.0);
    EXPECT_EQ(Coverage(r, cluster.points_C), 1.0);
    EXPECT_GT(r.volume_ratio, 1.0);
    EXPECT_LT(r.volume_ratio, 1.6);
    EXPECT_NEAR(r.volume, r.superquadric->Volume(), 1e-15);
    EXPECT_TRUE(r.fit.IsUsable());
    std::printf(
        "[ envelope ] full view %-12s vol/hull %.3f vol/true %.3f fit %.2f "
        "ms total %.2f ms\n",
        shape.kind == TrueShape::kBox        ? "box"
        : shape.kind == TrueShape::kCylinder ? "cylinder"
                                             : "ellipsoid",
        r.volume_ratio, r.volume / shape.Volume(), r.fit.time_ms, r.time_ms);
  }
}

struct PartialCase {
  const char* name;
  TrueShape shape;
  Eigen::Matrix3d R;
  double min_true_coverage;  // with completion
};

std::vector<PartialCase> PartialCases() {
  std::mt19937 rng(303);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  // Object axes: z up in the object is y in the camera (z forward).
  Eigen::Matrix3d upright;
  upright << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  const Eigen::Matrix3d yaw45 =
      upright * Eigen::AngleAxisd(0.25 * kPi, Eigen::Vector3d::UnitZ())
                    .toRotationMatrix();
  return {
      {"box face-on", Box(0.05, 0.05, 0.05), I, 0.99},
      {"box at 45 deg", Box(0.05, 0.05, 0.08), yaw45, 0.99},
      {"box random", Box(0.04, 0.06, 0.08), testing::RandomRotation3(&rng),
       0.97},
      {"can upright", Cylinder(0.033, 0.06), upright, 0.99},
      {"ellipsoid", Ellipsoid(0.05, 0.06, 0.07), testing::RandomRotation3(&rng),
       0.99},
  };
}

TEST(EnvelopeFitTest, PartialViewsAreCompletedBehindTheVisibleSurface) {
  std::mt19937 rng(305);
  for (const PartialCase& pc : PartialCases()) {
    ClusterSpec spec;
    spec.shape = pc.shape;
    spec.noise_sigma = 0.001;
    spec.partial = true;
    spec.num_points = 1500;
    const Eigen::Vector3d c(0.05, -0.05, 0.8);
    const testing::Cluster cluster = MakeCluster(spec, c, pc.R, &rng);
    const Eigen::Matrix3Xd truth = TrueSurface(pc.shape, c, pc.R, &rng);

    EnvelopeOptions options;
    const EnvelopeResult plain = FitEnvelope(cluster.points_C, options);
    options.partial_view.enabled = true;
    const EnvelopeResult completed = FitEnvelope(cluster.points_C, options);
    EXPECT_EQ(completed.coverage, 1.0);
    EXPECT_EQ(Coverage(completed, cluster.points_C), 1.0);
    EXPECT_GT(completed.num_virtual_points, cluster.points_C.cols() / 2);
    const double true_plain = Coverage(plain, truth);
    const double true_completed = Coverage(completed, truth);
    std::printf(
        "[ partial  ] %-14s %-12s true coverage %.3f (without completion "
        "%.3f) vol/true %.2f vol/hull %.2f%s%s\n",
        pc.name, ToString(completed.type), true_completed, true_plain,
        completed.volume / pc.shape.Volume(), completed.volume_ratio,
        completed.fallback_reason.empty() ? "" : " reason: ",
        completed.fallback_reason.c_str());
    EXPECT_GE(true_completed, pc.min_true_coverage) << pc.name;
    EXPECT_GE(true_completed, true_plain) << pc.name;
    EXPECT_LT(completed.volume / pc.shape.Volume(), 3.0) << pc.name;
  }
}

TEST(EnvelopeFitTest, DegenerateClustersGoToTheHullWithTheReason) {
  std::mt19937 rng(307);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.0002);
  const Eigen::Vector3d c(0.2, 0.1, 1.0);
  const Eigen::Matrix3d R = testing::RandomRotation3(&rng);
  Eigen::Matrix3Xd flat(3, 500), line(3, 500), few(3, 7), same(3, 30);
  for (int i = 0; i < 500; ++i) {
    flat.col(i) =
        c + R * Eigen::Vector3d(0.1 * u(rng), 0.06 * u(rng), noise(rng));
    line.col(i) = c + R * Eigen::Vector3d(0.1 * u(rng), noise(rng), noise(rng));
  }
  for (int i = 0; i < 7; ++i) {
    few.col(i) = c + 0.05 * Eigen::Vector3d(u(rng), u(rng), u(rng));
  }
  same.colwise() = c;
  struct Case {
    const Eigen::Matrix3Xd* points;
    std::string reason_prefix;
  };
  for (const Case& k : {Case{&flat, "degenerate: flat (sigma3/sigma1 = "},
                        Case{&line, "degenerate: collinear (sigma2/sigma1 = "},
                        Case{&few, "too few points: 7 < 20"},
                        Case{&same, "degenerate: all points coincide"}}) {
    const EnvelopeResult r = FitEnvelope(*k.points);
    EXPECT_EQ(r.type, EnvelopeType::kPolytope);
    EXPECT_THAT(r.fallback_reason, StartsWith(k.reason_prefix));
    EXPECT_THAT(r.fit.message, StartsWith("skipped: "));
    EXPECT_EQ(r.coverage, 1.0);
    EXPECT_EQ(Coverage(r, *k.points), 1.0);
    EXPECT_TRUE(r.hull.ok());
    EXPECT_GT(r.volume, 0.0);
    ASSERT_TRUE(r.polytope.has_value());
    std::printf("[ fallback ] %-45s planes %3d volume %.3g\n",
                r.fallback_reason.c_str(), r.polytope->num_planes(), r.volume);
  }
  // The flat cluster is thickened by the noise margin on each side.
  const EnvelopeResult r = FitEnvelope(flat);
  const Eigen::Vector3d up = R.col(2);
  const Eigen::VectorXd top = r.polytope->SurfacePoint(up);
  EXPECT_GT(top.norm(), 0.002 * 2);  // thickness + margin
  EXPECT_LT(top.norm(), 0.002 * 2 * 1.06 + 0.001);
}

TEST(EnvelopeFitTest, FlatButSolidClustersAreNotThickened) {
  // A slab 0.4 x 0.2 x 0.009 m (a door, a knife blade) sampled on its
  // surface: sigma3 / sigma1 < 0.05, "flat", but 9 mm thick, wider than
  // the 2 x 2 mm the copies would give it. Its own hull is used, with the
  // noise margin only (it was thickened by 2 mm each way and then got the
  // margin too: +30 % of volume here).
  std::mt19937 rng(311);
  const Eigen::Matrix3d R = testing::RandomRotation3(&rng);
  const Eigen::Vector3d half(0.2, 0.1, 0.0045);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> face(0, 5);
  Eigen::Matrix3Xd slab(3, 3000);
  for (int i = 0; i < slab.cols(); ++i) {
    Eigen::Vector3d p(u(rng), u(rng), u(rng));
    const int f = i < 2400 ? 4 + i % 2 : face(rng);  // mostly the big faces
    p[f / 2] = f % 2 == 0 ? -1.0 : 1.0;
    slab.col(i) = Eigen::Vector3d(0.3, 0.1, 1.0) + R * half.cwiseProduct(p);
  }
  const EnvelopeResult r = FitEnvelope(slab);
  EXPECT_THAT(r.fallback_reason, StartsWith("degenerate: flat"));
  ASSERT_TRUE(r.hull.ok());
  const ConvexHull own = ComputeConvexHull(slab, EnvelopeOptions().hull);
  ASSERT_TRUE(own.ok());
  EXPECT_NEAR(r.hull.volume, own.volume, 1e-9 * own.volume);
  EXPECT_EQ(Coverage(r, slab), 1.0);
  // Across the slab: half its thickness plus the 2 mm margin (and the
  // smoothing), not plus 4 mm.
  const Eigen::VectorXd top = r.polytope->SurfacePoint(R.col(2));
  EXPECT_GT(top.norm(), 0.0045 + 0.002);
  EXPECT_LT(top.norm(), (0.0045 + 0.002) * 1.06 + 0.0005);
}

TEST(EnvelopeFitTest, LooseOrUnconvergedFitsGoToTheHull) {
  std::mt19937 rng(309);
  // A tetrahedron: no superquadric envelope comes close to its hull.
  const Eigen::Vector3d v[4] = {
      {0.1, 0.1, 0.1}, {0.1, -0.1, -0.1}, {-0.1, 0.1, -0.1}, {-0.1, -0.1, 0.1}};
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  Eigen::Matrix3Xd tetra(3, 1200);
  for (int i = 0; i < 1200; ++i) {
    const int f = i % 4;
    double a = u01(rng), b = u01(rng);
    if (a + b > 1) {
      a = 1 - a;
      b = 1 - b;
    }
    const Eigen::Vector3d& p0 = v[f];
    const Eigen::Vector3d& p1 = v[(f + 1) % 4];
    const Eigen::Vector3d& p2 = v[(f + 2) % 4];
    tetra.col(i) =
        p0 + a * (p1 - p0) + b * (p2 - p0) + Eigen::Vector3d(0, 0, 1);
  }
  const EnvelopeResult loose = FitEnvelope(tetra);
  EXPECT_EQ(loose.type, EnvelopeType::kPolytope);
  EXPECT_THAT(loose.fallback_reason, StartsWith("loose: volume ratio "));
  EXPECT_THAT(loose.fallback_reason, HasSubstr(" > 1.6"));
  EXPECT_TRUE(loose.fit.IsUsable());  // the fit itself was fine
  EXPECT_EQ(loose.coverage, 1.0);
  EXPECT_LT(loose.volume_ratio, 1.4);
  std::printf("[ fallback ] tetrahedron: %s; polytope/hull %.3f, %d planes\n",
              loose.fallback_reason.c_str(), loose.volume_ratio,
              loose.polytope->num_planes());

  ClusterSpec spec;
  spec.shape = Box(0.04, 0.07, 0.10);
  const testing::Cluster box = MakeCluster(
      spec, Eigen::Vector3d(0, 0, 1), testing::RandomRotation3(&rng), &rng);
  EnvelopeOptions options;
  options.superquadric.max_iterations = 1;
  options.superquadric.axis_probe_iterations = 0;
  const EnvelopeResult unconverged = FitEnvelope(box.points_C, options);
  EXPECT_EQ(unconverged.type, EnvelopeType::kPolytope);
  EXPECT_THAT(unconverged.fallback_reason,
              StartsWith("fit did not converge: "));
  EXPECT_EQ(unconverged.coverage, 1.0);
  options = {};
  options.max_volume_ratio = 1.01;
  const EnvelopeResult strict = FitEnvelope(box.points_C, options);
  EXPECT_THAT(strict.fallback_reason, StartsWith("loose: volume ratio 1."));
  EXPECT_THAT(strict.fallback_reason, HasSubstr(" > 1.01"));
  // The hull envelope of a box is tight: within the smoothing (1.05^3) and
  // the 2 mm margin on each face (1.10 for this box).
  EXPECT_LT(strict.volume_ratio, 1.05 * 1.05 * 1.05 * 1.10);
}

TEST(EnvelopeFitTest, ObstacleFromTheEnvelope) {
  std::mt19937 rng(311);
  ClusterSpec spec;
  spec.shape = Cylinder(0.04, 0.08);
  spec.noise_sigma = 0.001;
  const testing::Cluster cluster =
      MakeCluster(spec, Eigen::Vector3d(0.3, 0.2, 1.1),
                  testing::RandomRotation3(&rng), &rng);
  for (double ratio : {1.6, 1.01}) {
    EnvelopeOptions options;
    options.max_volume_ratio = ratio;
    const EnvelopeResult r = FitEnvelope(cluster.points_C, options);
    const Obstacle<3> obstacle = r.MakeObstacle();
    EXPECT_EQ(obstacle.shape().type_name(), ToString(r.type));
    for (int i = 0; i < cluster.points_C.cols(); ++i) {
      EXPECT_LE(obstacle.Gamma(cluster.points_C.col(i)), 1.0);
    }
  }
  EXPECT_STREQ(ToString(EnvelopeType::kSuperquadric), "superquadric");
  EXPECT_STREQ(ToString(EnvelopeType::kPolytope), "polytope");
}

TEST(CompletePartialViewTest, SphereCapIsMirroredOntoTheBackOfTheSphere) {
  // A sphere of radius R at distance D: the visible cap, mirrored along
  // its rays, lands near the far half of the sphere.
  std::mt19937 rng(313);
  const double R = 0.05, D = 1.0;
  const Eigen::Vector3d center(0.0, 0.0, D);
  Eigen::Matrix3Xd cap(3, 2000);
  int k = 0;
  while (k < 2000) {
    const Eigen::Vector3d n = testing::RandomUnit(&rng);
    const Eigen::Vector3d p = center + R * n;
    if (n.dot(-p) > 0) cap.col(k++) = p;
  }
  PartialViewOptions options;
  options.enabled = true;
  const CompletedCloud cloud = CompletePartialView(cap, options);
  EXPECT_GT(cloud.num_virtual, 1900);
  EXPECT_NEAR(cloud.depth_direction_C.z(), 1.0, 1e-2);
  // The reflection centre is the sphere's, up to the tilt of the sampled
  // cap's principal axis (the rim correction R^2 / D is 2.5 mm here).
  EXPECT_LE((cloud.center_C - center).norm(), 0.03 * R);
  EXPECT_NEAR(cloud.center_C.z(), D, 0.4 * R * R / D);
  double max_distance = 0.0;
  int behind = 0;
  for (int i = 2000; i < cloud.points_C.cols(); ++i) {
    const Eigen::Vector3d p = cloud.points_C.col(i);
    max_distance = std::max(max_distance, std::abs((p - center).norm() - R));
    behind += p.z() > D;
  }
  EXPECT_LT(max_distance, 0.05 * R);
  EXPECT_GT(behind, 0.95 * cloud.num_virtual);
  EXPECT_LE((cloud.points_C.leftCols(2000) - cap).norm(), 0.0);
}

TEST(CompletePartialViewTest, HintIsTheCentreUnlessTooShallow) {
  // A square 0.1 wide at z = 1, seen from the origin.
  Eigen::Matrix3Xd face(3, 4);
  face << -0.05, 0.05, 0.05, -0.05, -0.05, -0.05, 0.05, 0.05, 1, 1, 1, 1;
  PartialViewOptions options;
  options.enabled = true;
  const Eigen::Vector3d deep(0.01, 0.02, 1.2);
  CompletedCloud cloud = CompletePartialView(face, options, &deep);
  EXPECT_EQ(cloud.center_C, deep);
  EXPECT_EQ(cloud.num_virtual, 4);
  EXPECT_LE((cloud.points_C.col(4) - (2 * deep - face.col(0))).norm(), 1e-15);
  // A hint in front of the minimum depth (half the width behind the face)
  // is moved back along the depth direction.
  const Eigen::Vector3d shallow(0.0, 0.0, 1.01);
  cloud = CompletePartialView(face, options, &shallow);
  EXPECT_NEAR(cloud.center_C.z(), 1.05, 1e-12);
  const Eigen::Vector3d bad(NAN, 0, 0);
  EXPECT_THAT([&] { CompletePartialView(face, options, &bad); },
              ThrowsMessage<std::invalid_argument>(
                  "CompletePartialView: the centre hint is not finite"));
}

TEST(CompletePartialViewTest, FaceOnBoxGetsTheMinimumDepthAndPlaneProjection) {
  // The front face of a cube, 0.1 wide, at z = 1: deep 0.1 by assumption 2.
  std::mt19937 rng(315);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  Eigen::Matrix3Xd face(3, 400);
  for (int i = 0; i < 400; ++i)
    face.col(i) = Eigen::Vector3d(u(rng), u(rng), 1.0);
  PartialViewOptions options;
  options.enabled = true;
  CompletedCloud cloud = CompletePartialView(face, options);
  const double width = face.row(0).maxCoeff() - face.row(0).minCoeff();
  EXPECT_NEAR(cloud.points_C.row(2).maxCoeff() - 1.0, width, 0.01 * width);
  options.min_depth_ratio = 3.0;
  cloud = CompletePartialView(face, options);
  EXPECT_NEAR(cloud.points_C.row(2).maxCoeff() - 1.0, 3 * width, 0.03 * width);
  // A support plane y = -0.2 (normal +y): every point gets its foot there.
  options.extend_to_support_plane = true;
  options.support_plane_C = Eigen::Vector4d(0, 1, 0, 0.2);
  cloud = CompletePartialView(face, options);
  EXPECT_EQ(cloud.num_virtual, 3 * 400);
  EXPECT_NEAR(cloud.points_C.row(1).minCoeff(), -0.2, 1e-12);
  // Disabled: a copy.
  options = {};
  cloud = CompletePartialView(face, options);
  EXPECT_EQ(cloud.num_virtual, 0);
  EXPECT_EQ(cloud.points_C, face);
}

TEST(CompletePartialViewTest, RaysAreClosedAtTheDepthBound) {
  // The front face of a cube, 0.1 wide, at z = 1, seen from the origin:
  // each point's twin lies on its own ray, on the plane z = 1 + 1.2 x 0.1
  // x sqrt(2) (the largest width is the diagonal).
  std::mt19937 rng(317);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  Eigen::Matrix3Xd face(3, 400);
  for (int i = 0; i < 400; ++i) {
    face.col(i) = Eigen::Vector3d(u(rng), u(rng), 1.0);
  }
  PartialViewOptions options;
  options.enabled = true;
  options.mode = CompletionMode::kRays;
  const CompletedCloud cloud = CompletePartialView(face, options);
  EXPECT_EQ(cloud.mode, CompletionMode::kRays);
  EXPECT_EQ(cloud.num_virtual, 400);
  EXPECT_NEAR(cloud.depth_direction_C.z(), 1.0, 1e-3);
  double length = 0.0;
  for (int i = 0; i < 400; ++i) {
    for (int j = 0; j < 400; ++j) {
      length = std::max(length, (face.col(i) - face.col(j)).norm());
    }
  }
  const double z_back = 1.0 + 1.2 * length;
  for (int i = 0; i < 400; ++i) {
    const Eigen::Vector3d p = face.col(i);
    const Eigen::Vector3d twin = cloud.points_C.col(400 + i);
    EXPECT_NEAR(twin.normalized().dot(p.normalized()), 1.0, 1e-12);
    // The view axis is within a degree of z: the back plane's depth along
    // z is within 1 % of the bound.
    EXPECT_NEAR(twin.z(), z_back, 0.01 * (z_back - 1.0));
  }
  // A point behind the viewpoint: the mirror instead.
  Eigen::Matrix3Xd around = face;
  around.col(0).z() = -1.0;
  EXPECT_EQ(CompletePartialView(around, options).mode, CompletionMode::kMirror);
  EXPECT_STREQ(ToString(CompletionMode::kRays), "rays");
  EXPECT_STREQ(ToString(CompletionMode::kMirror), "mirror");
  options.ray_depth_ratio = 0.0;
  EXPECT_THAT([&] { CompletePartialView(face, options); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("ray_depth_ratio must be finite and > 0, got 0")));
}

// n points of a strip 0.04 wide on the floor y = -0.05, from z = 1 to 1.3
// (seen from the origin it shows more depth than width), and ray-completion
// options.
Eigen::Matrix3Xd FloorStrip(int n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> x(-0.02, 0.02), z(1.0, 1.3);
  Eigen::Matrix3Xd strip(3, n);
  for (int i = 0; i < n; ++i) {
    strip.col(i) = Eigen::Vector3d(x(rng), -0.05, z(rng));
  }
  return strip;
}

PartialViewOptions RayOptions() {
  PartialViewOptions options;
  options.enabled = true;
  options.mode = CompletionMode::kRays;
  return options;
}

TEST(CompletePartialViewTest, RaysScaleWithTheVisibleDepth) {
  // The strip shows more depth (about 0.3) than width (about 0.04), so the
  // back plane lies 1.2 x its visible depth behind its front, not at its
  // deepest point.
  const Eigen::Matrix3Xd strip = FloorStrip(400, 323);
  PartialViewOptions options = RayOptions();
  const CompletedCloud cloud = CompletePartialView(strip, options);
  ASSERT_EQ(cloud.mode, CompletionMode::kRays);
  const Eigen::Vector3d v = cloud.depth_direction_C;
  const Eigen::RowVectorXd depth = v.transpose() * strip;
  const double z_front = depth.minCoeff();
  const double visible_depth = depth.maxCoeff() - z_front;
  ASSERT_GT(visible_depth, 0.25);
  const double z_back = z_front + 1.2 * visible_depth;
  for (int i = 0; i < 400; ++i) {
    const Eigen::Vector3d twin = cloud.points_C.col(400 + i);
    EXPECT_NEAR(twin.normalized().dot(strip.col(i).normalized()), 1.0, 1e-12);
    EXPECT_NEAR(v.dot(twin), z_back, 1e-9);
  }
  // Behind the deepest visible point by 0.2 x the visible depth (the rule
  // before put the plane at that point).
  EXPECT_NEAR(z_back - depth.maxCoeff(), 0.2 * visible_depth, 1e-12);
  // A ratio below 1 still reaches the deepest visible point.
  options.ray_depth_ratio = 0.5;
  const CompletedCloud shallow = CompletePartialView(strip, options);
  EXPECT_NEAR(v.dot(Eigen::Vector3d(shallow.points_C.col(400))),
              depth.maxCoeff(), 1e-9);
  EXPECT_NEAR(cloud.back_depth, z_back, 1e-12);
}

// A given back plane (FitDecomposedEnvelope's parts of a ray-completed
// view): the twins lie on it along the given axis, whatever the points
// would measure, and never in front of the deepest point.
TEST(CompletePartialViewTest, RaysToAGivenBackPlane) {
  const Eigen::Matrix3Xd strip = FloorStrip(200, 324);
  PartialViewOptions options = RayOptions();
  options.back_axis_C = Eigen::Vector3d(0, 0, 1);
  options.back_depth = 2.0;
  const CompletedCloud cloud = CompletePartialView(strip, options);
  ASSERT_EQ(cloud.mode, CompletionMode::kRays);
  EXPECT_EQ(cloud.depth_direction_C, options.back_axis_C);
  EXPECT_EQ(cloud.back_depth, 2.0);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d twin = cloud.points_C.col(200 + i);
    EXPECT_NEAR(twin.normalized().dot(strip.col(i).normalized()), 1.0, 1e-12);
    EXPECT_NEAR(twin.z(), 2.0, 1e-12);
  }
  options.back_depth = 1.1;  // in front of the deepest point (1.3)
  const CompletedCloud deepest = CompletePartialView(strip, options);
  EXPECT_NEAR(deepest.back_depth, strip.row(2).maxCoeff(), 1e-12);
  EXPECT_NEAR(deepest.points_C(2, 200), strip.row(2).maxCoeff(), 1e-12);
}

// FitEnvelope with the ray completion on a single view of `shape` at (c,
// R) seen from the origin (1500 points, noise 0.5 mm); returns the fit's
// coverage of the whole true surface.
double RayCompletedTrueCoverage(const TrueShape& shape,
                                const Eigen::Vector3d& c,
                                const Eigen::Matrix3d& R, std::mt19937* rng,
                                EnvelopeResult* r) {
  ClusterSpec spec;
  spec.shape = shape;
  spec.noise_sigma = 0.0005;
  spec.partial = true;
  spec.num_points = 1500;
  const testing::Cluster cluster = MakeCluster(spec, c, R, rng);
  const Eigen::Matrix3Xd truth = TrueSurface(shape, c, R, rng);
  EnvelopeOptions options;
  options.partial_view.enabled = true;
  options.partial_view.mode = CompletionMode::kRays;
  *r = FitEnvelope(cluster.points_C, options);
  return Coverage(*r, truth);
}

// An object seen along its length: a bar 0.04 x 0.04 x 0.3, its axis 20
// degrees off the view. Its far corner on the hidden side lies 0.04 sin 20
// = 1.4 cm behind the deepest visible point, and the completion reaches
// it (with the back plane at the deepest visible point, the rule before,
// the true coverage was 0.979).
TEST(EnvelopeFitTest, RayCompletionContainsAnObjectSeenAlongItsLength) {
  std::mt19937 rng(325);
  const Eigen::Matrix3d tilt =
      Eigen::AngleAxisd(20.0 * kPi / 180.0, Eigen::Vector3d::UnitX())
          .toRotationMatrix();
  EnvelopeResult r;
  const double true_coverage = RayCompletedTrueCoverage(
      Box(0.02, 0.02, 0.15), Eigen::Vector3d(0.0, 0.0, 0.8), tilt, &rng, &r);
  EXPECT_EQ(r.coverage, 1.0);
  EXPECT_EQ(true_coverage, 1.0);
}

// The ray completion contains the whole object when it is at most 1.2
// times its largest visible width deep: a cube seen across a corner (1.06
// times), a cylinder and an ellipsoid in the same pose.
TEST(EnvelopeFitTest, RayCompletionContainsTheWholeObject) {
  std::mt19937 rng(319);
  const Eigen::Matrix3d corner =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d(1, 1, 1).normalized(),
                                         Eigen::Vector3d(0, 0, -1))
          .toRotationMatrix();
  for (const TrueShape& shape : {Box(0.05, 0.05, 0.05), Cylinder(0.03, 0.08),
                                 Ellipsoid(0.05, 0.06, 0.07)}) {
    EnvelopeResult r;
    const double true_coverage = RayCompletedTrueCoverage(
        shape, Eigen::Vector3d(0.05, -0.05, 0.8), corner, &rng, &r);
    EXPECT_EQ(r.coverage, 1.0);
    std::printf("[ rays     ] %-9s %-12s true coverage %.4f vol/true %.2f\n",
                shape.kind == TrueShape::kBox        ? "box"
                : shape.kind == TrueShape::kCylinder ? "cylinder"
                                                     : "ellipsoid",
                ToString(r.type), true_coverage, r.volume / shape.Volume());
    EXPECT_GE(true_coverage, 0.999);
    // The cost: the silhouette's cone to 1.2 x its largest width (measured
    // 2.4-4.7 x the true volume).
    EXPECT_LT(r.volume / shape.Volume(), 6.0);
  }
}

// The choice (EnvelopeOptions::superquadric_factor): the superquadric only
// if it is at most the factor times the polytope envelope.
TEST(EnvelopeFitTest, SuperquadricOnlyWithinTheFactorOfThePolytope) {
  std::mt19937 rng(321);
  std::vector<testing::Cluster> clusters;
  for (const TrueShape& shape : {Box(0.04, 0.07, 0.10), Cylinder(0.033, 0.06),
                                 Ellipsoid(0.05, 0.07, 0.09)}) {
    ClusterSpec spec;
    spec.shape = shape;
    spec.noise_sigma = 0.001;
    clusters.push_back(MakeCluster(spec, Eigen::Vector3d(0.1, 0, 1),
                                   testing::RandomRotation3(&rng), &rng));
  }
  // A tetrahedron's surface: no superquadric comes near its hull.
  Eigen::Matrix3d corners;
  corners << 0.1, 0, 0, 0, 0.1, 0, 0, 0, 0.1;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  testing::Cluster tetra;
  tetra.points_C.resize(3, 2000);
  for (int i = 0; i < 2000; ++i) {
    double a = u(rng), b = u(rng);
    if (a + b > 1) {
      a = 1 - a;
      b = 1 - b;
    }
    const int face = i % 4;
    const Eigen::Vector3d p0 =
        face == 3 ? Eigen::Vector3d(corners.col(0)) : Eigen::Vector3d::Zero();
    const Eigen::Vector3d p1 = corners.col((face + 1) % 3);
    const Eigen::Vector3d p2 = corners.col((face + 2) % 3);
    tetra.points_C.col(i) =
        Eigen::Vector3d(0.1, 0, 1) + p0 + a * (p1 - p0) + b * (p2 - p0);
  }
  clusters.push_back(tetra);
  int polytopes = 0;
  for (const testing::Cluster& cluster : clusters) {
    EnvelopeOptions options;
    options.max_volume_ratio = 10.0;  // no cap
    options.superquadric_factor = 100.0;
    const EnvelopeResult sq = FitEnvelope(cluster.points_C, options);
    ASSERT_EQ(sq.type, EnvelopeType::kSuperquadric) << sq.fallback_reason;
    options.superquadric_factor = 1.0;
    options.max_volume_ratio = 1.0 + 1e-9;
    const EnvelopeResult poly = FitEnvelope(cluster.points_C, options);
    ASSERT_EQ(poly.type, EnvelopeType::kPolytope);
    for (double factor : {1.0, 1.1, 1.3}) {
      options = {};
      options.max_volume_ratio = 10.0;
      options.superquadric_factor = factor;
      const EnvelopeResult r = FitEnvelope(cluster.points_C, options);
      EXPECT_EQ(r.coverage, 1.0);
      if (sq.volume <= factor * poly.volume) {
        EXPECT_EQ(r.type, EnvelopeType::kSuperquadric);
        EXPECT_EQ(r.volume, sq.volume);
        EXPECT_FALSE(r.polytope.has_value());
      } else {
        ++polytopes;
        EXPECT_EQ(r.type, EnvelopeType::kPolytope);
        EXPECT_EQ(r.volume, poly.volume);
        EXPECT_THAT(r.fallback_reason,
                    StartsWith("larger than the polytope: volume ratio "));
        EXPECT_FALSE(r.superquadric.has_value());
      }
    }
  }
  EXPECT_GT(polytopes, 0);
}

TEST(PolytopeVolumeLowerBoundTest, IsTheSteinerTermOfTheHull) {
  Eigen::Matrix3Xd cube(3, 8);
  for (int i = 0; i < 8; ++i) {
    cube.col(i) = Eigen::Vector3d(0.1 * (i & 1), 0.1 * ((i >> 1) & 1),
                                  0.1 * ((i >> 2) & 1));
  }
  const ConvexHull hull = ComputeConvexHull(cube);
  ASSERT_TRUE(hull.ok());
  EXPECT_NEAR(PolytopeVolumeLowerBound(hull, 0.002), 1e-3 + 0.002 * 0.06,
              1e-12);
  EXPECT_EQ(PolytopeVolumeLowerBound(hull, 0.0), hull.volume);
  EXPECT_THAT([&] { PolytopeVolumeLowerBound(ConvexHull{}, 0.002); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("hull.ok()")));
  EXPECT_THAT([&] { PolytopeVolumeLowerBound(hull, -1.0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("noise_margin")));
}

// The bound is below the polytope envelope's volume as FitEnvelope
// estimates it, so the superquadrics it accepts without that estimate are
// those the full comparison keeps (sq <= superquadric_factor x polytope).
TEST(PolytopeVolumeLowerBoundTest, IsBelowThePolytopeEnvelopeItDecidesFor) {
  std::mt19937 rng(99);
  int early = 0;
  for (double scale : {0.5, 1.0, 2.0}) {
    for (const TrueShape& shape :
         {Box(0.04 * scale, 0.07 * scale, 0.10 * scale),
          Cylinder(0.033 * scale, 0.06 * scale),
          Ellipsoid(0.05 * scale, 0.07 * scale, 0.09 * scale)}) {
      ClusterSpec spec;
      spec.shape = shape;
      spec.noise_sigma = 0.001;
      const testing::Cluster cluster =
          MakeCluster(spec, Eigen::Vector3d(0.1, 0, 1),
                      testing::RandomRotation3(&rng), &rng);
      EnvelopeOptions options;
      options.max_volume_ratio = 1.0 + 1e-9;  // the polytope, always
      const EnvelopeResult poly = FitEnvelope(cluster.points_C, options);
      ASSERT_EQ(poly.type, EnvelopeType::kPolytope);
      const double bound =
          PolytopeVolumeLowerBound(poly.hull, options.noise_margin);
      EXPECT_GE(bound, poly.hull_volume);
      EXPECT_LE(bound, poly.volume);
      const EnvelopeResult r = FitEnvelope(cluster.points_C);
      if (r.type == EnvelopeType::kSuperquadric) {
        EXPECT_LE(r.volume, 1.1 * poly.volume);
        // Kept on the bound alone (over 1.1 x the hull, the old test).
        early += r.volume_ratio > 1.1 && r.volume <= 1.1 * bound;
      }
    }
  }
  EXPECT_GT(early, 0);
}

TEST(EnvelopeFitTest, RejectsBadOptionsAndPoints) {
  const Eigen::Matrix3Xd points = Eigen::Matrix3Xd::Random(3, 30);
  const auto expect_error = [&](const EnvelopeOptions& o,
                                const std::string& message) {
    std::string why;
    EXPECT_FALSE(o.IsValid(&why));
    EXPECT_EQ(why, message);
    EXPECT_FALSE(o.IsValid(nullptr));
    EXPECT_THAT([&] { FitEnvelope(points, o); },
                ThrowsMessage<std::invalid_argument>("FitEnvelope: options: " +
                                                     message));
  };
  EnvelopeOptions o;
  EXPECT_TRUE(o.IsValid(nullptr));
  o.superquadric.max_iterations = 0;
  expect_error(o, "superquadric: max_iterations must be >= 1, got 0");
  o = {};
  o.hull.merge_angle_deg = -1;
  expect_error(o, "hull: merge_angle_deg must be in [0, 30], got -1");
  o = {};
  o.partial_view.min_depth_ratio = -1;
  expect_error(o,
               "partial_view: min_depth_ratio must be finite and >= 0, got -1");
  o = {};
  o.partial_view.viewpoint_C.x() = NAN;
  expect_error(o, "partial_view: viewpoint must be finite");
  o = {};
  o.partial_view.extend_to_support_plane = true;
  o.partial_view.support_plane_C = Eigen::Vector4d(0, 0, 2, 0);
  expect_error(o,
               "partial_view: support_plane must be finite with a unit "
               "normal, got 0 0 2 0");
  o = {};
  o.noise_margin = -0.1;
  expect_error(o, "noise_margin must be finite and >= 0, got -0.1");
  o = {};
  o.max_volume_ratio = 1.0;
  expect_error(o, "max_volume_ratio must be finite and > 1, got 1");
  o = {};
  o.superquadric_factor = 0.9;
  expect_error(o, "superquadric_factor must be finite and >= 1, got 0.9");
  o = {};
  o.flat_ratio = 1.0;
  expect_error(o, "flat_ratio must be in [0, 1), got 1");
  o = {};
  o.collinear_ratio = NAN;
  expect_error(o, "collinear_ratio must be in [0, 1), got nan");
  o = {};
  o.min_thickness = 0;
  expect_error(o, "min_thickness must be finite and > 0, got 0");
  o = {};
  o.partial_view_size_weight = -1;
  expect_error(o, "partial_view_size_weight must be finite and >= 0, got -1");
  o = {};
  o.min_points = 0;
  expect_error(o, "min_points must be >= 1, got 0");
  o = {};
  o.polytope_smoothing = 0;
  expect_error(o, "polytope_smoothing must be in [0.0001, 1], got 0");

  EXPECT_THAT([&] { FitEnvelope(Eigen::Matrix3Xd(3, 0)); },
              ThrowsMessage<std::invalid_argument>("FitEnvelope: no points"));
  Eigen::Matrix3Xd bad = points;
  bad(2, 3) = NAN;
  EXPECT_THAT([&] { FitEnvelope(bad); },
              ThrowsMessage<std::invalid_argument>(
                  StartsWith("FitEnvelope: point 3 is not finite (")));
  PartialViewOptions pv;
  pv.enabled = true;
  EXPECT_THAT([&] { CompletePartialView(bad, pv); },
              ThrowsMessage<std::invalid_argument>(
                  StartsWith("CompletePartialView: point 3 is not finite")));
  pv.min_depth_ratio = INFINITY;
  EXPECT_THAT([&] { CompletePartialView(points, pv); },
              ThrowsMessage<std::invalid_argument>(
                  "CompletePartialView: options: min_depth_ratio must be "
                  "finite and >= 0, got inf"));
  pv = {};
  pv.enabled = true;
  Eigen::Matrix3Xd around(3, 2);
  around << 1, -1, 0, 0, 0, 0;
  EXPECT_THAT([&] { CompletePartialView(around, pv); },
              ThrowsMessage<std::invalid_argument>(
                  "CompletePartialView: the points' centroid is at the "
                  "viewpoint"));
}

// Real scans (skipped without ../shared/data, as in pipeline_test.cc).
std::string DataFile(const std::string& name) {
  return testing_data::SharedData("pcd/" + name).string();
}

// The envelope of the single object of `file` as the pipeline fits it
// (default config, the PCD VIEWPOINT, the plane if found), with the
// fallback threshold `max_volume_ratio` and `superquadric_factor`.
EnvelopeResult FitScanObject(const std::string& file, double max_volume_ratio,
                             Eigen::Matrix3Xd* points,
                             double superquadric_factor = 100.0) {
  const PointCloud cloud = ReadPcd(DataFile(file));
  const PerceptionConfig config;
  const PerceptionResult r = RunPerception(cloud, config);
  EXPECT_EQ(r.objects.size(), 1u) << file;
  if (r.objects.empty()) return {};
  EnvelopeOptions options = config.fit.envelope;
  options.max_volume_ratio = max_volume_ratio;
  options.superquadric_factor = superquadric_factor;
  options.partial_view.viewpoint_C = cloud.viewpoint_origin;
  if (r.plane) {
    options.partial_view.support_plane_C << r.plane->plane.normal_C,
        r.plane->plane.offset;
  } else {
    options.partial_view.extend_to_support_plane = false;
  }
  *points = r.objects[0].points_C;
  return FitEnvelope(*points, options);
}

// milk.pcd: a carton seen across an edge (two faces visible, about 0.12 x
// 0.10 x 0.245 m). It used to be loose (ratio 2.19, a diamond-shaped
// cross-section and a reflection centre 8 cm too deep); it now gets a
// box-like superquadric, 1.43 times its completed hull (whose own
// minimum-volume box is 1.33 times the hull). The default choice
// (superquadric_factor 1.1) takes the hull polytope, 1.26 times the hull:
// the superquadric is tested here with the choice left out.
TEST(EnvelopeFitRealScanTest, MilkCartonGetsATightBoxLikeSuperquadric) {
  DSAVOID_REQUIRE_SHARED(DataFile("milk.pcd"));
  Eigen::Matrix3Xd points;
  const EnvelopeResult r =
      FitScanObject("milk.pcd", EnvelopeOptions{}.max_volume_ratio, &points);
  ASSERT_EQ(r.type, EnvelopeType::kSuperquadric) << r.fallback_reason;
  EXPECT_EQ(r.coverage, 1.0);
  EXPECT_EQ(Coverage(r, points), 1.0);
  EXPECT_LT(r.volume_ratio, 1.45);
  EXPECT_LE(std::max(r.superquadric->eps1(), r.superquadric->eps2()), 0.6);
  // The completed carton: at most 1.5 times the visible faces' box.
  EXPECT_LT(r.hull_volume, 1.5 * 0.12 * 0.10 * 0.245);
  std::printf("[ realscan ] milk: %s ratio %.3f eps %.2f %.2f hull %.3g m^3\n",
              ToString(r.type), r.volume_ratio, r.superquadric->eps1(),
              r.superquadric->eps2(), r.hull_volume);
  const EnvelopeResult chosen =
      FitScanObject("milk.pcd", EnvelopeOptions{}.max_volume_ratio, &points,
                    EnvelopeOptions{}.superquadric_factor);
  EXPECT_EQ(chosen.type, EnvelopeType::kPolytope);
  EXPECT_EQ(Coverage(chosen, points), 1.0);
  EXPECT_LT(chosen.volume, r.volume);
  std::printf("[ realscan ] milk, default choice: %s ratio %.3f (%s)\n",
              ToString(chosen.type), chosen.volume_ratio,
              chosen.fallback_reason.c_str());
}

// table_scene_mug_stereo_textured.pcd: the mug (a cylinder with a handle,
// seen from above at an angle). The single-view completion mirrors the
// handle to the other side (the mug is not centrally symmetric), so its
// completed hull is not a cylinder: its minimum-volume box is 1.38 times
// the hull, and the best superquadric found is about 1.62 times the hull
// (it was 8.3 when the mirrored points reached 6 cm under the table).
// With the default limit 1.6 the hull polytope is used; with 1.8 the
// superquadric is kept and contains every point.
TEST(EnvelopeFitRealScanTest, MugGetsANearlyTightSuperquadric) {
  const std::string file = "table_scene_mug_stereo_textured.pcd";
  DSAVOID_REQUIRE_SHARED(DataFile(file));
  Eigen::Matrix3Xd points;
  const EnvelopeResult r = FitScanObject(file, 1.8, &points);
  ASSERT_EQ(r.type, EnvelopeType::kSuperquadric) << r.fallback_reason;
  EXPECT_EQ(r.coverage, 1.0);
  EXPECT_EQ(Coverage(r, points), 1.0);
  EXPECT_LT(r.volume_ratio, 1.75);
  EXPECT_LT(r.superquadric->axes().maxCoeff(), 0.12);
  std::printf("[ realscan ] mug: %s ratio %.3f eps %.2f %.2f hull %.3g m^3\n",
              ToString(r.type), r.volume_ratio, r.superquadric->eps1(),
              r.superquadric->eps2(), r.hull_volume);
}

}  // namespace
}  // namespace dsavoid
