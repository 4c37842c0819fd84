#pragma once
/// @file
/// Settings of the perception pipeline (pipeline.h), as read from
/// `configs/perception.yaml`. Every field has a default here; a config file
/// overrides any subset of them. The file is read strictly, like the scene
/// file: unknown keys, repeated keys, wrong types, non-finite numbers and
/// values out of range are errors naming the file and the field
/// (`perception.yaml: plane.distance_threshold: must be > 0, got -1`).
///
/// File format (version 1; every key optional; see configs/perception.yaml
/// for the documented defaults):
///
/// ```yaml
/// version: 1
/// filter:
///   crop_box: {min: [x, y, z], max: [x, y, z]}   # or null (no crop)
///   voxel_size: 0.005          # m; 0 disables the voxel grid
///   outliers: {enabled: true, neighbours: 20, std_ratio: 2.0}
/// plane:
///   enabled: true
///   distance_threshold: 0.01   # m
///   max_iterations: 1000
///   probability: 0.99
///   min_inliers: 500
///   max_attempts: 3
///   up: null                   # or [x, y, z]
///   max_tilt_deg: 20
///   max_behind_fraction: 0.02
///   objects: above_footprint   # all | above | above_footprint
///   footprint_margin: 0.02     # m
///   envelope: {thickness: 0.04, in_plane_power: 3, across_power: 2,
///              margin: 0.005}
/// clustering: {tolerance: 0.02, min_points: 100, max_points: 200000,
///              max_clusters: 50,
///              small: {enclose: true, noise_points: 10, noise_extent: 0.05}}
/// fit:
///   noise_margin: 0.002        # m
///   max_volume_ratio: 1.6
///   superquadric_factor: 1.1
///   flat_ratio: 0.05
///   collinear_ratio: 0.05
///   min_thickness: 0.001       # m
///   min_points: 20
///   polytope_smoothing: 0.05
///   partial_view: {enabled: true, min_depth_ratio: 1.0,
///                  extend_to_support_plane: true, detect_full_view: true}
///   outliers: {enabled: false, residual_ratio: 4, min_residual: 0.03,
///              link_ratio: 3, min_neighbours: 4, min_group_points: 10,
///              min_points: 50}
///   hull: {merge_angle_deg: 5, max_planes: 100}
///   decomposition: {max_parts: 1, min_gain: 0.05, overlap_ratio: 1.0,
///                   min_part_points: 30, positions: 8, face_normals: 4,
///                   max_search_points: 300}
///   superquadric: {max_iterations: 100, function_tolerance: 1e-5,
///                  parameter_tolerance: 1e-5, max_fit_points: 256,
///                  axis_probe_iterations: 3, axis_probe_points: 64,
///                  try_all_axes: false, loss_scale: 0.02, eps_min: 0.1,
///                  eps_max: 1.9, max_axis_ratio: 1.5}
/// organized:                   # organized clouds (organized_segmentation.h)
///   enabled: true
///   block_size: 0              # pixels; 0 = from filter.voxel_size
///   max_block_size: 4
///   normal_window: 0.015       # m
///   normal_angle_deg: 12
///   min_plane_extent: 0.4      # m
///   axial_noise: [0.0012, 0.0019]  # m, m^-1
///   threads: 2
/// ```

#include <optional>
#include <string>

#include <Eigen/Core>

#include "dsavoid/io/yaml_error.h"
#include "dsavoid/perception/convex_decomposition.h"
#include "dsavoid/perception/envelope_fit.h"
#include "dsavoid/perception/single_object.h"
#include "dsavoid/perception/view_mode.h"

