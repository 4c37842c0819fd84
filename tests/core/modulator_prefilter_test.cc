// The pre-filter of the culling (footnote 7) changes nothing but the cost:
// on random scenes of mixed shapes the modulation with it is bit for bit
// the modulation without it, and every obstacle it culls is one the
// culling test culls.

#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "dsavoid/core/modulator.h"
#include "dsavoid/core/polytope.h"
#include "dsavoid/core/sphere.h"
#include "dsavoid/core/superellipsoid.h"
#include "dsavoid/core/superquadric.h"
#include "test_utils.h"

namespace dsavoid {
namespace {

bool SameBits(const Vec<3>& a, const Vec<3>& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * 3) == 0;
}

// Compares the two modulators at x; returns the number of pre-filtered
// obstacles.
int ExpectSame(const Modulator<3>& filtered, const Modulator<3>& plain,
               const Vec<3>& x, const Vec<3>& f) {
  const Modulated<3> a = filtered.Modulate(x, f);
  const Modulated<3> b = plain.Modulate(x, f);
  EXPECT_TRUE(SameBits(a.velocity, b.velocity))
      << a.velocity.transpose() << " vs " << b.velocity.transpose();
  EXPECT_EQ(a.gamma_min, b.gamma_min);
  EXPECT_EQ(a.closest, b.closest);
  EXPECT_EQ(a.status, b.status);
  const double sigma = plain.options().relevance_threshold;
  int culled = 0;
  for (int k = 0; k < filtered.num_obstacles(); ++k) {
    if (!filtered.prefiltered(k)) continue;
    ++culled;
    // The culling test of the Modulator on the exact Gamma culls it too.
    const Obstacle<3>& o = plain.obstacle(k);
    const double gamma = o.Gamma(x);
    EXPECT_GE(gamma, 2.0);
    EXPECT_LE(std::exp(-std::log(gamma) / o.reactivity()), sigma) << k;
  }
  return culled;
}

TEST(ModulatorPrefilterTest, SameResultsAsCullingOnRandomScenes) {
  std::mt19937 rng(2024);
  const double sigmas[] = {1e-3, 1e-2, 0.1, 0.5, 1.5};
  int culled = 0;
  int evaluations = 0;
  for (int scene = 0; scene < 40; ++scene) {
    const int K = 1 + scene % 25;
    const double extent = scene % 2 == 0 ? 3.0 : 30.0;
    const std::vector<Obstacle<3>> obstacles =
        testing::RandomMixedScene(K, extent, &rng);
    for (double sigma : sigmas) {
      ModulationOptions on;
      on.relevance_threshold = sigma;
      ModulationOptions off = on;
      off.prefilter = false;
      const Modulator<3> filtered(obstacles, on);
      const Modulator<3> plain(obstacles, off);
      std::uniform_real_distribution<double> coordinate(-1.5 * extent,
                                                        1.5 * extent);
      for (int i = 0; i < 60; ++i) {
        const Vec<3> x(coordinate(rng), coordinate(rng), coordinate(rng));
        const Vec<3> f(coordinate(rng), -1.0, 0.5);
        culled += ExpectSame(filtered, plain, x, f);
        ++evaluations;
        if (plain.Modulate(x, f).status == PointStatus::kFree) {
          EXPECT_EQ(filtered.ModulationMatrix(x, f),
                    plain.ModulationMatrix(x, f));
        }
      }
    }
  }
  // Not vacuous: the pre-filter culled many obstacles.
  EXPECT_GT(culled, evaluations);
}

TEST(ModulatorPrefilterTest, NearAndFarTogether) {
  // A few obstacles around the robot and many far away: the far ones are
  // pre-filtered, yet enter the near ones' weights exactly.
  std::mt19937 rng(7);
  std::vector<Obstacle<3>> obstacles = testing::RandomMixedScene(5, 1.0, &rng);
  std::vector<Obstacle<3>> far = testing::RandomMixedScene(200, 40.0, &rng);
  for (Obstacle<3>& o : far) {
    if (o.center().norm() > 12.0) obstacles.push_back(std::move(o));
  }
  ModulationOptions on;
  on.relevance_threshold = 1e-2;
  ModulationOptions off = on;
  off.prefilter = false;
  const Modulator<3> filtered(obstacles, on);
  const Modulator<3> plain(obstacles, off);
  std::uniform_real_distribution<double> coordinate(-2.0, 2.0);
  int culled = 0;
  for (int i = 0; i < 500; ++i) {
    const Vec<3> x(coordinate(rng), coordinate(rng), coordinate(rng));
    culled += ExpectSame(filtered, plain, x, Vec<3>(1.0, 0.2, -0.3));
  }
  EXPECT_GT(culled, 50 * 500);
}

TEST(ModulatorPrefilterTest, FollowsChangedObstacles) {
  // mutable_obstacle: new pose, eta, rho and even a new shape are picked
  // up by the next evaluation.
  std::mt19937 rng(11);
  const std::vector<Obstacle<3>> obstacles =
      testing::RandomMixedScene(20, 20.0, &rng);
  ModulationOptions on;
  on.relevance_threshold = 1e-2;
  ModulationOptions off = on;
  off.prefilter = false;
  Modulator<3> filtered(obstacles, on);
  Modulator<3> plain(obstacles, off);
  std::uniform_real_distribution<double> coordinate(-20.0, 20.0);
  for (int round = 0; round < 30; ++round) {
    for (int i = 0; i < 20; ++i) {
      const Vec<3> x(coordinate(rng), coordinate(rng), coordinate(rng));
      ExpectSame(filtered, plain, x, Vec<3>(-1.0, 0.0, 0.0));
    }
    const int k = round % 20;
    const Vec<3> c(coordinate(rng), coordinate(rng), coordinate(rng));
    const double eta = 1.0 + 0.1 * round;
    const double rho = 0.5 + 0.2 * round;
    for (Modulator<3>* m : {&filtered, &plain}) {
      m->mutable_obstacle(k).SetPose(c, Mat<3>::Identity());
      m->mutable_obstacle(k).set_safety_factor(eta);
      m->mutable_obstacle(k).set_reactivity(rho);
    }
    if (round % 5 == 0) {
      Obstacle<3> replacement(std::make_unique<Sphere>(3, 2.0 + round));
      replacement.SetPose(c, Mat<3>::Identity());
      filtered.mutable_obstacle(k) = replacement;
      plain.mutable_obstacle(k) = replacement;
    }
  }
}

TEST(ModulatorPrefilterTest, RadialLowerBoundsHold) {
  std::mt19937 rng(5);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> scale(1.0, 50.0);
  int checked = 0;
  for (int s = 0; s < 200; ++s) {
    const std::unique_ptr<Shape> shape = testing::RandomMixedShape(&rng);
    double R = 0.0;
    double q = 0.0;
    if (!shape->RadialLowerBound(&R, &q)) {
      EXPECT_EQ(shape->type_name(), "polytope");
      continue;
    }
    for (int i = 0; i < 50; ++i) {
      Eigen::VectorXd u(3);
      u << normal(rng), normal(rng), normal(rng);
      u.normalize();
      EXPECT_LE(shape->SurfacePoint(u).norm(), R * (1.0 + 1e-9));
      const Eigen::VectorXd x = R * scale(rng) * u;
      EXPECT_GE(shape->Gamma(x), std::pow(x.norm() / R, q) * (1.0 - 1e-12));
      ++checked;
    }
  }
  EXPECT_GT(checked, 5000);
}

}  // namespace
}  // namespace dsavoid
