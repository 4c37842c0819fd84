#pragma once
/// @file
/// The figure of `dsavoid validate` (report.png): box plots of the volume
/// ratio per method (log scale) and a histogram of the coverage. Plain
/// data in.

#include <string>
#include <vector>

#include "dsavoid/plot/image.h"

namespace dsavoid {
namespace plot {

/// The values of one method.
struct ValidationSeries {
  std::string name;
  /// Volume ratios (> 0; others are left out).
  std::vector<double> volume_ratios;
  /// Coverages in [0, 1].
  std::vector<double> coverages;
};

/// Two panels side by side, each `panel_width` x `panel_height` pixels:
/// left, per method, a box (quartiles), its median line and whiskers (5th
/// and 95th percentiles) of the volume ratio on a log axis, with a dashed
/// line at 1 (the convex hull); right, the histogram of the coverage of
/// every method over 20 bins from the smallest coverage (at most 0.9) to
/// 1, one colour per method (ObjectColour(i)), bars side by side.
/// @throws std::invalid_argument on sizes outside [200, 4000] or no series.
Image RenderValidationFigure(const std::vector<ValidationSeries>& series,
                             const std::string& title, int panel_width = 800,
                             int panel_height = 500);

}  // namespace plot
}  // namespace dsavoid
