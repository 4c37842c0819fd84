#include "dsavoid/core/polytope.h"

#include <cmath>
#include <random>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "dsavoid/core/modulator.h"
#include "test_utils.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

Eigen::VectorXd NumericGradient(const Shape& shape, const Eigen::VectorXd& x) {
  const double h = 1e-7 * std::max(1.0, x.norm());
  Eigen::VectorXd g(x.size());
  for (int i = 0; i < x.size(); ++i) {
    Eigen::VectorXd xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    g[i] = (shape.Gamma(xp) - shape.Gamma(xm)) / (2 * h);
  }
  return g;
}

// A polytope with its vertices, for containment tests.
struct TestPolytope {
  Eigen::MatrixXd normals;   // d x m
  Eigen::VectorXd offsets;   // m
  Eigen::MatrixXd vertices;  // d x k
};

// The box |x_i| <= half[i] shifted by -center (so the origin is inside),
// then rotated by R: planes and all 2^d vertices.
TestPolytope Box(const Eigen::VectorXd& half, const Eigen::VectorXd& center,
                 const Eigen::MatrixXd& R) {
  const int d = static_cast<int>(half.size());
  TestPolytope p;
  p.normals.resize(d, 2 * d);
  p.offsets.resize(2 * d);
  for (int i = 0; i < d; ++i) {
    for (int sign = 0; sign < 2; ++sign) {
      const double s = sign == 0 ? 1.0 : -1.0;
      p.normals.col(2 * i + sign) = s * R.col(i) * (1.0 + i);  // unnormalised
      p.offsets[2 * i + sign] = (half[i] - s * center[i]) * (1.0 + i);
    }
  }
  p.vertices.resize(d, 1 << d);
  for (int v = 0; v < (1 << d); ++v) {
    Eigen::VectorXd corner(d);
    for (int i = 0; i < d; ++i) corner[i] = (v >> i & 1) ? half[i] : -half[i];
    p.vertices.col(v) = R * (corner - center);
  }
  return p;
}

// The convex hull of random points on an ellipsoid, given by its planes
// through all facets (brute force; small inputs only), with vertices.
TestPolytope RandomPolytope3(int num_points, std::mt19937* rng) {
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < num_points; ++i) {
    const Eigen::VectorXd u = testing::RandomDirection(3, rng);
    points.push_back(Eigen::Vector3d(1.0 * u[0], 0.6 * u[1], 0.3 * u[2]) +
                     Eigen::Vector3d(0.05, -0.02, 0.01));
  }
  std::vector<Eigen::Vector3d> normals;
  std::vector<double> offsets;
  const int n = static_cast<int>(points.size());
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      for (int c = b + 1; c < n; ++c) {
        Eigen::Vector3d nrm =
            (points[b] - points[a]).cross(points[c] - points[a]);
        if (nrm.norm() < 1e-9) continue;
        nrm.normalize();
        double off = nrm.dot(points[a]);
        if (off < 0) {
          nrm = -nrm;
          off = -off;
        }
        bool facet = true;
        for (const Eigen::Vector3d& p : points) {
          if (nrm.dot(p) > off + 1e-12) {
            facet = false;
            break;
          }
        }
        if (facet) {
          normals.push_back(nrm);
          offsets.push_back(off);
        }
      }
    }
  }
  TestPolytope p;
  p.normals.resize(3, static_cast<int>(normals.size()));
  p.offsets.resize(static_cast<int>(normals.size()));
  for (size_t j = 0; j < normals.size(); ++j) {
    p.normals.col(j) = normals[j];
    p.offsets[j] = offsets[j];
  }
  p.vertices.resize(3, n);
  for (int i = 0; i < n; ++i) p.vertices.col(i) = points[i];
  return p;
}

std::vector<TestPolytope> TestPolytopes() {
  std::mt19937 rng(41);
  std::vector<TestPolytope> list;
  list.push_back(Box(Eigen::Vector2d(1.0, 0.5), Eigen::Vector2d(0.2, -0.1),
                     testing::RandomRotation(2, &rng)));
  list.push_back(Box(Eigen::Vector3d(0.3, 0.6, 1.0),
                     Eigen::Vector3d(0.1, 0.2, -0.5),
                     testing::RandomRotation(3, &rng)));
  Eigen::VectorXd half(7), center(7);
  for (int i = 0; i < 7; ++i) {
    half[i] = 0.5 + 0.1 * i;
    center[i] = 0.05 * (i - 3);
  }
  list.push_back(Box(half, center, testing::RandomRotation(7, &rng)));
  list.push_back(RandomPolytope3(12, &rng));
  list.push_back(RandomPolytope3(30, &rng));
  return list;
}

