#include "dsavoid/perception/view_mode.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <unordered_set>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "dsavoid/core/constants.h"
#include "dsavoid/core/finite_points.h"
#include "dsavoid/perception/convex_hull.h"
#include "dsavoid/perception/superquadric_fit.h"

namespace dsavoid {
namespace {

// A point is behind a surface if the directions to the nearer points
// around it leave no angular gap this wide (degrees).
constexpr double kMaxGapDeg = 120.0;
// The neighbourhood of that test, in cell widths.
constexpr double kRadiusCells = 2.0;

std::string Format(double value) {
  std::ostringstream out;
  out.precision(2);
  out << value;
  return out.str();
}

}  // namespace

const char* ToString(ViewMode mode) {
  return mode == ViewMode::kFullView ? "full_view" : "single_view";
}

ViewDecision DecideViewMode(const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
                            const Eigen::Vector3d& viewpoint_C,
                            const ViewModeOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) {
    throw std::invalid_argument("DecideViewMode: options: " + why);
  }
  if (points_C.cols() == 0) {
    throw std::invalid_argument("DecideViewMode: no points");
  }
  CheckFinitePoints(points_C, "DecideViewMode");
  if (!viewpoint_C.allFinite()) {
    throw std::invalid_argument("DecideViewMode: the viewpoint is not finite");
  }
  ViewDecision decision;
  const Eigen::Index n = points_C.cols();
  const Eigen::Vector3d& o = viewpoint_C;

  // Rule 1: the sensor inside the hull, or points on both sides of it.
  if (n >= 4) {
    ConvexHullOptions exact;
    exact.merge_angle_deg = 0.0;
    exact.max_planes = 0;
    const ConvexHull hull = ComputeConvexHull(points_C, exact);
    if (hull.ok() &&
        ((hull.normals_C.transpose() * o - hull.offsets_C).array() < 0).all()) {
      decision.mode = ViewMode::kFullView;
      decision.viewpoint_inside = true;
      decision.reason = "viewpoint inside the points' convex hull";
      return decision;
    }
  }
  const Eigen::Vector3d centroid = points_C.rowwise().mean();
  const double distance = (centroid - o).norm();
  if (!(distance > 0)) {
    decision.mode = ViewMode::kFullView;
    decision.viewpoint_inside = true;
    decision.reason = "viewpoint at the points' centroid";
    return decision;
  }
  const Eigen::Vector3d d = (centroid - o) / distance;
  const Eigen::Vector3d e1 = d.unitOrthogonal();
  const Eigen::Vector3d e2 = d.cross(e1);
  Eigen::Matrix2Xd uv(2, n);
  Eigen::VectorXd range(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d ray = points_C.col(i) - o;
    const double t = ray.dot(d);
    if (!(t > 0)) {
      decision.mode = ViewMode::kFullView;
      decision.reason = "points on both sides of the viewpoint";
      return decision;
    }
    uv.col(i) = Eigen::Vector2d(ray.dot(e1), ray.dot(e2)) / t;
    range[i] = ray.norm();
  }
  if (n < 4) {
    decision.reason = "fewer than 4 points: no back to see";
    return decision;
  }

