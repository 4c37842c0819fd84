#include "dsavoid/library/kalman_filter.h"

#include <cmath>

#include <Eigen/Cholesky>

#include "dsavoid/core/check.h"

namespace dsavoid {

ConstantVelocityFilter::ConstantVelocityFilter(const Vec<3>& p_W,
                                               const Mat<3>& R,
                                               double velocity_sigma,
                                               double acceleration_density)
    : q_(acceleration_density) {
  DSAVOID_THROW_UNLESS(p_W.allFinite() && R.allFinite(), p_W.transpose());
  DSAVOID_THROW_UNLESS(std::isfinite(velocity_sigma) && velocity_sigma > 0.0,
                       velocity_sigma);
  DSAVOID_THROW_UNLESS(
      std::isfinite(acceleration_density) && acceleration_density >= 0.0,
      acceleration_density);
  x_.head<3>() = p_W;
  x_.tail<3>().setZero();
  P_.setZero();
  P_.topLeftCorner<3, 3>() = R;
  P_.bottomRightCorner<3, 3>() =
      Mat<3>::Identity() * (velocity_sigma * velocity_sigma);
}

void ConstantVelocityFilter::Predict(double dt) {
  DSAVOID_THROW_UNLESS(std::isfinite(dt) && dt >= 0.0, dt);
  Covariance F = Covariance::Identity();
  F.topRightCorner<3, 3>() = Mat<3>::Identity() * dt;
  x_.head<3>() += dt * x_.tail<3>();
  Covariance Q;
  const Mat<3> I = Mat<3>::Identity();
  Q.topLeftCorner<3, 3>() = I * (q_ * dt * dt * dt / 3.0);
  Q.topRightCorner<3, 3>() = I * (q_ * dt * dt / 2.0);
  Q.bottomLeftCorner<3, 3>() = I * (q_ * dt * dt / 2.0);
  Q.bottomRightCorner<3, 3>() = I * (q_ * dt);
  P_ = F * P_ * F.transpose() + Q;
}

double ConstantVelocityFilter::MahalanobisSquared(const Vec<3>& z_W,
                                                  const Mat<3>& R) const {
  const Vec<3> y = z_W - x_.head<3>();
  const Mat<3> S = P_.topLeftCorner<3, 3>() + R;
  return y.dot(S.ldlt().solve(y));
}

void ConstantVelocityFilter::Update(const Vec<3>& z_W, const Mat<3>& R) {
  const Vec<3> y = z_W - x_.head<3>();
  const Mat<3> S = P_.topLeftCorner<3, 3>() + R;
  // K = P H^T S^-1 with H = [I 0]: P H^T is the first three columns of P.
  const Eigen::Matrix<double, 6, 3> PHt = P_.leftCols<3>();
  const Eigen::Matrix<double, 6, 3> K =
      S.ldlt().solve(PHt.transpose()).transpose();
  x_ += K * y;
  Covariance IKH = Covariance::Identity();
  IKH.leftCols<3>() -= K;
  P_ = IKH * P_ * IKH.transpose() + K * R * K.transpose();
  P_ = 0.5 * (P_ + P_.transpose());
}

}  // namespace dsavoid
