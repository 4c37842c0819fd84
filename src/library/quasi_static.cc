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

double QuasiStaticRatio(const Vec<3>& x_W, const Vec<3>& xdot_W,
                        const Vec<3>& center_W, const Vec<3>& velocity_W,
                        double min_robot_speed) {
  const Vec<3> to_robot = x_W - center_W;
  const double distance = to_robot.norm();
  if (!(distance > 0.0)) return 0.0;
  const Vec<3> u = to_robot / distance;
  const double approach = std::max(0.0, velocity_W.dot(u));
  if (approach == 0.0) return 0.0;
  return approach / std::max(std::abs(xdot_W.dot(u)), min_robot_speed);
}

QuasiStaticCheck CheckQuasiStatic(const Vec<3>& x_W, const Vec<3>& xdot_W,
                                  const Vec<3>& center_W,
                                  const Vec<3>& velocity_W,
                                  const Mat<3>& velocity_covariance_W,
                                  const QuasiStaticOptions& options) {
  QuasiStaticCheck check;
  const Vec<3> to_robot = x_W - center_W;
  const double distance = to_robot.norm();
  if (!(distance > 0.0)) return check;
  const Vec<3> u = to_robot / distance;
  check.approach = std::max(0.0, velocity_W.dot(u));
  check.approach_sigma =
      std::sqrt(std::max(0.0, u.dot(velocity_covariance_W * u)));
  if (check.approach == 0.0) return check;
  check.ratio = check.approach /
                std::max(std::abs(xdot_W.dot(u)), options.min_robot_speed);
  check.exceeded = check.ratio > options.max_ratio;
  check.violation =
      check.exceeded &&
      check.approach > options.min_significance * check.approach_sigma;
  return check;
}

}  // namespace dsavoid
