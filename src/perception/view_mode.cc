#include "dsavoid/perception/view_mode.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "dsavoid/core/finite_points.h"
#include "dsavoid/perception/convex_hull.h"
#include "dsavoid/perception/superquadric_fit.h"

namespace dsavoid {
namespace {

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

bool ViewModeOptions::IsValid(std::string* why) const {
  std::ostringstream out;
  if (!(full_view_fraction > 0 && full_view_fraction < 1)) {
    out << "full_view_fraction must be in (0, 1), got " << full_view_fraction;
  } else if (!(std::isfinite(occlusion_margin_ratio) &&
               occlusion_margin_ratio >= 0)) {
    out << "occlusion_margin_ratio must be finite and >= 0, got "
        << occlusion_margin_ratio;
  } else if (points_per_cell < 1) {
    out << "points_per_cell must be >= 1, got " << points_per_cell;
  } else {
    return true;
  }
  if (why != nullptr) *why = out.str();
  return false;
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

  // Rule 2: occlusion in a grid of viewing directions.
  const Eigen::Vector2d lo = uv.rowwise().minCoeff();
  const Eigen::Vector2d hi = uv.rowwise().maxCoeff();
  const Eigen::Vector2d size = hi - lo;
  const double cells = std::max(1.0, double(n) / options.points_per_cell);
  // The occupied cells cover about the silhouette: the area of the
  // directions' bounding box, or their spread for a (nearly) straight
  // silhouette.
  const double area =
      std::max(size.prod(), 1e-12 * std::max(1e-300, size.squaredNorm()));
  double h = std::sqrt(area / cells);
  if (!(h > 0)) h = std::max(size.maxCoeff(), 1e-12);
  std::vector<std::pair<std::uint64_t, double>> keyed(
      static_cast<std::size_t>(n));  // (cell, range)
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector2d c = ((uv.col(i) - lo) / h).array().floor();
    const std::uint64_t key =
        (static_cast<std::uint64_t>(static_cast<std::uint32_t>(c[0])) << 32) |
        static_cast<std::uint32_t>(c[1]);
    keyed[static_cast<std::size_t>(i)] = {key, range[i]};
  }
  std::sort(keyed.begin(), keyed.end());
  const PrincipalAxes pa = ComputePrincipalAxes(points_C);
  const double smallest_extent = 2.0 * pa.box_half_extents.minCoeff();
  // The cell's width at the cloud's distance: a surface sloped at 63
  // degrees spans twice this much range within one cell.
  const double cell_width = h * distance;
  decision.margin = std::max(options.occlusion_margin_ratio * smallest_extent,
                             2.0 * cell_width);
  // In each cell, the points beyond the first gap in range wider than the
  // margin are behind a surface in front of them.
  Eigen::Index occluded = 0;
  for (std::size_t i = 0; i < keyed.size();) {
    std::size_t j = i + 1;
    bool behind = false;
    for (; j < keyed.size() && keyed[j].first == keyed[i].first; ++j) {
      behind = behind || keyed[j].second - keyed[j - 1].second > decision.margin;
      occluded += behind;
    }
    i = j;
  }
  decision.occluded_fraction = double(occluded) / n;
  const bool full = decision.occluded_fraction >= options.full_view_fraction;
  decision.mode = full ? ViewMode::kFullView : ViewMode::kSingleView;
  decision.reason = "occluded fraction " + Format(decision.occluded_fraction) +
                    (full ? " >= " : " < ") +
                    Format(options.full_view_fraction);
  return decision;
}

}  // namespace dsavoid
