#pragma once
/// @file
/// The constant-velocity Kalman filter of one track (position and velocity
/// of an obstacle's centroid in W).

#include <Eigen/Core>

#include "dsavoid/core/types.h"

namespace dsavoid {

/// State x = [p; v] (m, m/s, in W), covariance P (6 x 6).
///
/// Motion model: constant velocity driven by white-noise acceleration of
/// spectral density q (m^2/s^3) on each axis, so over dt
///
///   F = [I, dt I; 0, I],
///   Q = q [dt^3/3 I, dt^2/2 I; dt^2/2 I, dt I]
///
/// (the velocity's variance grows by q dt per prediction: q = 0.1 gives
/// about 0.06 m/s of unmodelled velocity change per 30 Hz frame).
/// Measurement: the centroid z = p + w, w ~ N(0, R) with R from the sensor
/// model of the observation (sensor_noise.h). The update uses the Joseph
/// form, so P stays symmetric positive definite.
///
/// Fixed-size Eigen; allocates nothing.
class ConstantVelocityFilter {
 public:
  using State = Eigen::Matrix<double, 6, 1>;
  using Covariance = Eigen::Matrix<double, 6, 6>;

  /// Starts at position `p_W` (covariance `R`, the first measurement's) at
  /// rest, velocity standard deviation `velocity_sigma` (m/s) on each axis.
  /// @throws std::invalid_argument on non-finite values, velocity_sigma <= 0
  ///   or acceleration_density < 0.
  ConstantVelocityFilter(const Vec<3>& p_W, const Mat<3>& R,
                         double velocity_sigma, double acceleration_density);

  /// Moves the state dt >= 0 seconds forward.
  /// @throws std::invalid_argument if dt is negative or not finite.
  void Predict(double dt);

  /// Squared Mahalanobis distance y^T S^-1 y of a measurement z, y = z - p,
  /// S = P_pp + R (the chi-square gate of the tracker, 3 degrees of
  /// freedom).
  double MahalanobisSquared(const Vec<3>& z_W, const Mat<3>& R) const;

  /// Corrects the state with measurement z (covariance R).
  void Update(const Vec<3>& z_W, const Mat<3>& R);

  Vec<3> position() const { return x_.head<3>(); }
  Vec<3> velocity() const { return x_.tail<3>(); }
  Mat<3> position_covariance() const { return P_.topLeftCorner<3, 3>(); }
  Mat<3> velocity_covariance() const { return P_.bottomRightCorner<3, 3>(); }
  const State& state() const { return x_; }
  const Covariance& covariance() const { return P_; }

 private:
  State x_;
  Covariance P_;
  double q_;
};

}  // namespace dsavoid
