#include "dsavoid/core/superquadric.h"

#include <cmath>
#include <random>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "dsavoid/core/constants.h"
#include "dsavoid/core/modulator.h"
#include "dsavoid/core/superellipsoid.h"
#include "test_utils.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// Central finite differences with a step relative to |x|.
Eigen::Vector3d NumericGradient(const Shape& shape, const Eigen::Vector3d& x) {
  const double h = 1e-6 * std::max(1.0, x.norm());
  Eigen::Vector3d g;
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    g[i] = (shape.Gamma(xp) - shape.Gamma(xm)) / (2 * h);
  }
  return g;
}

// Exponent pairs covering the accepted range, its ends included.
const std::vector<std::pair<double, double>>& ExponentPairs() {
  static const std::vector<std::pair<double, double>> pairs = {
      {1.0, 1.0}, {0.1, 0.1}, {1.9, 1.9}, {0.1, 1.0},
      {1.0, 0.1}, {0.3, 1.7}, {1.9, 0.1}, {0.55, 0.8}};
  return pairs;
}

TEST(SuperquadricTest, ValuesOnTheAxes) {
  const Superquadric s(Eigen::Vector3d(1.0, 2.0, 3.0), 0.4, 1.3);
  EXPECT_DOUBLE_EQ(s.Gamma(Eigen::Vector3d(1.0, 0.0, 0.0)), 1.0);
  EXPECT_DOUBLE_EQ(s.Gamma(Eigen::Vector3d(0.0, -2.0, 0.0)), 1.0);
  EXPECT_DOUBLE_EQ(s.Gamma(Eigen::Vector3d(0.0, 0.0, 3.0)), 1.0);
  EXPECT_EQ(s.Gamma(Eigen::Vector3d::Zero()), 0.0);
  EXPECT_EQ(s.type_name(), "superquadric");
  EXPECT_EQ(s.dimension(), 3);
}

TEST(SuperquadricTest, EqualExponentsAreThePapersSuperellipsoid) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> coordinate(-2.0, 2.0);
  for (double p : {1.0, 2.0, 5.0, 10.0}) {
    const Superquadric sq(Eigen::Vector3d(0.7, 1.1, 1.6), 1.0 / p, 1.0 / p);
    const Superellipsoid se({0.7, 1.1, 1.6}, {p, p, p});
    for (int trial = 0; trial < 100; ++trial) {
      const Eigen::Vector3d x(coordinate(rng), coordinate(rng),
                              coordinate(rng));
      Eigen::VectorXd g_sq(3), g_se(3);
      const double gamma_sq = sq.GammaAndGradient(x, g_sq);
      const double gamma_se = se.GammaAndGradient(x, g_se);
      EXPECT_NEAR(gamma_sq, gamma_se, 1e-12 * (1 + gamma_se)) << p;
      EXPECT_LE((g_sq - g_se).norm(), 1e-11 * (1 + g_se.norm())) << p;
    }
  }
}

TEST(SuperquadricTest, GradientMatchesFiniteDifferences) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> coordinate(-1.4, 1.4);
  for (const auto& [e1, e2] : ExponentPairs()) {
    const Superquadric s(Eigen::Vector3d(0.5, 0.8, 1.2), e1, e2);
    for (int trial = 0; trial < 200; ++trial) {
      const Eigen::Vector3d x(0.5 * coordinate(rng), 0.8 * coordinate(rng),
                              1.2 * coordinate(rng));
      Eigen::VectorXd g(3);
      const double gamma = s.GammaAndGradient(x, g);
      EXPECT_DOUBLE_EQ(gamma, s.Gamma(x));
      const Eigen::Vector3d numeric = NumericGradient(s, x);
      EXPECT_LE((g - numeric).norm(), 1e-6 * (1 + numeric.norm()))
          << "e = " << e1 << ", " << e2 << " x = " << x.transpose();
    }
  }
}

