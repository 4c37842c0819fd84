#pragma once
/// @file
/// A stable limit cycle (scene `ds: {type: limit_cycle}`), the flow of paper
/// Fig. 3c generalised to any radius, angular speed, centre and dimension.

#include <memory>
#include <string>

#include <Eigen/Core>

#include "dsavoid/sim/dynamics.h"

namespace dsavoid {

/// With z = x - c (c = the target, the cycle's centre), r^2 = z1^2 + z2^2,
/// radius R > 0 and angular speed w (rad/s, non-zero):
///
///   zdot1 = -w z2 - z1 (r^2 / R^2 - 1),
///   zdot2 =  w z1 - z2 (r^2 / R^2 - 1),
///   zdot_i = -z_i                      for 3 <= i <= d,
///
/// i.e. in polar form rdot = -r (r^2/R^2 - 1), thetadot = w: the circle
/// r = R in the x1-x2 plane through c is a stable limit cycle run at w
/// (counter-clockwise for w > 0), c is an unstable equilibrium, and the
/// other coordinates converge to c's. With R = 1, w = -1, c = 0 this is
/// exactly Fig. 3c: xdot1 = x2 - x1 (x1^2 + x2^2 - 1),
/// xdot2 = -x1 - x2 (x1^2 + x2^2 - 1). Autonomous; SetTarget moves the
/// cycle.
class LimitCycleDynamics final : public Dynamics {
 public:
  /// @param radius R > 0, finite, scene units.
  /// @param speed w, finite and non-zero, rad/s.
  /// @param center c, size d, finite.
  /// @throws DynamicsError (field `radius`, `speed` or `target`).
  LimitCycleDynamics(double radius, double speed,
                     const Eigen::VectorXd& center);

  double radius() const { return radius_; }
  double speed() const { return speed_; }

  std::string type_name() const override { return "limit_cycle"; }
  void Evaluate(double t, const Eigen::Ref<const Eigen::VectorXd>& x_W,
                Eigen::Ref<Eigen::VectorXd> f_W) const override;
  std::unique_ptr<Dynamics> Clone() const override;

 private:
  double radius_;
  double speed_;
  double inv_r2_;
};

}  // namespace dsavoid
