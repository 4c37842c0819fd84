#include "dsavoid/perception/plane_segmentation.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <memory>
#include <optional>
#include <stdexcept>

#include <pcl/ModelCoefficients.h>
#include <pcl/PointIndices.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>
#include <Eigen/Eigenvalues>

#include "dsavoid/core/superellipsoid.h"
#include "dsavoid/core/timer.h"
#include "dsavoid/io/yaml_field.h"
#include "perception/pcl_util.h"
#include "perception/plane_footprint.h"

namespace dsavoid {
namespace {

// Points farther than this many distance thresholds from the plane count
// as clearly in front of or behind it.
constexpr double kSideFactor = 3.0;

// Least-squares plane through `points_C` (columns `indices`): the centroid
// and the unit normal (smallest principal direction).
void FitPlane(const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
              const std::vector<int>& indices, Eigen::Vector3d* centroid,
              Eigen::Vector3d* normal) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int i : indices) mean += points_C.col(i);
  mean /= static_cast<double>(indices.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (int i : indices) {
    const Eigen::Vector3d d = points_C.col(i) - mean;
    covariance += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  *centroid = mean;
  *normal = solver.eigenvectors().col(0).normalized();
}

// PCL's RANSAC. Returns false where PCL logs "no solution" and returns an
// empty model.
bool Ransac(const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
            const PlaneConfig& config, Eigen::Vector4d* coefficients,
            std::vector<int>* inliers) {
  internal::SilencePcl();
  const pcl::PointCloud<pcl::PointXYZ>::Ptr cloud = internal::ToPcl(points_C);
  pcl::SACSegmentation<pcl::PointXYZ> segmentation;
  segmentation.setModelType(pcl::SACMODEL_PLANE);
  segmentation.setMethodType(pcl::SAC_RANSAC);
  segmentation.setDistanceThreshold(config.distance_threshold);
  segmentation.setMaxIterations(config.max_iterations);
  segmentation.setProbability(config.probability);
  segmentation.setOptimizeCoefficients(true);
  segmentation.setInputCloud(cloud);
  pcl::PointIndices indices;
  pcl::ModelCoefficients model;
  segmentation.segment(indices, model);
  if (model.values.size() != 4 || indices.indices.empty()) return false;
  for (int i = 0; i < 4; ++i) (*coefficients)[i] = model.values[i];
  if (!coefficients->allFinite() || coefficients->head<3>().norm() == 0.0) {
    return false;
  }
  inliers->assign(indices.indices.begin(), indices.indices.end());
  return true;
}

// Height of p above the plane n . p + d = 0.
double Height(const Eigen::Vector3d& normal, double offset,
              const Eigen::Vector3d& p) {
  return normal.dot(p) + offset;
}

// Refines RANSAC's plane, finds its inliers among `candidates` (sorted),
// orients it, measures its footprint and applies the support test. Returns
// the plane, or nothing with `status` and `why_not` set. `inliers` gets the
// refined plane's inliers (sorted) either way.
std::optional<SupportingPlane> TryPlane(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
    const Eigen::Vector3d& viewpoint_C, const std::vector<int>& candidates,
    const std::vector<int>& ransac_inliers, const PlaneConfig& config,
    std::vector<int>* inliers, PlaneStatus* status, std::string* why_not) {
  const int n = static_cast<int>(points_C.cols());
  // Refine by least squares on RANSAC's inliers (in double precision), then
  // take the inliers of the refined plane.
  Eigen::Vector3d centroid;
  Eigen::Vector3d normal;
  FitPlane(points_C, ransac_inliers, &centroid, &normal);
  double offset = -normal.dot(centroid);
  inliers->clear();
  for (int i : candidates) {
    if (std::abs(Height(normal, offset, points_C.col(i))) <=
        config.distance_threshold) {
      inliers->push_back(i);
    }
  }
  if (static_cast<int>(inliers->size()) < config.min_inliers) {
    *status = PlaneStatus::kTooFewInliers;
    *why_not = "best plane has " + std::to_string(inliers->size()) +
               " inliers, fewer than plane.min_inliers = " +
               std::to_string(config.min_inliers);
    return std::nullopt;
  }

  if (config.up) {
    const double cos_tilt = std::abs(normal.dot(config.up->normalized()));
    const double tilt_deg =
        std::acos(std::min(1.0, cos_tilt)) * 180.0 / 3.14159265358979323846;
    if (tilt_deg > config.max_tilt_deg) {
      *status = PlaneStatus::kTilted;
      *why_not = "plane of " + std::to_string(inliers->size()) +
                 " inliers is tilted " +
                 FormatNumber(std::round(tilt_deg * 10.0) / 10.0) +
                 " degrees from plane.up (max_tilt_deg " +
                 FormatNumber(config.max_tilt_deg) + ")";
      return std::nullopt;
    }
  }

  // Orientation: towards the sensor (if it lies on the plane, towards the
  // side with more points).
  const double viewpoint_height = Height(normal, offset, viewpoint_C);
  bool flip = viewpoint_height < 0;
  if (std::abs(viewpoint_height) <= config.distance_threshold) {
    long balance = 0;
    for (int i = 0; i < n; ++i) {
      balance += Height(normal, offset, points_C.col(i)) > 0 ? 1 : -1;
    }
    flip = balance < 0;
  }
  if (flip) {
    normal = -normal;
    offset = -offset;
  }

  // In-plane principal axes and footprint.
  SupportingPlane plane;
  plane.normal_C = normal;
  plane.offset = offset;
  internal::SetPlaneFootprint(points_C, *inliers, centroid, &plane);
  const Eigen::Vector3d u = plane.R_CP.col(0);
  const Eigen::Vector3d v = plane.R_CP.col(1);

  // Support test over every point that is not an inlier.
  const Eigen::Vector2d reach =
      plane.half_extents + Eigen::Vector2d::Constant(config.footprint_margin);
  const double side = kSideFactor * config.distance_threshold;
  std::size_t next_inlier = 0;
  for (int i = 0; i < n; ++i) {
    if (next_inlier < inliers->size() && (*inliers)[next_inlier] == i) {
      ++next_inlier;
      continue;
    }
    const Eigen::Vector3d d = points_C.col(i) - plane.origin_C;
    if (std::abs(d.dot(u)) > reach.x() || std::abs(d.dot(v)) > reach.y()) {
      continue;
    }
    const double h = d.dot(normal);
    if (h > side) ++plane.points_in_front;
    if (h < -side) ++plane.points_behind;
  }
  if (plane.points_behind > plane.points_in_front &&
      plane.points_behind >
          config.max_behind_fraction * static_cast<double>(plane.num_inliers)) {
    *status = PlaneStatus::kBehind;
    *why_not = "plane of " + std::to_string(plane.num_inliers) +
               " inliers has " + std::to_string(plane.points_behind) +
               " points behind it and " +
               std::to_string(plane.points_in_front) +
               " in front over its footprint (not a support)";
    return std::nullopt;
  }
  *status = PlaneStatus::kFound;
  return plane;
}

// The object points of an accepted plane, per config.objects (sorted).
std::vector<int> ObjectIndices(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
    const SupportingPlane& plane, const std::vector<int>& inliers,
    const PlaneConfig& config) {
  const int n = static_cast<int>(points_C.cols());
  const Eigen::Vector2d reach =
      plane.half_extents + Eigen::Vector2d::Constant(config.footprint_margin);
  const Eigen::Vector3d u = plane.R_CP.col(0);
  const Eigen::Vector3d v = plane.R_CP.col(1);
  std::vector<int> objects;
  std::size_t next_inlier = 0;
  for (int i = 0; i < n; ++i) {
    if (next_inlier < inliers.size() && inliers[next_inlier] == i) {
      ++next_inlier;
      continue;
    }
    const Eigen::Vector3d d = points_C.col(i) - plane.origin_C;
    const double h = d.dot(plane.normal_C);
    bool keep = true;
    switch (config.objects) {
      case ObjectRegion::kAll:
        break;
      case ObjectRegion::kAbove:
        keep = h > 0;
        break;
      case ObjectRegion::kAboveFootprint:
        keep = h > 0 && std::abs(d.dot(u)) <= reach.x() &&
               std::abs(d.dot(v)) <= reach.y();
        break;
    }
    if (keep) objects.push_back(i);
  }
  return objects;
}

}  // namespace

const char* ToString(PlaneStatus status) {
  switch (status) {
    case PlaneStatus::kFound:
      return "found";
    case PlaneStatus::kDisabled:
      return "disabled";
    case PlaneStatus::kTooFewPoints:
      return "too_few_points";
    case PlaneStatus::kNoModel:
      return "no_model";
    case PlaneStatus::kTooFewInliers:
      return "too_few_inliers";
    case PlaneStatus::kBehind:
      return "behind";
    case PlaneStatus::kTilted:
      return "tilted";
  }
  return "disabled";
}

PlaneSegmentationResult SegmentSupportingPlane(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
    const Eigen::Vector3d& viewpoint_C, const PlaneConfig& config) {
  const Timer timer;
  std::string why;
  if (!config.IsValid(&why)) {
    throw std::invalid_argument("SegmentSupportingPlane: " + why);
  }
  if (!points_C.allFinite() || !viewpoint_C.allFinite()) {
    throw std::invalid_argument(
        "SegmentSupportingPlane: a point or the viewpoint is not finite");
  }
  const int n = static_cast<int>(points_C.cols());
  PlaneSegmentationResult result;
  const auto keep_all = [&](PlaneStatus status, std::string message) {
    result.status = status;
    result.message = std::move(message);
    result.plane.reset();
    result.inliers.clear();
    result.object_indices.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) result.object_indices[i] = i;
    result.time_ms = timer.ElapsedMs();
    return result;
  };
  if (!config.enabled) return keep_all(PlaneStatus::kDisabled, "disabled");
  if (n < config.min_inliers) {
    return keep_all(PlaneStatus::kTooFewPoints,
                    std::to_string(n) +
                        " points, fewer than plane.min_inliers = " +
                        std::to_string(config.min_inliers));
  }

