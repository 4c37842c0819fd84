#include "dsavoid/core/modulator.h"

#include <cmath>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "dsavoid/core/literal_modulation.h"
#include "dsavoid/core/sphere.h"
#include "dsavoid/core/superellipsoid.h"
#include "test_utils.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

template <int D>
Vec<D> RandomVector(int d, std::mt19937* rng, double scale = 1.0) {
  std::normal_distribution<double> normal(0.0, scale);
  Vec<D> v(d);
  for (int i = 0; i < d; ++i) v[i] = normal(*rng);
  return v;
}

TEST(ModulatorTest, SphereReproducesEquation6) {
  // M_s = I + (r^2 / x^T x)^2 (x^T x I - 2 x x^T) ... Eq. (6) as printed
  // reads I + r^2/(x^T x)^2 (x^T x I - 2 x x^T).
  const double r = 2.0;
  std::vector<Obstacle<3>> obstacles;
  obstacles.emplace_back(std::make_unique<Sphere>(3, r));
  const Modulator<3> modulator(std::move(obstacles));
  std::mt19937 rng(1);
  for (int trial = 0; trial < 20; ++trial) {
    Vec<3> x = RandomVector<3>(3, &rng, 3.0);
    if (x.norm() < r) x *= 1.5 * r / x.norm();
    const double xx = x.squaredNorm();
    const Mat<3> expected =
        Mat<3>::Identity() + (r * r / (xx * xx)) * (xx * Mat<3>::Identity() -
                                                    2.0 * x * x.transpose());
    const Vec<3> f = RandomVector<3>(3, &rng);
    EXPECT_TRUE(modulator.ModulationMatrix(x, f).isApprox(expected, 1e-12));
  }
}

// Theorem 2 and Sec. 6: on each boundary, the normal velocity vanishes, for
// several random (rotated, asymmetric, anisotropically inflated) obstacles.
template <int D>
void CheckImpenetrability(int d, int K, int seed) {
  std::mt19937 rng(seed);
  for (int scene = 0; scene < 10; ++scene) {
    std::vector<Obstacle<D>> obstacles;
    for (int k = 0; k < K; ++k) {
      obstacles.push_back(testing::RandomObstacle<D>(d, &rng));
      obstacles.back().set_tail_effect(k % 2 == 0);
      // Spread the obstacles so boundary points are free of the others.
      Vec<D> c = obstacles.back().center();
      c[0] += 20.0 * k;
      obstacles.back().SetPose(c, obstacles.back().rotation());
    }
    const Modulator<D> modulator(obstacles);
    for (int k = 0; k < K; ++k) {
      for (int trial = 0; trial < 10; ++trial) {
        const Vec<D> x = testing::BoundaryPoint(
            modulator.obstacle(k), testing::RandomDirection(d, &rng));
        const Vec<D> f = RandomVector<D>(d, &rng);
        const Modulated<D> result = modulator.Modulate(x, f);
        Vec<D> n(d);
        modulator.obstacle(k).GammaAndNormal(x, &n);
        ASSERT_EQ(result.status, PointStatus::kFree);
        EXPECT_NEAR(result.gamma_min, 1.0, 1e-9);
        const double normal_speed = n.normalized().dot(result.velocity);
        const double tolerance = 1e-7 * (1.0 + f.norm());
        // Never into the obstacle; exactly tangent unless the tail effect
        // is off and the nominal flow departs (Eq. 23: lambda_1 = 1).
        EXPECT_GE(normal_speed, -tolerance);
        if (modulator.obstacle(k).tail_effect() || n.dot(f) < 0) {
          EXPECT_LE(std::abs(normal_speed), tolerance)
              << "d = " << d << " K = " << K << " k = " << k;
        }
      }
    }
  }
}

TEST(ModulatorTest, NormalVelocityVanishesOnBoundary) {
  CheckImpenetrability<2>(2, 1, 11);
  CheckImpenetrability<3>(3, 1, 12);
  CheckImpenetrability<Eigen::Dynamic>(7, 1, 13);
}

TEST(ModulatorTest, NormalVelocityVanishesOnEachBoundaryOfMany) {
  CheckImpenetrability<2>(2, 4, 21);
  CheckImpenetrability<3>(3, 5, 22);
  CheckImpenetrability<Eigen::Dynamic>(7, 3, 23);
}

