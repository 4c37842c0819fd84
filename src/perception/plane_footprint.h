#pragma once
// Private helper of plane_segmentation.cc and organized_segmentation.cc:
// the plane frame and footprint of a plane's inliers.

#include <cmath>
#include <vector>

#include <Eigen/Core>

#include "dsavoid/perception/plane_segmentation.h"

namespace dsavoid {
namespace internal {

// Given plane->normal_C and plane->offset (a plane through `centroid_C`),
// sets the in-plane principal axes R_CP = [u v n] (u the major axis of the
// inliers' in-plane covariance), the footprint (the inliers' bounding
// rectangle in u, v: half_extents, origin_C at its centre, on the plane),
// rms_distance (of Height over the inliers) and num_inliers, from the
// columns `inliers` (non-empty) of points_C.
void SetPlaneFootprint(const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
                       const std::vector<int>& inliers,
                       const Eigen::Vector3d& centroid_C,
                       SupportingPlane* plane);

// True if p_C lies over the plane's footprint grown by `margin` (m): its
// in-plane coordinates within half_extents + margin of origin_C.
inline bool OverFootprint(const SupportingPlane& plane,
                          const Eigen::Vector3d& p_C, double margin) {
  const Eigen::Vector3d d = p_C - plane.origin_C;
  return std::abs(d.dot(plane.R_CP.col(0))) <=
             plane.half_extents.x() + margin &&
         std::abs(d.dot(plane.R_CP.col(1))) <= plane.half_extents.y() + margin;
}

}  // namespace internal
}  // namespace dsavoid
