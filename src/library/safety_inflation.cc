#include "dsavoid/library/safety_inflation.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "dsavoid/core/check.h"

namespace dsavoid {
namespace {

bool Fail(std::string* why, const std::string& message) {
  if (why != nullptr) *why = message;
  return false;
}

bool FiniteAtLeast(double value, double low) {
  return std::isfinite(value) && value >= low;
}

}  // namespace

bool InflationOptions::IsValid(std::string* why) const {
  if (!sensor.IsValid(why)) return false;
  const struct {
    double value;
    double low;
    const char* name;
  } bounds[] = {{confidence, 0.0, "confidence"},
                {perception_latency, 0.0, "perception_latency"},
                {control_period, 0.0, "control_period"},
                {frame_period, 0.0, "frame_period"},
                {max_margin, 0.0, "max_margin"},
                {max_safety_factor, 1.0, "max_safety_factor"},
                {max_reactivity, 0.0, "max_reactivity"}};
  for (const auto& b : bounds) {
    if (!FiniteAtLeast(b.value, b.low)) {
      std::ostringstream out;
      out << b.name << " must be finite and >= " << b.low << " (is " << b.value
          << ")";
      return Fail(why, out.str());
    }
  }
  if (!(std::isfinite(base_reactivity) && base_reactivity > 0.0 &&
        base_reactivity <= max_reactivity)) {
    return Fail(why, "base_reactivity must be > 0 and <= max_reactivity");
  }
  if (!(std::isfinite(reference_speed) && reference_speed > 0.0)) {
    return Fail(why, "reference_speed must be finite and > 0");
  }
  if (safety_factor &&
      !(safety_factor->allFinite() && (safety_factor->array() >= 1.0).all())) {
    return Fail(why, "safety_factor must be finite and >= 1 on every axis");
  }
  if (reactivity && !(std::isfinite(*reactivity) && *reactivity > 0.0)) {
    return Fail(why, "reactivity must be finite and > 0");
  }
  return true;
}

Inflation ComputeInflation(const InflationInput& in,
                           const InflationOptions& options) {
  std::string why;
  DSAVOID_THROW_UNLESS(options.IsValid(&why), why);
  DSAVOID_THROW_UNLESS(
      in.half_sizes.allFinite() && (in.half_sizes.array() > 0.0).all(),
      in.half_sizes.transpose());
  DSAVOID_THROW_UNLESS(in.center_W.allFinite() && in.sensor_W.allFinite() &&
                           in.R_WO.allFinite() &&
                           in.position_covariance_W.allFinite() &&
                           in.velocity_W.allFinite(),
                       in.center_W.transpose(), in.velocity_W.transpose());
  DSAVOID_THROW_UNLESS(FiniteAtLeast(in.fit_residual, 0.0) &&
                           FiniteAtLeast(in.coverage_margin, 0.0),
                       in.fit_residual, in.coverage_margin);

  Inflation out;
  const Mat<3> S = PointCovariance(options.sensor, in.center_W, in.sensor_W);
  const double tau = options.perception_latency + options.control_period +
                     options.frame_period;
  out.fit_residual = in.fit_residual;
  out.coverage_margin = in.coverage_margin;
  out.speed = in.velocity_W.norm();
  for (int i = 0; i < 3; ++i) {
    const Vec<3> r = in.R_WO.col(i);
    out.sensor_sigma[i] = std::sqrt(std::max(r.dot(S * r), 0.0));
    out.track_sigma[i] =
        std::sqrt(std::max(r.dot(in.position_covariance_W * r), 0.0));
    out.motion[i] = std::abs(r.dot(in.velocity_W)) * tau;
    const double random = std::sqrt(out.sensor_sigma[i] * out.sensor_sigma[i] +
                                    out.track_sigma[i] * out.track_sigma[i] +
                                    in.fit_residual * in.fit_residual);
    const double margin =
        options.confidence * random + in.coverage_margin + out.motion[i];
    out.margin[i] = std::min(margin, options.max_margin);
    out.margin_bounded |= margin > options.max_margin;
    const double eta = 1.0 + out.margin[i] / in.half_sizes[i];
    out.safety_factor[i] = std::min(eta, options.max_safety_factor);
    out.eta_bounded |= eta > options.max_safety_factor;
  }
  out.reactivity = std::min(
      options.max_reactivity,
      options.base_reactivity * (1.0 + out.speed / options.reference_speed));

  // Precedence: the obstacle's manual eta, then its margin already in the
  // envelope (eta = 1, nothing added), then the options' manual eta.
  const std::optional<Vec<3>>& eta =
      in.safety_factor ? in.safety_factor : options.safety_factor;
  if (!in.safety_factor && in.margin_included) {
    out.margin.setZero();
    out.margin_bounded = false;
    out.eta_bounded = false;
    out.safety_factor = Vec<3>::Ones();
    out.margin_included = true;
  } else if (eta) {
    DSAVOID_THROW_UNLESS(eta->allFinite() && (eta->array() >= 1.0).all(),
                         eta->transpose());
    out.safety_factor = *eta;
    out.manual_safety_factor = true;
  }
  const std::optional<double>& rho =
      in.reactivity ? in.reactivity : options.reactivity;
  if (rho) {
    DSAVOID_THROW_UNLESS(std::isfinite(*rho) && *rho > 0.0, *rho);
    out.reactivity = *rho;
    out.manual_reactivity = true;
  }
  return out;
}

}  // namespace dsavoid