TEST(ModulatorTest, MovingObstacleBoundaryIsImpenetrableRelativeToIt) {
  std::vector<Obstacle<2>> obstacles;
  obstacles.emplace_back(std::make_unique<Sphere>(2, 1.0));
  obstacles.back().set_velocity(Vec<2>(0.5, -0.2));
  const Modulator<2> modulator(obstacles);
  const Vec<2> x(std::cos(0.3), std::sin(0.3));
  const Modulated<2> result = modulator.Modulate(x, Vec<2>(2.0, 1.0));
  EXPECT_NEAR(x.dot(result.velocity - Vec<2>(0.5, -0.2)), 0.0, 1e-12);
}

TEST(ModulatorTest, IdentityFarAway) {
  std::mt19937 rng(5);
  std::vector<Obstacle<3>> obstacles = {testing::RandomObstacle<3>(3, &rng),
                                        testing::RandomObstacle<3>(3, &rng)};
  const Modulator<3> modulator(obstacles);
  const Vec<3> far(1e4, -2e4, 3e4);
  EXPECT_TRUE(modulator.ModulationMatrix(far, Vec<3>(1, 0, 0))
                  .isApprox(Mat<3>::Identity(), 1e-7));
}

TEST(ModulatorTest, AttractorStaysAnEquilibrium) {
  std::mt19937 rng(6);
  std::vector<Obstacle<3>> obstacles = {testing::RandomObstacle<3>(3, &rng)};
  const Modulator<3> modulator(obstacles);
  const Vec<3> target = obstacles[0].center() + Vec<3>(10, 0, 0);
  const Modulated<3> result = modulator.Modulate(target, Vec<3>::Zero());
  EXPECT_EQ(result.velocity, Vec<3>::Zero());
}

// M_k = E D E^-1 with the literal Eq. (14) basis equals the closed form
// wherever that basis is regular.
template <int D>
void CheckClosedFormAgainstLiteral(int d, int seed) {
  std::mt19937 rng(seed);
  int compared = 0;
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Obstacle<D>> obstacles = {testing::RandomObstacle<D>(d, &rng)};
    obstacles[0].set_tail_effect(trial % 2 == 0);
    const Modulator<D> modulator(obstacles);
    const Vec<D> x = obstacles[0].center() + RandomVector<D>(d, &rng, 4.0);
    const Vec<D> f = RandomVector<D>(d, &rng);
    if (modulator.MinGamma(x) <= 1.0) continue;
    Vec<D> n(d);
    obstacles[0].GammaAndNormal(x, &n);
    n.normalize();
    if (std::abs(n[0]) < 1e-2) continue;  // Eq. (14) basis near-singular
    const Mat<D> closed = modulator.ModulationMatrix(x, f);
    // Recover the eigenvalues from the closed form, then rebuild literally.
    const Vec<D> Mn = closed * n;
    const double lambda_1 = n.dot(Mn);
    const Vec<D> t = (Mat<D>::Identity(d, d) - n * n.transpose()) *
                     Vec<D>(RandomVector<D>(d, &rng));
    const double lambda_t = t.dot(closed * t) / t.squaredNorm();
    Mat<D> literal(d, d);
    ASSERT_TRUE(LiteralModulationMatrix<D>(n, lambda_1, lambda_t, 0, &literal));
    EXPECT_TRUE(literal.isApprox(closed, 1e-9)) << "d = " << d;
    // And the whole literal evaluation path agrees.
    EXPECT_TRUE(modulator.ModulateLiteral(x, f).velocity.isApprox(
        modulator.Modulate(x, f).velocity, 1e-9));
    ++compared;
  }
  EXPECT_GT(compared, 50);
}

TEST(ModulatorTest, ClosedFormEqualsLiteralEq15) {
  CheckClosedFormAgainstLiteral<2>(2, 31);
  CheckClosedFormAgainstLiteral<3>(3, 32);
  CheckClosedFormAgainstLiteral<Eigen::Dynamic>(7, 33);
}

TEST(ModulatorTest, MultiObstacleLiteralAgrees) {
  std::mt19937 rng(41);
  std::vector<Obstacle<3>> obstacles;
  for (int k = 0; k < 6; ++k)
    obstacles.push_back(testing::RandomObstacle<3>(3, &rng));
  const Modulator<3> modulator(obstacles);
  int compared = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Vec<3> x = RandomVector<3>(3, &rng, 5.0);
    if (modulator.MinGamma(x) <= 1.0) continue;
    const Vec<3> f = RandomVector<3>(3, &rng);
    EXPECT_TRUE(modulator.ModulateLiteral(x, f).velocity.isApprox(
        modulator.Modulate(x, f).velocity, 1e-9));
    ++compared;
  }
  EXPECT_GT(compared, 50);
}

