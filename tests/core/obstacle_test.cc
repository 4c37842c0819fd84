#include "dsavoid/core/obstacle.h"

#include <cmath>
#include <cstdint>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "dsavoid/core/polytope.h"
#include "dsavoid/core/sphere.h"
#include "test_utils.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// The normal is the world-frame gradient of x -> Gamma(R^T (x - c) ./ eta),
// also for anisotropic eta (chain rule through eta and R).
template <int D>
void CheckNormalAgainstFiniteDifferences(int d, int seed) {
  std::mt19937 rng(seed);
  for (int trial = 0; trial < 20; ++trial) {
    const Obstacle<D> obstacle = testing::RandomObstacle<D>(d, &rng);
    Vec<D> x = obstacle.center();
    x += 3.0 * Vec<D>(testing::RandomDirection(d, &rng));
    Vec<D> n(d);
    const double gamma = obstacle.GammaAndNormal(x, &n);
    EXPECT_DOUBLE_EQ(gamma, obstacle.Gamma(x));
    Vec<D> numeric(d);
    const double h = 1e-6;
    for (int i = 0; i < d; ++i) {
      Vec<D> xp = x, xm = x;
      xp[i] += h;
      xm[i] -= h;
      numeric[i] = (obstacle.Gamma(xp) - obstacle.Gamma(xm)) / (2 * h);
    }
    EXPECT_LE((n - numeric).norm(), 1e-5 * (1 + numeric.norm()))
        << "d = " << d << " trial " << trial;
  }
}

TEST(ObstacleTest, NormalIsChainRuleGradient) {
  CheckNormalAgainstFiniteDifferences<2>(2, 1);
  CheckNormalAgainstFiniteDifferences<3>(3, 2);
  CheckNormalAgainstFiniteDifferences<Eigen::Dynamic>(7, 3);
}

TEST(ObstacleTest, QuadraticFastPathMatchesShape) {
  std::mt19937 rng(4);
  for (int trial = 0; trial < 20; ++trial) {
    Obstacle<3> ellipsoid(std::make_unique<Superellipsoid>(
        std::vector<double>{0.5, 1.0, 2.0}, std::vector<double>{1, 1, 1}));
    ellipsoid.SetPose(Vec<3>(1, -2, 3),
                      Mat<3>(testing::RandomRotation(3, &rng)));
    ellipsoid.set_safety_factor(Vec<3>(1.1, 1.5, 1.2));
    const Vec<3> x = Vec<3>(testing::RandomDirection(3, &rng)) * 4.0;
    const Vec<3> x_O = ellipsoid.ScaledLocal(x);
    Eigen::VectorXd grad(3);
    const double gamma = ellipsoid.shape().GammaAndGradient(x_O, grad);
    const Vec<3> n_expected =
        ellipsoid.rotation() * grad.cwiseProduct(Eigen::VectorXd(
                                   ellipsoid.safety_factor().cwiseInverse()));
    Vec<3> n;
    EXPECT_NEAR(ellipsoid.GammaAndNormal(x, &n), gamma, 1e-12 * gamma);
    EXPECT_NEAR(ellipsoid.Gamma(x), gamma, 1e-12 * gamma);
    EXPECT_TRUE(n.isApprox(n_expected, 1e-12));
  }
  // Overflow falls back to the general path: finite direction.
  Obstacle<2> sphere(std::make_unique<Sphere>(2, 1e-100));
  Vec<2> n;
  EXPECT_EQ(sphere.GammaAndNormal(Vec<2>(1e200, 0), &n), kGammaMax);
  EXPECT_TRUE(n.allFinite());
  EXPECT_GT(n[0], 0.0);
}

TEST(ObstacleTest, SafetyFactorInflatesPerAxis) {
  Obstacle<2> obstacle(std::make_unique<Sphere>(2, 1.0));
  obstacle.set_safety_factor(Vec<2>(1.3, 2.0));
  EXPECT_NEAR(obstacle.Gamma(Vec<2>(1.3, 0.0)), 1.0, 1e-15);
  EXPECT_NEAR(obstacle.Gamma(Vec<2>(0.0, -2.0)), 1.0, 1e-15);
  obstacle.SetPose(
      Vec<2>(1.0, 1.0),
      Mat<2>(Eigen::Matrix2d((Eigen::Matrix2d() << 0, -1, 1, 0).finished())));
  // The obstacle's first axis now points along world y.
  EXPECT_NEAR(obstacle.Gamma(Vec<2>(1.0, 2.3)), 1.0, 1e-15);
}

