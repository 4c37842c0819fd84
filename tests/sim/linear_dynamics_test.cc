#include "dsavoid/sim/linear_dynamics.h"

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "sim_test_utils.h"

namespace dsavoid {
namespace {

using ::dsavoid::testing::ErrorOf;
using ::dsavoid::testing::V;

TEST(LinearDynamicsTest, DiagonalGainByHand) {
  // Fig. 4b: xdot1 = -x1 + 3, xdot2 = -3 x2.
  const auto ds = LinearDynamics::FromGain(V({1, 3}), V({3, 0}));
  Eigen::VectorXd f(2);
  ds->Evaluate(0.0, V({1, 2}), f);
  EXPECT_NEAR(f[0], 2.0, 1e-15);
  EXPECT_NEAR(f[1], -6.0, 1e-15);
  EXPECT_EQ(ds->type_name(), "linear");
  EXPECT_EQ(ds->dimension(), 2);
}

TEST(LinearDynamicsTest, FullMatrixByHand) {
  Eigen::MatrixXd A(2, 2);
  A << 1, 2, 0, 3;
  const LinearDynamics ds(A, V({1, 1}));
  Eigen::VectorXd f(2);
  ds.Evaluate(5.0, V({2, 3}), f);  // x - target = (1, 2): A (x - t) = (5, 6)
  EXPECT_NEAR(f[0], -5.0, 1e-15);
  EXPECT_NEAR(f[1], -6.0, 1e-15);
}

TEST(LinearDynamicsTest, SetTargetMovesTheAttractor) {
  const auto ds = LinearDynamics::FromGain(V({2, 2, 2}), V({0, 0, 0}));
  ds->SetTarget(V({1, -2, 3}));
  Eigen::VectorXd f(3);
  ds->Evaluate(0.0, V({1, -2, 3}), f);
  EXPECT_EQ(f.norm(), 0.0);
  ds->Evaluate(0.0, V({0, 0, 0}), f);
  EXPECT_NEAR((f - V({2, -4, 6})).norm(), 0.0, 1e-15);
  EXPECT_THAT(ErrorOf<std::invalid_argument>([&] { ds->SetTarget(V({1})); }),
              ::testing::HasSubstr("target_W.size() == dimension_"));
}

TEST(LinearDynamicsTest, CloneIsIndependent) {
  const auto ds = LinearDynamics::FromGain(V({1, 1}), V({0, 0}));
  const auto copy = ds->Clone();
  ds->SetTarget(V({5, 5}));
  Eigen::VectorXd f(2);
  copy->Evaluate(0.0, V({1, 0}), f);
  EXPECT_NEAR((f - V({-1, 0})).norm(), 0.0, 1e-15);
}

TEST(LinearDynamicsTest, BadDefinitionsNameTheField) {
  EXPECT_EQ(ErrorOf<DynamicsError>([] {
              LinearDynamics(Eigen::MatrixXd::Ones(2, 3), V({0, 0}));
            }),
            "matrix: must be a square d x d matrix, got 2 x 3");
  Eigen::MatrixXd nan = Eigen::MatrixXd::Identity(2, 2);
  nan(1, 0) = std::nan("");
  EXPECT_EQ(ErrorOf<DynamicsError>([&] {
              LinearDynamics(nan, V({0, 0}));
            }),
            "matrix: must be finite");
  EXPECT_EQ(ErrorOf<DynamicsError>([] {
              LinearDynamics(Eigen::MatrixXd::Identity(2, 2), V({0, 0, 0}));
            }),
            "target: needs 2 numbers, got 3");
  EXPECT_EQ(ErrorOf<DynamicsError>([] {
              LinearDynamics::FromGain(V({1, 2, 3}), V({0, 0}));
            }),
            "gain: needs 2 numbers, got 3");
  EXPECT_EQ(ErrorOf<DynamicsError>([] {
              LinearDynamics::FromGain(V({1, INFINITY}), V({0, 0}));
            }),
            "gain: must be finite");
  EXPECT_EQ(ErrorOf<DynamicsError>([] {
              LinearDynamics(Eigen::MatrixXd::Identity(1, 1), V({0}));
            }),
            "dimension: must be in 2..16, got 1");
}

TEST(LinearDynamicsTest, WrongSizesThrow) {
  const auto ds = LinearDynamics::FromGain(V({1, 1}), V({0, 0}));
  Eigen::VectorXd f(2);
  EXPECT_THAT(ErrorOf<std::invalid_argument>([&] {
                ds->Evaluate(0.0, V({1, 2, 3}), f);
              }),
              ::testing::HasSubstr("x_W.size() == dimension_"));
  Eigen::VectorXd g(3);
  EXPECT_THAT(ErrorOf<std::invalid_argument>([&] {
                ds->Evaluate(0.0, V({1, 2}), g);
              }),
              ::testing::HasSubstr("f_W.size() == dimension_"));
}

}  // namespace
}  // namespace dsavoid
