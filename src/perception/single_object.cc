#include "dsavoid/perception/single_object.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <pcl/kdtree/kdtree_flann.h>
#include <Eigen/Eigenvalues>

#include "dsavoid/core/finite_points.h"
#include "dsavoid/core/timer.h"
#include "perception/pcl_util.h"

namespace dsavoid {
namespace {

// Fit-and-classify rounds of FindObjectOutliers (at most).
constexpr int kOutlierRounds = 3;

std::string Format(double value) {
  std::ostringstream out;
  out.precision(3);
  out << value;
  return out.str();
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const std::size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  return values[mid];
}

void CheckPoints(const Eigen::Ref<const Eigen::Matrix3Xd>& points,
                 const char* function) {
  if (points.cols() == 0) {
    throw std::invalid_argument(std::string(function) + ": no points");
  }
  CheckFinitePoints(points, function);
}

// Median distance of each point to its nearest other point.
double SampleSpacing(const pcl::KdTreeFLANN<pcl::PointXYZ>& tree,
                     const pcl::PointCloud<pcl::PointXYZ>& cloud) {
  std::vector<int> index(2);
  std::vector<float> squared(2);
  std::vector<double> nearest;
  nearest.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (tree.nearestKSearch(cloud[i], 2, index, squared) == 2) {
      nearest.push_back(std::sqrt(static_cast<double>(squared[1])));
    }
  }
  return Median(std::move(nearest));
}

// DBSCAN of `points` with radius `radius` and `min_neighbours` (other
// points) for a core point: the size of each point's group (0: noise).
std::vector<int> GroupSizes(const Eigen::Matrix3Xd& points, double radius,
                            int min_neighbours) {
  const std::size_t n = static_cast<std::size_t>(points.cols());
  std::vector<int> sizes(n, 0);
  if (n == 0) return sizes;
  const pcl::PointCloud<pcl::PointXYZ>::Ptr cloud = internal::ToPcl(points);
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(cloud);
  std::vector<std::vector<int>> neighbours(n);
  std::vector<float> squared;
  for (std::size_t i = 0; i < n; ++i) {
    tree.radiusSearch((*cloud)[i], radius, neighbours[i], squared);
  }
  const auto is_core = [&](std::size_t i) {
    return static_cast<int>(neighbours[i].size()) - 1 >= min_neighbours;
  };
  std::vector<int> group(n, -1);
  std::vector<int> group_size;
  for (std::size_t seed = 0; seed < n; ++seed) {
    if (group[seed] >= 0 || !is_core(seed)) continue;
    const int g = static_cast<int>(group_size.size());
    group_size.push_back(0);
    std::vector<std::size_t> stack = {seed};
    group[seed] = g;
    while (!stack.empty()) {
      const std::size_t i = stack.back();
      stack.pop_back();
      ++group_size[g];
      if (!is_core(i)) continue;  // border points do not extend the group
      for (int j : neighbours[i]) {
        if (group[j] >= 0) continue;
        group[j] = g;
        stack.push_back(static_cast<std::size_t>(j));
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (group[i] >= 0) sizes[i] = group_size[group[i]];
  }
  return sizes;
}

// Unit normal of the plane through the `k` nearest points of cloud[i]
// (itself included; PCA: the eigenvector of the smallest eigenvalue).
Eigen::Vector3d LocalNormal(const pcl::KdTreeFLANN<pcl::PointXYZ>& tree,
                            const pcl::PointCloud<pcl::PointXYZ>& cloud, int i,
                            int k) {
  std::vector<int> index(static_cast<std::size_t>(k));
  std::vector<float> squared(static_cast<std::size_t>(k));
  const int found = tree.nearestKSearch(cloud[static_cast<std::size_t>(i)], k,
                                        index, squared);
  if (found < 3) return Eigen::Vector3d::Zero();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int j = 0; j < found; ++j) {
    mean += cloud[static_cast<std::size_t>(index[j])]
                .getVector3fMap()
                .cast<double>();
  }
  mean /= found;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (int j = 0; j < found; ++j) {
    const Eigen::Vector3d d = cloud[static_cast<std::size_t>(index[j])]
                                  .getVector3fMap()
                                  .cast<double>() -
                              mean;
    scatter += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);
  return eigen.eigenvectors().col(0);
}

// Rule 3 of ObjectOutlierOptions: clears mask[i] of every masked point
// within tau of the tangent planes of at least `support` of its
// `candidates` nearest unmasked points within `radius`, in rounds (each against
// the mask of the round before) until nothing changes. Returns the points
// cleared.
int KeepPointsOnFaces(const pcl::KdTreeFLANN<pcl::PointXYZ>& tree,
                      const pcl::PointCloud<pcl::PointXYZ>& cloud, double tau,
                      double radius, int candidates, int support,
                      std::vector<bool>* mask) {
  constexpr int kNormalPoints = 10;
  constexpr int kMaxRounds = 10;
  const std::size_t n = mask->size();
  std::vector<Eigen::Vector3d> normal(n);
  std::vector<bool> has_normal(n, false);
  std::vector<int> index(static_cast<std::size_t>(candidates + 1));
  std::vector<float> squared(static_cast<std::size_t>(candidates + 1));
  int kept = 0;
  for (int round = 0; round < kMaxRounds; ++round) {
    std::vector<std::size_t> cleared;
    for (std::size_t i = 0; i < n; ++i) {
      if (!(*mask)[i]) continue;
      const int found =
          tree.nearestKSearch(cloud[i], candidates + 1, index, squared);
      const Eigen::Vector3d p = cloud[i].getVector3fMap().cast<double>();
      int on_face = 0;
      for (int j = 0; j < found && on_face < support; ++j) {
        const auto q = static_cast<std::size_t>(index[j]);
        if (q == i || (*mask)[q]) continue;
        if (squared[static_cast<std::size_t>(j)] > radius * radius) break;
        if (!has_normal[q]) {
          normal[q] =
              LocalNormal(tree, cloud, static_cast<int>(q), kNormalPoints);
          has_normal[q] = true;
        }
        const Eigen::Vector3d x = cloud[q].getVector3fMap().cast<double>();
        if (normal[q].squaredNorm() > 0.5 &&
            std::abs(normal[q].dot(p - x)) <= tau) {
          ++on_face;
        }
      }
      if (on_face >= support) cleared.push_back(i);
    }
    if (cleared.empty()) break;
    for (std::size_t i : cleared) (*mask)[i] = false;
    kept += static_cast<int>(cleared.size());
  }
  return kept;
}

// The points of `points` whose mask entry is false (`count` of them).
Eigen::Matrix3Xd KeptPoints(const Eigen::Ref<const Eigen::Matrix3Xd>& points,
                            const std::vector<bool>& mask, int count) {
  Eigen::Matrix3Xd kept(3, count);
  for (Eigen::Index i = 0, k = 0; i < points.cols(); ++i) {
    if (!mask[static_cast<std::size_t>(i)]) kept.col(k++) = points.col(i);
  }
  return kept;
}

// Step 4 of the outlier rule (ObjectOutlierOptions): clears the mask of
// every outlier outside `envelope` whose radial distance to it (along the
// ray from the envelope's centre; at least the Euclidean distance) is at
// most `near`, and updates the indices and count. Returns the points put back.
int PutBackNearEnvelope(const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
                        const EnvelopeResult& envelope, double near,
                        ObjectOutliers* outliers) {
  if (!envelope.superquadric && !envelope.polytope) return 0;
  const Shape& shape = envelope.shape();
  std::vector<int> still;
  int back = 0;
  for (int i : outliers->indices) {
    const Eigen::Vector3d x_E =
        envelope.R_CE.transpose() * (points_C.col(i) - envelope.center_C);
    const double norm = x_E.norm();
    // Inside: costs nothing, but stays an outlier (it would still pull the
    // envelope's fit).
    bool close = false;
    if (shape.Gamma(x_E) > 1.0 && norm > 0) {
      const double surface = shape.SurfacePoint(x_E / norm).norm();
      close = norm - surface <= near;
    }
    if (close) {
      outliers->mask[static_cast<std::size_t>(i)] = false;
      ++back;
    } else {
      still.push_back(i);
    }
  }
  outliers->indices = std::move(still);
  outliers->count = static_cast<int>(outliers->indices.size());
  return back;
}

}  // namespace

ObjectOutliers FindObjectOutliers(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
    const ObjectOutlierOptions& options) {
  const Timer timer;
  std::string why;
  if (!options.IsValid(&why)) {
    throw std::invalid_argument("FindObjectOutliers: options: " + why);
  }
  CheckPoints(points_C, "FindObjectOutliers");
  const Eigen::Index n = points_C.cols();
  ObjectOutliers result;
  result.mask.assign(static_cast<std::size_t>(n), false);
  const auto finish = [&](std::string rule) {
    result.rule = std::move(rule);
    result.time_ms = timer.ElapsedMs();
    return result;
  };
  if (!options.enabled) return finish("disabled");
  if (n < options.min_points) {
    return finish("too few points: " + std::to_string(n) + " < " +
                  std::to_string(options.min_points));
  }
  const double L = ComputePrincipalAxes(points_C).box_half_extents.maxCoeff();
  internal::SilencePcl();
  const pcl::PointCloud<pcl::PointXYZ>::Ptr cloud = internal::ToPcl(points_C);
  const auto tree = std::make_shared<pcl::KdTreeFLANN<pcl::PointXYZ>>();
  tree->setInputCloud(cloud);
  const double spacing = SampleSpacing(*tree, *cloud);
  const double radius = options.link_ratio * spacing;
  result.link_radius = radius;
  // Rounds: the surface fitted to the points kept so far, the rule applied
  // to every point, until the outliers no longer change.
  Eigen::Matrix3Xd kept = points_C;
  for (int round = 0; round < kOutlierRounds; ++round) {
    const SuperquadricFitResult fit = FitSuperquadric(kept, options.fit);
    if (!fit.surface.has_value() ||
        fit.status == SuperquadricFitStatus::kFailed) {
      if (round == 0) return finish("robust fit failed: " + fit.message);
      break;
    }
    // 1. Signed radial distances to the robust surface.
    const Superquadric& surface = *fit.surface;
    Eigen::VectorXd r(n);
    std::vector<double> magnitude(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Vector3d x =
          fit.R_CS.transpose() * (points_C.col(i) - fit.center_C);
      const double phi = surface.RadialGauge(x);
      r[i] = phi > 0 ? x.norm() * (1.0 - 1.0 / phi) : -L;
      magnitude[static_cast<std::size_t>(i)] = std::abs(r[i]);
    }
    const double sigma = 1.4826 * Median(magnitude);
    const double tau =
        std::max(options.residual_ratio * sigma, options.min_residual * L);
    result.residual_threshold = tau;
    std::vector<int> off;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (std::abs(r[i]) > tau) off.push_back(static_cast<int>(i));
    }
    // 2. Isolated among the off-surface points.
    Eigen::Matrix3Xd off_points(3, static_cast<Eigen::Index>(off.size()));
    for (std::size_t k = 0; k < off.size(); ++k) {
      off_points.col(static_cast<Eigen::Index>(k)) = points_C.col(off[k]);
    }
    const std::vector<int> sizes =
        radius > 0 ? GroupSizes(off_points, radius, options.min_neighbours)
                   : std::vector<int>(off.size(), 0);
    std::vector<bool> mask(static_cast<std::size_t>(n), false);
    for (std::size_t k = 0; k < off.size(); ++k) {
      if (sizes[k] < options.min_group_points) {
        mask[static_cast<std::size_t>(off[k])] = true;
      }
    }
    // 3. Not on a face of its neighbours (a corner or edge of a polyhedral
    // object the robust superquadric does not follow).
    result.kept_on_faces =
        options.face_support > 0
            ? KeepPointsOnFaces(
                  *tree, *cloud, std::min(tau, options.residual_ratio * sigma),
                  options.face_radius_ratio * radius, options.face_candidates,
                  options.face_support, &mask)
            : 0;
    std::vector<int> indices;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (mask[static_cast<std::size_t>(i)]) {
        indices.push_back(static_cast<int>(i));
      }
    }
    const bool same = mask == result.mask;
    result.mask = std::move(mask);
    result.indices = std::move(indices);
    if (same || static_cast<Eigen::Index>(result.indices.size()) > n - 20) {
      break;
    }
    kept.resize(3, n - static_cast<Eigen::Index>(result.indices.size()));
    for (Eigen::Index i = 0, k = 0; i < n; ++i) {
      if (!result.mask[static_cast<std::size_t>(i)])
        kept.col(k++) = points_C.col(i);
    }
  }
  result.count = static_cast<int>(result.indices.size());
  return finish("off the surface by more than " +
                Format(result.residual_threshold) +
                " m and isolated (in a group of fewer than " +
                std::to_string(options.min_group_points) + " within " +
                Format(radius) + " m), and on no face of its neighbours (" +
                std::to_string(result.kept_on_faces) + " such points kept)");
}

