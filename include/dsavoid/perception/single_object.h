#pragma once
/// @file
/// The envelope of a cloud of one object (issue 11; `dsavoid fit --single`,
/// `dsavoid library add`): no plane, no clustering, one envelope that
/// contains the object's points whatever their sampling, with the outliers
/// left out by a stated rule and the view mode decided from the cloud.

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dsavoid/perception/envelope_fit.h"
#include "dsavoid/perception/view_mode.h"

namespace dsavoid {

/// Outliers of one object (FindObjectOutliers). The rule: a point is an
/// outlier if it is *off the object's surface* and *isolated*:
/// 1. Off the surface: a robust superquadric (FitSuperquadric: Cauchy loss,
///    every point) gives each point its signed radial distance
///    r_i = |x_i| (1 - 1 / Phi(x_i)) to the fitted surface (x_i in the fit
///    frame, Phi the radial gauge; r > 0 outside). The point is off the
///    surface if |r_i| > tau = max(residual_ratio * sigma, min_residual *
///    L), sigma = 1.4826 median_i |r_i| (the robust scale of the
///    residuals), L the largest half extent of the points' principal-axes
///    box.
/// 2. Isolated: among the off-surface points only, a density clustering
///    (DBSCAN) with radius e = link_ratio * s, s the median over all points
///    of the distance to the nearest other point (the sample spacing), and
///    core points those with at least `min_neighbours` off-surface
///    neighbours within e. Off-surface points in a group of fewer than
///    `min_group_points` are isolated: outliers. Larger groups are parts
///    of the object the superquadric does not model (a handle, a spout), as
///    densely sampled as the rest of the surface, and are kept.
/// 3. Not on a face of its neighbours: an isolated off-surface point is
///    kept if it lies within tau of the tangent planes (normals from the 10
///    nearest points of each) of at least `face_support` of its
///    `face_candidates` nearest kept points within face_radius_ratio x e.
///    A corner or edge of a polyhedral object, which a superquadric cannot
///    follow and which is too small to form a group of its own, lies on
///    the extensions of its adjacent faces; an outlier hovering a distance
///    d > tau off the surface does not. (The fit soak, `dsavoid soak
///    --fit`, found boxes cut by random planes whose corner points were
///    left out and ended up outside the envelope.) The candidates reach
///    beyond e because a sharp corner has neighbours on one side only: its
///    nearest kept point can lie more than e away (docs/reliability.md).
/// 4. Not near the envelope (FitSingleObject, single views only; options
///    SingleObjectOptions::near_envelope_ratio and near_envelope_rounds):
///    once the envelope of the kept points is fitted, an outlier *outside*
///    it whose radial distance to it (along the ray from the envelope's
///    centre; at least the Euclidean distance) is at most
///    near_envelope_ratio x tau (default 3) is put back, and the envelope
///    is fitted again, for at most near_envelope_rounds rounds. The
///    tolerance is rule 1's tau (keeping the point costs at most a few tau
///    of envelope), but measured against the envelope, which follows the
///    sharp corners, tiny facets and pinched rims that the robust
///    superquadric does not. Outliers inside the envelope stay outliers
///    (keeping them costs nothing, but they would pull the refit). Single
///    views only: there the robust superquadric sees one side of the
///    object, and all 12 of the fit soak's 10,000 clouds whose object
///    points ended outside the envelope were single views; in full views
///    the step would cost about 10 % of the removed outliers and no cloud
///    needs it. 3 tau, not tau: with tau, 3 object points of the soak's
///    10,000 clouds (sharp polytopes without noise or outliers, points on
///    tiny facets 1.2-2.3 tau outside) stayed out; with 3 tau none, for
///    65.1 % of the injected outliers removed instead of 71.3 %. An
///    envelope is an obstacle: a point of the object left outside it is a
///    collision the avoidance cannot see, a kept outlier only a larger
///    detour (docs/reliability.md).
/// Uniform outliers are about (n_outliers / V)^(-1/3) apart in the volume
/// V, much sparser than a sampled surface, so they form no group; an
/// outlier within tau of the surface is kept (it costs at most tau of
/// envelope). With fewer than `min_points` points, or when the robust fit
/// fails, nothing is removed (and the reason says so).
struct ObjectOutlierOptions {
  /// The defaults of `fit`: FitSuperquadric's with try_all_axes.
  static SuperquadricFitOptions RobustFitOptions() {
    SuperquadricFitOptions fit;
    fit.try_all_axes = true;
    return fit;
  }

  bool enabled = true;
  double residual_ratio = 4.0;  ///< > 0.
  double min_residual = 0.03;   ///< Fraction of L, >= 0.
  double link_ratio = 3.0;      ///< > 0.
  /// Face rule (3. below): a point's `face_candidates` nearest points are
  /// tried (>= 1), and it is kept if it lies within tau of the tangent
  /// planes of at least `face_support` of them (>= 1; 0 turns the rule off).
  int face_candidates = 12;
  int face_support = 3;
  /// Face rule: candidates within this multiple of the link radius e
  /// (finite, >= 1). 1 (e itself) left the corner points of 17 of 200
  /// random sharp polytopes out; 3 none (docs/reliability.md).
  double face_radius_ratio = 3.0;
  int min_neighbours = 4;     ///< >= 1.
  int min_group_points = 10;  ///< >= 1.
  int min_points = 50;        ///< >= 1.
  /// The robust fit (its noise margin does not matter here). Every
  /// principal axis is tried as the z axis (try_all_axes): with outliers
  /// the short probes pick the wrong one for some shapes (measured: a
  /// parametric e = (1.5, 0.6) cloud with 20 % outliers lost 18 of its
  /// points and got a polytope 1.56 times its volume; 1.21 with all axes).
  SuperquadricFitOptions fit = RobustFitOptions();

