#pragma once
/// @file
/// Pipeline step 2 (issue 4): the supporting plane of a scene (a table),
/// found by RANSAC (pcl::SACSegmentation, kept out of this header), its
/// envelope as an obstacle (the paper's table model, Sec. 8.3.1), and the
/// object points that remain.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dsavoid/core/obstacle.h"
#include "dsavoid/perception/perception_config.h"

namespace dsavoid {

/// Outcome of SegmentSupportingPlane. Only kFound gives a plane; every
/// other status is a normal outcome for a cloud without a support (a single
/// scanned object), with all points kept as object points.
enum class PlaneStatus {
  kFound,          ///< A supporting plane was found.
  kDisabled,       ///< plane.enabled is false.
  kTooFewPoints,   ///< The cloud has fewer points than plane.min_inliers.
  kNoModel,        ///< RANSAC found no plane at all.
  kTooFewInliers,  ///< The best plane has fewer than plane.min_inliers.
  kBehind,         ///< The best plane has points behind it over its
                   ///< footprint: a face of an object, not a support.
  kTilted,         ///< The best plane is tilted more than max_tilt_deg
                   ///< from plane.up.
};

/// "found", "disabled", "too_few_points", "no_model", "too_few_inliers",
/// "behind", "tilted".
const char* ToString(PlaneStatus status);

/// A supporting plane in the cloud frame C (metres).
///
/// The plane is {p : n . p + d = 0}; h(p) = n . p + d is the signed height
/// of p above it, positive on the sensor's side (n points towards the
/// viewpoint). The plane frame P has its origin on the plane at the centre
/// of the footprint and axes R_CP = [u v n]: u and v are the principal
/// in-plane directions of the inliers (u the longer), n the normal.
struct SupportingPlane {
  Eigen::Vector3d normal_C = Eigen::Vector3d::UnitZ();  ///< n, unit.
  double offset = 0.0;                                  ///< d.
  Eigen::Vector3d origin_C = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_CP = Eigen::Matrix3d::Identity();
  /// Half sizes of the footprint (the inliers' bounding rectangle in P)
  /// along u and v.
  Eigen::Vector2d half_extents = Eigen::Vector2d::Zero();
  int num_inliers = 0;
  /// RMS of h over the inliers.
  double rms_distance = 0.0;
  /// Non-inlier points over the footprint (grown by footprint_margin)
  /// more than 3 distance thresholds in front of / behind the plane.
  int points_in_front = 0;
  int points_behind = 0;

  /// h(p) for p in C.
  double Height(const Eigen::Vector3d& p_C) const {
    return normal_C.dot(p_C) + offset;
  }
};

/// The result of SegmentSupportingPlane.
struct PlaneSegmentationResult {
  PlaneStatus status = PlaneStatus::kDisabled;
  /// Why no plane was kept (empty when kFound).
  std::string message;
  /// Set iff status == kFound.
  std::optional<SupportingPlane> plane;
  /// Indices of the plane inliers (|h| <= distance_threshold), ascending;
  /// empty unless kFound.
  std::vector<int> inliers;
  /// Indices of the object points, ascending: per plane.objects when a
  /// plane was found, every point otherwise.
  std::vector<int> object_indices;
  /// Planes RANSAC proposed, in order, with their inlier counts (the last
  /// one is the kept plane when kFound).
  std::vector<int> candidate_inliers;
  double time_ms = 0.0;
};

/// Finds the supporting plane of `points_C` (3 x n, finite):
/// 1. RANSAC (pcl::SACSegmentation, plane model, distance_threshold,
///    max_iterations, probability; deterministic: PCL's fixed seed), then a
///    least-squares refit to the inliers, whose inlier set is recomputed.
/// 2. The normal is oriented towards `viewpoint_C` (the sensor position;
///    if it lies on the plane, towards the side with more points).
/// 3. Footprint: the inliers' bounding rectangle in their in-plane
///    principal axes.
/// 4. Support test: a face of an object seen at an angle has the rest of
///    the object behind it, a table has its objects in front of it (what is
///    below the table top is hidden from the sensor by it). The plane is
///    rejected if, over the footprint, more points lie behind it than in
///    front and they exceed max_behind_fraction x inliers. With plane.up
///    set, a plane tilted more than max_tilt_deg from it is rejected too.
///    Then steps 1-4 run again without the rejected plane's inliers, up to
///    max_attempts planes in all; the status is that of the last attempt
///    (kBehind / kTilted if the last plane was rejected, kTooFewInliers /
///    kNoModel if nothing large was left).
/// 5. Object points: per `config.objects`.
/// Never prints (PCL's console output is silenced).
/// @throws std::invalid_argument if `config` is invalid or a point or the
///   viewpoint is not finite.
PlaneSegmentationResult SegmentSupportingPlane(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
    const Eigen::Vector3d& viewpoint_C, const PlaneConfig& config);

/// The envelope of a supporting plane: a flat superellipsoid in the plane
/// frame, centred below the plane,
///
///   Gamma(x_P) = (u / a)^(2p) + (v / b)^(2p) + (w / c)^(2q),
///
/// with p = in_plane_power, q = across_power, w the height above the
/// envelope centre. Its top face lies `margin` above the highest inlier;
/// its thickness 2c is config.thickness (grown if the inliers spread over
/// more than thickness - 2 margin, and slightly if margin = 0 would put an
/// inlier on the boundary). The in-plane axes are the footprint's half
/// extents scaled by the exact factor that puts every inlier inside:
///
///   s = max_i [((|u_i| / A)^(2p) + (|v_i| / B)^(2p)) / (1 - (|w_i| /
///   c)^(2q))]^(1 / (2p)),
///
/// a = s A + margin, b = s B + margin (A, B the footprint half extents, at
/// least the distance threshold each).
struct PlaneEnvelope {
  Eigen::Vector3d center_C = Eigen::Vector3d::Zero();
  /// R_CO = the plane's R_CP.
  Eigen::Matrix3d R_CO = Eigen::Matrix3d::Identity();
  /// a, b, c.
  Eigen::Vector3d axes = Eigen::Vector3d::Ones();
  /// p, p, q.
  Eigen::Vector3d powers = Eigen::Vector3d::Ones();
  /// Fraction of the inliers with Gamma <= 1 (1.0 by construction).
  double coverage = 0.0;

  /// The envelope as an obstacle (a `superellipsoid` shape), named `name`.
  Obstacle<Eigen::Dynamic> ToObstacle(const std::string& name) const;
  /// Its volume (the superellipsoid formula with the Gamma function).
  double Volume() const;
};

/// Builds the envelope of `plane` around `inliers_C` (3 x m, the plane's
/// inliers, m >= 1).
/// @throws std::invalid_argument if `config` is invalid or there are no
///   inliers.
PlaneEnvelope MakePlaneEnvelope(
    const SupportingPlane& plane,
    const Eigen::Ref<const Eigen::Matrix3Xd>& inliers_C,
    const PlaneConfig& config);

}  // namespace dsavoid
