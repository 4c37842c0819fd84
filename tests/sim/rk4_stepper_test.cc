#include "dsavoid/sim/rk4_stepper.h"

#include <cmath>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "dsavoid/core/superellipsoid.h"
#include "dsavoid/sim/linear_dynamics.h"
#include "sim_test_utils.h"

namespace dsavoid {
namespace {

using ::dsavoid::testing::V;

TEST(Rk4StepperTest, ClassicStepInASmoothField) {
  const std::unique_ptr<LinearDynamics> ds =
      LinearDynamics::FromGain(V({1, 1}), V({0, 0}));
  const Modulator<2> free({});
  const ModulatedField<2> field(*ds, free);
  Rk4Stepper<2> rk4(2, 6);
  BoundarySafeStep<2> safe(0, 2);
  Vec<2> x(1, 0);
  Vec<2> f;
  Modulated<2> m;
  ASSERT_TRUE(field.Evaluate(0.0, x, &f, &m));
  const Rk4StepResult r = rk4.Step(field, &safe, 0.0, 0.1, m, &x);
  EXPECT_TRUE(r.finite);
  EXPECT_EQ(r.substeps, 0);
  EXPECT_FALSE(r.clipped);
  // x' = -x: one RK4 step multiplies by 1 - h + h^2/2 - h^3/6 + h^4/24.
  const double h = 0.1;
  EXPECT_NEAR(x[0], 1 - h + h * h / 2 - h * h * h / 6 + std::pow(h, 4) / 24,
              1e-15);
}

// The issue-8 freeze in one step: a steep slab (powers 4) that the DS pushes
// straight into. The fourth stage of a 0.05 s step lands inside, where the
// interior policy pushes back; the classic step would then stand still
// (or go backwards). The step must make progress toward the boundary and
// stay outside.
TEST(Rk4StepperTest, StagesInsideAnObstacleNeverStopTheStep) {
  std::vector<Obstacle<2>> obstacles;
  obstacles.emplace_back(std::make_unique<Superellipsoid>(
      std::vector<double>{1.0, 0.3}, std::vector<double>{4.0, 4.0}));
  obstacles.back().set_safety_factor(1.1);
  const Modulator<2> modulator(std::move(obstacles));
  const std::unique_ptr<LinearDynamics> ds =
      LinearDynamics::FromGain(V({10, 10}), V({0, -2}));
  const ModulatedField<2> field(*ds, modulator);
  for (int halvings : {0, 6}) {
    Rk4Stepper<2> rk4(2, halvings);
    BoundarySafeStep<2> safe(1, 2);
    // Just above the top face, Gamma ~ 1.1.
    Vec<2> x(0.05, 0.33 * std::pow(1.1, 1.0 / 8.0));
    const Vec<2> start = x;
    Vec<2> f;
    Modulated<2> m;
    ASSERT_TRUE(field.Evaluate(0.0, x, &f, &m));
    ASSERT_EQ(m.status, PointStatus::kFree);
    const Rk4StepResult r = rk4.Step(field, &safe, 0.0, 0.05, m, &x);
    EXPECT_TRUE(r.finite);
    EXPECT_LT(x[1], start[1] - 1e-4) << "halvings " << halvings;
    EXPECT_GE(modulator.obstacle(0).Gamma(x), 1.0);
  }
}

}  // namespace
}  // namespace dsavoid