TEST(SuperquadricTest, NoNanOnCoordinatePlanesAndAtTheOrigin) {
  for (const auto& [e1, e2] : ExponentPairs()) {
    const Superquadric s(Eigen::Vector3d(1.0, 2.0, 0.5), e1, e2);
    Eigen::VectorXd g(3);
    s.GammaAndGradient(Eigen::Vector3d::Zero(), g);
    EXPECT_EQ(g.norm(), 0.0);
    const std::vector<Eigen::Vector3d> points = {
        {0.0, 0.7, 0.2},  {0.3, 0.0, -0.2}, {0.4, -0.6, 0.0},
        {0.0, 0.0, -0.3}, {0.0, 1.0, 0.0},  {-0.9, 0.0, 0.0}};
    for (const Eigen::Vector3d& x : points) {
      const double gamma = s.GammaAndGradient(x, g);
      ASSERT_TRUE(std::isfinite(gamma));
      ASSERT_TRUE(g.allFinite()) << x.transpose();
      for (int i = 0; i < 3; ++i) {
        if (x[i] == 0.0) EXPECT_EQ(g[i], 0.0) << x.transpose();
      }
      EXPECT_GT(g.dot(x), 0.0);  // outward: Gamma grows along the ray
      const Eigen::Vector3d numeric = NumericGradient(s, x);
      EXPECT_LE((g - numeric).norm(), 1e-5 * (1 + numeric.norm()))
          << "e = " << e1 << ", " << e2 << " x = " << x.transpose();
    }
  }
}

TEST(SuperquadricTest, ConvexAlongRandomSegments) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> coordinate(-1.5, 1.5);
  for (const auto& [e1, e2] : ExponentPairs()) {
    const Superquadric s(Eigen::Vector3d(0.6, 1.0, 0.9), e1, e2);
    for (int trial = 0; trial < 300; ++trial) {
      const Eigen::Vector3d a(coordinate(rng), coordinate(rng),
                              coordinate(rng));
      const Eigen::Vector3d b(coordinate(rng), coordinate(rng),
                              coordinate(rng));
      const double mid = s.Gamma(0.5 * (a + b));
      const double chord = 0.5 * (s.Gamma(a) + s.Gamma(b));
      EXPECT_LE(mid, chord * (1 + 1e-12)) << e1 << ", " << e2;
    }
  }
}

TEST(SuperquadricTest, HomogeneousInPointAndAxes) {
  const Superquadric s(Eigen::Vector3d(0.6, 1.0, 0.9), 0.7, 1.4);
  const Eigen::Vector3d x(0.3, -0.5, 0.8);
  const double q = 2.0 / 0.7;
  EXPECT_NEAR(s.Gamma(2.5 * x), std::pow(2.5, q) * s.Gamma(x),
              1e-12 * s.Gamma(2.5 * x));
  const Superquadric big = s.Scaled(1.7);
  EXPECT_NEAR(big.axes()[1], 1.7, 1e-15);
  EXPECT_NEAR(big.Gamma(x), std::pow(1.7, -q) * s.Gamma(x), 1e-14);
  EXPECT_NEAR(big.Volume(), std::pow(1.7, 3) * s.Volume(), 1e-12);
}

TEST(SuperquadricTest, VolumeMatchesClosedFormsAndMonteCarlo) {
  const Eigen::Vector3d axes(0.5, 0.8, 1.2);
  EXPECT_NEAR(Superquadric(axes, 1.0, 1.0).Volume(),
              4.0 / 3.0 * kPi * axes.prod(), 1e-12);
  // Cylinder-like (e1 -> 0, e2 = 1) tends to pi a1 a2 2 a3, box to 8 abc.
  EXPECT_NEAR(Superquadric(axes, 0.1, 1.0).Volume() /
                  (kPi * axes[0] * axes[1] * 2 * axes[2]),
              1.0, 0.05);
  EXPECT_NEAR(Superquadric(axes, 0.1, 0.1).Volume() / (8 * axes.prod()), 1.0,
              0.1);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (const auto& [e1, e2] : ExponentPairs()) {
    const Superquadric s(axes, e1, e2);
    const int n = 200000;
    int inside = 0;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d x(axes[0] * unit(rng), axes[1] * unit(rng),
                              axes[2] * unit(rng));
      inside += s.Gamma(x) <= 1.0;
    }
    const double estimate = 8.0 * axes.prod() * inside / n;
    EXPECT_NEAR(s.Volume() / estimate, 1.0, 0.01) << e1 << ", " << e2;
  }
}

