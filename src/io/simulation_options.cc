#include "dsavoid/io/simulation_options.h"

#include <cmath>

#include "dsavoid/io/yaml_field.h"

namespace dsavoid {
namespace {

// Round-off margin of the step counts, in steps.
constexpr double kStepSlack = 1e-9;

bool Fail(std::string* why, const std::string& field,
          const std::string& problem) {
  if (why != nullptr) *why = field + ": " + problem;
  return false;
}

bool Positive(double value) { return std::isfinite(value) && value > 0.0; }

std::string Got(double value) { return ", got " + FormatNumber(value); }

}  // namespace

bool EscapeOptions::IsValid(std::string* why) const {
  if (!Positive(alpha)) {
    return Fail(why, "alpha", "must be finite and > 0" + Got(alpha));
  }
  if (!(stall_speed_ratio > 0.0 && stall_speed_ratio < 1.0)) {
    return Fail(why, "stall_speed_ratio",
                "must be in (0, 1)" + Got(stall_speed_ratio));
  }
  if (!Positive(stall_gamma)) {
    return Fail(why, "stall_gamma",
                "must be finite and > 0" + Got(stall_gamma));
  }
  if (!(resume_speed_ratio >= stall_speed_ratio && resume_speed_ratio <= 1.0)) {
    return Fail(why, "resume_speed_ratio",
                "must be in [stall_speed_ratio (" +
                    FormatNumber(stall_speed_ratio) + "), 1]" +
                    Got(resume_speed_ratio));
  }
  if (!Positive(stall_window)) {
    return Fail(why, "stall_window",
                "must be finite and > 0" + Got(stall_window));
  }
  if (!(chatter_ratio > 0.0 && chatter_ratio < 1.0)) {
    return Fail(why, "chatter_ratio", "must be in (0, 1)" + Got(chatter_ratio));
  }
  return true;
}

long SimulationOptions::MaxSteps() const {
  return static_cast<long>(std::ceil(duration / dt - kStepSlack));
}

long SimulationOptions::WindowSteps() const {
  return static_cast<long>(std::ceil(escape.stall_window / dt - kStepSlack));
}

bool SimulationOptions::IsValid(std::string* why) const {
  if (!Positive(dt)) return Fail(why, "dt", "must be finite and > 0" + Got(dt));
  if (!Positive(duration)) {
    return Fail(why, "duration", "must be finite and > 0" + Got(duration));
  }
  if (dt > duration) {
    return Fail(
        why, "dt",
        "must be <= duration (" + FormatNumber(duration) + ")" + Got(dt));
  }
  if (duration / dt > kMaxSteps) {
    return Fail(why, "dt",
                "duration / dt must be at most 1e8 steps" + Got(duration / dt));
  }
  if (!Positive(tolerance)) {
    return Fail(why, "tolerance", "must be finite and > 0" + Got(tolerance));
  }
  if (!(max_halvings >= 0 && max_halvings <= kMaxHalvings)) {
    return Fail(why, "max_halvings",
                "must be within 0.." + std::to_string(kMaxHalvings) + ", got " +
                    std::to_string(max_halvings));
  }
  std::string escape_why;
  if (!escape.IsValid(&escape_why)) {
    if (why != nullptr) *why = "escape." + escape_why;
    return false;
  }
  const double window = escape.stall_window / dt;
  if (!(window > kMinWindowSteps - 1 + kStepSlack &&
        window <= kMaxWindowSteps)) {
    return Fail(why, "escape.stall_window",
                "must span 2 to 10^4 steps of dt (" + FormatNumber(dt) +
                    " s), got " + FormatNumber(escape.stall_window) + " s (" +
                    FormatNumber(window) + " steps)");
  }
  return true;
}

}  // namespace dsavoid