  // Rule 2: occlusion in a grid of viewing directions. The cell size h
  // (gnomonic units) gives about points_per_cell points per cell.
  const auto cell_size = [&](const Eigen::Matrix2Xd& dirs) {
    const Eigen::Vector2d size =
        dirs.rowwise().maxCoeff() - dirs.rowwise().minCoeff();
    const double cells =
        std::max(1.0, double(dirs.cols()) / options.points_per_cell);
    // The occupied cells cover about the silhouette: the area of the
    // directions' bounding box, or their spread for a (nearly) straight
    // silhouette.
    const double area =
        std::max(size.prod(), 1e-12 * std::max(1e-300, size.squaredNorm()));
    const double cell = std::sqrt(area / cells);
    return cell > 0 ? cell : std::max(size.maxCoeff(), 1e-12);
  };
  // Even out the sampling first: one point per cube of the cell's width at
  // the cloud's distance (the first in index order). Parametric sampling
  // crowds edges and corners and leaves faces sparse, so that the front
  // faces of many cells would hold no point at all.
  {
    const double voxel = cell_size(uv) * distance;
    const Eigen::Vector3d corner = points_C.rowwise().minCoeff();
    std::unordered_set<std::uint64_t> taken;
    std::vector<Eigen::Index> keep;
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Vector3d c =
          ((points_C.col(i) - corner) / voxel).array().floor();
      const std::uint64_t key =
          (static_cast<std::uint64_t>(c[0]) & 0x1fffff) |
          ((static_cast<std::uint64_t>(c[1]) & 0x1fffff) << 21) |
          ((static_cast<std::uint64_t>(c[2]) & 0x1fffff) << 42);
      if (taken.insert(key).second) keep.push_back(i);
    }
    if (keep.size() >= 4) {
      Eigen::Matrix2Xd uv_kept(2, static_cast<Eigen::Index>(keep.size()));
      Eigen::VectorXd range_kept(static_cast<Eigen::Index>(keep.size()));
      for (std::size_t k = 0; k < keep.size(); ++k) {
        uv_kept.col(static_cast<Eigen::Index>(k)) = uv.col(keep[k]);
        range_kept[static_cast<Eigen::Index>(k)] = range[keep[k]];
      }
      uv = std::move(uv_kept);
      range = std::move(range_kept);
    }
  }
  const Eigen::Index m = uv.cols();
  const Eigen::Vector2d lo = uv.rowwise().minCoeff();
  const double h = cell_size(uv);
  const PrincipalAxes pa = ComputePrincipalAxes(points_C);
  const double smallest_extent = 2.0 * pa.box_half_extents.minCoeff();
  // Points surrounded, within `radius` (gnomonic units) of their viewing
  // direction, by points nearer than they are by more than `margin`: the
  // directions to those nearer points leave no angular gap of
  // kMaxGapDeg or more around the point's own direction. Such a point is
  // behind a surface in front of it (a full view's back side). A single
  // view's point seen through a gap of an open object (the back legs of a
  // chair between the front ones) has nearer points on one side only: the
  // gap it is seen through.
  const double max_gap = kMaxGapDeg * kPi / 180.0;
  std::vector<std::pair<std::uint64_t, Eigen::Index>> keyed(
      static_cast<std::size_t>(m));  // (cell, point)
  std::vector<double> angles;
  const auto occluded_at = [&](double radius, double margin) {
    const auto cell_of = [&](const Eigen::Vector2d& p) {
      const Eigen::Vector2d c = ((p - lo) / radius).array().floor();
      return std::pair<std::int64_t, std::int64_t>(
          static_cast<std::int64_t>(c[0]), static_cast<std::int64_t>(c[1]));
    };
    const auto key_of = [](std::int64_t a, std::int64_t b) {
      return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
             static_cast<std::uint32_t>(b);
    };
    for (Eigen::Index i = 0; i < m; ++i) {
      const auto c = cell_of(uv.col(i));
      keyed[static_cast<std::size_t>(i)] = {key_of(c.first, c.second), i};
    }
    std::sort(keyed.begin(), keyed.end());
    Eigen::Index occluded = 0;
    for (Eigen::Index i = 0; i < m; ++i) {
      const auto c = cell_of(uv.col(i));
      angles.clear();
      for (std::int64_t a = c.first - 1; a <= c.first + 1; ++a) {
        for (std::int64_t b = c.second - 1; b <= c.second + 1; ++b) {
          if (a < 0 || b < 0) continue;
          const std::uint64_t key = key_of(a, b);
          auto it =
              std::lower_bound(keyed.begin(), keyed.end(),
                               std::pair<std::uint64_t, Eigen::Index>(key, 0));
          for (; it != keyed.end() && it->first == key; ++it) {
            const Eigen::Index j = it->second;
            const Eigen::Vector2d du = uv.col(j) - uv.col(i);
            if (du.squaredNorm() < radius * radius &&
                range[j] < range[i] - margin) {
              angles.push_back(std::atan2(du[1], du[0]));
            }
          }
        }
      }
      if (angles.size() < 3) continue;
      std::sort(angles.begin(), angles.end());
      double gap = angles.front() + 2.0 * kPi - angles.back();
      for (std::size_t k = 1; k < angles.size(); ++k) {
        gap = std::max(gap, angles[k] - angles[k - 1]);
      }
      occluded += gap < max_gap;
    }
    return occluded;
  };
  // Three scales, h, 2h and 4h (neighbourhoods of radius kRadiusCells
  // times that), the largest fraction counting: unevenly sampled clouds
  // (dense edges, sparse faces) leave the front face of many fine cells
  // empty. The margin grows with the cell (a surface sloped at 63 degrees
  // spans twice the cell's width at the cloud's distance in range within
  // one cell); a grazing rim of a single view has its nearer points on one
  // side only, so it is not surrounded at any scale.
  Eigen::Index occluded = 0;
  for (const double scale : {1.0, 2.0, 4.0}) {
    const double margin =
        std::max(options.occlusion_margin_ratio * smallest_extent,
                 2.0 * scale * h * distance);
    const Eigen::Index here = occluded_at(kRadiusCells * scale * h, margin);
    if (scale == 1.0 || here > occluded) {
      occluded = here;
      decision.margin = margin;
    }
  }
  decision.occluded_fraction = double(occluded) / m;
  const bool full = decision.occluded_fraction >= options.full_view_fraction;
  decision.mode = full ? ViewMode::kFullView : ViewMode::kSingleView;
  decision.reason = "occluded fraction " + Format(decision.occluded_fraction) +
                    (full ? " >= " : " < ") +
                    Format(options.full_view_fraction);
  return decision;
}

}  // namespace dsavoid
