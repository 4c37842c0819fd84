#pragma once
/// @file
/// Evenly spaced streamlines of a planar vector field, for phase plots.
/// Pure Eigen: no OpenCV.

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dsavoid/plot/frame.h"

namespace dsavoid {
namespace plot {

/// A planar velocity field: writes the velocity at plane point p to `v` and
/// returns true, or returns false where it is not defined (inside an
/// obstacle); a streamline stops there.
using PlaneField =
    std::function<bool(const Eigen::Vector2d& p, Eigen::Vector2d* v)>;

/// Options of TraceStreamlines, with their defaults.
struct StreamlineOptions {
  /// Distance between neighbouring streamlines, as a fraction of the
  /// larger side of the range. A cell grid of this size controls density:
  /// a streamline stops when it enters a cell another one already crosses.
  double spacing = 1.0 / 28.0;
  /// Integration step along a streamline, as a fraction of `spacing`.
  double step = 0.2;
  /// Streamlines shorter than this many spacings are dropped.
  double min_length = 1.5;
  /// Speeds below this fraction of the median speed sampled over the grid
  /// end a streamline (it has reached an equilibrium).
  double min_relative_speed = 1e-4;
  /// Hard cap on integration steps per direction.
  int max_steps = 20000;

  /// True if all values are finite and positive (spacing <= 1, step <= 1);
  /// otherwise `why` (if non-null) says which one is wrong.
  bool IsValid(std::string* why) const;
};

/// One streamline: plane points in the direction of the flow.
using Streamline = std::vector<Eigen::Vector2d>;

/// Streamlines of `field` over `range`: seeds at the cell centres, taken
/// from the border of the range inwards, each traced forwards and
/// backwards along the normalised field with midpoint (RK2) steps, until it
/// leaves the range, reaches a point where the field is undefined or nearly
/// zero, or enters a cell already crossed (by another streamline or by its
/// own earlier part). Deterministic; O(cells x steps per cell) evaluations.
/// @throws std::invalid_argument if range or options are invalid.
std::vector<Streamline> TraceStreamlines(const PlaneField& field,
                                         const PlotRange& range,
                                         const StreamlineOptions& options = {});

}  // namespace plot
}  // namespace dsavoid
