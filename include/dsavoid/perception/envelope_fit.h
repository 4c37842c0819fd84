#pragma once
/// @file
/// The envelope of one cluster (issue 4, pipeline steps 4-7): partial-view
/// completion, the superquadric fit with its enclosing scale, and the
/// convex-hull Polytope fallback, with the reason it was taken.

#include <optional>
#include <string>

#include <Eigen/Core>

#include "dsavoid/core/obstacle.h"
#include "dsavoid/core/polytope.h"
#include "dsavoid/core/superquadric.h"
#include "dsavoid/perception/convex_hull.h"
#include "dsavoid/perception/superquadric_fit.h"

namespace dsavoid {

/// Single-view completion. A cloud from one viewpoint shows only the front
/// of an object. CompletePartialView adds, for every visible point p in
/// front of a centre c (along the depth direction d), its point reflection
///
///   p' = 2 c - p,
///
/// where d is the least-variance axis of the visible points, pointing away
/// from the viewpoint o (the normal of a face seen face-on, the axis of a
/// spherical cap, the depth of a box seen across an edge), depths z are
/// measured along d from the centroid, and c is:
/// - given (FitEnvelope passes the centre of the superquadric fitted to the
///   visible points when the fit converged with at least 90 % inliers: for
///   curved or multi-face views it is well determined),
///   or else the point on the axis through the centroid at the rim depth
///   z_rim + rho^2 / D (z_rim: deepest visible point; rho: half the largest
///   width of the cloud across d; D: distance of the centroid from o; for
///   a sphere of radius R the rim lies R^2 / D in front of the centre);
/// - then moved back along d, if needed, to the depth
///   z_front + min_depth_ratio w / 2 (z_front: mean depth of the 5 % of
///   the points nearest that axis, w: smallest width of the cloud across
///   d, over 90 directions).
///
/// Assumptions (what makes the completed cloud contain the object):
/// 1. The object is convex and centrally symmetric about c (boxes,
///    cylinders, spheres, superquadrics; roughly, most household objects).
/// 2. It is at least min_depth_ratio times its smaller visible width deep.
///    This decides when the view shows no depth (a box face-on, a can seen
///    from the top): the default 1 treats such a view as a cube-like
///    object; raise it for objects known to be deeper than wide, lower it
///    for plates and books.
/// 3. Optionally, the object stands on a support plane (the table): every
///    real and virtual point is also projected onto it, so the envelope
///    reaches down to the plane, and c is raised along the plane normal to
///    at least half the height of the highest point (with assumption 1 the
///    centre of an object standing on the plane is at half its height; a
///    lower c would mirror its top under the table).
/// Violations (a mug seen from the top, a concave object) leave part of the
/// object outside; the validation issue measures how often.
///
/// CompletionMode::kRays (the `--single` default) makes no shape
/// assumption beyond a depth bound. Seen from o, every point of the object
/// lies on a viewing ray through a visible point p, behind p (p is the
/// first surface the ray meets). With the view axis v (the unit vector
/// from o to the centroid), depths z = v . (x - o), z_front and z_max the
/// smallest and largest visible depth, L the largest width of the visible
/// points across v (over 90 directions) and E = max(L, z_max - z_front)
/// the largest extent the view shows, every visible point p gets the
/// virtual twin
///
///   p' = o + (p - o) z_back / z(p),
///   z_back = max(z_front + ray_depth_ratio E, z_max),
///
/// the point of its ray on the back plane z = z_back. The hull of the p and
/// p' contains the segment [p, p'] of every ray, hence every object, convex
/// or not, whatever its symmetry, that is at most ray_depth_ratio E deep
/// along v (up to the gaps between neighbouring rays at the silhouette).
/// E is L unless the view shows more depth than width (an object seen
/// along its length): the visible depth is then a measured extent of the
/// object like its widths, and the bound scales with it, so the back plane
/// never ends at the deepest visible point (for ratio >= 1 it lies
/// (ratio - 1) E or more behind it).
/// Cost: the cone of the silhouette to the full bound (a sphere: 1.25
/// times its volume at ratio 1). If a point is not in front of o
/// (z <= 0), the cloud is completed by the mirror instead
/// (CompletedCloud::mode says which).
enum class CompletionMode {
  kMirror,  ///< Point reflection about the centre c (scene default).
  kRays,    ///< The viewing rays closed at a depth bound.
};

/// "mirror" or "rays".
const char* ToString(CompletionMode mode);

struct PartialViewOptions {
  bool enabled = false;
  CompletionMode mode = CompletionMode::kMirror;
  /// kRays: the object's depth along the view over the largest extent
  /// the view shows (E above), at most (> 0). Measured on the rendered
  /// validation views (PSB, 213 views): 0.90 of the views need <= 1.02,
  /// 0.95 <= 1.04, 0.99 <= 1.12, one 1.35; YCB (30) <= 1.06
  /// (docs/validation.md, "Single views").
  double ray_depth_ratio = 1.2;
  /// kRays: the back plane given instead of measured from the points, as
  /// its depth z_back (> 0) along the unit view axis `back_axis_C` from the
  /// viewpoint (the plane v . (x - o) = z_back); the virtual twins lie on
  /// it, or on the plane through the deepest point if that is deeper. 0:
  /// measured (above). FitDecomposedEnvelope sets it for the parts of a
  /// ray-completed view, so that every part is completed to the whole
  /// view's back plane (CompletedCloud::back_depth).
  double back_depth = 0.0;
  Eigen::Vector3d back_axis_C = Eigen::Vector3d::Zero();
  /// Sensor origin o in the frame of the points (the PCD VIEWPOINT).
  Eigen::Vector3d viewpoint_C = Eigen::Vector3d::Zero();
  /// Minimum depth over smaller visible width (assumption 2), >= 0.
  double min_depth_ratio = 1.0;
  /// Assumption 3: project every point onto the plane
  /// support_plane_C . (x, 1) = 0 (unit normal pointing to the object's
  /// side; points on the other side are not projected).
  bool extend_to_support_plane = false;
  Eigen::Vector4d support_plane_C = Eigen::Vector4d(0, 0, 1, 0);

