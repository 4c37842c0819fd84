#include "dsavoid/plot/frame.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "dsavoid/core/check.h"

namespace dsavoid {
namespace plot {

bool PlotRange::IsValid(std::string* why) const {
  const auto fail = [why](const std::string& message) {
    if (why != nullptr) *why = message;
    return false;
  };
  if (!(std::isfinite(x_min) && std::isfinite(x_max) && std::isfinite(y_min) &&
        std::isfinite(y_max))) {
    return fail("range bounds must be finite");
  }
  if (!(x_min < x_max)) {
    return fail("range needs xmin < xmax, got xmin = " + std::to_string(x_min) +
                ", xmax = " + std::to_string(x_max));
  }
  if (!(y_min < y_max)) {
    return fail("range needs ymin < ymax, got ymin = " + std::to_string(y_min) +
                ", ymax = " + std::to_string(y_max));
  }
  return true;
}

PlotFrame::PlotFrame(const PlotRange& range, const PixelRect& rect)
    : range_(range), rect_(rect) {
  std::string why;
  if (!range.IsValid(&why)) throw std::invalid_argument("PlotFrame: " + why);
  DSAVOID_THROW_UNLESS(rect.width > 0 && rect.height > 0, rect.width,
                       rect.height);
}

Eigen::Vector2d PlotFrame::ToPixel(const Eigen::Vector2d& p) const {
  return {rect_.left + (p.x() - range_.x_min) * x_scale(),
          rect_.top + (range_.y_max - p.y()) * y_scale()};
}

Eigen::Vector2d PlotFrame::FromPixel(const Eigen::Vector2d& pixel) const {
  return {range_.x_min + (pixel.x() - rect_.left) / x_scale(),
          range_.y_max - (pixel.y() - rect_.top) / y_scale()};
}

namespace {

double NiceStep(double span, int target) {
  const double raw = span / std::max(1, target - 1);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double fraction = raw / magnitude;
  double nice = 10.0;
  if (fraction <= 1.0) {
    nice = 1.0;
  } else if (fraction <= 2.0) {
    nice = 2.0;
  } else if (fraction <= 2.5) {
    nice = 2.5;
  } else if (fraction <= 5.0) {
    nice = 5.0;
  }
  return nice * magnitude;
}

}  // namespace

std::vector<double> NiceTicks(double lo, double hi, int target) {
  DSAVOID_THROW_UNLESS(std::isfinite(lo) && std::isfinite(hi) && lo < hi, lo,
                       hi);
  DSAVOID_THROW_UNLESS(target >= 2, target);
  double step = NiceStep(hi - lo, target);
  const double slack = 1e-9 * (hi - lo);
  std::vector<double> ticks;
  // A step so large that fewer than two ticks fit: halve it (nicely).
  for (int attempt = 0; attempt < 4; ++attempt) {
    ticks.clear();
    const double first = std::ceil((lo - slack) / step) * step;
    for (int i = 0; i < 1000; ++i) {
      const double value = first + i * step;
      if (value > hi + slack) break;
      ticks.push_back(std::abs(value) < step * 1e-9 ? 0.0 : value);
    }
    if (ticks.size() >= 2) break;
    step = NiceStep(step, 3);
  }
  return ticks;
}

std::string TickLabel(double value, double step) {
  if (std::abs(value) < std::abs(step) * 1e-9) return "0";
  const double s = std::abs(step);
  char buffer[64];
  if (std::abs(value) >= 1e6 || s < 1e-5) {
    // Scientific: as many significant digits as tell ticks apart.
    const int digits = std::clamp(
        static_cast<int>(std::ceil(std::log10(std::abs(value) / s) + 1e-9)) + 1,
        1, 15);
    std::snprintf(buffer, sizeof(buffer), "%.*g", digits, value);
    return buffer;
  }
  int decimals = 0;
  // Fewest decimals that print the step itself exactly (to 1e-6).
  while (decimals < 10) {
    const double scaled = s * std::pow(10.0, decimals);
    if (std::abs(scaled - std::round(scaled)) < 1e-6 * std::max(1.0, scaled)) {
      break;
    }
    ++decimals;
  }
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, value);
  return buffer;
}

PlotRange FitRange(const std::vector<Eigen::Vector2d>& points, double pad,
                   double aspect) {
  DSAVOID_THROW_UNLESS(std::isfinite(aspect) && aspect > 0, aspect);
  DSAVOID_THROW_UNLESS(std::isfinite(pad) && pad >= 0, pad);
  PlotRange r{-1.0, 1.0, -1.0, 1.0};
  if (!points.empty()) {
    const double inf = std::numeric_limits<double>::infinity();
    r = {inf, -inf, inf, -inf};
    for (const Eigen::Vector2d& p : points) {
      DSAVOID_THROW_UNLESS(p.allFinite(), p.x(), p.y());
      r.x_min = std::min(r.x_min, p.x());
      r.x_max = std::max(r.x_max, p.x());
      r.y_min = std::min(r.y_min, p.y());
      r.y_max = std::max(r.y_max, p.y());
    }
    const double size = std::max(r.width(), r.height());
    const double half_unit = size > 0 ? 0.0 : 0.5;
    r.x_min -= pad * size + half_unit;
    r.x_max += pad * size + half_unit;
    r.y_min -= pad * size + half_unit;
    r.y_max += pad * size + half_unit;
  }
  // Equal scale: widen the axis that is too short for the pixel aspect.
  const double w = r.width();
  const double h = r.height();
  if (w / h < aspect) {
    const double grow = 0.5 * (h * aspect - w);
    r.x_min -= grow;
    r.x_max += grow;
  } else {
    const double grow = 0.5 * (w / aspect - h);
    r.y_min -= grow;
    r.y_max += grow;
  }
  return r;
}

}  // namespace plot
}  // namespace dsavoid
