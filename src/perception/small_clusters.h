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
// counted in counts.small_enclosed. When the scene's clusters are single
// views (fit.envelope.partial_view.enabled), the ellipsoid encloses the
// cluster completed along the viewing rays from `viewpoint_C`
// (CompletionMode::kRays): a small cluster is the visible side of an
// object, and its hidden side must be inside too (the stream loop's ball,
// seen as a few dozen pixels, was enclosed by its visible cap alone). A
// cluster lying on one of the result's planes (every point within 3 times
// max(plane.distance_threshold, the plane's inlier RMS) of it, over its
// footprint grown by plane.footprint_margin) is a fragment of the plane or noise on it: it is
// enclosed as seen, not completed (its rays would reach behind the plane).
// The result's planes must be set before the call.
void AppendSmallClusters(const Eigen::Matrix3Xd& points,
                         const std::vector<std::vector<int>>& components,
                         const PerceptionConfig& config,
                         const Eigen::Vector3d& viewpoint_C,
                         PerceptionResult* result);

}  // namespace dsavoid
