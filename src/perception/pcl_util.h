#pragma once
// Private helpers of the PCL wrappers (cloud_filter.cc, plane_segmentation.cc,
// clustering.cc): conversion between Eigen point matrices and PCL clouds,
// silencing PCL's console output (the pipeline never prints), timing.

#include <mutex>

#include <pcl/console/print.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <Eigen/Core>

namespace dsavoid {
namespace internal {

// PCL logs its failures (and some warnings) to the console; our wrappers
// report them in result structs instead. Called before every PCL use.
inline void SilencePcl() {
  static std::once_flag once;
  std::call_once(
      once, [] { pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS); });
}

// points (3 x n, double) -> PCL cloud (float).
inline pcl::PointCloud<pcl::PointXYZ>::Ptr ToPcl(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->resize(static_cast<std::size_t>(points.cols()));
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    pcl::PointXYZ& p = (*cloud)[static_cast<std::size_t>(i)];
    p.x = static_cast<float>(points(0, i));
    p.y = static_cast<float>(points(1, i));
    p.z = static_cast<float>(points(2, i));
  }
  cloud->width = static_cast<std::uint32_t>(cloud->size());
  cloud->height = 1;
  cloud->is_dense = true;
  return cloud;
}

// PCL cloud -> points (3 x n, double).
inline Eigen::Matrix3Xd FromPcl(const pcl::PointCloud<pcl::PointXYZ>& cloud) {
  Eigen::Matrix3Xd points(3, static_cast<Eigen::Index>(cloud.size()));
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const pcl::PointXYZ& p = cloud[i];
    points.col(static_cast<Eigen::Index>(i)) = Eigen::Vector3d(p.x, p.y, p.z);
  }
  return points;
}

}  // namespace internal
}  // namespace dsavoid