EnvelopeOptions SingleObjectEnvelopeOptions(const SingleObjectOptions& options,
                                            ViewMode mode) {
  EnvelopeOptions envelope = options.envelope;
  envelope.partial_view.enabled = mode == ViewMode::kSingleView;
  envelope.partial_view.viewpoint_C = options.viewpoint_C;
  envelope.partial_view.mode = options.completion;
  envelope.partial_view.extend_to_support_plane = false;
  return envelope;
}

SingleObjectResult FitSingleObject(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
    const SingleObjectOptions& options) {
  const Timer timer;
  std::string why;
  if (!options.IsValid(&why)) {
    throw std::invalid_argument("FitSingleObject: options: " + why);
  }
  CheckPoints(points_C, "FitSingleObject");
  SingleObjectResult result;
  result.num_points = static_cast<int>(points_C.cols());
  result.outliers = FindObjectOutliers(points_C, options.outliers);
  result.timing.outliers_ms = result.outliers.time_ms;
  result.num_kept = result.num_points - result.outliers.count;
  Eigen::Matrix3Xd kept =
      KeptPoints(points_C, result.outliers.mask, result.num_kept);

  const Timer view_timer;
  switch (options.view) {
    case ViewModeChoice::kAuto:
      if (options.organized) {
        result.view.mode = ViewMode::kSingleView;
        result.view.reason = "organized: one depth image";
      } else {
        result.view =
            DecideViewMode(kept, options.viewpoint_C, options.view_mode);
      }
      break;
    case ViewModeChoice::kSingle:
      result.view.mode = ViewMode::kSingleView;
      result.view.reason = "forced: single view";
      break;
    case ViewModeChoice::kFull:
      result.view.mode = ViewMode::kFullView;
      result.view.reason = "forced: full view";
      break;
  }
  result.timing.view_ms = view_timer.ElapsedMs();

  const EnvelopeOptions envelope_options =
      SingleObjectEnvelopeOptions(options, result.view.mode);
  result.envelope = FitEnvelope(kept, envelope_options);
  result.timing.fit_ms = result.envelope.time_ms;
  // Step 4 of the outlier rule (single views): outliers within
  // near_envelope_ratio x tau of the envelope are put back, and the
  // envelope fitted again.
  const double near =
      result.view.mode == ViewMode::kSingleView
          ? options.near_envelope_ratio * result.outliers.residual_threshold
          : 0.0;
  for (int round = 0; round < options.near_envelope_rounds && near > 0 &&
                      result.outliers.count > 0;
       ++round) {
    const int back =
        PutBackNearEnvelope(points_C, result.envelope, near, &result.outliers);
    if (back == 0) break;
    result.outliers.kept_near_envelope += back;
    result.num_kept = result.num_points - result.outliers.count;
    kept = KeptPoints(points_C, result.outliers.mask, result.num_kept);
    result.envelope = FitEnvelope(kept, envelope_options);
    result.timing.fit_ms += result.envelope.time_ms;
  }
  if (result.outliers.kept_near_envelope > 0) {
    result.outliers.rule += ", and not within " + Format(near) +
                            " m of the envelope (" +
                            std::to_string(result.outliers.kept_near_envelope) +
                            " such points put back)";
  }
  result.timing.total_ms = timer.ElapsedMs();
  return result;
}

}  // namespace dsavoid
