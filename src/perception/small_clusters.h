#pragma once
// The clusters dropped for being below clustering.min_points, shared by the
// unorganized (pipeline.cc) and organized (organized_segmentation.cc)
// paths: no object vanishes because its cluster is small.

#include <vector>

#include <Eigen/Core>

#include "dsavoid/perception/perception_config.h"
#include "dsavoid/perception/pipeline.h"

namespace dsavoid {

// Appends one SmallCluster per entry of `components` (indices into
// `points`, the result's filtered points) to result->small_clusters: noise
// (fewer than clustering.noise_points points AND extent below
// clustering.noise_extent) is counted in counts.small_noise; the others get
// an enclosing ellipsoid obstacle "small<k>" (if clustering.enclose_small),
// counted in counts.small_enclosed.
void AppendSmallClusters(const Eigen::Matrix3Xd& points,
                         const std::vector<std::vector<int>>& components,
                         const PerceptionConfig& config,
                         PerceptionResult* result);

}  // namespace dsavoid