  /// True if usable; otherwise `why` (if non-null) says which field.
  bool IsValid(std::string* why) const;
};

/// The cloud of CompletePartialView: the input points first, then the
/// virtual ones.
struct CompletedCloud {
  Eigen::Matrix3Xd points_C;
  int num_virtual = 0;
  /// The reflection centre c (zero when disabled).
  Eigen::Vector3d center_C = Eigen::Vector3d::Zero();
  /// The depth direction d (kRays: the view axis v; zero when disabled).
  Eigen::Vector3d depth_direction_C = Eigen::Vector3d::Zero();
  /// kRays: the back plane's depth z_back along v from the viewpoint (zero
  /// otherwise).
  double back_depth = 0.0;
  /// The completion used (kRays falls back to kMirror, see CompletionMode).
  CompletionMode mode = CompletionMode::kMirror;
};

/// Adds the virtual points described at PartialViewOptions (a copy of the
/// input when disabled), reflected about `center_hint_C` if non-null.
/// @throws std::invalid_argument on invalid options, no points, a point
///   or hint that is not finite, or a centroid at the viewpoint.
CompletedCloud CompletePartialView(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
    const PartialViewOptions& options,
    const Eigen::Vector3d* center_hint_C = nullptr);

/// Options of FitEnvelope, with their defaults.
struct EnvelopeOptions {
  /// The surface fit; its noise_margin is replaced by `noise_margin`.
  SuperquadricFitOptions superquadric;
  ConvexHullOptions hull;
  PartialViewOptions partial_view;
  /// Radial clearance of every point inside a superquadric envelope, and
  /// the outward shift of every hull plane for a polytope, in point units
  /// (metres). >= 0.
  double noise_margin = 0.002;
  /// A fit whose envelope is larger than this times the cluster's convex
  /// hull is "loose" and replaced by the hull envelope whatever that
  /// envelope's volume (a cap). > 1.
  double max_volume_ratio = 1.6;
  /// The choice between the two envelopes: the superquadric is kept if its
  /// volume is at most superquadric_factor times the volume of the polytope
  /// envelope the fallback builds (the hull planes moved out by
  /// noise_margin, rounded by polytope_smoothing), else the polytope is
  /// used ("larger than the polytope"). The factor is the volume a
  /// superquadric may cost for its cheaper Gamma (one closed form against a
  /// scan of up to hull.max_planes planes: docs/perception.md, "Which
  /// envelope"). >= 1; 1 keeps the smaller of the two.
  double superquadric_factor = 1.1;
  /// Degenerate clusters go straight to the hull (PCA standard deviations
  /// sigma1 >= sigma2 >= sigma3): flat if sigma3 < flat_ratio sigma1,
  /// collinear if sigma2 < collinear_ratio sigma1. Each in [0, 1).
  double flat_ratio = 0.05;
  double collinear_ratio = 0.05;
  /// Degenerate clusters are thickened by max(noise_margin, min_thickness)
  /// along each degenerate axis (both ways) so that their hull is 3-D, but
  /// only along the axes where the cluster is narrower than twice that
  /// (a flat but solid cluster's own hull has volume: it gets the
  /// polytope's noise_margin only). > 0, point units.
  double min_thickness = 0.001;
  /// With partial_view enabled, the surface fit's size_weight (see
  /// SuperquadricFitOptions): a single view leaves the hidden depth free,
  /// and the fitted centre, which places the mirrored points, slides back
  /// with it unless the smallest superquadric through the points is
  /// preferred. >= 0.
  double partial_view_size_weight = 0.0;
  /// Clusters with fewer points skip the fit (>= 1).
  int min_points = 20;
  /// Smoothing r of the Polytope envelope (its inflation bound is 1 + r).
  double polytope_smoothing = kDefaultPolytopeSmoothing;

