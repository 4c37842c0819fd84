#pragma once
/// @file
/// The plotted window of a figure and its mapping to pixels, plus "nice"
/// axis ticks. Pure arithmetic: no OpenCV.

#include <string>
#include <vector>

#include <Eigen/Core>

namespace dsavoid {
namespace plot {

/// An axis-aligned window [x_min, x_max] x [y_min, y_max] of the plotted
/// plane, in scene units (the units of the two plotted state coordinates).
struct PlotRange {
  double x_min = -1.0;
  double x_max = 1.0;
  double y_min = -1.0;
  double y_max = 1.0;

  double width() const { return x_max - x_min; }
  double height() const { return y_max - y_min; }
  bool Contains(const Eigen::Vector2d& p) const {
    return p.x() >= x_min && p.x() <= x_max && p.y() >= y_min && p.y() <= y_max;
  }
  /// True if every bound is finite and min < max on both axes; otherwise
  /// `why` (if non-null) says which bound is wrong.
  bool IsValid(std::string* why) const;
};

/// Pixel rectangle [left, left + width) x [top, top + height) of an image.
struct PixelRect {
  double left = 0.0;
  double top = 0.0;
  double width = 1.0;
  double height = 1.0;
};

/// Maps the plane of a PlotRange onto a pixel rectangle: x grows to the
/// right, y grows upwards (image rows grow downwards). Pixel coordinates are
/// continuous: pixel (c, r) covers [c, c+1) x [r, r+1), its centre is
/// (c + 0.5, r + 0.5).
class PlotFrame {
 public:
  /// @throws std::invalid_argument if the range is invalid or the rectangle
  ///   has a non-positive size.
  PlotFrame(const PlotRange& range, const PixelRect& rect);

  const PlotRange& range() const { return range_; }
  const PixelRect& rect() const { return rect_; }

  /// Pixel position (column, row) of the plane point p.
  Eigen::Vector2d ToPixel(const Eigen::Vector2d& p) const;
  /// Plane point at the pixel position (column, row).
  Eigen::Vector2d FromPixel(const Eigen::Vector2d& pixel) const;
  /// Pixels per scene unit along x and along y.
  double x_scale() const { return rect_.width / range_.width(); }
  double y_scale() const { return rect_.height / range_.height(); }

 private:
  PlotRange range_;
  PixelRect rect_;
};

/// Tick positions for an axis over [lo, hi]: multiples of a step from
/// {1, 2, 2.5, 5} x 10^k chosen so that there are about `target` ticks
/// (at least 2 when the interval allows). Only values inside [lo, hi]
/// (within a relative 1e-9) are returned, in increasing order.
/// @throws std::invalid_argument unless lo < hi are finite and target >= 2.
std::vector<double> NiceTicks(double lo, double hi, int target);

/// The tick label of `value` for ticks spaced `step` apart: just enough
/// decimals to tell neighbouring ticks apart, "0" for values that are zero
/// to within step * 1e-9; scientific notation (just enough significant
/// digits) for |value| >= 1e6 or step < 1e-5.
std::string TickLabel(double value, double step);

/// A range holding every point of `points` (plane points), padded by
/// `pad` times its size on each side, then widened about its centre along
/// one axis so that x and y have the same scale on a plot area of
/// `aspect` = width / height pixels. A degenerate extent (one point, or all
/// points on a line) becomes one unit wide. An empty list gives [-1, 1]^2
/// widened likewise.
/// @throws std::invalid_argument if a point is not finite or aspect <= 0.
PlotRange FitRange(const std::vector<Eigen::Vector2d>& points, double pad,
                   double aspect);

}  // namespace plot
}  // namespace dsavoid
