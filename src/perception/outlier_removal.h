#pragma once
// Statistical outlier removal (private to cloud_filter.cc; exposed for its
// test). The statistic is pcl::StatisticalOutlierRemoval's, step for step
// and in the same float/double arithmetic, so the kept points are the same:
//
//   d_i = (1/k) sum_{j = 1..k} sqrt(|p_i - q_ij|^2)   (q_ij: the k nearest
//         neighbours of p_i other than itself; squared distances in float),
//   keep p_i  iff  d_i <= mean(d) + std_ratio * stddev(d),
//
// with stddev the sample standard deviation. Only the neighbour search
// differs: an exact k-nearest search in a uniform grid of cells holding
// about ten points each, instead of PCL's FLANN k-d tree queried one point
// at a time (4.5 us per point on the table scene; the grid search takes
// about a tenth of that, docs/perception.md).

#include <vector>

#include <Eigen/Core>

namespace dsavoid {
namespace internal {

/// keep[i] is 1 if point i is kept. Requires points.size() > k >= 1; the
/// points must be finite.
std::vector<char> StatisticalInliers(const std::vector<Eigen::Vector3f>& points,
                                     int k, double std_ratio);

/// The same decision made by pcl::StatisticalOutlierRemoval itself (the
/// reference for the tests).
std::vector<char> PclStatisticalInliers(
    const std::vector<Eigen::Vector3f>& points, int k, double std_ratio);

}  // namespace internal
}  // namespace dsavoid
