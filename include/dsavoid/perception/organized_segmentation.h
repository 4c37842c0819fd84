#pragma once
/// @file
/// Steps 1-3 of the pipeline (pipeline.h) for organized clouds (a depth
/// image: PointCloud::organized, width x height pixels, empty pixels
/// dropped by the reader), on the image grid instead of a voxel grid, a k-d
/// tree and RANSAC (issue 10, "Perception at frame rate"):
///
///   1. Decimation: square blocks of b x b pixels become one grid cell, the
///      mean of the block's front-most surface (its pixels within the depth
///      tolerance of the nearest one; a block with fewer than b^2/4 of
///      them is empty). b = organized.block_size, or, when 0, the smallest
///      b that makes a cell at the median range z_med at least as coarse as
///      the unorganized path's voxel (b z_med / f >= filter.voxel_size, f
///      the focal length estimated from the pixel map) and averages the
///      axial noise down to it (sigma(z_med) / b <= filter.voxel_size),
///      at most max_block_size. Cells with no 4-neighbour within the depth
///      tolerance are outliers (flying pixels) and dropped.
///   2. Normals from the grid: window means over (2h+1)^2 cells from
///      integral images, n = (M(r, c+h) - M(r, c-h)) x (M(r+h, c) -
///      M(r-h, c)) oriented towards the sensor (PCL's AVERAGE_3D_GRADIENT
///      idea on the decimated grid; h = normal_window at z_med, in cells).
///   3. Planes by region growing on the grid: from a seed whose normal
///      agrees with its 4 neighbours', a 4-neighbour joins when its normal
///      is within normal_angle_deg of the region's fitted plane normal and
///      it lies within t(z) of that plane, t(z) = max(distance_threshold,
///      3 sigma(z) / b), sigma(z) = a + b (z - 0.4)^2 (axial_noise). The
///      region plane is refitted (least squares) each time it doubles. A
///      region is a plane when it covers >= plane.min_inliers pixels and the
///      shorter side of its footprint is >= min_plane_extent; coplanar
///      planes merge (a floor split by a table); each plane then grows by
///      distance alone into adjacent cells within t(z) (edge cells whose
///      window normal mixes two surfaces).
///   4. Objects: connected components of the other cells, 4-neighbours
///      joined when closer than max(clustering.tolerance, 3 b z / f);
///      clustering's size limits; plane.objects decides, per component
///      centroid, which components are kept (above: in front of every
///      plane; above_footprint: not behind a plane over its footprint, and
///      over the footprint of a horizontal plane and in front of it, if
///      there is a horizontal plane; all: every one); a component lying
///      within a plane's slab (between envelope.thickness behind it and 3
///      distance thresholds in front, over its footprint: the visible edge
///      of a table top) joins that plane.
///
/// Everything is in the cloud frame C, metres. Never prints.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "dsavoid/io/point_cloud.h"
#include "dsavoid/perception/cloud_filter.h"
#include "dsavoid/perception/clustering.h"
#include "dsavoid/perception/perception_config.h"
#include "dsavoid/perception/pipeline.h"
#include "dsavoid/perception/plane_segmentation.h"

namespace dsavoid {

/// One plane found on the grid.
struct OrganizedPlane {
  /// Normal towards the sensor, footprint, inlier count (cells), rms.
  SupportingPlane plane;
  /// Indices into OrganizedSegmentation::points_C, ascending.
  std::vector<int> inliers;
  /// Near horizontal: within plane.max_tilt_deg of plane.up when given,
  /// else within 60 degrees of the camera's up (-y of the VIEWPOINT
  /// orientation). Only these carry objects (single-view completion down
  /// to the plane) and can be the supporting plane.
  bool horizontal = false;
};

/// Wall time of each grid pass, ms.
struct OrganizedTiming {
  double decimate_ms = 0.0;  ///< Step 1.
  double normals_ms = 0.0;   ///< Step 2.
  double planes_ms = 0.0;    ///< Step 3.
  double objects_ms = 0.0;   ///< Step 4.
  double total_ms = 0.0;
};

/// The segmented grid.
struct OrganizedSegmentation {
  /// Grid: cells of block_size x block_size pixels, grid_width x
  /// grid_height of them.
  int block_size = 1;
  int grid_width = 0;
  int grid_height = 0;
  /// Focal length estimated from the pixel map (pixels) and the median
  /// range of the valid pixels (metres).
  double focal_length = 0.0;
  double median_range = 0.0;
  /// The non-empty, non-outlier cells p_C (3 x m), row-major grid order.
  Eigen::Matrix3Xd points_C;
  /// Pixels after the crop box, cells, cells after the outlier test
  /// (FilterCounts::after_voxel and after_outliers).
  FilterCounts counts;
  /// Planes, by decreasing inlier count.
  std::vector<OrganizedPlane> planes;
  /// Objects: cell indices per kept component (ClusteringResult's order and
  /// counts).
  ClusteringResult objects;
  /// Cells of components that plane.objects leaves out (the region outside
  /// the supports), not counted in `objects`.
  int outside_points = 0;
  OrganizedTiming timing;
};

/// Clusters of more than this many points are fitted on a reduced set
/// (EnvelopeFitPoints).
inline constexpr Eigen::Index kEnvelopeFitPoints = 500;

/// The points FitEnvelope is given for a cluster (3 x n): all of them up
/// to kEnvelopeFitPoints, else the vertices of their convex hull and an
/// even subsample. Every envelope is convex and contains the points it is
/// given, so it contains the hull of the vertices and with it every
/// cluster point; the subsample keeps the fit's surface and principal axes
/// those of the cluster. The points unchanged if the hull fails.
Eigen::Matrix3Xd EnvelopeFitPoints(const Eigen::Matrix3Xd& cluster_C);

/// Runs steps 1-4 above on `cloud`.
/// @throws std::invalid_argument if `config` is invalid or `cloud` is not
///   organized (organized, width x height >= 1 x 2, one pixel per point,
///   each inside the grid).
OrganizedSegmentation SegmentOrganized(const PointCloud& cloud,
                                       const PerceptionConfig& config);

/// The whole pipeline on the grid: SegmentOrganized, then the planes'
/// envelopes and one envelope per object, fitted on organized.threads
/// threads (a cluster of more than 500 cells is fitted on its convex
/// hull vertices and an even subsample: the envelope is convex, so it still
/// contains every cell of the cluster). The largest horizontal plane is
/// PerceptionResult::plane (its envelope as plane.envelope says, obstacle
/// "table"); every other plane is in PerceptionResult::other_planes, a slab of
/// its inliers' spread plus envelope.margin on each side ("thickness from the
/// noise"). Each object reaches down (single-view completion) to the highest
/// horizontal plane below it whose footprint it stands over. filtered_points_C
/// are the cells; labels and counts as RunPerception's.
/// @throws std::invalid_argument as SegmentOrganized.
PerceptionResult RunOrganizedPerception(const PointCloud& cloud,
                                        const PerceptionConfig& config);

}  // namespace dsavoid
