#pragma once
/// @file
/// The perception pipeline of issue 4: a point cloud in, obstacles out.
///
///   1. filter (cloud_filter.h): crop box, voxel grid, outlier removal;
///   2. supporting plane (plane_segmentation.h): RANSAC, kept as a flat
///      superellipsoid obstacle (the paper's table, Sec. 8.3.1) and
///      removed from the object points;
///   3. clustering (clustering.h): Euclidean clusters of the object points;
///   4-7. per cluster, an enclosing envelope (envelope_fit.h): single-view
///      completion from the PCD VIEWPOINT (down to the plane, if any), a
///      superquadric fitted with Ceres and scaled so that every point has
///      Gamma <= 1, or the convex-hull polytope when the fit fails, does
///      not converge, is loose or the cluster is degenerate.
///
/// Frames (suffixes of names): C is the frame of the cloud (the sensor's
/// frame, in which the PCD file gives its points and VIEWPOINT); every
/// point, pose and plane here is in C, in metres. E is the frame of an
/// envelope (its shape frame S in core terms), P the plane frame of the
/// supporting plane (plane_segmentation.h); W, the world frame of scenes,
/// is C when the obstacles are used as a scene. The pipeline returns a
/// result struct with per-stage timing and never prints.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dsavoid/core/obstacle.h"
#include "dsavoid/io/point_cloud.h"
#include "dsavoid/perception/cloud_filter.h"
#include "dsavoid/perception/clustering.h"
#include "dsavoid/perception/convex_decomposition.h"
#include "dsavoid/perception/envelope_fit.h"
#include "dsavoid/perception/perception_config.h"
#include "dsavoid/perception/plane_segmentation.h"
#include "dsavoid/perception/single_object.h"
#include "dsavoid/perception/view_mode.h"

