#pragma once
/// @file
/// Pipeline step 1 (issue 4): crop box, voxel grid and statistical outlier
/// removal of a point cloud, with PCL (kept out of this header).

#include <string>

#include <Eigen/Core>

#include "dsavoid/perception/perception_config.h"

namespace dsavoid {

/// Outcome of FilterCloud.
enum class FilterStatus {
  kOk,      ///< `points` holds the filtered cloud (possibly empty).
  kFailed,  ///< The settings cannot be applied to this cloud (`message`).
};

/// Point counts after each filter (a disabled filter keeps the count).
struct FilterCounts {
  int input = 0;
  /// Points whose coordinates are finite doubles but overflow a float
  /// (|x| > 3.4e38), which PCL cannot hold: dropped first.
  int out_of_range = 0;
  int after_crop = 0;
  int after_voxel = 0;
  int after_outliers = 0;
};

/// The filtered cloud.
struct FilterResult {
  FilterStatus status = FilterStatus::kOk;
  /// Why the filter failed (empty when kOk).
  std::string message;
  /// Filtered points p_C, metres, one per column. PCL filters in single
  /// precision: coordinates are rounded to float.
  Eigen::Matrix3Xd points;
  FilterCounts counts;
  double time_ms = 0.0;
};

/// Applies, in order and each only if enabled in `config`:
/// 1. the crop box (pcl::CropBox: min <= p <= max on every axis);
/// 2. the voxel grid (pcl::VoxelGrid: each occupied cube of edge
///    voxel_size becomes the centroid of its points). It fails (kFailed,
///    naming filter.voxel_size) if the cloud's bounding box holds more than
///    2^31 - 1 voxels, where PCL would log a warning and return the cloud
///    unfiltered;
/// 3. statistical outlier removal: drops a point whose mean distance to
///    its k nearest neighbours exceeds mu + std_ratio * sigma of those mean
///    distances over the cloud. The decision is
///    pcl::StatisticalOutlierRemoval's (same statistic, same arithmetic: tested
///    to keep the same points); the neighbour search is our exact grid search,
///    about 10 times faster than PCL's per-point k-d tree queries. Skipped when
///    the cloud has at most k points.
/// `points_C` (3 x n) must be finite. Never prints.
/// @throws std::invalid_argument if `config` is invalid or a point is not
///   finite.
FilterResult FilterCloud(const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
                         const FilterConfig& config);

}  // namespace dsavoid
