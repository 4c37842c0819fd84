#pragma once
// PCL's own organized pipeline at full resolution, for comparison with
// organized_segmentation.h in benchmarks and tests (issue 10: "Report each
// stage's cost beside PCL's in the same run"): integral-image normals
// (AVERAGE_3D_GRADIENT), OrganizedMultiPlaneSegmentation with refinement,
// and OrganizedConnectedComponentSegmentation with a
// EuclideanClusterComparator over the non-plane pixels, as in PCL's
// organized segmentation demo. Not used by the pipeline. Private: no PCL
// type appears here.

#include "dsavoid/io/point_cloud.h"

namespace dsavoid {
namespace internal {

struct PclOrganizedTiming {
  double convert_ms = 0.0;  // PointCloud -> organized pcl::PointCloud (NaN)
  double normals_ms = 0.0;
  double planes_ms = 0.0;
  double components_ms = 0.0;
  double total_ms = 0.0;  // normals + planes + components
};

struct PclOrganizedResult {
  int planes = 0;      // refined planar regions
  int components = 0;  // Euclidean components of >= min_points pixels
  int largest_plane_inliers = 0;
  PclOrganizedTiming timing;
};

// Runs PCL's pipeline on `cloud` (organized). Planes: >= min_plane_inliers
// pixels, 2 degrees, distance_threshold metres; components: neighbours
// closer than cluster_tolerance metres, >= min_points pixels.
// Throws std::invalid_argument if the cloud is not organized.
PclOrganizedResult RunPclOrganizedReference(const PointCloud& cloud,
                                            int min_plane_inliers,
                                            double distance_threshold,
                                            double cluster_tolerance,
                                            int min_points);

}  // namespace internal
}  // namespace dsavoid
