#include "plot/silhouette.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

namespace dsavoid {
namespace plot {
namespace {

// Sub-pixel bits of the rasterised polygons.
constexpr int kShift = 4;
// Far-away coordinates are clamped (keeps the fixed-point range).
constexpr double kLimit = 1e6;

// The point c + t d, t > 0, where Gamma = 1 along the ray from the centre c
// (inside) through c + d: bracketed by doubling, then bisected. Gamma grows
// along such a ray for the convex shapes of the core (its sublevel sets are
// star-shaped about c).
Eigen::Vector3d OnBoundaryAlong(const Obstacle<3>& obstacle,
                                const Eigen::Vector3d& c,
                                const Eigen::Vector3d& d) {
  constexpr int kMaxDoublings = 60;
  constexpr int kBisections = 60;
  if (!(d.squaredNorm() > 0.0)) return c;
  double lo = 0.0;
  double hi = 1.0;
  for (int i = 0; i < kMaxDoublings && obstacle.Gamma(c + hi * d) < 1.0; ++i) {
    lo = hi;
    hi *= 2.0;
  }
  for (int i = 0; i < kBisections; ++i) {
    const double mid = 0.5 * (lo + hi);
    (obstacle.Gamma(c + mid * d) < 1.0 ? lo : hi) = mid;
  }
  return c + hi * d;
}

}  // namespace

Mesh InflatedSurfaceMesh(const Obstacle<3>& obstacle, const Mesh& surface_S) {
  Mesh mesh = surface_S;
  const Eigen::Matrix3d R = obstacle.rotation();
  const Eigen::Vector3d c = obstacle.center();
  const Eigen::Vector3d eta = obstacle.safety_factor();
  const bool inflated_copy = obstacle.uses_inflated_copy();
  for (Eigen::Index i = 0; i < mesh.vertices.cols(); ++i) {
    const Eigen::Vector3d scaled = R * eta.cwiseProduct(mesh.vertices.col(i));
    mesh.vertices.col(i) =
        inflated_copy ? OnBoundaryAlong(obstacle, c, scaled) : c + scaled;
  }
  return mesh;
}

bool FacesViewer(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                 const Eigen::Vector3d& c,
                 const Eigen::Vector3d& towards_viewer) {
  return (b - a).cross(c - a).dot(towards_viewer) > 0.0;
}

void Silhouette::AddConvex(const std::vector<Eigen::Vector2d>& polygon) {
  if (polygon.size() < 3) return;
  std::vector<cv::Point> fixed;
  fixed.reserve(polygon.size());
  for (const Eigen::Vector2d& p : polygon) {
    if (!p.allFinite()) return;
    const double x = std::clamp(p.x(), -kLimit, kLimit);
    const double y = std::clamp(p.y(), -kLimit, kLimit);
    x_min_ = std::min(x_min_, x);
    x_max_ = std::max(x_max_, x);
    y_min_ = std::min(y_min_, y);
    y_max_ = std::max(y_max_, y);
    fixed.emplace_back(static_cast<int>(std::lround(x * (1 << kShift))),
                       static_cast<int>(std::lround(y * (1 << kShift))));
  }
  polygons_.push_back(std::move(fixed));
}

bool Silhouette::Rasterise() {
  if (polygons_.empty()) return false;
  const int x0 = std::max(0, static_cast<int>(std::floor(x_min_)) - 1);
  const int y0 = std::max(0, static_cast<int>(std::floor(y_min_)) - 1);
  const int x1 = std::min(size_.width, static_cast<int>(std::ceil(x_max_)) + 2);
  const int y1 =
      std::min(size_.height, static_cast<int>(std::ceil(y_max_)) + 2);
  if (x1 <= x0 || y1 <= y0) return false;
  roi_ = cv::Rect(x0, y0, x1 - x0, y1 - y0);
  mask_ = cv::Mat::zeros(roi_.height, roi_.width, CV_8UC1);
  const cv::Point offset(x0 << kShift, y0 << kShift);
  std::vector<cv::Point> shifted;
  for (const std::vector<cv::Point>& polygon : polygons_) {
    shifted.resize(polygon.size());
    for (std::size_t i = 0; i < polygon.size(); ++i) {
      shifted[i] = polygon[i] - offset;
    }
    cv::fillConvexPoly(mask_, shifted, cv::Scalar(255), cv::LINE_8, kShift);
  }
  return cv::countNonZero(mask_) > 0;
}

std::vector<std::vector<cv::Point>> Silhouette::Outlines() const {
  std::vector<std::vector<cv::Point>> contours;
  if (mask_.empty()) return contours;
  cv::Mat work = mask_.clone();  // findContours may modify its input
  cv::findContours(work, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE,
                   roi_.tl());
  return contours;
}

}  // namespace plot
}  // namespace dsavoid