namespace dsavoid {

/// An axis-aligned box in the cloud frame S (metres): points with
/// min <= p <= max (every coordinate) are kept.
struct CropBox {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(-1.0);
  Eigen::Vector3d max = Eigen::Vector3d::Constant(1.0);
};

/// Pipeline step 1: crop, voxel grid, statistical outlier removal.
struct FilterConfig {
  /// Optional crop box (applied first); none keeps every point.
  std::optional<CropBox> crop_box;
  /// Edge of the voxel grid cells, metres (each occupied cell becomes the
  /// centroid of its points); 0 disables the grid. >= 0.
  double voxel_size = 0.005;
  /// Statistical outlier removal: a point is dropped if the mean distance
  /// to its `outlier_neighbours` nearest neighbours exceeds
  /// mean + outlier_std_ratio * stddev of that distance over the cloud.
  bool outlier_removal = true;
  int outlier_neighbours = 20;     ///< k >= 1.
  double outlier_std_ratio = 2.0;  ///< > 0.

  /// True if every value is in range; otherwise `why` (if non-null) names
  /// the first bad field as in the file (`filter.voxel_size: ...`).
  bool IsValid(std::string* why) const;
};

/// Which points remain object points once a supporting plane is found.
enum class ObjectRegion {
  kAll,             ///< Every point that is not a plane inlier.
  kAbove,           ///< Points on the sensor's side of the plane.
  kAboveFootprint,  ///< Above, and over the plane's footprint (a prism).
};

/// "all", "above" or "above_footprint".
const char* ToString(ObjectRegion region);

/// The envelope of the supporting plane, as the paper models its table
/// (Sec. 8.3.1): a flat superellipsoid below the objects, large in-plane,
/// Gamma = (u/a)^(2 p) + (v/b)^(2 p) + (w/c)^(2 q) in the plane frame
/// (u, v in-plane, w along the normal), p = in_plane_power,
/// q = across_power.
struct PlaneEnvelopeConfig {
  /// Full thickness 2c of the slab, metres (> 0): its top face sits
  /// `margin` above the highest inlier, the rest extends below the plane.
  double thickness = 0.04;
  double in_plane_power = 3.0;  ///< p > 1/2 (convex, C1).
  double across_power = 2.0;    ///< q > 1/2.
  /// Clearance above the highest inlier, metres (>= 0).
  double margin = 0.005;
};

/// Pipeline step 2: the supporting plane (RANSAC).
struct PlaneConfig {
  /// false: never look for a plane (every point is an object point).
  bool enabled = true;
  /// Largest distance of an inlier to the plane, metres (> 0).
  double distance_threshold = 0.01;
  int max_iterations = 1000;  ///< RANSAC iterations, >= 1.
  /// RANSAC's probability of drawing one outlier-free sample, in (0, 1).
  double probability = 0.99;
  /// Fewer inliers than this: no plane (>= 3).
  int min_inliers = 500;
  /// Planes tried (>= 1): when the largest plane is rejected by the
  /// support test or the tilt test below (a wall or the far floor seen
  /// behind the table, a face of a box), RANSAC runs again on the points
  /// that are not its inliers, up to this many times.
  int max_attempts = 3;
  /// The up direction in the cloud frame, if known (e.g. from the robot's
  /// kinematics; non-zero, any length): then only planes whose normal lies
  /// within max_tilt_deg of it (either sign) can be the support. None: any
  /// orientation.
  std::optional<Eigen::Vector3d> up;
  /// In (0, 90] degrees.
  double max_tilt_deg = 20.0;
  /// A supporting plane carries its objects on the sensor's side. Points
  /// over its footprint that lie more than 3 distance thresholds behind it
  /// are counted; the plane is rejected (plane = none) if they are more
  /// than the points in front of it and more than this fraction of the
  /// inliers (a face of a box seen at an angle, with the other faces behind
  /// it). In [0, 1].
  double max_behind_fraction = 0.02;
  ObjectRegion objects = ObjectRegion::kAboveFootprint;
  /// Growth of the footprint (the inliers' in-plane bounding rectangle)
  /// for kAboveFootprint and for the behind test, metres (>= 0).
  double footprint_margin = 0.02;
  /// A small cluster (below clustering.min_points) whose every point lies
  /// within fragment_bands x max(distance_threshold, the plane inliers' RMS
  /// distance) of a perceived plane, over its footprint grown by
  /// footprint_margin, is a fragment of that plane (or noise on it): it is
  /// enclosed as it is, not completed along its viewing rays behind the
  /// plane. Depth noise grows with the square of the range: the far
  /// fragments of a table seen at 1.5 m (Kinect model) lie up to 2.7 cm off
  /// a plane whose inliers have an RMS of 5 mm (docs/stream.md). >= 0 (0:
  /// every small cluster is completed).
  double fragment_bands = 3.0;
  PlaneEnvelopeConfig envelope;

