// Ignoring irrelevant obstacles (ModulationOptions::ignore_irrelevant,
// footnote 7 taken literally): the velocity is, bit for bit, the modulation
// around the relevant set R(x) alone; gamma_min is exact below 2 and a lower
// bound above; the candidate list follows the robot and changed obstacles;
// and far obstacles cost nothing between rebuilds.

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "dsavoid/core/modulator.h"
#include "dsavoid/core/sphere.h"
#include "test_utils.h"

namespace dsavoid {
namespace {

constexpr double kGammaCap = 1e300;  // the core's kGammaMax, for the term

// Gamma^(-1/rho) as the Modulator computes it (GammaPowerTerm).
double PowerTerm(double gamma, double rho) {
  const double g = std::min(std::max(gamma, 1.0), kGammaCap);
  return rho == 1.0 ? 1.0 / g : std::exp(-std::log(g) / rho);
}

// rho* = max(1, max_k rho_k), the exponent of the relevance test.
double CommonRho(const std::vector<Obstacle<3>>& obstacles) {
  double rho = 1.0;
  for (const Obstacle<3>& o : obstacles) rho = std::max(rho, o.reactivity());
  return rho;
}

bool SameBits(const Vec<3>& a, const Vec<3>& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * 3) == 0;
}

ModulationOptions Ignoring(double sigma) {
  ModulationOptions options;
  options.relevance_threshold = sigma;
  options.ignore_irrelevant = true;
  return options;
}

// The reference: the relevant set by brute force, and the plain culling
// Modulator over that set alone. Returns |R|.
int ExpectLikeRelevantSet(const Modulator<3>& ignoring,
                          const std::vector<Obstacle<3>>& obstacles,
                          const Vec<3>& x, const Vec<3>& f) {
  const double sigma = ignoring.options().relevance_threshold;
  const double rho_star = CommonRho(obstacles);
  std::vector<Obstacle<3>> relevant;
  std::vector<int> indices;
  double exact_min = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < obstacles.size(); ++k) {
    const double gamma = obstacles[k].Gamma(x);
    exact_min = std::min(exact_min, gamma);
    if (PowerTerm(gamma, rho_star) > sigma) {
      relevant.push_back(obstacles[k]);
      indices.push_back(static_cast<int>(k));
    }
  }
  ModulationOptions plain_options;
  plain_options.relevance_threshold = sigma;
  plain_options.prefilter = false;
  const Modulator<3> plain(relevant, plain_options);
  const Modulated<3> a = ignoring.Modulate(x, f);
  EXPECT_EQ(ignoring.num_relevant(), static_cast<int>(indices.size()));
  for (int j = 0; j < std::min<int>(ignoring.num_relevant(), indices.size());
       ++j) {
    EXPECT_EQ(ignoring.relevant(j), indices[j]);
  }
  if (exact_min < 1.0 || relevant.empty()) {
    // Inside (the interior policy acts on the deepest obstacle, the same
    // either way) or nothing relevant (the velocity is f).
    if (relevant.empty() && exact_min >= 1.0) {
      EXPECT_TRUE(SameBits(a.velocity, f));
    }
  } else {
    const Modulated<3> b = plain.Modulate(x, f);
    EXPECT_TRUE(SameBits(a.velocity, b.velocity))
        << a.velocity.transpose() << " vs " << b.velocity.transpose();
    EXPECT_EQ(a.status, b.status);
  }
  // gamma_min: exact below 2, never above the true minimum.
  if (exact_min < 2.0) {
    EXPECT_EQ(a.gamma_min, exact_min);
    EXPECT_EQ(obstacles[a.closest].Gamma(x), exact_min);
  } else {
    EXPECT_LE(a.gamma_min, exact_min);
    EXPECT_GE(a.gamma_min, 2.0 * (1.0 - 1e-6));
  }
  return static_cast<int>(indices.size());
}