  /// True if usable; otherwise `why` (if non-null) says which field.
  bool IsValid(std::string* why) const;
};

/// What FindObjectOutliers left out, and why.
struct ObjectOutliers {
  /// mask[i] is true for an outlier (one entry per input point).
  std::vector<bool> mask;
  /// The outliers' indices, ascending.
  std::vector<int> indices;
  int count = 0;
  /// The rule with its numbers ("off the surface by more than 0.0041 m and
  /// isolated (fewer than 10 in a group within 0.0087 m) ..."; FitSingleObject
  /// appends step 4's distance and count when it put points back), or why
  /// nothing was removed ("disabled", "too few points: 12 < 50", "robust
  /// fit failed: ...").
  std::string rule;
  double residual_threshold = 0.0;  ///< tau, point units (0 if not run).
  double link_radius = 0.0;         ///< e, point units (0 if not run).
  /// Off-surface isolated points kept by the face rule.
  int kept_on_faces = 0;
  /// Outliers put back by FitSingleObject for lying within
  /// near_envelope_ratio x tau of the envelope (step 4; 0 from
  /// FindObjectOutliers).
  int kept_near_envelope = 0;
  double time_ms = 0.0;
};

/// The outliers of the object cloud `points_C` (3 x n, finite, frame C)
/// by the rule of ObjectOutlierOptions. Deterministic, never prints.
/// @throws std::invalid_argument on invalid options, no points or a point
///   that is not finite.
ObjectOutliers FindObjectOutliers(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
    const ObjectOutlierOptions& options = {});

/// How FitSingleObject decides the view mode.
enum class ViewModeChoice {
  kAuto,    ///< DecideViewMode on the kept points.
  kSingle,  ///< Always a single view (completed from the viewpoint).
  kFull,    ///< Always a full view (never completed).
};

/// Options of FitSingleObject, with their defaults.
struct SingleObjectOptions {
  /// The sensor origin in C (a PCD's VIEWPOINT; the origin for PLY files
  /// and meshes). Only a single view uses it (and the decision).
  Eigen::Vector3d viewpoint_C = Eigen::Vector3d::Zero();
  ViewModeChoice view = ViewModeChoice::kAuto;
  /// The points are (a subset of) one depth image seen from viewpoint_C:
  /// an organized PCD (height > 1, PCL's image layout) or a rendered view.
  /// A depth image holds one point per pixel ray, so nothing in it lies
  /// behind anything else: with kAuto it is a single view without
  /// DecideViewMode's occlusion test (reason "organized: one depth
  /// image"). That test is for clouds of unknown origin; on the 213
  /// rendered PSB views it called 4 objects seen through their own holes
  /// full views (docs/validation.md, "The view-mode rule").
  bool organized = false;
  ViewModeOptions view_mode;
  ObjectOutlierOptions outliers;
  /// The envelope; partial_view.enabled, partial_view.viewpoint_C and
  /// partial_view.mode are set from the view decision, viewpoint_C and
  /// `completion`, and a support plane is never used (there is none).
  EnvelopeOptions envelope;
  /// How a single view is completed: the viewing rays closed at a depth
  /// bound (kRays, default: no symmetry assumed, measured in
  /// docs/validation.md) or the scene pipeline's mirror (kMirror).
  CompletionMode completion = CompletionMode::kRays;
  /// Step 4 of the outlier rule (ObjectOutlierOptions): an outlier whose
  /// radial distance outside the envelope is at most this multiple of tau
  /// is put back and the envelope fitted again (finite, >= 0; 0 turns the
  /// step off).
  double near_envelope_ratio = 3.0;
  /// Step 4: fit-and-put-back rounds at most (0..100; 0 turns it off).
  int near_envelope_rounds = 3;

  /// True if usable; otherwise `why` (if non-null) says which field.
  bool IsValid(std::string* why) const;
};

/// Outcome of FitSingleObject.
enum class SingleObjectStatus {
  kOk,  ///< The envelope contains every kept point.
};

/// Wall times, ms.
struct SingleObjectTiming {
  double outliers_ms = 0.0;
  double view_ms = 0.0;
  double fit_ms = 0.0;
  double total_ms = 0.0;
};

/// The envelope of one object.
struct SingleObjectResult {
  SingleObjectStatus status = SingleObjectStatus::kOk;
  /// The envelope of the kept points (coverage 1.0 of them; virtual points
  /// of a single view included).
  EnvelopeResult envelope;
  ViewDecision view;
  ObjectOutliers outliers;
  int num_points = 0;  ///< Input points.
  int num_kept = 0;    ///< Input points minus outliers.
  SingleObjectTiming timing;
};

/// The envelope of the cloud `points_C` (3 x n, frame C, metres) of one
/// object: outliers left out (FindObjectOutliers, if enabled), the view
/// mode decided on the kept points (DecideViewMode, unless forced), and
/// FitEnvelope on the kept points, completed behind the visible side only
/// for a single view; for a single view, outliers within tau of the
/// envelope put back and the envelope fitted again (step 4 of
/// ObjectOutlierOptions). Every kept point has Gamma <= 1. Never prints.
/// @throws std::invalid_argument on invalid options, no points or a point
///   that is not finite.
SingleObjectResult FitSingleObject(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
    const SingleObjectOptions& options = {});

/// The envelope options FitSingleObject uses for a cloud of view mode
/// `mode` (for callers that fit the kept points again, e.g. decomposed).
EnvelopeOptions SingleObjectEnvelopeOptions(const SingleObjectOptions& options,
                                            ViewMode mode);

}  // namespace dsavoid