  /// As FilterConfig::IsValid (fields `plane.*`).
  bool IsValid(std::string* why) const;
};

/// Pipeline step 3: Euclidean clustering of the object points.
struct ClusteringConfig {
  /// Largest gap between two points of one cluster, metres (> 0).
  double tolerance = 0.02;
  /// Clusters with fewer points are dropped (counted), >= 1.
  int min_points = 100;
  /// Clusters with more points are dropped (counted), >= min_points.
  int max_points = 200000;
  /// Only the largest this many clusters are fitted (>= 1); the rest are
  /// dropped (counted).
  int max_clusters = 50;
  /// Clusters below min_points are reported (PerceptionResult::
  /// small_clusters: points, extent) and, if `enclose_small`, each gets a
  /// small enclosing ellipsoid (EnclosingEllipsoid) unless it is noise:
  /// fewer than `noise_points` points (>= 1) AND an extent (the largest
  /// side of its principal-axes box) below `noise_extent` (metres, >= 0).
  /// So no object vanishes for being sampled sparsely, while isolated
  /// outlier points and specks stay dropped. A chain of k isolated points
  /// spans up to (k - 1) tolerances: 3 of the 5 % outliers of the
  /// synthetic table scene spanned 2.6 cm, hence 5 cm.
  bool enclose_small = true;
  int noise_points = 10;
  double noise_extent = 0.05;

  /// As FilterConfig::IsValid (fields `clustering.*`).
  bool IsValid(std::string* why) const;
};

/// The defaults of FitConfig::envelope: FitEnvelope's, with single-view
/// completion on and objects extended down to the supporting plane.
inline EnvelopeOptions DefaultEnvelopeOptions() {
  EnvelopeOptions options;
  options.partial_view.enabled = true;
  options.partial_view.extend_to_support_plane = true;
  return options;
}

/// Pipeline steps 4-7: the envelope of each cluster (envelope_fit.h).
struct FitConfig {
  /// FitEnvelope's options. The pipeline sets, per cloud,
  /// partial_view.viewpoint_C (the PCD VIEWPOINT origin) and
  /// partial_view.support_plane_C (the supporting plane, oriented towards
  /// the sensor); extend_to_support_plane only applies when a plane was
  /// found.
  EnvelopeOptions envelope = DefaultEnvelopeOptions();
  /// With envelope.partial_view enabled, decide per cluster whether it was
  /// seen from the viewpoint or all around (DecideViewMode, view_mode.h)
  /// and complete only single views. True single views are completed as
  /// before; a cluster sampled all around (a merged scan) is not mirrored.
  bool detect_full_view = true;
  ViewModeOptions view_mode;
  /// Per-cluster outliers (FindObjectOutliers, single_object.h): off by
  /// default in scene mode (the filter's statistical outlier removal runs
  /// first, and scene results stay as they were); on in `fit --single`.
  /// When on, a cluster's outliers are left out of its envelope and
  /// labelled unassigned.
  ObjectOutlierOptions outliers = SceneOutlierOptions();
  /// Convex decomposition of concave clusters (convex_decomposition.h): with
  /// max_parts > 1 a cluster whose hull is loose is split into up to
  /// max_parts parts, one obstacle each (PerceivedObject::part_obstacles).
  /// Default 1 (off): whether to turn it on, and how many parts, is left to
  /// the validation results (docs/perception.md, "Convex decomposition").
  DecompositionOptions decomposition;
  /// false: objects are segmented but not enveloped (PerceivedObject's
  /// envelope left default, no obstacle), for a caller that fits them
  /// itself, e.g. the closed loop's refit cache (stream/stream_loop.h).
  /// Planes and small clusters are still enveloped. Not a file key.
  bool envelopes = true;

