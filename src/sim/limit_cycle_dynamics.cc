#include "dsavoid/sim/limit_cycle_dynamics.h"

#include <cmath>

namespace dsavoid {
namespace {

double CheckedRadius(double radius) {
  if (!(std::isfinite(radius) && radius > 0.0)) {
    throw DynamicsError(
        "radius", "must be finite and > 0, got " + std::to_string(radius));
  }
  return radius;
}

}  // namespace

LimitCycleDynamics::LimitCycleDynamics(double radius, double speed,
                                       const Eigen::VectorXd& center)
    : Dynamics(static_cast<int>(center.size()), center),
      radius_(CheckedRadius(radius)),
      speed_(speed),
      inv_r2_(1.0 / (radius * radius)) {
  if (!(std::isfinite(speed) && speed != 0.0)) {
    throw DynamicsError(
        "speed", "must be finite and non-zero, got " + std::to_string(speed));
  }
  if (!std::isfinite(inv_r2_)) {
    throw DynamicsError("radius", "too small: 1/radius^2 overflows");
  }
}

void LimitCycleDynamics::Evaluate(double /*t*/,
                                  const Eigen::Ref<const Eigen::VectorXd>& x_W,
                                  Eigen::Ref<Eigen::VectorXd> f_W) const {
  CheckSizes(x_W, f_W);
  const Eigen::VectorXd& c = target();
  const double z1 = x_W[0] - c[0];
  const double z2 = x_W[1] - c[1];
  const double radial = (z1 * z1 + z2 * z2) * inv_r2_ - 1.0;
  f_W[0] = -speed_ * z2 - z1 * radial;
  f_W[1] = speed_ * z1 - z2 * radial;
  for (int i = 2; i < dimension(); ++i) f_W[i] = c[i] - x_W[i];
}

std::unique_ptr<Dynamics> LimitCycleDynamics::Clone() const {
  return std::make_unique<LimitCycleDynamics>(*this);
}

}  // namespace dsavoid
