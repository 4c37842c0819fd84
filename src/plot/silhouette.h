#pragma once
// Silhouettes of triangle meshes on a raster: the region covered by their
// projected triangles and its outline. Shared by the stream overview (an
// orthographic projection) and the depth video (a pinhole projection).
// Private to the plot stage (OpenCV).

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "dsavoid/core/obstacle.h"
#include "dsavoid/geometry/mesh.h"

namespace dsavoid {
namespace plot {

// The boundary the controller keeps out of, Gamma(x~) = 1 with the safety
// factor eta (Table 1): `surface_S`, the mesh of the obstacle's shape in its
// frame S (ShapeSurfaceMesh), with each vertex p_S moved to
// c + R_WO (eta .* p_S), in W. Where eta is applied as an inflated copy of
// the shape instead (Obstacle::uses_inflated_copy: a slanted polytope with
// an anisotropic eta, whose scaled copy would not contain it), each vertex
// is then moved along its ray from c onto that boundary, Gamma = 1.
Mesh InflatedSurfaceMesh(const Obstacle<3>& obstacle, const Mesh& surface_S);

// True if the triangle (a, b, c), counter-clockwise seen from outside,
// faces the viewer: its normal n = (b - a) x (c - a) has
// n . towards_viewer > 0. For a closed, consistently oriented mesh (seen
// from outside), the projections of these triangles alone cover its
// silhouette: every line of sight through it enters the mesh through one.
bool FacesViewer(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                 const Eigen::Vector3d& c,
                 const Eigen::Vector3d& towards_viewer);

// The union of convex polygons given in pixel coordinates of an image of
// `size` (OpenCV's: pixel (c, r) has its centre at (c, r)), rasterised into
// a mask covering only their bounding box within the image.
class Silhouette {
 public:
  explicit Silhouette(cv::Size size) : size_(size) {}

  // Adds a convex polygon (>= 3 points; fewer are ignored). Non-finite
  // points drop the polygon.
  void AddConvex(const std::vector<Eigen::Vector2d>& polygon);

  // Rasterises the polygons added so far. False if none falls inside the
  // image.
  bool Rasterise();
  // After Rasterise: the mask (255 inside) and where it lies in the image.
  const cv::Mat& mask() const { return mask_; }
  const cv::Rect& roi() const { return roi_; }
  // After Rasterise: the outer outlines, in image pixel coordinates.
  std::vector<std::vector<cv::Point>> Outlines() const;

 private:
  cv::Size size_;
  std::vector<std::vector<cv::Point>> polygons_;  // fixed point, 4 bits
  double x_min_ = 1e300, y_min_ = 1e300, x_max_ = -1e300, y_max_ = -1e300;
  cv::Mat mask_;
  cv::Rect roi_;
};

}  // namespace plot
}  // namespace dsavoid
