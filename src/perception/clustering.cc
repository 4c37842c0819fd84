#include "dsavoid/perception/clustering.h"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include "dsavoid/core/timer.h"
#include "perception/pcl_util.h"

namespace dsavoid {

ClusteringResult ExtractClusters(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
    const ClusteringConfig& config) {
  const Timer timer;
  std::string why;
  if (!config.IsValid(&why)) {
    throw std::invalid_argument("ExtractClusters: " + why);
  }
  if (!points_C.allFinite()) {
    throw std::invalid_argument("ExtractClusters: a point is not finite");
  }
  ClusteringResult result;
  if (points_C.cols() == 0) {
    result.time_ms = timer.ElapsedMs();
    return result;
  }
  internal::SilencePcl();
  const pcl::PointCloud<pcl::PointXYZ>::Ptr cloud = internal::ToPcl(points_C);
  const pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(
      new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(cloud);
  // Every component (size limits applied below, so that what is dropped
  // can be counted).
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> extraction;
  extraction.setClusterTolerance(config.tolerance);
  extraction.setMinClusterSize(1);
  extraction.setMaxClusterSize(std::numeric_limits<int>::max());
  extraction.setSearchMethod(tree);
  extraction.setInputCloud(cloud);
  std::vector<pcl::PointIndices> components;
  extraction.extract(components);

  std::vector<std::vector<int>> kept;
  for (const pcl::PointIndices& component : components) {
    const int size = static_cast<int>(component.indices.size());
    if (size < config.min_points) {
      ++result.small_clusters;
      result.small_points += size;
      std::vector<int> indices(component.indices.begin(),
                               component.indices.end());
      std::sort(indices.begin(), indices.end());
      result.small_components.push_back(std::move(indices));
    } else if (size > config.max_points) {
      ++result.large_clusters;
      result.large_points += size;
    } else {
      std::vector<int> indices(component.indices.begin(),
                               component.indices.end());
      std::sort(indices.begin(), indices.end());
      kept.push_back(std::move(indices));
    }
  }
  result.num_components = static_cast<int>(components.size());
  std::sort(kept.begin(), kept.end(),
            [](const std::vector<int>& a, const std::vector<int>& b) {
              if (a.size() != b.size()) return a.size() > b.size();
              return a.front() < b.front();
            });
  while (static_cast<int>(kept.size()) > config.max_clusters) {
    ++result.extra_clusters;
    result.extra_points += static_cast<int>(kept.back().size());
    kept.pop_back();
  }
  result.clusters = std::move(kept);
  result.time_ms = timer.ElapsedMs();
  return result;
}

}  // namespace dsavoid