  // Points RANSAC may still use (not inliers of a rejected plane).
  std::vector<int> candidates(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) candidates[i] = i;
  for (int attempt = 0;; ++attempt) {
    Eigen::Matrix3Xd subset(3, static_cast<Eigen::Index>(candidates.size()));
    for (std::size_t k = 0; k < candidates.size(); ++k) {
      subset.col(static_cast<Eigen::Index>(k)) = points_C.col(candidates[k]);
    }
    if (static_cast<int>(candidates.size()) < config.min_inliers) {
      return keep_all(PlaneStatus::kTooFewInliers,
                      result.message + (result.message.empty() ? "" : "; ") +
                          "too few points left for another plane");
    }
    Eigen::Vector4d coefficients;
    std::vector<int> ransac_inliers;
    if (!Ransac(subset, config, &coefficients, &ransac_inliers)) {
      return keep_all(PlaneStatus::kNoModel,
                      result.message + (result.message.empty() ? "" : "; ") +
                          "RANSAC found no plane");
    }
    for (int& i : ransac_inliers) i = candidates[i];
    PlaneStatus status = PlaneStatus::kFound;
    std::string why_not;
    std::vector<int> inliers;
    std::optional<SupportingPlane> plane =
        TryPlane(points_C, viewpoint_C, candidates, ransac_inliers, config,
                 &inliers, &status, &why_not);
    result.candidate_inliers.push_back(static_cast<int>(inliers.size()));
    if (plane) {
      result.status = PlaneStatus::kFound;
      result.message.clear();
      result.plane = plane;
      result.inliers = std::move(inliers);
      result.object_indices =
          ObjectIndices(points_C, *plane, result.inliers, config);
      result.time_ms = timer.ElapsedMs();
      return result;
    }
    result.message += (result.message.empty() ? "" : "; ") + why_not;
    const bool rejected =
        status == PlaneStatus::kBehind || status == PlaneStatus::kTilted;
    if (!rejected || attempt + 1 >= config.max_attempts) {
      return keep_all(status, result.message);
    }
    // Try again without this plane's inliers.
    std::vector<int> rest;
    std::set_difference(candidates.begin(), candidates.end(), inliers.begin(),
                        inliers.end(), std::back_inserter(rest));
    candidates = std::move(rest);
  }
}

