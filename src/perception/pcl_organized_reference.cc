#include "perception/pcl_organized_reference.h"

#include <cmath>
#include <memory>
#include <set>
#include <stdexcept>
#include <vector>

#include <pcl/features/integral_image_normal.h>
#include <pcl/segmentation/euclidean_cluster_comparator.h>
#include <pcl/segmentation/organized_connected_component_segmentation.h>
#include <pcl/segmentation/organized_multi_plane_segmentation.h>

#include "dsavoid/core/timer.h"
#include "perception/pcl_util.h"

namespace dsavoid {
namespace internal {

PclOrganizedResult RunPclOrganizedReference(const PointCloud& cloud,
                                            int min_plane_inliers,
                                            double distance_threshold,
                                            double cluster_tolerance,
                                            int min_points) {
  if (!cloud.organized || cloud.pixels.cols() != cloud.size()) {
    throw std::invalid_argument(
        "RunPclOrganizedReference: the cloud is not organized");
  }
  SilencePcl();
  PclOrganizedResult result;
  Timer timer;
  using Cloud = pcl::PointCloud<pcl::PointXYZ>;
  Cloud::Ptr organized(new Cloud(static_cast<std::uint32_t>(cloud.width),
                                 static_cast<std::uint32_t>(cloud.height)));
  const float nan = std::nanf("");
  for (pcl::PointXYZ& p : *organized) p.x = p.y = p.z = nan;
  for (Eigen::Index i = 0; i < cloud.size(); ++i) {
    pcl::PointXYZ& p = (*organized)(static_cast<int>(cloud.pixels(1, i)),
                                    static_cast<int>(cloud.pixels(0, i)));
    p.x = static_cast<float>(cloud.points(0, i));
    p.y = static_cast<float>(cloud.points(1, i));
    p.z = static_cast<float>(cloud.points(2, i));
  }
  organized->is_dense = false;
  result.timing.convert_ms = timer.ElapsedMs();

  timer = Timer();
  pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
  pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> estimation;
  estimation.setNormalEstimationMethod(estimation.AVERAGE_3D_GRADIENT);
  estimation.setMaxDepthChangeFactor(0.02f);
  estimation.setNormalSmoothingSize(10.0f);
  estimation.setInputCloud(organized);
  estimation.compute(*normals);
  result.timing.normals_ms = timer.ElapsedMs();

  timer = Timer();
  pcl::OrganizedMultiPlaneSegmentation<pcl::PointXYZ, pcl::Normal, pcl::Label>
      planes;
  planes.setMinInliers(static_cast<unsigned>(min_plane_inliers));
  planes.setAngularThreshold(2.0 * M_PI / 180.0);
  planes.setDistanceThreshold(distance_threshold);
  planes.setInputNormals(normals);
  planes.setInputCloud(organized);
  std::vector<pcl::PlanarRegion<pcl::PointXYZ>,
              Eigen::aligned_allocator<pcl::PlanarRegion<pcl::PointXYZ>>>
      regions;
  std::vector<pcl::ModelCoefficients> coefficients;
  std::vector<pcl::PointIndices> inliers;
  pcl::PointCloud<pcl::Label>::Ptr labels(new pcl::PointCloud<pcl::Label>);
  std::vector<pcl::PointIndices> label_indices;
  std::vector<pcl::PointIndices> boundary_indices;
  planes.segmentAndRefine(regions, coefficients, inliers, labels, label_indices,
                          boundary_indices);
  result.timing.planes_ms = timer.ElapsedMs();
  result.planes = static_cast<int>(regions.size());
  for (const pcl::PointIndices& plane : inliers) {
    result.largest_plane_inliers = std::max(
        result.largest_plane_inliers, static_cast<int>(plane.indices.size()));
  }

  timer = Timer();
  // Plane labels are excluded, as in PCL's demo.
  auto exclude = std::make_shared<std::set<std::uint32_t>>();
  for (std::size_t k = 0; k < label_indices.size(); ++k) {
    if (static_cast<int>(label_indices[k].indices.size()) >=
        min_plane_inliers) {
      exclude->insert(static_cast<std::uint32_t>(k));
    }
  }
  auto comparator = std::make_shared<
      pcl::EuclideanClusterComparator<pcl::PointXYZ, pcl::Label>>();
  comparator->setInputCloud(organized);
  comparator->setLabels(labels);
  comparator->setExcludeLabels(exclude);
  comparator->setDistanceThreshold(static_cast<float>(cluster_tolerance),
                                   false);
  pcl::PointCloud<pcl::Label> component_labels;
  std::vector<pcl::PointIndices> components;
  pcl::OrganizedConnectedComponentSegmentation<pcl::PointXYZ, pcl::Label>
      segmentation(comparator);
  segmentation.setInputCloud(organized);
  segmentation.segment(component_labels, components);
  result.timing.components_ms = timer.ElapsedMs();
  for (const pcl::PointIndices& component : components) {
    if (static_cast<int>(component.indices.size()) >= min_points) {
      ++result.components;
    }
  }
  result.timing.total_ms = result.timing.normals_ms + result.timing.planes_ms +
                           result.timing.components_ms;
  return result;
}

}  // namespace internal
}  // namespace dsavoid
