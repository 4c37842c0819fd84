#pragma once
/// @file
/// Superquadric fit of one point-cloud cluster (issue 4, pipeline steps 4
/// and 5): a robust least-squares surface fit with Ceres, then the
/// enclosing scale that makes the envelope contain every point.

#include <optional>
#include <string>

#include <Eigen/Core>

#include "dsavoid/core/superquadric.h"

namespace dsavoid {

/// Principal axes of a point set (PCA of its sample covariance) and its
/// oriented bounding box in those axes. Frame C is the frame of the points
/// (camera or world), in their units (metres).
struct PrincipalAxes {
  Eigen::Vector3d centroid_C = Eigen::Vector3d::Zero();
  /// Columns: unit principal directions in C, by decreasing variance, a
  /// right-handed frame (det = +1).
  Eigen::Matrix3d axes_C = Eigen::Matrix3d::Identity();
  /// Standard deviations along those directions, sigma(0) >= sigma(1) >=
  /// sigma(2) >= 0.
  Eigen::Vector3d sigma = Eigen::Vector3d::Zero();
  /// Centre of the oriented bounding box, in C.
  Eigen::Vector3d box_center_C = Eigen::Vector3d::Zero();
  /// Half extents of the box along axes_C.
  Eigen::Vector3d box_half_extents = Eigen::Vector3d::Zero();
};

/// PCA of `points_C` (3 x n, n >= 1, finite).
/// @throws std::invalid_argument if there are no points or one is not
///   finite.
PrincipalAxes ComputePrincipalAxes(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_C);

/// Options of FitSuperquadric, with their defaults.
struct SuperquadricFitOptions {
  /// Levenberg-Marquardt iterations of the main solve (>= 1).
  int max_iterations = 100;
  /// Ceres' convergence tolerances: relative cost decrease and relative
  /// step size, each in (0, 1). The envelope does not depend on them for
  /// its containment (the enclosing step makes it exact).
  double function_tolerance = 1e-5;
  double parameter_tolerance = 1e-5;
  /// Clusters with more points are subsampled to this many (a fixed-seed
  /// random subset) for the surface fit; the enclosing step always uses
  /// every point. >= 20.
  int max_fit_points = 256;
  /// Choice of the superquadric's z axis (the axis of exponent e1) and of
  /// the start: each principal axis as z, with x and y on the other two
  /// principal axes or turned 45 degrees about z (6 starts), is solved for
  /// this many iterations on `axis_probe_points` points, and the
  /// lowest-cost probe is continued.
  /// 0: no probes, z is the principal axis whose half extent stands apart
  /// (in log scale) from the other two, right for cylinders long or flat
  /// but not for every superquadric with e1 != e2. >= 0.
  int axis_probe_iterations = 3;
  /// Points of the probe subset (>= 20).
  int axis_probe_points = 64;
  /// Instead of probes, run the full solve with each principal axis as z
  /// and keep the lowest final cost (about 3 times slower; the most
  /// thorough).
  bool try_all_axes = false;
  /// Scale of the Cauchy robust loss, as a fraction of the cluster size
  /// (the largest half extent of its oriented bounding box): residuals much
  /// larger than it count as outliers. > 0.
  double loss_scale = 0.02;
  /// How the Cauchy-robust residuals reach Ceres: true, one residual block
  /// of all fit points with the loss correction applied inside
  /// (internal::SuperquadricRadialCosts: the same cost, gradient and
  /// Gauss-Newton matrix to rounding, without Ceres' per-block work);
  /// false, one block per point with a ceres::CauchyLoss (before
  /// 2026-12-24). The two give the same iterates up to rounding, not bit
  /// for bit.
  bool single_residual_block = true;
  /// The Levenberg-Marquardt step from the normal equations (Ceres'
  /// DENSE_NORMAL_CHOLESKY: 11 unknowns, the damping keeps them positive
  /// definite) instead of a QR factorisation of the Jacobian (DENSE_QR,
  /// before 2026-12-24). Together with single_residual_block = false,
  /// false gives the earlier fit bit for bit.
  bool normal_equations = true;
  /// Weight w of the size prior (as in Solina and Bajcsy's fit, whose
  /// cost carries a factor sqrt(a1 a2 a3)): the cost gets the term
  /// (1/2) n w^2 (a1 a2 a3)^(2/3) (n fit points, axes in cluster sizes), so
  /// of the superquadrics that pass through the points the smallest wins.
  /// It decides the axes the points leave free: the hidden depth of a
  /// partial view (a box seen across an edge would otherwise get its back
  /// faces as far as max_axis_ratio allows, and the centre too deep).
  /// 0 (the default) disables it; FitEnvelope uses
  /// EnvelopeOptions::partial_view_size_weight for partial views. >= 0.
  double size_weight = 0.0;
  /// Bounds of both exponents, within [kSuperquadricEpsMin,
  /// kSuperquadricEpsMax] (the envelope is then convex and C1), min < max.
  double eps_min = kSuperquadricEpsMin;
  double eps_max = kSuperquadricEpsMax;
  /// Upper bound of every axis, in cluster sizes (the largest half extent
  /// of the cluster's oriented bounding box), > 1. Without it, clusters
  /// with unobserved sides (partial views) admit degenerate fits: huge thin
  /// slabs that pass through the points.
  double max_axis_ratio = 1.5;
  /// Radial noise margin of the envelope, in point units (metres): after the
  /// fit, each point lies at least this far inside the envelope along the
  /// ray from its centre. >= 0.
  double noise_margin = 0.0;
  /// Objective evaluations of TightenSuperquadric (each costs one gauge
  /// per support point), >= 20.
  int tighten_evaluations = 300;
  /// True if the options are usable; otherwise `why` (if non-null) says
  /// which field is wrong and why.
  bool IsValid(std::string* why) const;
};

/// Outcome of FitSuperquadric.
enum class SuperquadricFitStatus {
  kConverged,      ///< Ceres converged; surface and envelope are set.
  kNoConvergence,  ///< Iteration limit reached; surface and envelope set.
  kFailed,         ///< No usable solution (too few points, solver error).
};

/// "converged", "no_convergence" or "failed".
const char* ToString(SuperquadricFitStatus status);

/// The result of FitSuperquadric. The superquadric frame S is placed in the
/// point frame C by x_C = center_C + R_CS x_S.
struct SuperquadricFitResult {
  SuperquadricFitStatus status = SuperquadricFitStatus::kFailed;
  /// Why the fit failed, or Ceres' termination message.
  std::string message;
  /// True if the fit converged (surface and envelope are set).
  bool IsUsable() const {
    return status == SuperquadricFitStatus::kConverged && envelope.has_value();
  }