  /// The defaults of `outliers`: disabled.
  static ObjectOutlierOptions SceneOutlierOptions() {
    ObjectOutlierOptions options;
    options.enabled = false;
    return options;
  }

  /// As FilterConfig::IsValid (fields `fit.*`).
  bool IsValid(std::string* why) const;
};

/// The image-grid path for organized clouds (organized_segmentation.h):
/// steps 1-3 on a decimated depth image instead of a voxel grid, a k-d
/// tree and RANSAC. The filter's voxel_size, the plane's distance
/// threshold, object region and envelope and the clustering's tolerance
/// and size limits keep their meaning.
struct OrganizedConfig {
  /// false: organized clouds take the unorganized path too.
  bool enabled = true;
  /// Edge of the square pixel blocks averaged into one grid cell; 0 picks
  /// it per cloud: the smallest b whose footprint b z_med / f at the
  /// median range is at least filter.voxel_size (the cell size the
  /// unorganized path uses), at most max_block_size. >= 0.
  int block_size = 0;
  int max_block_size = 4;  ///< >= 1.
  /// Normals: half width of the averaging window, metres at the median
  /// depth (rounded to whole cells, at least 1 cell). > 0.
  double normal_window = 0.015;
  /// Two neighbouring cells lie on one plane when their normals differ by
  /// less than this (degrees, in (0, 90)) and each lies within the
  /// distance threshold of the other's tangent plane.
  double normal_angle_deg = 12.0;
  /// A plane region becomes a plane (a slab obstacle) when the shorter
  /// side of its footprint is at least this, metres (> 0); smaller planar
  /// patches (faces of boxes) stay object points.
  double min_plane_extent = 0.4;
  /// Axial depth noise sigma(z) = a + b (z - 0.4)^2 metres (a, b >= 0; the
  /// Kinect model of Khoshelham and Elberink 2012): the plane threshold at
  /// depth z is max(plane.distance_threshold, 3 sigma(z) / block_size).
  Eigen::Vector2d axial_noise = Eigen::Vector2d(0.0012, 0.0019);
  /// Threads for the envelope fits (>= 1; the grid passes run on one: a
  /// second thread did not pay for them, docs/performance.md).
  int threads = 2;

  /// As FilterConfig::IsValid (fields `organized.*`).
  bool IsValid(std::string* why) const;
};

/// Everything the pipeline needs.
struct PerceptionConfig {
  FilterConfig filter;
  PlaneConfig plane;
  ClusteringConfig clustering;
  FitConfig fit;
  OrganizedConfig organized;

  /// True if every value is in range; otherwise `why` (if non-null) names
  /// the first bad field (`plane.distance_threshold: must be > 0, got 0`).
  bool IsValid(std::string* why) const;
};

/// Reads and validates a perception config file (`{}`: the defaults).
/// @throws YamlError `<path>: <field>: <problem>` for a missing file, an
///   empty document (no YAML node: an empty file or only comments), a
///   YAML syntax error, an unknown or repeated key, a wrong type, a
///   non-finite number or a value out of range.
PerceptionConfig LoadPerceptionConfig(const std::string& path);

/// Parses config YAML text; `source_name` stands for the file in messages.
/// @throws YamlError as LoadPerceptionConfig.
PerceptionConfig ParsePerceptionConfig(const std::string& yaml_text,
                                       const std::string& source_name);

}  // namespace dsavoid
