#include "perception/outlier_removal.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>

#include <pcl/filters/statistical_outlier_removal.h>

#include "perception/cell_grid.h"
#include "perception/pcl_util.h"

namespace dsavoid {
namespace internal {
namespace {

// Squared distance in float, as FLANN's L2_Simple<float>.
inline float SquaredDistance(const Eigen::Vector3f& a,
                             const Eigen::Vector3f& b) {
  const float dx = a.x() - b.x();
  const float dy = a.y() - b.y();
  const float dz = a.z() - b.z();
  return dx * dx + dy * dy + dz * dz;
}

// PCL's statistic from the mean neighbour distances.
std::vector<char> Classify(const std::vector<float>& distances,
                           double std_ratio) {
  double sum = 0;
  double sq_sum = 0;
  for (const float& distance : distances) {
    sum += distance;
    sq_sum += distance * distance;
  }
  const double n = static_cast<double>(distances.size());
  const double mean = sum / n;
  const double variance = (sq_sum - sum * sum / n) / (n - 1);
  const double threshold = mean + std_ratio * std::sqrt(variance);
  std::vector<char> keep(distances.size());
  for (std::size_t i = 0; i < distances.size(); ++i) {
    keep[i] = distances[i] > threshold ? 0 : 1;
  }
  return keep;
}

}  // namespace

std::vector<char> StatisticalInliers(const std::vector<Eigen::Vector3f>& points,
                                     int k, double std_ratio) {
  const std::size_t n = points.size();
  const int wanted = k + 1;  // the point itself comes first
  // Cell size: about ten points per occupied cell, so that most searches
  // end after the 3 x 3 x 3 block around the point. Start from the
  // bounding box and halve or double (a surface fills few cells of its box).
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(HUGE_VAL);
  Eigen::Vector3d hi = Eigen::Vector3d::Constant(-HUGE_VAL);
  for (const Eigen::Vector3f& p : points) {
    lo = lo.cwiseMin(p.cast<double>());
    hi = hi.cwiseMax(p.cast<double>());
  }
  const double extent = std::max((hi - lo).maxCoeff(), 1e-30);
  // At most 2^20 cells per axis (the key holds 21 bits).
  const double h_min = extent / double(1 << 20);
  const double target = std::max(10.0, 0.5 * wanted);
  double h = std::max(extent / std::cbrt(static_cast<double>(n)), h_min);
  std::unique_ptr<CellGrid> cells = std::make_unique<CellGrid>(points, h);
  for (int step = 0; step < 12; ++step) {
    const double per_cell =
        static_cast<double>(n) / static_cast<double>(cells->occupied());
    double next = h;
    if (per_cell > 2.0 * target && h / 2 >= h_min) next = h / 2;
    if (per_cell < 0.5 * target && cells->occupied() > 1) next = h * 2;
    if (next == h) break;
    h = next;
    cells = std::make_unique<CellGrid>(points, h);
  }
  const CellGrid& grid = *cells;

  std::vector<float> distances(n);
  std::vector<float> best(static_cast<std::size_t>(wanted));
  // Exact search by shells of cells at Chebyshev distance r; after shell r
  // every point not yet seen is at least r h away.
  const auto shell_search = [&](std::size_t i) {
    const Eigen::Vector3f& p = points[i];
    const Eigen::Vector3i c = grid.Cell(p);
    int count = 0;  // best[0..count) sorted ascending
    const auto offer = [&](int j) {
      const float d = SquaredDistance(p, points[static_cast<std::size_t>(j)]);
      if (count == wanted && d >= best[count - 1]) return;
      int at = count < wanted ? count++ : count - 1;
      while (at > 0 && best[at - 1] > d) {
        best[at] = best[at - 1];
        --at;
      }
      best[at] = d;
    };
    for (int r = 0;; ++r) {
      for (int dx = -r; dx <= r; ++dx) {
        for (int dy = -r; dy <= r; ++dy) {
          const bool face = std::abs(dx) == r || std::abs(dy) == r;
          for (int dz = -r; dz <= r; dz += (face ? 1 : 2 * r)) {
            grid.ForEachIn(c + Eigen::Vector3i(dx, dy, dz), offer);
            if (r == 0) break;
          }
        }
      }
      const double reach = r * h;
      if (count == wanted && static_cast<double>(best[count - 1]) <=
                                 reach * reach * (1.0 - 1e-6)) {
        break;
      }
      if (reach > extent + 2.0 * h) break;  // every point seen
    }
  };
  // Mean of the square roots of best[1..k], summed in ascending order as
  // PCL sums its sorted neighbour distances.
  const auto mean_distance = [&]() {
    double dist_sum = 0.0;
    for (int j = 1; j < wanted; ++j) dist_sum += std::sqrt(best[j]);
    return static_cast<float>(dist_sum / k);
  };

  // The fast path: the points of one cell share their candidates, the
  // 3 x 3 x 3 block of cells around it; a point whose (k+1)-th candidate is
  // within h of it has its exact k nearest there. The others take the
  // shell search.
  const double h2 = h * h * (1.0 - 1e-6);
  std::vector<int> members;
  std::vector<float> cx, cy, cz, d, small;
  grid.ForEachCell(
      [&](const Eigen::Vector3i& cell, const int* first, const int* last) {
        cx.clear();
        cy.clear();
        cz.clear();
        for (int dx = -1; dx <= 1; ++dx) {
          for (int dy = -1; dy <= 1; ++dy) {
            for (int dz = -1; dz <= 1; ++dz) {
              grid.ForEachIn(cell + Eigen::Vector3i(dx, dy, dz), [&](int j) {
                const Eigen::Vector3f& q = points[static_cast<std::size_t>(j)];
                cx.push_back(q.x());
                cy.push_back(q.y());
                cz.push_back(q.z());
              });
            }
          }
        }
        const std::size_t m = cx.size();
        d.resize(m);
        float previous_worst = 0.0f;
        for (const int* it = first; it != last; ++it) {
          const std::size_t i = static_cast<std::size_t>(*it);
          const Eigen::Vector3f& p = points[i];
          if (static_cast<int>(m) < wanted) {
            shell_search(i);
            distances[i] = mean_distance();
            continue;
          }
          for (std::size_t j = 0; j < m; ++j) {
            const float dx = p.x() - cx[j];
            const float dy = p.y() - cy[j];
            const float dz = p.z() - cz[j];
            d[j] = dx * dx + dy * dy + dz * dz;
          }
          // The wanted smallest, sorted. Neighbouring points have similar
          // neighbour distances: first keep only the candidates within twice
          // the previous point's (k+1)-th squared distance, which are few; if
          // fewer than wanted pass, select among all.
          small.clear();
          if (previous_worst > 0) {
            const float cut = 2.0f * previous_worst;
            for (std::size_t j = 0; j < m; ++j) {
              if (d[j] <= cut) small.push_back(d[j]);
            }
          }
          if (static_cast<int>(small.size()) < wanted)
            small.assign(d.begin(), d.end());
          std::nth_element(small.begin(), small.begin() + (wanted - 1),
                           small.end());
          std::copy(small.begin(), small.begin() + wanted, best.begin());
          std::sort(best.begin(), best.end());
          const float worst = best[wanted - 1];
          previous_worst = worst;
          if (static_cast<double>(worst) > h2) shell_search(i);
          distances[i] = mean_distance();
        }
      });
  return Classify(distances, std_ratio);
}

std::vector<char> PclStatisticalInliers(
    const std::vector<Eigen::Vector3f>& points, int k, double std_ratio) {
  SilencePcl();
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (const Eigen::Vector3f& p : points) {
    cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  }
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
  sor.setInputCloud(cloud);
  sor.setMeanK(k);
  sor.setStddevMulThresh(std_ratio);
  pcl::Indices kept;
  sor.filter(kept);
  std::vector<char> keep(points.size(), 0);
  for (const auto i : kept) keep[static_cast<std::size_t>(i)] = 1;
  return keep;
}

}  // namespace internal
}  // namespace dsavoid