TEST(PolytopeTest, FacetIsPushedOutByExactlyTheSmoothing) {
  const Polytope box(
      (Eigen::MatrixXd(3, 6) << 1, -1, 0, 0, 0, 0, 0, 0, 2, -2, 0, 0, 0, 0, 0,
       0, 1, -1)
          .finished(),
      (Eigen::VectorXd(6) << 1.0, 1.0, 1.0, 1.0, 0.5, 0.5).finished(), 0.1);
  // Facet centre x = 1 (plane x <= 1): Gamma = (1 / 1.1)^2 there, and the
  // envelope crosses the x axis at 1.1.
  EXPECT_NEAR(box.Gamma(Eigen::Vector3d(1.0, 0.0, 0.0)), 1.0 / 1.21, 1e-15);
  EXPECT_NEAR(box.SurfacePoint(Eigen::Vector3d(1, 0, 0))[0], 1.1, 1e-11);
  EXPECT_NEAR(box.SurfacePoint(Eigen::Vector3d(0, -1, 0))[1], -0.55, 1e-11);
  EXPECT_EQ(box.Gamma(Eigen::Vector3d::Zero()), 0.0);
  EXPECT_DOUBLE_EQ(box.inflation_bound(), 1.1);
  EXPECT_DOUBLE_EQ(box.PlaneGauge(Eigen::Vector3d(0.5, 0.0, 0.25)), 0.5);
  EXPECT_EQ(box.type_name(), "polytope");
  EXPECT_EQ(box.num_planes(), 6);
  // The vertex (1, 0.5, 0.5): three facets active, well inside the bound.
  const double at_vertex = box.Gamma(Eigen::Vector3d(1.0, 0.5, 0.5));
  EXPECT_LT(at_vertex, 1.0);
  // Along the vertex ray the envelope is at s (1, .5, .5) with
  // 3 (s - 1)^2 = r^2: s = 1 + r / sqrt(3).
  const Eigen::VectorXd corner =
      box.SurfacePoint(Eigen::Vector3d(1.0, 0.5, 0.5));
  EXPECT_NEAR(corner[0], 1.0 + 0.1 / std::sqrt(3.0), 1e-11);
}

TEST(PolytopeTest, ContainsVerticesAndStaysWithinTheInflationBound) {
  std::mt19937 rng(43);
  for (const TestPolytope& t : TestPolytopes()) {
    for (double r :
         {kMinPolytopeSmoothing, 0.01, kDefaultPolytopeSmoothing, 0.3, 1.0}) {
      const Polytope p(t.normals, t.offsets, r);
      const int d = p.dimension();
      for (int v = 0; v < t.vertices.cols(); ++v) {
        EXPECT_LE(p.Gamma(t.vertices.col(v)), 1.0 + 1e-12)
            << "d = " << d << " r = " << r;
        EXPECT_LE(p.PlaneGauge(t.vertices.col(v)), 1.0 + 1e-12);
      }
      // Every envelope point satisfies 1 <= h <= 1 + r.
      double worst = 0.0;
      for (int trial = 0; trial < 200; ++trial) {
        const Eigen::VectorXd x =
            p.SurfacePoint(testing::RandomDirection(d, &rng));
        const double h = p.PlaneGauge(x);
        EXPECT_GE(h, 1.0 - 1e-10);
        EXPECT_LE(h, 1.0 + r + 1e-10);
        worst = std::max(worst, h);
      }
      // The bound is reached along a facet normal through its foot point
      // when the facet is large compared with r (its neighbours inactive
      // there): always for boxes, for small r on the random hulls.
      const bool reached = t.vertices.cols() == (1 << d) || r <= 0.05;
      for (int j = 0; j < p.num_planes(); ++j) {
        const Eigen::VectorXd n = t.normals.col(j);
        const Eigen::VectorXd foot = n * (t.offsets[j] / n.squaredNorm());
        const Eigen::VectorXd x = p.SurfacePoint(foot);
        worst = std::max(worst, p.PlaneGauge(x));
      }
      EXPECT_LE(worst, 1.0 + r + 1e-10);
      if (reached) {
        EXPECT_NEAR(worst, 1.0 + r, 1e-9) << "d = " << d << " r = " << r;
      }
    }
  }
}

