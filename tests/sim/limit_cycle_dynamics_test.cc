#include "dsavoid/sim/limit_cycle_dynamics.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "sim_test_utils.h"

namespace dsavoid {
namespace {

using ::dsavoid::testing::ErrorOf;
using ::dsavoid::testing::V;

TEST(LimitCycleDynamicsTest, ByHand) {
  const LimitCycleDynamics ds(2.0, 0.5, V({1, 1}));
  Eigen::VectorXd f(2);
  ds.Evaluate(0.0, V({3, 1}), f);  // on the cycle: pure rotation
  EXPECT_NEAR(f[0], 0.0, 1e-15);
  EXPECT_NEAR(f[1], 1.0, 1e-15);
  ds.Evaluate(0.0, V({1, 2}), f);  // z = (0, 1): r^2/R^2 - 1 = -0.75
  EXPECT_NEAR(f[0], -0.5, 1e-15);
  EXPECT_NEAR(f[1], 0.75, 1e-15);
  EXPECT_EQ(ds.type_name(), "limit_cycle");
}

TEST(LimitCycleDynamicsTest, UnitCycleWithNegativeSpeedIsFig3c) {
  const LimitCycleDynamics ds(1.0, -1.0, V({0, 0}));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  Eigen::VectorXd f(2);
  for (int i = 0; i < 100; ++i) {
    const double x1 = u(rng), x2 = u(rng);
    const double r2 = x1 * x1 + x2 * x2;
    ds.Evaluate(0.0, V({x1, x2}), f);
    EXPECT_NEAR(f[0], x2 - x1 * (r2 - 1.0), 1e-12);
    EXPECT_NEAR(f[1], -x1 - x2 * (r2 - 1.0), 1e-12);
  }
}

TEST(LimitCycleDynamicsTest, ExtraDimensionsConvergeAndTargetMoves) {
  LimitCycleDynamics ds(1.0, 2.0, V({0, 0, 4}));
  Eigen::VectorXd f(3);
  ds.Evaluate(0.0, V({1, 0, 1}), f);
  EXPECT_NEAR((f - V({0, 2, 3})).norm(), 0.0, 1e-15);
  ds.SetTarget(V({1, 0, 0}));
  ds.Evaluate(0.0, V({2, 0, 1}), f);
  EXPECT_NEAR((f - V({0, 2, -1})).norm(), 0.0, 1e-15);
}

TEST(LimitCycleDynamicsTest, BadParametersNameTheField) {
  EXPECT_EQ(ErrorOf<DynamicsError>([] {
              LimitCycleDynamics(0.0, 1.0, V({0, 0}));
            }),
            "radius: must be finite and > 0, got 0.000000");
  EXPECT_EQ(ErrorOf<DynamicsError>([] {
              LimitCycleDynamics(1.0, 0.0, V({0, 0}));
            }),
            "speed: must be finite and non-zero, got 0.000000");
  EXPECT_EQ(ErrorOf<DynamicsError>([] {
              LimitCycleDynamics(1e-200, 1.0, V({0, 0}));
            }),
            "radius: too small: 1/radius^2 overflows");
  EXPECT_EQ(ErrorOf<DynamicsError>([] {
              LimitCycleDynamics(1.0, NAN, V({0, 0}));
            }),
            "speed: must be finite and non-zero, got nan");
}

}  // namespace
}  // namespace dsavoid