  /// True if usable; otherwise `why` (if non-null) says which field.
  bool IsValid(std::string* why) const;
};

/// Which shape an envelope is.
enum class EnvelopeType { kSuperquadric, kPolytope };

/// "superquadric" or "polytope" (the scene-file type names).
const char* ToString(EnvelopeType type);

/// The envelope of one cluster. Its frame E (the shape frame of the
/// envelope) sits in the frame C of the points by x_C = center_C + R_CE x_E
/// (for a polytope, R_CE = I).
struct EnvelopeResult {
  EnvelopeType type = EnvelopeType::kPolytope;
  /// Why the hull fallback was taken (empty for superquadric envelopes),
  /// e.g. "loose: volume ratio 2.1 > 1.6", "degenerate: flat (sigma3/sigma1
  /// = 0.01 < 0.05)", "fit did not converge: ...", "fit failed: ...",
  /// "too few points: 7 < 20".
  std::string fallback_reason;

  Eigen::Vector3d center_C = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_CE = Eigen::Matrix3d::Identity();
  /// The envelope shape in E: exactly one is set.
  std::optional<Superquadric> superquadric;
  std::optional<Polytope> polytope;

  /// Fraction of the points (input and virtual) with Gamma <= 1: 1.0.
  double coverage = 0.0;
  /// Envelope volume: closed form for a superquadric; for a polytope a
  /// quasi-Monte-Carlo estimate (8192 Halton points, about 1 %).
  double volume = 0.0;
  /// Volume of the convex hull of the points (input and virtual; of the
  /// thickened points for a degenerate cluster).
  double hull_volume = 0.0;
  /// volume / hull_volume.
  double volume_ratio = 0.0;

  /// The superquadric fit as attempted (status kFailed and a message when
  /// it was skipped). Its timing and iterations go into reports.
  SuperquadricFitResult fit;
  /// The hull used for the ratio or the fallback (thickened when the
  /// cluster is degenerate).
  ConvexHull hull;

