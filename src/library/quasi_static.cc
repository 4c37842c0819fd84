#include "dsavoid/library/quasi_static.h"

#include <algorithm>
#include <cmath>

namespace dsavoid {

bool QuasiStaticOptions::IsValid(std::string* why) const {
  if (!(std::isfinite(max_ratio) && max_ratio > 0.0)) {
    if (why != nullptr) *why = "max_ratio must be finite and > 0";
    return false;
  }
  if (!(std::isfinite(min_robot_speed) && min_robot_speed > 0.0)) {
    if (why != nullptr) *why = "min_robot_speed must be finite and > 0";
    return false;
  }
  if (!(std::isfinite(min_significance) && min_significance >= 0.0)) {
    if (why != nullptr) *why = "min_significance must be finite and >= 0";
    return false;
  }
  return true;
}

namespace {

// The unit vector u from the obstacle's centre to the robot and the
// approach speed max(0, v_o . u); false (both unset) if x = c.
bool Approach(const Vec<3>& x_W, const Vec<3>& center_W,
              const Vec<3>& velocity_W, Vec<3>* u, double* approach) {
  const Vec<3> to_robot = x_W - center_W;
  const double distance = to_robot.norm();
  if (!(distance > 0.0)) return false;
  *u = to_robot / distance;
  *approach = std::max(0.0, velocity_W.dot(*u));
  return true;
}

// a / max(|xdot . u|, min_robot_speed), 0 if a = 0.
double RatioAlong(const Vec<3>& u, double approach, const Vec<3>& xdot_W,
                  double min_robot_speed) {
  if (approach == 0.0) return 0.0;
  return approach / std::max(std::abs(xdot_W.dot(u)), min_robot_speed);
}

}  // namespace

double QuasiStaticRatio(const Vec<3>& x_W, const Vec<3>& xdot_W,
                        const Vec<3>& center_W, const Vec<3>& velocity_W,
                        double min_robot_speed) {
  Vec<3> u;
  double approach = 0.0;
  if (!Approach(x_W, center_W, velocity_W, &u, &approach)) return 0.0;
  return RatioAlong(u, approach, xdot_W, min_robot_speed);
}

QuasiStaticCheck CheckQuasiStatic(const Vec<3>& x_W, const Vec<3>& xdot_W,
                                  const Vec<3>& center_W,
                                  const Vec<3>& velocity_W,
                                  const Mat<3>& velocity_covariance_W,
                                  const QuasiStaticOptions& options) {
  QuasiStaticCheck check;
  Vec<3> u;
  if (!Approach(x_W, center_W, velocity_W, &u, &check.approach)) return check;
  check.approach_sigma =
      std::sqrt(std::max(0.0, u.dot(velocity_covariance_W * u)));
  check.ratio = RatioAlong(u, check.approach, xdot_W, options.min_robot_speed);
  check.exceeded = check.ratio > options.max_ratio;
  check.violation =
      check.exceeded &&
      check.approach > options.min_significance * check.approach_sigma;
  return check;
}

}  // namespace dsavoid