namespace internal {

void SetPlaneFootprint(const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
                       const std::vector<int>& inliers,
                       const Eigen::Vector3d& centroid_C,
                       SupportingPlane* plane) {
  const Eigen::Vector3d& normal = plane->normal_C;
  const Eigen::Vector3d seed = std::abs(normal.x()) < 0.9
                                   ? Eigen::Vector3d::UnitX()
                                   : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d e1 = (seed - seed.dot(normal) * normal).normalized();
  const Eigen::Vector3d e2 = normal.cross(e1);
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
  double sum_h2 = 0.0;
  for (int i : inliers) {
    const Eigen::Vector3d d = points_C.col(i) - centroid_C;
    const Eigen::Vector2d q(d.dot(e1), d.dot(e2));
    covariance += q * q.transpose();
    const double h = plane->Height(points_C.col(i));
    sum_h2 += h * h;
  }
  plane->rms_distance = std::sqrt(sum_h2 / static_cast<double>(inliers.size()));
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(covariance);
  const Eigen::Vector2d major = solver.eigenvectors().col(1);
  const Eigen::Vector3d u = (major.x() * e1 + major.y() * e2).normalized();
  const Eigen::Vector3d v = normal.cross(u);
  plane->R_CP.col(0) = u;
  plane->R_CP.col(1) = v;
  plane->R_CP.col(2) = normal;
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(HUGE_VAL);
  Eigen::Vector2d hi = Eigen::Vector2d::Constant(-HUGE_VAL);
  for (int i : inliers) {
    const Eigen::Vector3d d = points_C.col(i) - centroid_C;
    const Eigen::Vector2d q(d.dot(u), d.dot(v));
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  const Eigen::Vector2d mid = 0.5 * (lo + hi);
  plane->half_extents = 0.5 * (hi - lo);
  // The centroid_C lies on the refined plane, so the origin does too.
  plane->origin_C = centroid_C + mid.x() * u + mid.y() * v;
  plane->num_inliers = static_cast<int>(inliers.size());
}

}  // namespace internal

Obstacle<Eigen::Dynamic> PlaneEnvelope::ToObstacle(
    const std::string& name) const {
  Obstacle<Eigen::Dynamic> obstacle(std::make_unique<Superellipsoid>(
      std::vector<double>{axes[0], axes[1], axes[2]},
      std::vector<double>{powers[0], powers[1], powers[2]}));
  obstacle.SetPose(Vec<Eigen::Dynamic>(center_C), Mat<Eigen::Dynamic>(R_CO));
  obstacle.set_name(name);
  return obstacle;
}

double PlaneEnvelope::Volume() const {
  // Volume of sum_i |x_i / a_i|^(k_i) <= 1, k_i = 2 p_i:
  //   V = 2^3 prod_i a_i Gamma(1 + 1/k_i) / Gamma(1 + sum_i 1/k_i).
  double log_volume = 3.0 * std::log(2.0);
  double sum = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double inv_k = 1.0 / (2.0 * powers[i]);
    log_volume += std::log(axes[i]) + std::lgamma(1.0 + inv_k);
    sum += inv_k;
  }
  return std::exp(log_volume - std::lgamma(1.0 + sum));
}

