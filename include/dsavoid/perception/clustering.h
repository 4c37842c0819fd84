#pragma once
/// @file
/// Pipeline step 3 (issue 4): Euclidean clustering of the object points
/// (pcl::EuclideanClusterExtraction, kept out of this header).

#include <vector>

#include <Eigen/Core>

#include "dsavoid/perception/perception_config.h"

namespace dsavoid {

/// Clusters, and what was dropped.
struct ClusteringResult {
  /// Point indices of each kept cluster (ascending within a cluster);
  /// clusters by decreasing size, ties by their smallest index.
  std::vector<std::vector<int>> clusters;
  /// Connected components found (before the size limits).
  int num_components = 0;
  /// Components dropped for having fewer than min_points points, and their
  /// points.
  int small_clusters = 0;
  int small_points = 0;
  /// Point indices of each small component (ascending within one), in
  /// PCL's order: the pipeline reports them and encloses those that are not
  /// noise.
  std::vector<std::vector<int>> small_components;
  /// Components dropped for having more than max_points points.
  int large_clusters = 0;
  int large_points = 0;
  /// Clusters beyond max_clusters (the smallest ones), dropped.
  int extra_clusters = 0;
  int extra_points = 0;
  double time_ms = 0.0;
};

/// Splits `points_C` (3 x n, finite) into connected components: two points
/// are connected when closer than config.tolerance (a k-d tree radius
/// search, as PCL's EuclideanClusterExtraction), then applies min_points,
/// max_points and max_clusters. Deterministic. Never prints.
/// @throws std::invalid_argument if `config` is invalid or a point is not
///   finite.
ClusteringResult ExtractClusters(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
    const ClusteringConfig& config);

}  // namespace dsavoid