TEST(SuperquadricTest, OverflowGivesClampedGammaAndFiniteDirection) {
  const Superquadric s(Eigen::Vector3d(1.0, 1.0, 1.0), 0.1, 0.1);
  Eigen::VectorXd g(3);
  EXPECT_EQ(s.GammaAndGradient(Eigen::Vector3d(1e40, 1.0, 0.0), g), kGammaMax);
  ASSERT_TRUE(g.allFinite());
  EXPECT_NEAR(g.normalized()[0], 1.0, 1e-12);
  EXPECT_EQ(s.GammaAndGradient(Eigen::Vector3d(-1e300, 3e299, -1e300), g),
            kGammaMax);
  ASSERT_TRUE(g.allFinite());
  EXPECT_LT(g[0], 0.0);
  EXPECT_GT(g[1], 0.0);
  EXPECT_LT(g[2], 0.0);
  // Huge but representable Gamma stays exact (no intermediate overflow).
  const Superquadric flat(Eigen::Vector3d(1.0, 1.0, 1.0), 1.9, 0.1);
  const Eigen::Vector3d far(1e18, 0.5e18, 0.0);
  const double expected = std::pow(1e18, 2.0 / 1.9) *
                          std::pow(1.0 + std::pow(0.5, 20.0), 0.1 / 1.9);
  EXPECT_NEAR(flat.Gamma(far) / expected, 1.0, 1e-12);
  // Tiny points: the gradient underflows, a positive multiple is returned
  // (same direction as at the rescaled point).
  const Eigen::Vector3d tiny(1e-300, -2e-300, 0.5e-300);
  const double gamma_tiny = s.GammaAndGradient(tiny, g);
  EXPECT_GE(gamma_tiny, 0.0);
  Eigen::VectorXd g_unit(3);
  s.GammaAndGradient(tiny * 1e300, g_unit);
  ASSERT_GT(g.norm(), 0.0);
  EXPECT_LE((g.normalized() - g_unit.normalized()).norm(), 1e-12);
}

TEST(SuperquadricTest, SurfacePointLiesOnBoundary) {
  std::mt19937 rng(23);
  for (const auto& [e1, e2] : ExponentPairs()) {
    const Superquadric s(Eigen::Vector3d(0.5, 1.5, 1.0), e1, e2);
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::VectorXd p =
          s.SurfacePoint(testing::RandomDirection(3, &rng));
      EXPECT_NEAR(s.Gamma(p), 1.0, 1e-10);
    }
  }
}

TEST(SuperquadricTest, NormalVelocityVanishesOnBoundaryInModulator) {
  std::mt19937 rng(29);
  for (const auto& [e1, e2] : ExponentPairs()) {
    Obstacle<3> obstacle(
        std::make_unique<Superquadric>(Eigen::Vector3d(0.5, 1.5, 1.0), e1, e2));
    obstacle.SetPose(Vec<3>(1.0, -2.0, 0.5),
                     Mat<3>(testing::RandomRotation(3, &rng)));
    const Modulator<3> modulator({obstacle});
    for (int trial = 0; trial < 30; ++trial) {
      const Vec<3> x =
          testing::BoundaryPoint(obstacle, testing::RandomDirection(3, &rng));
      const Vec<3> f(testing::RandomDirection(3, &rng));
      const Modulated<3> out = modulator.Modulate(x, f);
      ASSERT_TRUE(out.velocity.allFinite());
      Vec<3> n;
      obstacle.GammaAndNormal(x, &n);
      EXPECT_LE(std::abs(n.normalized().dot(out.velocity)), 1e-8)
          << e1 << ", " << e2;
    }
  }
}