  int num_points = 0;          ///< Input points.
  int num_virtual_points = 0;  ///< Points added by CompletePartialView.
  double time_ms = 0.0;        ///< Wall time of the whole call.

  /// The envelope shape (whichever is set).
  const Shape& shape() const;
  /// Size along the axes of E: a superquadric's a1, a2, a3; for a polytope,
  /// the half extents of the hull's bounding box about center_C (R_CE = I).
  Eigen::Vector3d Axes() const;
  /// An Obstacle<3> with this shape and pose (defaults otherwise).
  Obstacle<3> MakeObstacle() const;
};

/// A lower bound of the volume of the polytope envelope that FitEnvelope
/// builds from `hull` with `noise_margin` (units^3), without building it:
///
///   V_polytope >= V(H + delta B) >= V(H) + delta A(H).
///
/// The polytope's planes are the hull's merged facet planes at the support
/// of the hull vertices moved out by the margin delta (HullPolytope; more
/// if rounding requires), so it contains the Minkowski sum of the hull H
/// and the ball of radius delta; the rounded envelope contains the
/// polytope (Polytope: gamma <= h); and by Steiner's formula the volume of
/// H + delta B is V(H) + delta A(H) + delta^2 M(H) + 4/3 pi delta^3 with
/// M(H) >= 0 for a convex H. FitEnvelope keeps a superquadric whose volume
/// is at most superquadric_factor times this bound without computing the
/// polytope's volume (the choice is the same: docs/perception.md, "Which
/// envelope").
/// @throws std::invalid_argument if the hull is not ok or noise_margin is
///   negative or not finite.
double PolytopeVolumeLowerBound(const ConvexHull& hull, double noise_margin);

/// The envelope of the cluster `points_C` (3 x n, frame C, metres):
/// completion (if enabled), degeneracy test (PCA of all points), convex
/// hull of all points, superquadric fitted to the real points and enclosing
/// all of them (real and virtual). The completion's centre is the fitted
/// centre, except along the fitted axes with flat faces (the exponents
/// shaping that axis below 0.6), where it is the middle of the real points'
/// extent (the fit leaves the hidden back faces, hence the centre, free
/// there). The enclosing envelope is then tightened (TightenSuperquadric on
/// the hull vertices) from the fit and from the hull's minimum-volume box
/// (a face on a hull plane, e = 0.3 start), and the smaller is kept. The
/// superquadric is kept unless the fit failed, did not converge, is loose
/// (max_volume_ratio) or is larger than superquadric_factor times the
/// polytope envelope; otherwise the hull's Polytope (planes moved out by
/// noise_margin). With partial_view.mode kRays the completion ignores the
/// fitted centre. Either way
/// every point, real or virtual, has Gamma <= 1 (coverage 1.0). Never prints.
/// @throws std::invalid_argument on invalid options, no points or a point
///   that is not finite.
EnvelopeResult FitEnvelope(const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
                           const EnvelopeOptions& options = {});

/// A small enclosing envelope for a cluster too small to fit (issue 11: no
/// object vanishes): the ellipsoid (superquadric e1 = e2 = 1) on the
/// principal axes of `points_C` with semi-axes the half extents of their
/// principal-axes box (at least `min_thickness`), scaled by the exact
/// enclosing factor of EncloseSuperquadric so that every point lies at
/// least `noise_margin` inside it along the ray from its centre. Type
/// superquadric, coverage 1.0, hull_volume and volume_ratio 0 (no hull);
/// fit.message says "enclosing ellipsoid of a small cluster". Never prints.
/// @throws std::invalid_argument if there are no points, a point is not
///   finite, noise_margin < 0 or min_thickness <= 0 (or not finite).
EnvelopeResult EnclosingEllipsoid(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_C, double noise_margin,
    double min_thickness);

}  // namespace dsavoid