// A polytope with slanted faces and an anisotropic eta is evaluated through
// Shape::InflatedCopy: the inflated obstacle contains the true shape, and
// copies carry the inflated copy along.
TEST(ObstacleTest, AnisotropicEtaOnASlantedPolytopeContainsTheShape) {
  Eigen::MatrixXd n(2, 3);
  n << 1.0, -1.0, 0.1, -1.0, -1.0, 1.0;
  Obstacle<2> obstacle(
      std::make_unique<Polytope>(n, Eigen::Vector3d(1.0, 0.3, 0.8), 0.05));
  obstacle.SetPose(Vec<2>(0.5, -0.2),
                   Mat<2>(Eigen::Rotation2Dd(0.7).toRotationMatrix()));
  EXPECT_FALSE(obstacle.uses_inflated_copy());
  obstacle.set_safety_factor(Vec<2>(1.6, 1.0));
  EXPECT_TRUE(obstacle.uses_inflated_copy());
  const Obstacle<2> copy = obstacle;
  EXPECT_TRUE(copy.uses_inflated_copy());
  for (int k = 0; k < 360; ++k) {
    const double a = 2.0 * M_PI * k / 360.0;
    const Eigen::VectorXd x_O = obstacle.shape().SurfacePoint(
        Eigen::Vector2d(std::cos(a), std::sin(a)));
    const Vec<2> x_W = obstacle.center() + obstacle.rotation() * Vec<2>(x_O);
    EXPECT_LE(obstacle.Gamma(x_W), 1.0 + 1e-12) << "direction " << k;
    EXPECT_EQ(copy.Gamma(x_W), obstacle.Gamma(x_W));
  }
  obstacle.set_safety_factor(1.2);
  EXPECT_FALSE(obstacle.uses_inflated_copy());
}

TEST(ObstacleTest, CopiesAreDeep) {
  Obstacle<3> a(std::make_unique<Sphere>(3, 2.0));
  a.set_name("ball");
  Obstacle<3> b = a;
  b.set_reactivity(2.0);
  EXPECT_EQ(b.name(), "ball");
  EXPECT_NE(&a.shape(), &b.shape());
  EXPECT_EQ(a.reactivity(), 1.0);
}

TEST(ObstacleTest, RejectsBadParameters) {
  Obstacle<3> o(std::make_unique<Sphere>(3, 1.0));
  EXPECT_THAT([&] { o.set_safety_factor(0.5); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("eta = 0.5")));
  EXPECT_THAT(
      [&] { o.set_safety_factor(Vec<3>(1.0, 1.2, 0.9)); },
      ThrowsMessage<std::invalid_argument>(HasSubstr("i, eta_i = 2, 0.9")));
  EXPECT_THAT([&] { o.set_reactivity(0.0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("rho = 0")));
  EXPECT_THAT([&] { o.set_reactivity(NAN); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("rho = nan")));
  EXPECT_THAT([&] { o.set_velocity(Vec<3>(0, INFINITY, 0)); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("allFinite")));
  EXPECT_THAT([&] { o.SetPose(Vec<3>::Zero(), 2 * Mat<3>::Identity()); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("orthogonality")));
  EXPECT_THAT([] { Obstacle<2>(std::make_unique<Sphere>(3, 1.0)); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("d, D = 3, 2")));
  EXPECT_THAT([] { Obstacle<2>(nullptr); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("nullptr")));
  Obstacle<Eigen::Dynamic> dynamic(std::make_unique<Sphere>(7, 1.0));
  EXPECT_THAT([&] { dynamic.set_velocity(Vec<Eigen::Dynamic>::Zero(6)); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("6, 7")));
}

TEST(ObstacleTest, RevisionFollowsShapeEtaAndRho) {
  Obstacle<3> a(std::make_unique<Sphere>(3, 1.0));
  const Obstacle<3> b(std::make_unique<Sphere>(3, 1.0));
  EXPECT_NE(a.revision(), b.revision());
  Obstacle<3> copy = a;
  EXPECT_EQ(copy.revision(), a.revision());
  const std::uint64_t before = a.revision();
  a.SetPose(Vec<3>(1.0, 2.0, 3.0), Mat<3>::Identity());  // pose: not part
  EXPECT_EQ(a.revision(), before);
  a.set_safety_factor(1.5);
  EXPECT_NE(a.revision(), before);
  const std::uint64_t eta_changed = a.revision();
  a.set_reactivity(2.0);
  EXPECT_NE(a.revision(), eta_changed);
  EXPECT_NE(a.revision(), before);
  copy = b;
  EXPECT_EQ(copy.revision(), b.revision());
}

}  // namespace
}  // namespace dsavoid
