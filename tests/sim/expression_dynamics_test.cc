#include "dsavoid/sim/expression_dynamics.h"

#include <cmath>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "sim_test_utils.h"

namespace dsavoid {
namespace {

using ::dsavoid::testing::ErrorOf;
using ::dsavoid::testing::V;
using ::testing::HasSubstr;

TEST(ExpressionDynamicsTest, Fig3aByHand) {
  const ExpressionDynamics ds({"log((x1 + 3)^2 + 2)", "sin(x1)"}, V({0, 0}));
  Eigen::VectorXd f(2);
  ds.Evaluate(0.0, V({1, 0.5}), f);
  EXPECT_NEAR(f[0], std::log(18.0), 1e-14);
  EXPECT_NEAR(f[1], std::sin(1.0), 1e-14);
  EXPECT_FALSE(ds.is_time_dependent());
  EXPECT_EQ(ds.type_name(), "expression");
}

TEST(ExpressionDynamicsTest, NonAutonomousFig3dByHand) {
  const ExpressionDynamics ds({"log((x1 + 3)^2 / (t + 1) + 2)",
                               "sin(5 * t) - 0.1", "0.05 * t * cos(x2)"},
                              V({0, 0, 0}));
  EXPECT_TRUE(ds.is_time_dependent());
  Eigen::VectorXd f(3);
  ds.Evaluate(2.0, V({1, 0.5, 0}), f);
  EXPECT_NEAR(f[0], std::log(16.0 / 3.0 + 2.0), 1e-14);
  EXPECT_NEAR(f[1], std::sin(10.0) - 0.1, 1e-14);
  EXPECT_NEAR(f[2], 0.1 * std::cos(0.5), 1e-14);
}

TEST(ExpressionDynamicsTest, Table2cAndPrecedence) {
  // Table 2 (c): xdot = y, ydot = -x + 0.9 y (1 - x^2); and -x1^2 = -(x1^2).
  const ExpressionDynamics ds({"x2 + 0 * -x1^2", "-x1 + 0.9 * x2 * (1 - x1^2)"},
                              V({0, 0}));
  Eigen::VectorXd f(2);
  ds.Evaluate(0.0, V({2, -1}), f);
  EXPECT_NEAR(f[0], -1.0, 1e-15);
  EXPECT_NEAR(f[1], -2.0 + 0.9 * -1.0 * (1.0 - 4.0), 1e-14);
  const ExpressionDynamics minus({"-x1^2", "x1 > 0 ? 1 : 2"}, V({0, 0}));
  minus.Evaluate(0.0, V({3, -1}), f);
  EXPECT_EQ(f[0], -9.0);
  EXPECT_EQ(f[1], 1.0);
}

TEST(ExpressionDynamicsTest, TargetVariablesFollowSetTarget) {
  ExpressionDynamics ds({"target1 - x1", "2 * (target2 - x2)"}, V({1, 2}));
  Eigen::VectorXd f(2);
  ds.Evaluate(0.0, V({0, 0}), f);
  EXPECT_EQ(f[0], 1.0);
  EXPECT_EQ(f[1], 4.0);
  ds.SetTarget(V({-1, 0}));
  ds.Evaluate(0.0, V({0, 0}), f);
  EXPECT_EQ(f[0], -1.0);
  EXPECT_EQ(f[1], 0.0);
}

TEST(ExpressionDynamicsTest, NonFiniteValuesAreReturnedNotHidden) {
  const ExpressionDynamics ds({"log(x1)", "1 / x2"}, V({0, 0}));
  Eigen::VectorXd f(2);
  ds.Evaluate(0.0, V({-1, 0}), f);
  EXPECT_TRUE(std::isnan(f[0]));
  EXPECT_TRUE(std::isinf(f[1]));
}

TEST(ExpressionDynamicsTest, CloneIsIndependentAndThreadSafe) {
  const ExpressionDynamics ds({"-x1 + target1", "t * x2"}, V({3, 0}));
  const auto copy = ds.Clone();
  copy->SetTarget(V({0, 0}));
  Eigen::VectorXd f(2), g(2);
  ds.Evaluate(2.0, V({1, 1}), f);
  copy->Evaluate(2.0, V({1, 1}), g);
  EXPECT_EQ(f[0], 2.0);
  EXPECT_EQ(g[0], -1.0);
  EXPECT_EQ(f[1], 2.0);
  EXPECT_EQ(g[1], 2.0);
  // Two clones evaluated in parallel give the serial results.
  const auto a = ds.Clone();
  const auto b = ds.Clone();
  double sum_a = 0.0, sum_b = 0.0;
  const auto run = [](const Dynamics* dynamics, double* sum) {
    Eigen::VectorXd out(2);
    for (int i = 0; i < 20000; ++i) {
      dynamics->Evaluate(0.001 * i, V({0.001 * i, 1.0}), out);
      *sum += out[0] + out[1];
    }
  };
  std::thread ta(run, a.get(), &sum_a);
  std::thread tb(run, b.get(), &sum_b);
  ta.join();
  tb.join();
  double serial = 0.0;
  run(&ds, &serial);
  EXPECT_EQ(sum_a, serial);
  EXPECT_EQ(sum_b, serial);
}

TEST(ExpressionDynamicsTest, BadFormulasGiveClearErrors) {
  const Eigen::VectorXd o = V({0, 0});
  EXPECT_EQ(ErrorOf<DynamicsError>([&] {
              ExpressionDynamics({"-x1", "x1 +* 2"}, o);
            }),
            "expressions[1]: muParser: Unexpected operator \"*\" found at "
            "position 4 in \"x1 +* 2\"");
  EXPECT_EQ(ErrorOf<DynamicsError>([&] {
              ExpressionDynamics({"y", "x1"}, o);
            }),
            "expressions[0]: muParser: Unexpected token \"y\" found at "
            "position 0 (variables: x1..x2, t, target1..target2) in \"y\"");
  EXPECT_EQ(ErrorOf<DynamicsError>([&] {
              ExpressionDynamics({"x1", "sin(x1"}, o);
            }),
            "expressions[1]: muParser: Missing parenthesis in \"sin(x1\"");
  EXPECT_EQ(ErrorOf<DynamicsError>([&] {
              ExpressionDynamics({"x1", "x2 +-"}, o);
            }),
            "expressions[1]: muParser: an operator lacks its operand in "
            "\"x2 +-\"");
  EXPECT_EQ(ErrorOf<DynamicsError>([&] {
              ExpressionDynamics({"x1", " "}, o);
            }),
            "expressions[1]: empty formula");
  EXPECT_EQ(ErrorOf<DynamicsError>([&] {
              ExpressionDynamics({"x1 = 2", "x2"}, o);
            }),
            "expressions[0]: assignments are not allowed in a formula, got "
            "\"x1 = 2\"");
  EXPECT_EQ(ErrorOf<DynamicsError>([&] {
              ExpressionDynamics({"x1", "x2 += 1"}, o);
            }),
            "expressions[1]: assignments are not allowed in a formula, got "
            "\"x2 += 1\"");
  EXPECT_EQ(ErrorOf<DynamicsError>([&] {
              ExpressionDynamics({"x1, x2", "x2"}, o);
            }),
            "expressions[0]: one formula per component, got a "
            "comma-separated list of 2");
  EXPECT_EQ(ErrorOf<DynamicsError>([] { ExpressionDynamics({"x1"}, V({0})); }),
            "expressions: needs one formula per dimension (2..16), got 1");
  EXPECT_EQ(ErrorOf<DynamicsError>([] {
              ExpressionDynamics({"x1", "x2"}, V({0, 0, 0}));
            }),
            "target: needs 2 numbers, got 3");
  // Comparisons are not assignments.
  EXPECT_NO_THROW(ExpressionDynamics({"x1 >= 0 ? 1 : 0", "x1 == x2"}, o));
  EXPECT_NO_THROW(ExpressionDynamics({"x1 != 0", "x1 <= x2"}, o));
}

}  // namespace
}  // namespace dsavoid
