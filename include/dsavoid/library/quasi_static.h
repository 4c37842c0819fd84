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

}  // namespace dsavoid
