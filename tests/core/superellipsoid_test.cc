#include "dsavoid/core/superellipsoid.h"

#include <cmath>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace dsavoid {
namespace {

using ::testing::HasSubstr;

// Central finite differences of Gamma.
Eigen::VectorXd NumericGradient(const Shape& shape, const Eigen::VectorXd& x) {
  const double h = 1e-6;
  Eigen::VectorXd g(x.size());
  for (int i = 0; i < x.size(); ++i) {
    Eigen::VectorXd xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    g[i] = (shape.Gamma(xp) - shape.Gamma(xm)) / (2 * h);
  }
  return g;
}

TEST(SuperellipsoidTest, EllipsoidValue) {
  const Superellipsoid s({1.0, 2.0}, {1.0, 1.0});
  EXPECT_DOUBLE_EQ(s.Gamma(Eigen::Vector2d(1.0, 0.0)), 1.0);
  EXPECT_DOUBLE_EQ(s.Gamma(Eigen::Vector2d(0.0, -2.0)), 1.0);
  EXPECT_DOUBLE_EQ(s.Gamma(Eigen::Vector2d(0.5, 1.0)), 0.5);
  EXPECT_DOUBLE_EQ(s.Gamma(Eigen::Vector2d::Zero()), 0.0);
  EXPECT_FALSE(s.is_asymmetric());
}

TEST(SuperellipsoidTest, PaperFig4AsymmetricObstacle) {
  // (x1/1)^2 + (x2/2)^2 for x1 > 0, (x1/3)^4 + (x2/2)^2 elsewhere.
  const Superellipsoid s({1, 2}, {1, 1}, {3, 2}, {2, 1});
  EXPECT_TRUE(s.is_asymmetric());
  EXPECT_DOUBLE_EQ(s.Gamma(Eigen::Vector2d(1.0, 0.0)), 1.0);
  EXPECT_DOUBLE_EQ(s.Gamma(Eigen::Vector2d(-3.0, 0.0)), 1.0);
  EXPECT_DOUBLE_EQ(s.Gamma(Eigen::Vector2d(-1.5, 1.0)), 0.0625 + 0.25);
}

TEST(SuperellipsoidTest, GradientMatchesFiniteDifferences) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int d : {2, 3, 7}) {
    std::vector<double> a(d), p(d), an(d), pn(d);
    for (int i = 0; i < d; ++i) {
      a[i] = 0.5 + i * 0.3;
      an[i] = 1.5 - i * 0.1;
      p[i] = 1 + (i % 3);
      pn[i] = 0.75 + 0.5 * i;  // non-integer powers too
    }
    const Superellipsoid s(a, p, an, pn);
    for (int trial = 0; trial < 50; ++trial) {
      Eigen::VectorXd x(d);
      for (int i = 0; i < d; ++i) x[i] = u(rng);
      Eigen::VectorXd g(d);
      const double gamma = s.GammaAndGradient(x, g);
      EXPECT_DOUBLE_EQ(gamma, s.Gamma(x));
      const Eigen::VectorXd numeric = NumericGradient(s, x);
      EXPECT_LE((g - numeric).norm(), 1e-5 * (1 + numeric.norm()))
          << "d = " << d << " x = " << x.transpose();
    }
  }
}

TEST(SuperellipsoidTest, GradientVanishesOnCoordinatePlanesAndOrigin) {
  const Superellipsoid s({1, 2, 3}, {1, 2, 0.75});
  Eigen::VectorXd g(3);
  s.GammaAndGradient(Eigen::Vector3d(0.0, 0.5, 0.0), g);
  EXPECT_EQ(g[0], 0.0);
  EXPECT_EQ(g[2], 0.0);
  EXPECT_GT(g[1], 0.0);
  s.GammaAndGradient(Eigen::Vector3d::Zero(), g);
  EXPECT_EQ(g.norm(), 0.0);
}

TEST(SuperellipsoidTest, OverflowGivesFiniteClampedGammaAndDirection) {
  const Superellipsoid s({1, 1}, {200, 1});
  const Eigen::Vector2d x(1e10, 1.0);
  Eigen::VectorXd g(2);
  const double gamma = s.GammaAndGradient(x, g);
  EXPECT_EQ(gamma, kGammaMax);
  ASSERT_TRUE(g.allFinite());
  EXPECT_GT(g[0], 0.0);
  EXPECT_GE(g[1], 0.0);
  EXPECT_NEAR(g.normalized()[0], 1.0, 1e-12);
  EXPECT_EQ(s.Gamma(Eigen::Vector2d(-1e300, 1e300)), kGammaMax);
}

TEST(SuperellipsoidTest, SurfacePointLiesOnBoundary) {
  const Superellipsoid s({1, 2}, {1, 1}, {3, 2}, {2, 1});
  for (double angle = 0; angle < 6.28; angle += 0.3) {
    const Eigen::Vector2d u(std::cos(angle), std::sin(angle));
    const Eigen::VectorXd p = s.SurfacePoint(u);
    EXPECT_NEAR(s.Gamma(p), 1.0, 1e-10);
  }
}

TEST(SuperellipsoidTest, RejectsBadArguments) {
  EXPECT_THAT(
      [] { Superellipsoid({1.0}, {1.0}); },
      ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("dimension")));
  EXPECT_THAT(
      [] {
        Superellipsoid({1.0, -2.0}, {1.0, 1.0});
      },
      ::testing::ThrowsMessage<std::invalid_argument>(
          HasSubstr("(axes_name, i, a = axes, 1, -2)")));
  EXPECT_THAT(
      [] {
        Superellipsoid({1.0, 2.0}, {1.0, 0.5});
      },
      ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("p > 0.5")));
  EXPECT_THAT(
      [] {
        Superellipsoid({1.0, 2.0}, {1.0, NAN});
      },
      ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("powers")));
  EXPECT_THAT(
      [] {
        Superellipsoid({1.0, 2.0}, {1.0});
      },
      ::testing::ThrowsMessage<std::invalid_argument>(
          HasSubstr("must both have 2 entries")));
  EXPECT_THAT(
      [] {
        Superellipsoid({1, 2}, {1, 1}, {1, 0}, {1, 1});
      },
      ::testing::ThrowsMessage<std::invalid_argument>(
          HasSubstr("axes_negative")));
}

}  // namespace
}  // namespace dsavoid
