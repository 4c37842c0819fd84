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
/// Everything is in the frame S of the cloud, in metres. The pipeline
/// returns a result struct with per-stage timing and never prints.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dsavoid/core/obstacle.h"
#include "dsavoid/io/point_cloud.h"
#include "dsavoid/perception/cloud_filter.h"
#include "dsavoid/perception/clustering.h"
#include "dsavoid/perception/envelope_fit.h"
#include "dsavoid/perception/perception_config.h"
#include "dsavoid/perception/plane_segmentation.h"

namespace dsavoid {

/// One cluster and its envelope.
struct PerceivedObject {
  /// 0, 1, ... in order of decreasing cluster size.
  int id = 0;
  /// The cluster's points p_S (3 x n).
  Eigen::Matrix3Xd points_S;
  EnvelopeType envelope_type = EnvelopeType::kSuperquadric;
  /// The envelope as an obstacle (shape in its frame O, pose in S), named
  /// `object<id>`.
  std::optional<Obstacle<Eigen::Dynamic>> obstacle;
  /// Pose of the envelope frame O in S: p_S = center_S + R_SO p_O.
  Eigen::Vector3d center_S = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_SO = Eigen::Matrix3d::Identity();
  /// Superquadric: a1, a2, a3. Polytope: half extents of the hull's
  /// bounding box about the centre, along the axes of O (R_SO = I).
  Eigen::Vector3d axes = Eigen::Vector3d::Zero();
  /// Superquadric: e1, e2. Polytope: empty.
  std::optional<Eigen::Vector2d> eps;
  /// Fraction of the cluster points (real and virtual) with envelope
  /// Gamma <= 1: 1.0.
  double coverage = 0.0;
  /// Volume inside the envelope, m^3.
  double volume = 0.0;
  /// Volume of the convex hull of the cluster points (real and virtual),
  /// m^3.
  double hull_volume = 0.0;
  /// volume / hull_volume.
  double volume_ratio = 0.0;
  /// Wall time of the envelope of this cluster (completion, hull, fit), ms.
  double fit_ms = 0.0;
  /// Solver iterations of the superquadric fit.
  int iterations = 0;
  /// The superquadric fit's status ("converged", "no_convergence",
  /// "failed").
  std::string fit_status;
  /// Virtual points added by the single-view completion.
  int virtual_points = 0;
  /// Why the superquadric was replaced by the hull fallback; empty when the
  /// superquadric is kept.
  std::optional<std::string> fallback_reason;
};

/// The supporting plane and its envelope.
struct PerceivedPlane {
  SupportingPlane plane;
  PlaneEnvelope envelope;
};

/// Point counts along the pipeline.
struct PerceptionCounts {
  int input = 0;             ///< Valid points of the cloud.
  FilterCounts filter;       ///< After each filter.
  int plane_inliers = 0;     ///< 0 without a plane.
  int object_points = 0;     ///< Points left for clustering.
  int clustered_points = 0;  ///< Points in kept clusters.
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
  /// One per kept cluster, by id.
  std::vector<PerceivedObject> objects;
  /// The filtered cloud p_S (3 x m) and, per point, its object id, or
  /// kLabelPlane, or kLabelUnassigned (dropped region or cluster).
  Eigen::Matrix3Xd filtered_points_S;
  std::vector<int> labels;
  PerceptionCounts counts;
  ClusteringResult clustering;  ///< Without the index lists.
  PerceptionTiming timing;

  /// The obstacles, in scene-file order: the plane's envelope first (named
  /// "table"), then every object with an envelope ("object<id>").
  std::vector<Obstacle<Eigen::Dynamic>> Obstacles() const;
};

/// Runs the pipeline on `cloud` (its points, in S; its VIEWPOINT origin is
/// the sensor position used to orient the plane and for partial views).
/// @throws std::invalid_argument if `config` is invalid (IsValid).
PerceptionResult RunPerception(const PointCloud& cloud,
                               const PerceptionConfig& config);

}  // namespace dsavoid
