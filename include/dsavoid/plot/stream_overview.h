#pragma once
/// @file
/// The overview figure of a stream run (`dsavoid stream`: DIR/overview.png):
/// a top view (x1-x2) and a side view (x1-x3) of the world W at one metric
/// scale, with the true objects, the envelopes the controller used over
/// time, the robot path coloured by its true clearance, the target path,
/// a colour bar and a legend. Plain data in; rendered with OpenCV, which
/// stays out of this header.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "dsavoid/core/obstacle.h"
#include "dsavoid/geometry/mesh.h"
#include "dsavoid/plot/frame.h"
#include "dsavoid/plot/image.h"

namespace dsavoid {
namespace plot {

/// What the scene looked like at one time.
struct OverviewSnapshot {
  double time_s = 0.0;
  /// The true objects at time_s (W, metres).
  std::vector<Mesh> true_meshes_W;
  /// The obstacles the controller used at time_s (inflated envelopes, 3-D,
  /// W); drawn as the outline of their inflated surface Gamma(x~) = 1.
  std::vector<Obstacle<3>> envelopes_W;
};

/// What the overview shows.
struct StreamOverviewInput {
  /// Printed above both panels (printable ASCII; may be empty).
  std::string title;
  /// In time order (non-decreasing time_s), at least one. At most
  /// kOverviewMaxSnapshots of them, evenly spread and always the last, are
  /// drawn, older ones fainter.
  std::vector<OverviewSnapshot> snapshots;
  /// The robot path, 3 x n (n >= 1), W.
  Eigen::Matrix3Xd robot_W;
  /// n values: the true clearance at each robot point (m); < 0 =
  /// penetration (drawn in kPenetrationColour).
  std::vector<double> clearance_m;
  /// The target path, 3 x m (m >= 1), W; dashed.
  Eigen::Matrix3Xd target_W;
  /// Clearances at and above this (m, finite, > 0) take the last colour of
  /// the map.
  double clearance_scale_m = 0.1;
};

/// Snapshots drawn at most.
inline constexpr int kOverviewMaxSnapshots = 12;

/// Colours (exposed for tests and legends).
inline constexpr Rgb kTrueObjectFill{190, 190, 190};
inline constexpr Rgb kTrueObjectEdge{110, 110, 110};
inline constexpr Rgb kEnvelopeColour{20, 70, 190};
inline constexpr Rgb kPenetrationColour{230, 0, 230};
inline constexpr Rgb kTargetColour{30, 30, 30};

/// The colour of the robot path at clearance `clearance_m`: from red (0)
/// through yellow (scale / 2) to green (scale and above), linear in
/// between; kPenetrationColour below 0.
/// @throws std::invalid_argument if clearance_m is NaN or scale_m is not
///   finite and > 0.
Rgb ClearanceColour(double clearance_m, double scale_m);

/// Where the two panels of DrawStreamOverview lie in its image: their plot
/// areas, mapping (x1, x2) of W (top) and (x1, x3) of W (side) to pixels.
/// Both have the same x1 range and the same scale (pixels per metre) on
/// both axes.
struct StreamOverviewLayout {
  PlotFrame top;
  PlotFrame side;
};

/// The layout of DrawStreamOverview(input, width, height).
/// @throws std::invalid_argument as DrawStreamOverview.
StreamOverviewLayout LayoutStreamOverview(const StreamOverviewInput& input,
                                          int width = 1600, int height = 800);

/// Renders the overview, `width` x `height` pixels (width in [640, 4000],
/// height in [320, 4000]): two panels side by side (top view, side view)
/// with axes, ticks and the scale in metres, a colour bar of the clearance
/// and a legend on the right. In each panel, from the bottom up: the true
/// objects (filled silhouettes of their meshes' projections, grey, older
/// snapshots lighter), the envelopes' outlines (older snapshots fainter and
/// thinner), the target path (dashed, a cross at its end), the robot path
/// coloured by clearance, a disc at its start and a square at its end.
/// @throws std::invalid_argument on a size out of range, no snapshot,
///   snapshots out of time order, an empty robot or target path, a
///   clearance count other than the robot point count, a non-finite point,
///   time, vertex or clearance, a mesh triangle index out of range, an
///   envelope that is not 3-D, a bad clearance scale or a title that is not
///   printable ASCII.
Image DrawStreamOverview(const StreamOverviewInput& input, int width = 1600,
                         int height = 800);

}  // namespace plot
}  // namespace dsavoid