TEST(ModulatorIgnoreTest, VelocityIsTheModulationAroundTheRelevantSet) {
  std::mt19937 rng(2026);
  const double sigmas[] = {1e-3, 1e-2, 0.1, 0.5};
  int relevant = 0;
  int evaluations = 0;
  for (int scene = 0; scene < 30; ++scene) {
    const int K = 1 + scene % 25;
    const double extent = scene % 2 == 0 ? 3.0 : 30.0;
    const std::vector<Obstacle<3>> obstacles =
        testing::RandomMixedScene(K, extent, &rng);
    for (double sigma : sigmas) {
      const Modulator<3> ignoring(obstacles, Ignoring(sigma));
      std::uniform_real_distribution<double> coordinate(-1.5 * extent,
                                                        1.5 * extent);
      for (int i = 0; i < 40; ++i) {
        const Vec<3> x(coordinate(rng), coordinate(rng), coordinate(rng));
        const Vec<3> f(coordinate(rng), -1.0, 0.5);
        relevant += ExpectLikeRelevantSet(ignoring, obstacles, x, f);
        ++evaluations;
      }
    }
  }
  // Not vacuous: most evaluations had some relevant obstacle, and fewer
  // than all.
  EXPECT_GT(relevant, evaluations / 2);
}

TEST(ModulatorIgnoreTest, CandidateListFollowsAWalkAndChangedObstacles) {
  // A random walk of small steps through near and far obstacles: the
  // result at every step is the reference's, although the candidate list
  // is rebuilt only now and then; obstacles moved through mutable_obstacle
  // are seen at once.
  std::mt19937 rng(5);
  std::vector<Obstacle<3>> obstacles = testing::RandomMixedScene(6, 1.5, &rng);
  for (Obstacle<3>& o : testing::RandomMixedScene(150, 40.0, &rng)) {
    if (o.center().norm() > 10.0) obstacles.push_back(std::move(o));
  }
  Modulator<3> ignoring(obstacles, Ignoring(1e-2));
  std::normal_distribution<double> step(0.0, 0.01);
  Vec<3> x(2.5, 2.5, 2.5);
  for (int i = 0; i < 3000; ++i) {
    x += Vec<3>(step(rng), step(rng), step(rng));
    ExpectLikeRelevantSet(ignoring, obstacles, x, Vec<3>(-1.0, -1.0, -0.5));
    if (i % 500 == 499) {
      // Move a far obstacle next to the robot.
      const int k = 10 + i / 500;
      const Vec<3> c = x + Vec<3>(0.0, 0.0, 3.0);
      ignoring.mutable_obstacle(k).SetPose(c, Mat<3>::Identity());
      obstacles[k].SetPose(c, Mat<3>::Identity());
    }
  }
  EXPECT_LT(ignoring.num_rebuilds(), 3000 / 5);
  EXPECT_LT(ignoring.num_candidates(), static_cast<int>(obstacles.size()));
}

TEST(ModulatorIgnoreTest, FarObstaclesAreNotTouchedBetweenRebuilds) {
  // 5 balls near the path, 500 far ones: the candidates are the near ones.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<Obstacle<3>> obstacles;
  for (int k = 0; k < 505; ++k) {
    Vec<3> direction(unit(rng), unit(rng), unit(rng));
    direction.normalize();
    const double distance =
        k < 5 ? 0.5 + 0.1 * k : 3.0 + 17.0 * (unit(rng) + 1.0);
    Obstacle<3> o(std::make_unique<Sphere>(3, 0.1));
    o.SetPose(distance * direction, Mat<3>::Identity());
    o.set_safety_factor(1.3);
    obstacles.push_back(std::move(o));
  }
  const Modulator<3> ignoring(obstacles, Ignoring(1e-2));
  Vec<3> x = Vec<3>::Zero();
  for (int i = 0; i < 1000; ++i) {
    x[0] = 1e-3 * i;  // 1 mm per control step
    ignoring.Modulate(x, Vec<3>(1.0, 0.0, 0.0));
  }
  EXPECT_LE(ignoring.num_candidates(), 5);
  EXPECT_LE(ignoring.num_rebuilds(), 10);
}