TEST(ModulatorTest, TailEffectOffLeavesDepartingFlowNormal) {
  std::vector<Obstacle<2>> obstacles;
  obstacles.emplace_back(std::make_unique<Sphere>(2, 1.0));
  obstacles[0].set_tail_effect(false);
  const Modulator<2> modulator(obstacles);
  const Vec<2> x(2.0, 0.0);  // n = +x
  const Vec<2> f(1.0, 1.0);  // moving away: lambda_1 = 1 (Eq. 23)
  const Mat<2> M = modulator.ModulationMatrix(x, f);
  EXPECT_NEAR((M * Vec<2>(1, 0)).x(), 1.0, 1e-15);
  EXPECT_NEAR((M * Vec<2>(0, 1)).y(), 1.0 + 0.25, 1e-15);
  // Approaching: lambda_1 = 1 - 1/Gamma.
  EXPECT_NEAR(modulator.ModulationMatrix(x, -f)(0, 0), 0.75, 1e-15);
}

TEST(ModulatorTest, ReactivityFollowsEquation22) {
  std::vector<Obstacle<2>> obstacles;
  obstacles.emplace_back(std::make_unique<Sphere>(2, 1.0));
  obstacles[0].set_reactivity(2.0);
  const Modulator<2> modulator(obstacles);
  const Mat<2> M = modulator.ModulationMatrix(Vec<2>(2.0, 0.0), Vec<2>(-1, 0));
  const double s = 1.0 / std::pow(4.0, 0.5);  // Gamma = 4
  EXPECT_NEAR(M(0, 0), 1.0 - s, 1e-15);
  EXPECT_NEAR(M(1, 1), 1.0 + s, 1e-15);
}

TEST(ModulatorTest, InsideEscapesAlongOutwardNormal) {
  std::vector<Obstacle<2>> obstacles;
  obstacles.emplace_back(std::make_unique<Sphere>(2, 1.0));
  const Modulator<2> modulator(obstacles);
  const Modulated<2> result =
      modulator.Modulate(Vec<2>(0.0, 0.5), Vec<2>(-3.0, 4.0));
  EXPECT_EQ(result.status, PointStatus::kInside);
  EXPECT_NEAR(result.gamma_min, 0.25, 1e-15);
  EXPECT_TRUE(result.velocity.isApprox(Vec<2>(0.0, 5.0)));
  // At the reference point the gradient vanishes: first axis, no NaN.
  const Modulated<2> centre = modulator.Modulate(Vec<2>::Zero(), Vec<2>(1, 0));
  EXPECT_TRUE(centre.velocity.allFinite());
  EXPECT_TRUE(centre.velocity.isApprox(Vec<2>(1.0, 0.0)));
}

TEST(ModulatorTest, InsideClampPolicyIsTheReferenceCode) {
  std::vector<Obstacle<2>> obstacles;
  obstacles.emplace_back(std::make_unique<Sphere>(2, 1.0));
  ModulationOptions options;
  options.interior_policy = InteriorPolicy::kClamp;
  const Modulator<2> modulator(obstacles, options);
  const Modulated<2> result =
      modulator.Modulate(Vec<2>(0.0, 0.5), Vec<2>(1.0, 1.0));
  EXPECT_EQ(result.status, PointStatus::kInside);
  // lambda_1 = 0 along n = +y, lambda_i = 2 along x.
  EXPECT_TRUE(result.velocity.isApprox(Vec<2>(2.0, 0.0)));
}

TEST(ModulatorTest, TouchingObstaclesStopRelativeMotion) {
  std::vector<Obstacle<2>> obstacles;
  obstacles.emplace_back(std::make_unique<Sphere>(2, 1.0));
  obstacles.emplace_back(std::make_unique<Sphere>(2, 1.0));
  obstacles[1].SetPose(Vec<2>(2.0, 0.0), Mat<2>::Identity());
  const Modulator<2> modulator(obstacles);
  const Modulated<2> result =
      modulator.Modulate(Vec<2>(1.0, 0.0), Vec<2>(1, 1));
  EXPECT_EQ(result.status, PointStatus::kContact);
  EXPECT_EQ(result.velocity, Vec<2>::Zero());
  EXPECT_THAT(
      [&] { modulator.ModulationMatrix(Vec<2>(1.0, 0.0), Vec<2>(1, 1)); },
      ThrowsMessage<std::invalid_argument>(HasSubstr("not a free point")));
}

