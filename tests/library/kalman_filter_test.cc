// The constant-velocity Kalman filter.

#include "dsavoid/library/kalman_filter.h"

#include <cmath>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <Eigen/Cholesky>

namespace dsavoid {
namespace {

TEST(ConstantVelocityFilterTest, RecoversAConstantVelocityFromNoisyPositions) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.003);
  const Vec<3> start(0.5, -0.2, 0.8);
  const Vec<3> velocity(0.3, -0.1, 0.05);
  const Mat<3> R = Mat<3>::Identity() * (0.003 * 0.003);
  // q = 0.01 m^2/s^3: a smoothly moving object.
  ConstantVelocityFilter filter(start, R, 1.0, 0.01);
  const double dt = 1.0 / 30.0;
  for (int k = 1; k <= 60; ++k) {
    filter.Predict(dt);
    Vec<3> z = start + k * dt * velocity;
    for (int i = 0; i < 3; ++i) z[i] += noise(rng);
    filter.Update(z, R);
  }
  // After 2 s at 30 Hz with 3 mm noise: within 3 cm/s per axis.
  EXPECT_LT((filter.velocity() - velocity).cwiseAbs().maxCoeff(), 0.03);
  EXPECT_LT((filter.position() - (start + 2.0 * velocity)).norm(), 0.01);
  // The error is within 3 sigma of the reported covariance.
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(std::abs(filter.velocity()[i] - velocity[i]),
              3.0 * std::sqrt(filter.velocity_covariance()(i, i)));
  }
  const Eigen::LLT<ConstantVelocityFilter::Covariance> llt(filter.covariance());
  EXPECT_EQ(llt.info(), Eigen::Success);
}

TEST(ConstantVelocityFilterTest, PredictionGrowsTheCovariance) {
  ConstantVelocityFilter filter(Vec<3>::Zero(), Mat<3>::Identity() * 1e-4, 0.5,
                                0.1);
  filter.Update(Vec<3>(0.01, 0.0, 0.0), Mat<3>::Identity() * 1e-4);
  const double before = filter.position_covariance()(0, 0);
  filter.Predict(0.1);
  EXPECT_GT(filter.position_covariance()(0, 0), before);
  // The gate: farther measurements are less likely.
  const Mat<3> R = Mat<3>::Identity() * 1e-4;
  EXPECT_LT(filter.MahalanobisSquared(Vec<3>(0.02, 0.0, 0.0), R),
            filter.MahalanobisSquared(Vec<3>(0.2, 0.0, 0.0), R));
}

TEST(ConstantVelocityFilterTest, RejectsBadArguments) {
  EXPECT_THAT(
      [] {
        ConstantVelocityFilter(Vec<3>::Zero(), Mat<3>::Identity(), 0.0, 0.1);
      },
      ::testing::ThrowsMessage<std::invalid_argument>(
          ::testing::HasSubstr("velocity_sigma = 0")));
  EXPECT_THROW(
      ConstantVelocityFilter(Vec<3>::Zero(), Mat<3>::Identity(), 1.0, -1.0),
      std::invalid_argument);
  ConstantVelocityFilter filter(Vec<3>::Zero(), Mat<3>::Identity(), 1.0, 0.1);
  EXPECT_THAT([&] { filter.Predict(-0.1); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("dt = -0.1")));
}

}  // namespace
}  // namespace dsavoid