PlaneEnvelope MakePlaneEnvelope(
    const SupportingPlane& plane,
    const Eigen::Ref<const Eigen::Matrix3Xd>& inliers_C,
    const PlaneConfig& config) {
  std::string why;
  if (!config.IsValid(&why)) {
    throw std::invalid_argument("MakePlaneEnvelope: " + why);
  }
  if (inliers_C.cols() == 0 || !inliers_C.allFinite()) {
    throw std::invalid_argument(
        "MakePlaneEnvelope: needs at least one inlier, all finite");
  }
  const PlaneEnvelopeConfig& e = config.envelope;
  const Eigen::Index m = inliers_C.cols();
  // Inliers in the plane frame.
  const Eigen::Matrix3Xd local =
      plane.R_CP.transpose() * (inliers_C.colwise() - plane.origin_C);
  const double h_max = local.row(2).maxCoeff();
  const double h_min = local.row(2).minCoeff();
  const double thickness =
      std::max(e.thickness, (h_max - h_min) + 2.0 * e.margin);
  double c = 0.5 * thickness;
  const double top = h_max + e.margin;
  const double center_height = top - c;
  const double q2 = 2.0 * e.across_power;
  const double p2 = 2.0 * e.in_plane_power;
  // Keep every inlier strictly inside across the slab (margin = 0 could put
  // the highest one on its top face).
  constexpr double kMaxAcross = 0.999;
  double t_max = 0.0;
  for (Eigen::Index i = 0; i < m; ++i) {
    t_max = std::max(t_max,
                     std::pow(std::abs(local(2, i) - center_height) / c, q2));
  }
  if (t_max > kMaxAcross) c *= std::pow(t_max / kMaxAcross, 1.0 / q2);

  const double floor_extent = config.distance_threshold;
  const double A = std::max(plane.half_extents.x(), floor_extent);
  const double B = std::max(plane.half_extents.y(), floor_extent);
  double s_pow = 0.0;  // max of s^(2p)
  for (Eigen::Index i = 0; i < m; ++i) {
    const double t = std::pow(std::abs(local(2, i) - center_height) / c, q2);
    const double in_plane = std::pow(std::abs(local(0, i)) / A, p2) +
                            std::pow(std::abs(local(1, i)) / B, p2);
    s_pow = std::max(s_pow, in_plane / (1.0 - t));
  }
  // A few ulps of slack on the exact factor against rounding.
  const double s = std::max(std::pow(s_pow, 1.0 / p2), 1e-3) * (1.0 + 1e-9);

  PlaneEnvelope envelope;
  envelope.R_CO = plane.R_CP;
  envelope.center_C = plane.origin_C + center_height * plane.normal_C;
  envelope.axes = Eigen::Vector3d(s * A + e.margin, s * B + e.margin, c);
  envelope.powers =
      Eigen::Vector3d(e.in_plane_power, e.in_plane_power, e.across_power);
  const Superellipsoid shape(
      {envelope.axes[0], envelope.axes[1], envelope.axes[2]},
      {envelope.powers[0], envelope.powers[1], envelope.powers[2]});
  Eigen::Index inside = 0;
  for (Eigen::Index i = 0; i < m; ++i) {
    const Eigen::Vector3d x =
        plane.R_CP.transpose() * (inliers_C.col(i) - envelope.center_C);
    if (shape.Gamma(x) <= 1.0) ++inside;
  }
  envelope.coverage = static_cast<double>(inside) / static_cast<double>(m);
  return envelope;
}

}  // namespace dsavoid