TEST(SuperquadricTest, RejectsBadArguments) {
  const Eigen::Vector3d ok(1.0, 1.0, 1.0);
  EXPECT_THAT(
      [] { Superquadric(Eigen::Vector3d(1.0, -2.0, 1.0), 1, 1); },
      ThrowsMessage<std::invalid_argument>(HasSubstr("(i, a = 1, -2)")));
  EXPECT_THAT([] { Superquadric(Eigen::Vector3d(1.0, 1.0, NAN), 1, 1); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("(i, a = 2, ")));
  EXPECT_THAT([] { Superquadric(Eigen::Vector3d(0.0, 1.0, 1.0), 1, 1); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("a > 0")));
  EXPECT_THAT([] { Superquadric(Eigen::Vector3d(1e-320, 1, 1), 1, 1); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("std::isfinite(1.0 / a)")));
  EXPECT_THAT([&] { Superquadric(ok, 0.05, 1.0); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("eps1 >= kSuperquadricEpsMin && eps1 <= "
                            "kSuperquadricEpsMax failed (eps1 = 0.05")));
  EXPECT_THAT([&] { Superquadric(ok, 1.0, 2.0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("(eps2 = 2)")));
  EXPECT_THAT([&] { Superquadric(ok, NAN, 1.0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("eps1 = nan")));
  EXPECT_THAT([&] { Superquadric(ok, 1.0, 1.0).Scaled(-1.0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("scale = -1")));
  const Superquadric s(ok, 1.0, 1.0);
  EXPECT_THAT(
      [&] { s.Gamma(Eigen::Vector2d(1.0, 0.0)); },
      ThrowsMessage<std::invalid_argument>(HasSubstr("x_S.size() == 3")));
  Eigen::VectorXd g(2);
  EXPECT_THAT(
      [&] { s.GammaAndGradient(Eigen::Vector3d(1.0, 0.0, 0.0), g); },
      ThrowsMessage<std::invalid_argument>(HasSubstr("grad_S.size() == 3")));
}

TEST(SuperquadricTest, FreeVolumeIsTheMemberVolume) {
  const Eigen::Vector3d axes(0.4, 1.1, 2.5);
  for (const auto& [e1, e2] : ExponentPairs()) {
    EXPECT_EQ(SuperquadricVolume(axes, e1, e2),
              Superquadric(axes, e1, e2).Volume())
        << e1 << " " << e2;
  }
}

// Phi = F^(e1/2): 1 on the surface, degree 1 along rays, 0 at the centre,
// and finite where F itself would overflow.
TEST(SuperquadricTest, RadialGaugeIsTheDegreeOneGamma) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> coord(-2.0, 2.0);
  const Eigen::Vector3d axes(0.5, 1.2, 0.8);
  for (const auto& [e1, e2] : ExponentPairs()) {
    const Superquadric s(axes, e1, e2);
    EXPECT_EQ(s.RadialGauge(Eigen::Vector3d::Zero()), 0.0);
    for (int trial = 0; trial < 50; ++trial) {
      const Eigen::Vector3d x(coord(rng), coord(rng), coord(rng));
      const double phi = s.RadialGauge(x);
      EXPECT_NEAR(phi, std::pow(s.Gamma(x), 0.5 * e1), 1e-9 * phi)
          << e1 << " " << e2 << " " << x.transpose();
      EXPECT_NEAR(s.RadialGauge(x / phi), 1.0, 1e-12);
      EXPECT_NEAR(s.RadialGauge(3.5 * x), 3.5 * phi, 1e-12 * phi);
    }
    const double far = s.RadialGauge(Eigen::Vector3d(1e200, 0.0, 0.0));
    EXPECT_NEAR(far / 1e200, 1.0 / axes[0], 1e-12) << e1 << " " << e2;
  }
}

}  // namespace
}  // namespace dsavoid