namespace dsavoid {

/// One cluster and its envelope.
struct PerceivedObject {
  /// The object's identity. RunPerception assigns the cluster rank: 0, 1,
  /// ... in order of decreasing cluster size, which can change from frame
  /// to frame. A caller that keeps ids stable across frames (a tracker)
  /// supplies its own with AssignObjectIds; PerceptionResult::labels and
  /// the obstacle name `object<id>` always follow this id.
  int id = 0;
  /// The cluster's points p_C (3 x n) that the envelope contains: all of
  /// them, or those left once `outliers` are taken out.
  Eigen::Matrix3Xd points_C;
  /// Single view (completed behind its visible side) or full view, and
  /// why: DecideViewMode when fit.detect_full_view and single-view
  /// completion are on; otherwise the configured mode.
  ViewDecision view;
  /// The cluster's outliers left out of its envelope (fit.outliers; by
  /// default disabled: count 0).
  ObjectOutliers outliers;
  /// The envelope fit of the cluster: type, pose of the envelope frame E
  /// in C (x_C = center_C + R_CE x_E), shape, coverage, volumes, the
  /// superquadric fit (status, iterations), the hull, the fallback reason
  /// and the wall time.
  EnvelopeResult envelope;
  /// The envelope as an obstacle (shape in E, pose in C), named
  /// `object<id>`.
  std::optional<Obstacle<Eigen::Dynamic>> obstacle;
  /// With fit.decomposition.max_parts > 1: the cluster's decomposition and
  /// part envelopes (FitDecomposedEnvelope on points_C; `envelope` is then
  /// its whole-cluster envelope).
  std::optional<DecomposedEnvelope> decomposition;
  /// When decomposition->decomposed: one obstacle per part, named
  /// `object<id>_part<k>` (k from 0), which replace `obstacle` in
  /// PerceptionResult::Obstacles (`obstacle` stays the single envelope,
  /// for tracking and recognition). Empty otherwise.
  std::vector<Obstacle<Eigen::Dynamic>> part_obstacles;
};

/// A cluster dropped for having fewer than clustering.min_points points:
/// reported, and enclosed by a small ellipsoid unless it is noise (the rule
/// at ClusteringConfig::noise_points), so that no object vanishes.
struct SmallCluster {
  Eigen::Matrix3Xd points_C;
  int num_points = 0;
  /// Centre and full side lengths of the points' principal-axes box, m.
  Eigen::Vector3d center_C = Eigen::Vector3d::Zero();
  Eigen::Vector3d extent = Eigen::Vector3d::Zero();
  /// Classified as noise: no envelope.
  bool noise = false;
  /// EnclosingEllipsoid of the points (unless noise or
  /// clustering.enclose_small is false).
  std::optional<EnvelopeResult> envelope;
  /// The envelope as an obstacle named `small<k>` (k: its index in
  /// PerceptionResult::small_clusters).
  std::optional<Obstacle<Eigen::Dynamic>> obstacle;
};

/// The supporting plane and its envelope.
struct PerceivedPlane {
  SupportingPlane plane;
  PlaneEnvelope envelope;
};

/// Point counts along the pipeline.
struct PerceptionCounts {
  int input = 0;          ///< Valid points of the cloud.
  FilterCounts filter;    ///< After each filter.
  int plane_inliers = 0;  ///< 0 without a plane.
  int object_points = 0;  ///< Points left for clustering.
  /// Points in kept clusters (their object outliers included).
  int clustered_points = 0;
  int object_outliers = 0;  ///< Left out of kept clusters (fit.outliers).
  int small_enclosed = 0;   ///< Small clusters with an envelope.
  int small_noise = 0;      ///< Small clusters classified as noise.
};

/// Wall time of each stage, ms.
struct PerceptionTiming {
  double filter_ms = 0.0;
  double plane_ms = 0.0;
  double cluster_ms = 0.0;
  /// plane_ms + cluster_ms.
  double segment_ms = 0.0;
  /// All envelope fits.
  double fit_ms = 0.0;
  /// The whole RunPerception call.
  double total_ms = 0.0;
};

/// Outcome of RunPerception.
enum class PerceptionStatus {
  kOk,      ///< Ran to the end (possibly with no plane and no object).
  kFailed,  ///< A stage could not run on this cloud (`message`).
};

/// Labels of filtered points that belong to no object (see
/// PerceptionResult::labels).
inline constexpr int kLabelPlane = -1;
inline constexpr int kLabelUnassigned = -2;

/// Which implementation of steps 1-3 ran.
enum class SegmentationPath {
  kUnorganized,  ///< Voxel grid, outlier removal, RANSAC, k-d tree.
  kOrganized,    ///< The image grid (organized_segmentation.h).
};

/// "unorganized" or "organized".
const char* ToString(SegmentationPath path);

/// Everything the pipeline found.
struct PerceptionResult {
  PerceptionStatus status = PerceptionStatus::kOk;
  /// Why the pipeline failed (empty when kOk).
  std::string message;
  /// Plane search outcome (see PlaneStatus), with its message.
  PlaneStatus plane_status = PlaneStatus::kDisabled;
  std::string plane_message;
  /// The plane, if a supporting plane was found.
  std::optional<PerceivedPlane> plane;
  /// The organized path's other planes (walls, a floor beside a table top),
  /// each a thin slab, by decreasing inlier count; empty on the unorganized
  /// path.
  std::vector<PerceivedPlane> other_planes;
  SegmentationPath path = SegmentationPath::kUnorganized;
  /// Organized path: pixels per grid cell edge (0 otherwise).
  int block_size = 0;
  /// One per kept cluster, in order of decreasing cluster size.
  std::vector<PerceivedObject> objects;
  /// Every cluster dropped for being below clustering.min_points.
  std::vector<SmallCluster> small_clusters;
  /// The filtered cloud p_C (3 x m) and, per point, its object id, or
  /// kLabelPlane, or kLabelUnassigned (dropped region or cluster).
  Eigen::Matrix3Xd filtered_points_C;
  std::vector<int> labels;
  PerceptionCounts counts;
  ClusteringResult clustering;  ///< Without the index lists.
  PerceptionTiming timing;

  /// The obstacles, in scene-file order: the plane's envelope first (named
  /// "table"), then the other planes ("plane1", "plane2", ...), then every
  /// object with an envelope ("object<id>", or its parts
  /// "object<id>_part<k>" when decomposed), then every enclosed small
  /// cluster ("small<k>").
  std::vector<Obstacle<Eigen::Dynamic>> Obstacles() const;
};

/// Runs the pipeline on `cloud` (its points, in C; its VIEWPOINT origin is
/// the sensor position used to orient the plane and for partial views).
/// @throws std::invalid_argument if `config` is invalid (IsValid).
PerceptionResult RunPerception(const PointCloud& cloud,
                               const PerceptionConfig& config);

/// Gives object k the id ids[k] (k in the order of result->objects): sets
/// PerceivedObject::id, renames its obstacle `object<id>` (and its part
/// obstacles `object<id>_part<k>`) and relabels its
/// points in result->labels. For a tracker that keeps ids stable across
/// frames.
/// @throws std::invalid_argument unless ids has one entry per object and
///   the ids are distinct and >= 0 (labels < 0 mean plane or unassigned).
void AssignObjectIds(const std::vector<int>& ids, PerceptionResult* result);

}  // namespace dsavoid