TEST(PolytopeTest, GradientMatchesFiniteDifferences) {
  std::mt19937 rng(47);
  std::uniform_real_distribution<double> radius(0.2, 1.6);
  for (const TestPolytope& t : TestPolytopes()) {
    for (double r : {0.01, 0.05, 0.5}) {
      const Polytope p(t.normals, t.offsets, r);
      const int d = p.dimension();
      for (int trial = 0; trial < 200; ++trial) {
        // Points around the envelope, where the active sets change most.
        const Eigen::VectorXd x =
            radius(rng) * p.SurfacePoint(testing::RandomDirection(d, &rng));
        Eigen::VectorXd g(d);
        const double gamma = p.GammaAndGradient(x, g);
        EXPECT_DOUBLE_EQ(gamma, p.Gamma(x));
        const Eigen::VectorXd numeric = NumericGradient(p, x);
        EXPECT_LE((g - numeric).norm(), 1e-5 * (1 + numeric.norm()))
            << "d = " << d << " r = " << r << " x = " << x.transpose();
        EXPECT_GT(g.dot(x), 0.0);
      }
    }
  }
}

TEST(PolytopeTest, GradientIsContinuousAcrossEdgesAndVertices) {
  // C1: along a fine scan across the rounded edge and vertex regions, the
  // gradient changes by O(step), never by a jump.
  const TestPolytope t =
      Box(Eigen::Vector3d(1.0, 1.0, 1.0), Eigen::Vector3d::Zero(),
          Eigen::Matrix3d::Identity());
  const Polytope p(t.normals, t.offsets, 0.05);
  const int steps = 20000;
  const Eigen::Vector3d a(1.04, -0.2, 0.9), b(1.04, 1.2, 1.1);
  Eigen::VectorXd g_prev(3), g(3);
  p.GammaAndGradient(a, g_prev);
  double max_rate = 0.0;
  for (int i = 1; i <= steps; ++i) {
    const Eigen::Vector3d x = a + (b - a) * (double(i) / steps);
    p.GammaAndGradient(x, g);
    max_rate = std::max(max_rate, (g - g_prev).norm() * steps / (b - a).norm());
    g_prev = g;
  }
  // Curvature scale ~ 1 / (r b) = 20: a jump would give ~1e4.
  EXPECT_LT(max_rate, 200.0);
}

TEST(PolytopeTest, ConvexAlongRandomSegments) {
  std::mt19937 rng(53);
  std::uniform_real_distribution<double> radius(0.0, 2.0);
  for (const TestPolytope& t : TestPolytopes()) {
    const Polytope p(t.normals, t.offsets, 0.05);
    const int d = p.dimension();
    for (int trial = 0; trial < 300; ++trial) {
      const Eigen::VectorXd a =
          radius(rng) * p.SurfacePoint(testing::RandomDirection(d, &rng));
      const Eigen::VectorXd b =
          radius(rng) * p.SurfacePoint(testing::RandomDirection(d, &rng));
      const double mid = p.Gamma(0.5 * (a + b));
      EXPECT_LE(mid, 0.5 * (p.Gamma(a) + p.Gamma(b)) * (1 + 1e-12) + 1e-15);
    }
  }
}