TEST(ModulatorTest, LargePowersNeverGiveNaN) {
  std::vector<Obstacle<3>> obstacles;
  obstacles.emplace_back(std::make_unique<Superellipsoid>(
      std::vector<double>{1, 1, 1}, std::vector<double>{300, 300, 300}));
  obstacles.emplace_back(std::make_unique<Sphere>(3, 1e-3));
  obstacles[1].SetPose(Vec<3>(1e200, 0, 0), Mat<3>::Identity());
  const Modulator<3> modulator(obstacles);
  for (const Vec<3>& x : {Vec<3>(1e6, 3, -2), Vec<3>(2, 0, 0),
                          Vec<3>(1.0001, 0.5, 0.5), Vec<3>(1e300, 1e300, 0)}) {
    const Modulated<3> result = modulator.Modulate(x, Vec<3>(-1, 0.5, 0.2));
    EXPECT_TRUE(result.velocity.allFinite()) << x.transpose();
    EXPECT_FALSE(std::isnan(result.gamma_min));
  }
}

TEST(ModulatorTest, CullingIsBoundedBySigma) {
  std::mt19937 rng(51);
  std::vector<Obstacle<3>> obstacles;
  for (int k = 0; k < 30; ++k) {
    obstacles.push_back(testing::RandomObstacle<3>(3, &rng));
    Vec<3> c = obstacles.back().center() * 5.0;
    obstacles.back().SetPose(c, obstacles.back().rotation());
  }
  ModulationOptions options;
  options.relevance_threshold = 1e-3;
  const Modulator<3> exact(obstacles);
  const Modulator<3> culled(obstacles, options);
  for (int trial = 0; trial < 100; ++trial) {
    const Vec<3> x = RandomVector<3>(3, &rng, 15.0);
    if (exact.MinGamma(x) <= 1.0) continue;
    const Vec<3> f = RandomVector<3>(3, &rng);
    const Vec<3> a = exact.Modulate(x, f).velocity;
    const Vec<3> b = culled.Modulate(x, f).velocity;
    // Each skipped factor differs from I by at most sigma in norm.
    EXPECT_LE((a - b).norm(), 30 * 1.2e-3 * f.norm() * 8.0);
  }
}

TEST(ModulatorTest, RejectsBadInput) {
  std::vector<Obstacle<Eigen::Dynamic>> obstacles;
  obstacles.emplace_back(std::make_unique<Sphere>(3, 1.0));
  obstacles.emplace_back(std::make_unique<Sphere>(4, 1.0));
  EXPECT_THAT([&] { Modulator<Eigen::Dynamic> m(obstacles); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("k, d, dimension_ = 1, 4, 3")));
  obstacles.pop_back();
  const Modulator<Eigen::Dynamic> modulator(obstacles);
  EXPECT_THAT(
      [&] {
        modulator.Modulate(Vec<Eigen::Dynamic>::Zero(2),
                           Vec<Eigen::Dynamic>::Zero(2));
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("2, 3")));
  Vec<Eigen::Dynamic> x = Vec<Eigen::Dynamic>::Constant(3, 2.0);
  x[1] = NAN;
  EXPECT_THAT([&] { modulator.Modulate(x, Vec<Eigen::Dynamic>::Zero(3)); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("non-finite input x = [2, nan, 2]")));
  ModulationOptions options;
  options.relevance_threshold = -1;
  EXPECT_THAT([&] { Modulator<Eigen::Dynamic> m(obstacles, options); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("relevance_threshold must be finite and >= 0")));
  EXPECT_THAT([&] { modulator.obstacle(3); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("3, 1")));
}

TEST(ModulatorTest, NoObstaclesPassesNominalThrough) {
  const Modulator<2> modulator({});
  const Modulated<2> result = modulator.Modulate(Vec<2>(1, 2), Vec<2>(3, 4));
  EXPECT_EQ(result.velocity, Vec<2>(3, 4));
  EXPECT_EQ(result.closest, -1);
  EXPECT_TRUE(std::isinf(result.gamma_min));
}

}  // namespace
}  // namespace dsavoid