  Eigen::Vector3d center_C = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_CS = Eigen::Matrix3d::Identity();
  /// The least-squares surface (points lie on both sides of it).
  std::optional<Superquadric> surface;
  /// The surface scaled by `enclosing_scale`: every point has Gamma <= 1,
  /// with the noise margin.
  std::optional<Superquadric> envelope;
  double enclosing_scale = 0.0;
  /// Fraction of the points with envelope Gamma <= 1 (1.0 when set).
  double coverage = 0.0;
  /// RMS radial distance (point units) of the points the robust loss
  /// treats as inliers (|residual| <= 3 loss scales) to the surface.
  double rms_inlier_residual = 0.0;
  /// Fraction of the fit points that are such inliers.
  double inlier_fraction = 0.0;

  int iterations = 0;  ///< Solver iterations (all solves).
  /// Objective evaluations of TightenSuperquadric (0 if not applied).
  int tighten_evaluations = 0;
  double initial_cost = 0.0;  ///< Ceres cost at the start of the last solve.
  double final_cost = 0.0;    ///< Ceres cost at the solution.
  double time_ms = 0.0;       ///< Wall time of the whole call.
  int num_points = 0;         ///< Points given.
  int num_fit_points = 0;     ///< Points used by the surface fit.
};

/// Fits a superquadric to the cluster `points_C` (3 x n, frame C):
///
/// 1. Normalise: centre on the oriented bounding box, divide by its largest
///    half extent (the solver sees unit-size clusters whatever the units).
/// 2. Initialise from PCA: orientation = principal axes (z chosen as in
///    SuperquadricFitOptions::axis_probe_iterations), axes = box half
///    extents, centre = box centre, e1 = e2 = 1 (ellipsoid).
/// 3. Minimise sum_i rho(d_i^2) (Levenberg-Marquardt, Ceres) over a1..a3,
///    e1, e2 and the 6-dof pose, with d_i the radial distance of point i
///    to the surface (see src/perception/superquadric_cost.h; analytic
///    Jacobian) and rho the Cauchy loss. The rotation lives on SO(3) and
///    the shape on a manifold that keeps a_i in (1e-3, max_axis_ratio)
///    cluster sizes and e in (eps_min, eps_max) without bound constraints.
///    If the result has e2 > 1.3 (a diamond-like cross-section: a box seen
///    across an edge is fitted as well by a diamond on its diagonals), the
///    shape turned by 45 degrees about z with e2' = 2 - e2 and in-plane axes
///    over sqrt 2 is solved too, and kept unless its cost is over 1.25
///    times the diamond's.
/// 4. Enclose: F(x; s a) = s^(-2/e1) F(x; a), so with Phi = F^(e1/2) (the
///    radial gauge, homogeneous of degree 1 in x) the smallest scale that
///    puts point x_i inside, with the radial margin delta, is
///      s = max_i Phi_i (1 + delta / |x_i|) = max_i (Phi_i + delta / rho_i),
///    rho_i = |x_i| / Phi_i being the surface radius along x_i's ray. The
///    envelope's coverage is then checked with Superquadric::Gamma and is
///    1.0 (s is nudged up by a few ulps where rounding requires).
///
/// Never prints.
/// @throws std::invalid_argument if the options are invalid, or a point is
///   not finite.
SuperquadricFitResult FitSuperquadric(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
    const SuperquadricFitOptions& options = {});

/// Step 4 of FitSuperquadric on its own: sets fit->envelope to
/// fit->surface scaled by the smallest factor that puts every point of
/// `points_C` inside with the radial `noise_margin` (formula above), and
/// fit->enclosing_scale and fit->coverage. Used to enclose more points than
/// were fitted (the virtual points of a partial view). Returns false (and
/// clears the envelope) if no finite positive scale exists, e.g. no points.
/// @throws std::invalid_argument if fit is null or has no surface, the
///   margin is negative or not finite, or a point is not finite.
bool EncloseSuperquadric(const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
                         double noise_margin, SuperquadricFitResult* fit);

/// Step 5: the smallest enclosing envelope near the fit. The surface fit
/// minimises distances, not the envelope; its exact enclosing scale
/// (EncloseSuperquadric) is one factor for all axes, so a rounded corner or
/// a slightly shifted centre inflates every axis. This minimises the
/// enclosed volume directly,
///   min over (a, e1, e2, t) of  V(s a, e1, e2),
///   s = max_j Phi_j(a, e, t) (1 + delta / |x_j - t|)   (exact enclosing),
/// over the axes, both exponents (within options.eps_min, eps_max) and the
/// centre t (the orientation is the fit's), by Nelder-Mead from the fit,
/// on `support_C`: the points that decide containment (the vertices of the
/// convex hull of points_C suffice, the envelope being convex). The result
/// is then enclosed exactly on all of `points_C` (EncloseSuperquadric) and
/// replaces *fit (surface, centre, envelope, scale, coverage) only if its
/// volume is smaller; returns whether it did (and then adds its time to
/// time_ms).
/// @throws std::invalid_argument if fit is null or has no surface, the
///   margin is negative or not finite, the options are invalid or a point
///   is not finite.
bool TightenSuperquadric(const Eigen::Ref<const Eigen::Matrix3Xd>& support_C,
                         const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
                         double noise_margin,
                         const SuperquadricFitOptions& options,
                         SuperquadricFitResult* fit);

}  // namespace dsavoid