TEST(PolytopeTest, HomogeneousAndOverflowSafe) {
  const TestPolytope t =
      Box(Eigen::Vector3d(1.0, 2.0, 0.5), Eigen::Vector3d(0.1, 0.0, 0.2),
          Eigen::Matrix3d::Identity());
  const Polytope p(t.normals, t.offsets);
  const Eigen::Vector3d x(0.8, 1.9, -0.3);
  EXPECT_NEAR(p.Gamma(3.0 * x), 9.0 * p.Gamma(x), 1e-13);
  EXPECT_NEAR(p.Gamma(1e-150 * x) / (1e-300 * p.Gamma(x)), 1.0, 1e-12);
  Eigen::VectorXd g(3), g_unit(3);
  EXPECT_EQ(p.GammaAndGradient(Eigen::Vector3d(1e300, -1e300, 1e299), g),
            kGammaMax);
  ASSERT_TRUE(g.allFinite());
  p.GammaAndGradient(Eigen::Vector3d(1.0, -1.0, 0.1), g_unit);
  EXPECT_LE((g.normalized() - g_unit.normalized()).norm(), 1e-12);
  const Eigen::Vector3d tiny(1e-320, 0.0, -1e-320);
  p.GammaAndGradient(tiny, g);
  ASSERT_TRUE(g.allFinite());
  ASSERT_GT(g.norm(), 0.0);
  p.GammaAndGradient(Eigen::Vector3d(1.0, 0.0, -1.0), g_unit);
  EXPECT_LE((g.normalized() - g_unit.normalized()).norm(), 1e-12);
  p.GammaAndGradient(Eigen::Vector3d::Zero(), g);
  EXPECT_EQ(g.norm(), 0.0);
}

TEST(PolytopeTest, NormalVelocityVanishesOnBoundaryInModulator) {
  std::mt19937 rng(59);
  for (const TestPolytope& t : TestPolytopes()) {
    if (t.normals.rows() != 3) continue;
    Obstacle<3> obstacle(std::make_unique<Polytope>(t.normals, t.offsets));
    obstacle.SetPose(Vec<3>(-1.0, 2.0, 0.3),
                     Mat<3>(testing::RandomRotation(3, &rng)));
    obstacle.set_safety_factor(Vec<3>(1.2, 1.0, 1.1));
    const Modulator<3> modulator({obstacle});
    for (int trial = 0; trial < 50; ++trial) {
      const Vec<3> x =
          testing::BoundaryPoint(obstacle, testing::RandomDirection(3, &rng));
      const Vec<3> f(testing::RandomDirection(3, &rng));
      const Modulated<3> out = modulator.Modulate(x, f);
      ASSERT_TRUE(out.velocity.allFinite());
      Vec<3> n;
      obstacle.GammaAndNormal(x, &n);
      EXPECT_LE(std::abs(n.normalized().dot(out.velocity)), 1e-8);
    }
  }
}

// Eq. 21's element-wise scaling tilts slanted faces: a corner of P can stay
// outside the scaled copy (`dsavoid soak` found it, docs/reliability.md).
// InflatedCopy moves each face out instead and contains the envelope; it is
// null where the scaling already inflates (a box, an isotropic eta).
TEST(PolytopeTest, InflatedCopyContainsTheEnvelopeWhereTheScalingDoesNot) {
  // A triangle-like 2-D polytope with one long slanted face.
  Eigen::MatrixXd n(2, 3);
  n << 1.0, -1.0, 0.1, -1.0, -1.0, 1.0;
  const Eigen::Vector3d b(1.0, 0.3, 0.8);
  const Polytope p(n, b, 0.05);
  const Eigen::Vector2d eta(1.6, 1.0);
  int outside_scaled = 0;
  const std::unique_ptr<Shape> copy = p.InflatedCopy(eta);
  ASSERT_NE(copy, nullptr);
  for (int k = 0; k < 720; ++k) {
    const double a = 2.0 * M_PI * k / 720.0;
    const Eigen::VectorXd x =
        p.SurfacePoint(Eigen::Vector2d(std::cos(a), std::sin(a)));
    if (p.Gamma(x.cwiseQuotient(eta)) > 1.0 + 1e-9) ++outside_scaled;
    EXPECT_LE(copy->Gamma(x), 1.0 + 1e-12) << "direction " << k;
  }
  EXPECT_GT(outside_scaled, 0) << "the example must show the scaling's gap";
  // Each face moves out by |n_j| / |n_j ./ eta|.
  const Polytope& q = dynamic_cast<const Polytope&>(*copy);
  EXPECT_DOUBLE_EQ(q.offsets()[0], b[0] * std::sqrt(2.0) /
                                       Eigen::Vector2d(1.0 / 1.6, -1.0).norm());
  EXPECT_EQ(p.InflatedCopy(Eigen::Vector2d(1.3, 1.3)), nullptr);
  const TestPolytope box =
      Box(Eigen::Vector2d(1.0, 0.5), Eigen::Vector2d::Zero(),
          Eigen::Matrix2d::Identity());
  EXPECT_EQ(Polytope(box.normals, box.offsets).InflatedCopy(eta), nullptr);
  EXPECT_THAT([&] { p.InflatedCopy(Eigen::Vector3d::Ones()); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("eta.size()")));
}

