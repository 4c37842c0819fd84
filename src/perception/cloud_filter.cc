#include "dsavoid/perception/cloud_filter.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <pcl/filters/crop_box.h>
#include <pcl/filters/voxel_grid.h>

#include "dsavoid/core/timer.h"
#include "dsavoid/io/yaml_field.h"
#include "perception/outlier_removal.h"
#include "perception/pcl_util.h"

namespace dsavoid {
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

constexpr double kFloatMax = std::numeric_limits<float>::max();

// Axis-aligned bounds of a non-empty cloud.
struct Bounds {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(kFloatMax);
  Eigen::Vector3d hi = Eigen::Vector3d::Constant(-kFloatMax);
};

Bounds CloudBounds(const Cloud& cloud) {
  Bounds b;
  for (const pcl::PointXYZ& p : cloud) {
    const Eigen::Vector3d q(p.x, p.y, p.z);
    b.lo = b.lo.cwiseMin(q);
    b.hi = b.hi.cwiseMax(q);
  }
  return b;
}

// Number of voxel cells PCL's VoxelGrid would index (as a double: the
// product can exceed any integer type).
double VoxelCount(const Bounds& b, double leaf) {
  double count = 1.0;
  for (int i = 0; i < 3; ++i) {
    count *= std::floor((b.hi[i] - b.lo[i]) / leaf) + 1;
  }
  return count;
}

}  // namespace

FilterResult FilterCloud(const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
                         const FilterConfig& config) {
  const Timer timer;
  std::string why;
  if (!config.IsValid(&why)) {
    throw std::invalid_argument("FilterCloud: " + why);
  }
  if (!points_C.allFinite()) {
    throw std::invalid_argument("FilterCloud: a point is not finite");
  }
  internal::SilencePcl();
  FilterResult result;
  result.counts.input = static_cast<int>(points_C.cols());

  // Points PCL's float storage cannot hold.
  Cloud::Ptr cloud(new Cloud);
  cloud->reserve(static_cast<std::size_t>(points_C.cols()));
  for (Eigen::Index i = 0; i < points_C.cols(); ++i) {
    if (points_C.col(i).cwiseAbs().maxCoeff() > kFloatMax) {
      ++result.counts.out_of_range;
      continue;
    }
    cloud->push_back(pcl::PointXYZ(static_cast<float>(points_C(0, i)),
                                   static_cast<float>(points_C(1, i)),
                                   static_cast<float>(points_C(2, i))));
  }
  cloud->is_dense = true;

  if (config.crop_box && !cloud->empty()) {
    pcl::CropBox<pcl::PointXYZ> crop;
    crop.setInputCloud(cloud);
    const Eigen::Vector3f lo = config.crop_box->min.cast<float>();
    const Eigen::Vector3f hi = config.crop_box->max.cast<float>();
    crop.setMin(Eigen::Vector4f(lo.x(), lo.y(), lo.z(), 1.0f));
    crop.setMax(Eigen::Vector4f(hi.x(), hi.y(), hi.z(), 1.0f));
    Cloud::Ptr cropped(new Cloud);
    crop.filter(*cropped);
    cloud = cropped;
  }
  result.counts.after_crop = static_cast<int>(cloud->size());

  if (config.voxel_size > 0 && !cloud->empty()) {
    const Bounds bounds = CloudBounds(*cloud);
    const double voxels = VoxelCount(bounds, config.voxel_size);
    if (!(voxels <= std::numeric_limits<std::int32_t>::max())) {
      const Eigen::Vector3d size = bounds.hi - bounds.lo;
      result.status = FilterStatus::kFailed;
      result.message =
          "filter.voxel_size: " + FormatNumber(config.voxel_size) +
          " m is too small for a cloud of extent " + FormatNumber(size[0]) +
          " x " + FormatNumber(size[1]) + " x " + FormatNumber(size[2]) + " m" +
          " (more than 2^31 - 1 voxels); use a larger voxel or a crop box";
      result.time_ms = timer.ElapsedMs();
      return result;
    }
    pcl::VoxelGrid<pcl::PointXYZ> grid;
    grid.setInputCloud(cloud);
    const float leaf = static_cast<float>(config.voxel_size);
    grid.setLeafSize(leaf, leaf, leaf);
    Cloud::Ptr voxelized(new Cloud);
    grid.filter(*voxelized);
    cloud = voxelized;
  }
  result.counts.after_voxel = static_cast<int>(cloud->size());

  if (config.outlier_removal &&
      static_cast<int>(cloud->size()) > config.outlier_neighbours) {
    // pcl::StatisticalOutlierRemoval's statistic with a faster neighbour
    // search (outlier_removal.h).
    std::vector<Eigen::Vector3f> points;
    points.reserve(cloud->size());
    for (const pcl::PointXYZ& p : *cloud) points.emplace_back(p.x, p.y, p.z);
    const std::vector<char> keep = internal::StatisticalInliers(
        points, config.outlier_neighbours, config.outlier_std_ratio);
    Cloud::Ptr inliers(new Cloud);
    inliers->reserve(cloud->size());
    for (std::size_t i = 0; i < keep.size(); ++i) {
      if (keep[i]) inliers->push_back((*cloud)[i]);
    }
    cloud = inliers;
  }
  result.counts.after_outliers = static_cast<int>(cloud->size());

  result.points = internal::FromPcl(*cloud);
  result.time_ms = timer.ElapsedMs();
  return result;
}

}  // namespace dsavoid