TEST(ModulatorIgnoreTest, VelocityStepAtTheRelevanceBorderIsBounded) {
  // The step when obstacle i enters R: the velocity around R against the
  // velocity around R + {i}, for the left-out i with the smallest gap (the
  // next to enter). Bound (Modulator, "Ignoring"): (|R| + 1) sigma |f|
  // prod_j (1 + Gamma_j^(-1/rho_j)) over R + {i}.
  std::mt19937 rng(17);
  const double sigma = 1e-2;
  double worst_ratio = 0.0;  // step / bound
  double worst_step = 0.0;   // step / |f|
  int cases = 0;
  for (int scene = 0; scene < 40; ++scene) {
    std::vector<Obstacle<3>> obstacles =
        testing::RandomMixedScene(2 + scene % 10, 4.0, &rng);
    for (Obstacle<3>& o : obstacles) o.set_velocity(Vec<3>::Zero());
    const double rho_star = CommonRho(obstacles);
    const Modulator<3> ignoring(obstacles, Ignoring(sigma));
    std::uniform_real_distribution<double> coordinate(-8.0, 8.0);
    for (int i = 0; i < 200; ++i) {
      const Vec<3> x(coordinate(rng), coordinate(rng), coordinate(rng));
      const Vec<3> f(1.0, 0.3, -0.2);
      std::vector<Obstacle<3>> widened;
      double bound_product = 1.0;
      int next = -1;
      double next_gamma = std::numeric_limits<double>::infinity();
      double gamma_min = std::numeric_limits<double>::infinity();
      for (const Obstacle<3>& o : obstacles) {
        const double gamma = o.Gamma(x);
        gamma_min = std::min(gamma_min, gamma);
        if (PowerTerm(gamma, rho_star) > sigma) {
          widened.push_back(o);
          bound_product *= 1.0 + PowerTerm(gamma, o.reactivity());
        } else if (gamma < next_gamma) {
          next_gamma = gamma;
          next = static_cast<int>(&o - obstacles.data());
        }
      }
      if (next < 0 || gamma_min < 1.0 + 1e-9) continue;
      const int R = static_cast<int>(widened.size());
      widened.push_back(obstacles[next]);
      bound_product *=
          1.0 + PowerTerm(next_gamma, obstacles[next].reactivity());
      ModulationOptions plain;
      plain.relevance_threshold = sigma;
      const Modulated<3> a = ignoring.Modulate(x, f);
      const Modulated<3> b = Modulator<3>(widened, plain).Modulate(x, f);
      const double step = (a.velocity - b.velocity).norm() / f.norm();
      const double bound = (R + 1) * sigma * bound_product;
      EXPECT_LE(step, bound) << "R = " << R;
      worst_ratio = std::max(worst_ratio, step / bound);
      worst_step = std::max(worst_step, step);
      ++cases;
    }
  }
  EXPECT_GT(cases, 1000);
  EXPECT_GT(worst_step, 0.0);
  RecordProperty("worst_step_over_f", std::to_string(worst_step));
  RecordProperty("worst_step_over_bound", std::to_string(worst_ratio));
  std::printf("worst step %.3g |f|, %.3g of the bound, %d cases\n", worst_step,
              worst_ratio, cases);
}

TEST(ModulatorIgnoreTest, NeedsAThreshold) {
  ModulationOptions options;
  options.ignore_irrelevant = true;
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("relevance_threshold"), std::string::npos);
  EXPECT_THROW(Modulator<3>(std::vector<Obstacle<3>>{}, options),
               std::invalid_argument);
}

}  // namespace
}  // namespace dsavoid