TEST(PolytopeTest, RejectsBadArguments) {
  const TestPolytope box =
      Box(Eigen::Vector3d(1.0, 1.0, 1.0), Eigen::Vector3d::Zero(),
          Eigen::Matrix3d::Identity());
  const Eigen::MatrixXd& n = box.normals;
  const Eigen::VectorXd& b = box.offsets;
  EXPECT_THAT(
      [] { Polytope(Eigen::MatrixXd::Ones(1, 3), Eigen::Vector3d::Ones()); },
      ThrowsMessage<std::invalid_argument>(HasSubstr("dimension")));
  EXPECT_THAT([&] { Polytope(n.leftCols(3), b.head(3)); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("m >= d + 1 failed (m, d = 3, 3)")));
  EXPECT_THAT([&] { Polytope(n, b.head(5)); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("offsets.size() == m failed (offsets.size(), m = "
                            "5, 6)")));
  Eigen::VectorXd bad_b = b;
  bad_b[2] = 0.0;
  EXPECT_THAT([&] { Polytope(n, bad_b); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("b > 0 failed (j, b = 2, 0)")));
  bad_b[2] = NAN;
  EXPECT_THAT([&] { Polytope(n, bad_b); }, ThrowsMessage<std::invalid_argument>(
                                               HasSubstr("(j, b = 2, nan)")));
  Eigen::MatrixXd bad_n = n;
  bad_n.col(4).setZero();
  EXPECT_THAT([&] { Polytope(bad_n, b); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("n_norm > 0 failed (j, n_norm = 4, 0)")));
  bad_n = n;
  bad_n(1, 1) = INFINITY;
  EXPECT_THAT([&] { Polytope(bad_n, b); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("allFinite")));
  Eigen::VectorXd tiny_b = b;
  tiny_b[0] = 1e-310;
  EXPECT_THAT([&] { Polytope(n, tiny_b); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("std::isfinite(c_norm1)")));
  for (double r : {0.0, 1e-5, 1.5, double(NAN)}) {
    EXPECT_THAT([&] { Polytope(n, b, r); },
                ThrowsMessage<std::invalid_argument>(HasSubstr("smoothing")))
        << r;
  }
  // Unbounded: a box without its top face; a prism without caps (the
  // normals do not span R^3); a wedge whose normals all point to +x.
  Eigen::MatrixXd open_n(3, 5);
  open_n << 1, -1, 0, 0, 0, 0, 0, 1, -1, 0, 0, 0, 0, 0, -1;
  EXPECT_THAT([&] { Polytope(open_n, Eigen::VectorXd::Ones(5)); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("bounded failed (rank, d, residual = 3, 3, ")));
  Eigen::MatrixXd prism(3, 4);
  prism << 1, -1, 0, 0, 0, 0, 1, -1, 0, 0, 0, 0;
  EXPECT_THAT([&] { Polytope(prism, Eigen::VectorXd::Ones(4)); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("bounded failed (rank, d, residual = 2, 3, ")));
  Eigen::MatrixXd wedge(3, 4);
  wedge << 1, 1, 1, 1, 1, -1, 0, 0, 0, 0, 1, -1;
  EXPECT_THAT(
      [&] { Polytope(wedge, Eigen::VectorXd::Ones(4)); },
      ThrowsMessage<std::invalid_argument>(HasSubstr("bounded failed")));
  const Polytope p(n, b);
  EXPECT_THAT([&] { p.Gamma(Eigen::Vector2d(1.0, 0.0)); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("x_S.size() == dimension()")));
  EXPECT_THAT([&] { p.PlaneGauge(Eigen::Vector2d(1.0, 0.0)); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("x_S.size() == dimension()")));
  Eigen::VectorXd g(2);
  EXPECT_THAT([&] { p.GammaAndGradient(Eigen::Vector3d(1, 0, 0), g); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("grad_S.size() == dimension()")));
}

}  // namespace
}  // namespace dsavoid
