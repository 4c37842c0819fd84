#pragma once
/// @file
/// A phase-plot figure of a scene, as a paper prints it: obstacles filled,
/// safety margins dashed, streamlines of the modulated field with arrows,
/// trajectories, start points and the target, axes with ticks and labels.
/// Rendered with OpenCV (anti-aliased, white background), which stays out
/// of this header.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dsavoid/core/obstacle.h"
#include "dsavoid/plot/frame.h"
#include "dsavoid/plot/image.h"
#include "dsavoid/plot/slice.h"
#include "dsavoid/plot/streamlines.h"

namespace dsavoid {
namespace plot {

/// Colours of the figure elements (exposed for tests and legends).
inline constexpr Rgb kBackground{255, 255, 255};
inline constexpr Rgb kObstacleFill{196, 196, 196};
inline constexpr Rgb kObstacleEdge{70, 70, 70};
inline constexpr Rgb kMarginColour{0, 0, 0};
inline constexpr Rgb kStreamlineColour{150, 150, 150};
inline constexpr Rgb kModulatedColour{20, 70, 190};
inline constexpr Rgb kNominalColour{215, 40, 40};
inline constexpr Rgb kEscapeColour{230, 30, 30};

/// How a trajectory is drawn.
enum class TrajectoryKind {
  /// The modulated system: solid blue.
  kModulated,
  /// A run that stalled (e.g. at a local minimum): dashed blue (paper
  /// Fig. 8d), its end marked with a small black square.
  kStalled,
  /// The original (unmodulated) dynamics: dashed red (Figs. 19, 20).
  kNominal,
};

/// A trajectory of the scene's state, shown projected onto the plotted
/// axes.
struct FigureTrajectory {
  /// States in W, one per column (d x N, N >= 1).
  Eigen::MatrixXd states;
  TrajectoryKind kind = TrajectoryKind::kModulated;
  /// Optional, N entries: true where the state was produced by the escape
  /// procedure (Algorithm 1); those parts are drawn thick red (Fig. 4).
  std::vector<bool> escaping;
};

/// An equilibrium point of the modulated DS on an obstacle boundary, drawn
/// as the paper's Fig. 4 draws it.
enum class MarkerKind {
  /// A saddle point: a hollow circle.
  kSaddle,
  /// A local minimum: a hollow diamond.
  kMinimum,
  /// An unstable point (repels across and along the boundary): a hollow
  /// triangle.
  kSource,
};

/// A marked point of the scene's state, shown projected onto the plotted
/// axes.
struct FigureMarker {
  Eigen::VectorXd x;  ///< In W, size d.
  MarkerKind kind = MarkerKind::kSaddle;
};

/// The modulated velocity at a state x (size d) written to `xdot`; returns
/// false where it is not defined (inside an obstacle or its margin).
using StateField =
    std::function<bool(const Eigen::VectorXd& x, Eigen::VectorXd* xdot)>;

/// What a figure shows. All states have the dimension of the view.
struct Figure {
  std::vector<Obstacle<Eigen::Dynamic>> obstacles;
  /// Streamlines are traced in the slice plane from the plotted components
  /// of this field; empty: no streamlines.
  StateField field;
  std::vector<FigureTrajectory> trajectories;
  /// Equilibrium points to mark (e.g. from FindBoundaryEquilibria).
  std::vector<FigureMarker> markers;
  /// The attractor, drawn as a black star; empty: none.
  std::optional<Eigen::VectorXd> target;
};

/// How the figure is drawn, with its defaults.
struct FigureOptions {
  /// Output size in pixels, each in [200, 4000].
  int width = 800;
  int height = 600;
  /// The plotted window. Empty: fitted to the trajectories, the target and
  /// the obstacles near them, with equal scales on both axes.
  std::optional<PlotRange> range;
  /// The plotted plane (axes and slice point).
  SliceView view;
  bool streamlines = true;
  StreamlineOptions streamline_options;
  /// In 3-D and N-D views, trajectory states farther from the slice plane
  /// than 1 % of the larger side of the window whose projection falls on an
  /// obstacle's (inflated) slice are drawn lighter and thinner: the run
  /// passes beside that obstacle, not through it.
  bool fade_off_slice = true;
  /// Axis names: "xi" draws xi_1, xi_2 (the paper's state), "theta" draws
  /// theta_i (joint space); any other (ASCII) text is printed followed by
  /// the 1-based axis index.
  std::string axis_symbol = "xi";
  /// Appended to each axis name, e.g. "rad" gives "theta_1 (rad)".
  std::string axis_unit;
  /// Printed above the plot if not empty (ASCII).
  std::string title;

  /// True if the options are usable; otherwise `why` says what is wrong.
  bool IsValid(std::string* why) const;
};

/// A rendered figure and where its plot area lies.
struct RenderedFigure {
  Image image;
  /// Maps plane points to pixels of `image`.
  PlotFrame frame;
  int num_streamlines = 0;
};

/// The plot area (the axes box) RenderFigure draws for `options`, in
/// output pixels: the figure less the margins for tick labels, axis names
/// and the title (their sizes depend only on options.width, options.height
/// and whether options.title is empty). Not checked for validity.
PixelRect FigurePlotArea(const FigureOptions& options);

/// Renders `figure` as `options` say.
/// @throws std::invalid_argument if the options are invalid or a state,
///   obstacle or target does not have the view's dimension.
RenderedFigure RenderFigure(const Figure& figure, const FigureOptions& options);

/// Several views of one figure tiled row by row into one image: panel k is
/// RenderFigure(figure, panels[k]) placed in column k % columns, row
/// k / columns, each cell as large as the largest panel, white elsewhere.
/// @throws std::invalid_argument if `panels` is empty, columns < 1, or as
///   RenderFigure for any panel.
Image RenderPanels(const Figure& figure,
                   const std::vector<FigureOptions>& panels, int columns);

/// A quantity along a trajectory over time, e.g. min_k Gamma_k (paper
/// Fig. 20b plots the distance to the closest obstacle).
struct TimeSeries {
  std::vector<double> t;      ///< Times in s, increasing.
  std::vector<double> value;  ///< One finite value per time.
  /// kNominal: dashed red; otherwise solid blue.
  TrajectoryKind kind = TrajectoryKind::kModulated;
};

/// What a time-series figure shows.
struct SeriesFigure {
  std::vector<TimeSeries> series;
  /// A dashed horizontal reference line (e.g. Gamma = 1, the boundary).
  std::optional<double> level;
};

/// How a time-series figure is drawn, with its defaults.
struct SeriesOptions {
  int width = 800;   ///< In [200, 4000].
  int height = 400;  ///< In [200, 4000].
  /// x: time (s), y: value. Empty: all samples and the level, y from 0.
  std::optional<PlotRange> range;
  /// Name of the value axis, drawn as the axis names of FigureOptions
  /// ("Gamma" draws a capital Gamma), with a subscript (e.g. "min").
  std::string symbol = "Gamma";
  std::string subscript = "min";
  std::string title;

  /// True if usable; otherwise `why` says what is wrong.
  bool IsValid(std::string* why) const;
};

/// Renders the series against time (x: t in s).
/// @throws std::invalid_argument if the options are invalid, or a series
///   has sizes that differ, non-finite values or decreasing times.
RenderedFigure RenderSeries(const SeriesFigure& figure,
                            const SeriesOptions& options);

}  // namespace plot
}  // namespace dsavoid
