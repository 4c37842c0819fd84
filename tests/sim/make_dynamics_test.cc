#include "dsavoid/sim/make_dynamics.h"

#include <cmath>

#include <gtest/gtest.h>

#include "sim_test_utils.h"

namespace dsavoid {
namespace {

using ::dsavoid::testing::ErrorOf;
using ::dsavoid::testing::V;

Eigen::VectorXd Eval(const Dynamics& ds, double t, const Eigen::VectorXd& x) {
  Eigen::VectorXd f(x.size());
  ds.Evaluate(t, x, f);
  return f;
}

TEST(MakeDynamicsTest, EveryTypeByHand) {
  DsSpec linear;
  linear.type = DsType::kLinear;
  linear.target = V({3, 0});
  linear.matrix = V({1, 3}).asDiagonal();
  const auto a = MakeDynamics(linear, 2);
  EXPECT_EQ(a->type_name(), "linear");
  EXPECT_LE((Eval(*a, 0, V({1, 1})) - V({2, -3})).norm(), 1e-15);

  DsSpec expression;
  expression.type = DsType::kExpression;
  expression.target = V({0, 0});
  expression.expressions = {"cos(x1)", "sin(x2) + t"};  // Table 2 (b) + t
  const auto b = MakeDynamics(expression, 2);
  EXPECT_EQ(b->type_name(), "expression");
  EXPECT_LE(
      (Eval(*b, 2, V({1, 2})) - V({std::cos(1.0), std::sin(2.0) + 2})).norm(),
      1e-15);

  DsSpec cycle;
  cycle.type = DsType::kLimitCycle;
  cycle.target = V({0, 0});
  cycle.radius = 1.0;
  cycle.speed = -1.0;
  const auto c = MakeDynamics(cycle, 2);
  EXPECT_EQ(c->type_name(), "limit_cycle");
  // Fig. 3c at (2, 0): (0 - 2 (4 - 1), -2 - 0) = (-6, -2).
  EXPECT_LE((Eval(*c, 0, V({2, 0})) - V({-6, -2})).norm(), 1e-15);

  DsSpec gmr;
  gmr.type = DsType::kGmr;
  gmr.target = V({1, 1});
  gmr.priors = V({1});
  gmr.means = Eigen::MatrixXd::Zero(1, 4);
  Eigen::MatrixXd S = Eigen::MatrixXd::Identity(4, 4);
  S(2, 2) = 2;
  S(0, 2) = S(2, 0) = -1;
  gmr.covariances = {S};
  const auto g = MakeDynamics(gmr, 2);
  EXPECT_EQ(g->type_name(), "gmr");
  EXPECT_LE((Eval(*g, 0, V({3, 2})) - V({-2, 0})).norm(), 1e-14);
}

TEST(MakeDynamicsTest, EmptyTargetIsTheOrigin) {
  DsSpec spec;
  spec.type = DsType::kLinear;
  spec.matrix = Eigen::MatrixXd::Identity(3, 3);
  const auto ds = MakeDynamics(spec, 3);
  EXPECT_EQ(ds->target(), Eigen::VectorXd::Zero(3));
}

TEST(MakeDynamicsTest, BadDefinitionsNameTheScenePath) {
  DsSpec expression;
  expression.type = DsType::kExpression;
  expression.target = V({0, 0});
  expression.expressions = {"-x1", "x1 +* 2"};
  EXPECT_EQ(ErrorOf<DynamicsError>([&] { MakeDynamics(expression, 2); }),
            "ds.expressions[1]: muParser: Unexpected operator \"*\" found at "
            "position 4 in \"x1 +* 2\"");
  expression.expressions = {"-x1"};
  EXPECT_EQ(ErrorOf<DynamicsError>([&] { MakeDynamics(expression, 2); }),
            "ds.expressions: needs one formula per dimension (2), got 1");

  DsSpec linear;
  linear.type = DsType::kLinear;
  linear.target = V({0, 0, 0});
  linear.matrix = Eigen::MatrixXd::Identity(2, 2);
  EXPECT_EQ(ErrorOf<DynamicsError>([&] { MakeDynamics(linear, 2); }),
            "ds.target: needs 2 numbers, got 3");
  linear.target = V({0, 0});
  EXPECT_EQ(ErrorOf<DynamicsError>([&] { MakeDynamics(linear, 3); }),
            "ds.target: needs 3 numbers, got 2");
  linear.target.resize(0);
  EXPECT_EQ(ErrorOf<DynamicsError>([&] { MakeDynamics(linear, 3); }),
            "ds.matrix: must be 3 x 3, got 2 x 2");

  DsSpec cycle;
  cycle.type = DsType::kLimitCycle;
  cycle.radius = -1;
  cycle.speed = 1;
  EXPECT_EQ(ErrorOf<DynamicsError>([&] { MakeDynamics(cycle, 2); }),
            "ds.radius: must be finite and > 0, got -1.000000");

  DsSpec gmr;
  gmr.type = DsType::kGmr;
  gmr.priors = V({1});
  gmr.means = Eigen::MatrixXd::Zero(1, 4);
  Eigen::MatrixXd S = Eigen::MatrixXd::Identity(4, 4);
  S(1, 1) = 0.0;
  gmr.covariances = {S};
  EXPECT_EQ(ErrorOf<DynamicsError>([&] { MakeDynamics(gmr, 2); }),
            "ds.covariances[0]: must be positive definite (Cholesky failed)");
}

}  // namespace
}  // namespace dsavoid
