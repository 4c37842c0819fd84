#pragma once
/// @file
/// Full view or single view, decided from the cloud (issue 11). A cloud
/// taken from one viewpoint shows the front of an object and is completed
/// behind it (CompletePartialView, envelope_fit.h); a cloud sampled all
/// around the object (a merged scan, mesh samples, a PCD whose VIEWPOINT is
/// the default origin inside or behind the points) must not be: mirroring
/// its back side again inflates the envelope and rounds its shape.
///
/// The rule (DecideViewMode), for the points p_i and the viewpoint o:
/// 1. Full view if o lies inside the convex hull of the points (a sensor
///    is never inside the object it sees: the visible points of an object
///    lie on it, so their hull is inside it), or if some point is not in
///    front of o along the mean viewing direction d = (centroid - o) /
///    |centroid - o|, i.e. (p_i - o) . d <= 0 (points on both sides of the
///    sensor).
/// 2. Otherwise, every point gets its viewing direction from o (gnomonic
///    coordinates u = (p - o) . e1 / t, v = (p - o) . e2 / t, t = (p - o)
///    . d) and its range r = |p - o|. The (u, v) plane is cut into square
///    cells of width h holding about `points_per_cell` points on average;
///    the cloud is first thinned to one point per cube of side h D (D =
///    |centroid - o|: the cell's width at the cloud), so that sampling
///    crowded along edges (parametric superquadric sampling) does not leave
///    the front faces of most cells empty. A point is *occluded* (behind a
///    surface in front of it) if the points within 2 h of its direction
///    that are nearer than it by more than the margin m = max(
///    occlusion_margin_ratio * E, 2 w) surround it: the directions to them
///    leave no angular gap of 120 degrees or more around its own. E is the
///    smallest extent of the points (twice the smallest half extent of
///    their principal-axes box), w the cell's width at the cloud (a surface
///    sloped at up to 63 degrees spans less than 2 w of range in one cell).
///    A depth image has one point per ray: the back side of an open object
///    (the far legs of a chair or table, seen between the near ones) is
///    seen beside the near parts, which lie on one side of it only, so it
///    is not occluded; a cloud all around an object has its back side
///    behind its front, surrounded by it. (Until 2026-12-17 a point counted
///    as occluded if it was merely beyond a gap in range within its cell:
///    open objects then read as full views and were never completed.)
///    This runs at cell widths h, 2h and 4h and the largest occluded
///    fraction counts. Full view if it is
///    >= `full_view_fraction`, single view otherwise.
///    Measured (docs/validation.md, "The view-mode rule"): the 213 PSB
///    depth-image views (3 per mesh) give a median 0.001, 207 below 0.12
///    (the gap rule before: median 0.030, 187 below); the 71 PSB meshes'
///    full-view samples seen from 6 outside viewpoints each give a median
///    0.397, 350 of 426 at or above 0.12 (before: 0.335, 334; the rest are
///    thin objects, the plate case below). Default 0.12.
///
/// Limits: a thin object seen face-on from all around (a plate) has its
/// back within the margin of its front and is taken as a single view (its
/// completion is then a cube-like envelope around it, conservative); a
/// single view whose VIEWPOINT is on the wrong side of the points (a cloud
/// moved after capture without updating it) cannot be told from a correct
/// one and is completed on the wrong side.

#include <string>

#include <Eigen/Core>

namespace dsavoid {

/// How a cloud was taken.
enum class ViewMode {
  kSingleView,  ///< From one viewpoint: completed behind the visible side.
  kFullView,    ///< All around the object: fitted as it is.
};

/// "single_view" or "full_view" (the report's names).
const char* ToString(ViewMode mode);

/// Options of DecideViewMode, with their defaults.
struct ViewModeOptions {
  /// Occluded fraction from which a cloud is a full view, in (0, 1).
  double full_view_fraction = 0.12;
  /// Occlusion margin over the smallest extent of the points, >= 0.
  double occlusion_margin_ratio = 0.1;
  /// Mean points per occupied cell of the direction grid, >= 1.
  int points_per_cell = 3;

  /// True if usable; otherwise `why` (if non-null) says which field.
  bool IsValid(std::string* why) const;
};

/// The decision and the numbers behind it.
struct ViewDecision {
  ViewMode mode = ViewMode::kSingleView;
  /// Why, with the numbers: "viewpoint inside the points' convex hull",
  /// "points on both sides of the viewpoint", "occluded fraction 0.46 >=
  /// 0.2", "occluded fraction 0.01 < 0.2", or what the caller forced.
  std::string reason;
  bool viewpoint_inside = false;
  /// Fraction of the points behind another point on nearly the same ray
  /// (rule 2; 0 when rule 1 decided).
  double occluded_fraction = 0.0;
  /// The occlusion margin used, in point units (0 when rule 1 decided).
  double margin = 0.0;
};

/// Decides whether `points_C` (3 x n, frame C, metres) were seen from the
/// single viewpoint `viewpoint_C` (the PCD VIEWPOINT origin) or all around
/// (the rule above). Deterministic, never prints. Fewer than 4 points, or
/// points that are all (nearly) coplanar, are a single view unless rule 1
/// applies (there is no back to see).
/// @throws std::invalid_argument on invalid options, no points, or a point
///   or viewpoint that is not finite.
ViewDecision DecideViewMode(const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
                            const Eigen::Vector3d& viewpoint_C,
                            const ViewModeOptions& options = {});

}  // namespace dsavoid
