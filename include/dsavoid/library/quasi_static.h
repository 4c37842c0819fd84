#pragma once
/// @file
/// The paper's quasi-static assumption (Sec. 8.3.1), checked: an
/// obstacle's approach speed must be much smaller than the robot's speed in
/// the same direction.

#include <string>

#include "dsavoid/core/types.h"

namespace dsavoid {

/// Options of the quasi-static check.
struct QuasiStaticOptions {
  /// A ratio above this is a violation ("significantly smaller": one order
  /// of magnitude by default). Finite, > 0.
  double max_ratio = 0.1;
  /// Robot speeds below this (m/s) count as this, so a robot at rest gives
  /// a large, finite ratio. Finite, > 0.
  double min_robot_speed = 0.01;
  /// A violation also needs a significant approach: the approach speed a
  /// above min_significance standard deviations sigma_a of the tracked
  /// velocity along the line (QuasiStaticCheck). An approach the tracker
  /// cannot tell from zero (the velocity noise of a still object's track)
  /// is not a violation. Finite, >= 0; 0 counts every ratio above
  /// max_ratio (the raw count).
  double min_significance = 2.0;

  /// True if the options are usable; otherwise `why` says what is wrong.
  bool IsValid(std::string* why) const;
};

/// The quasi-static ratio of one obstacle:
///
///   u = (x - c) / |x - c|          (from the obstacle's centre to the robot)
///   a = max(0, v_o . u)            (approach speed; 0 when receding)
///   ratio = a / max(|xdot . u|, min_robot_speed),
///
/// with x, xdot the robot's position and velocity and c, v_o the obstacle's
/// centre and velocity, all in W. 0 for a still or receding obstacle, and
/// for x = c. The paper's assumption holds where ratio << 1. Allocates
/// nothing.
double QuasiStaticRatio(const Vec<3>& x_W, const Vec<3>& xdot_W,
                        const Vec<3>& center_W, const Vec<3>& velocity_W,
                        double min_robot_speed);

/// One obstacle's quasi-static check at one control step.
struct QuasiStaticCheck {
  double ratio = 0.0;     ///< QuasiStaticRatio
  double approach = 0.0;  ///< a, m/s
  /// Standard deviation of v_o . u, sqrt(u^T P_v u), with P_v the
  /// velocity covariance of the obstacle's track (m/s; 0 for x = c).
  double approach_sigma = 0.0;
  /// ratio > max_ratio: the assumption fails for the tracked velocity as
  /// it is (the raw count, noise included).
  bool exceeded = false;
  /// exceeded and a > min_significance sigma_a: a violation.
  bool violation = false;
};

/// QuasiStaticRatio with the significance of the approach (see
/// QuasiStaticOptions::min_significance); `velocity_covariance_W` is the
/// track filter's velocity covariance (m^2/s^2, W). Allocates nothing.
/// @pre options.IsValid(nullptr).
QuasiStaticCheck CheckQuasiStatic(const Vec<3>& x_W, const Vec<3>& xdot_W,
                                  const Vec<3>& center_W,
                                  const Vec<3>& velocity_W,
                                  const Mat<3>& velocity_covariance_W,
                                  const QuasiStaticOptions& options);

}  // namespace dsavoid
