#include "dsavoid/perception/recognition.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <Eigen/Dense>
#include <opencv2/core.hpp>
#include <opencv2/surface_matching.hpp>

#include "dsavoid/core/check.h"
#include "dsavoid/core/finite_points.h"
#include "dsavoid/core/timer.h"
#include "dsavoid/geometry/surface_sampling.h"
#include "dsavoid/perception/superquadric_fit.h"
#include "perception/cell_grid.h"

namespace dsavoid {
namespace {

using internal::CellGrid;

// Models need this many samples to be trained and scored.
constexpr int kMinModelPoints = 50;
// A downsampled cluster needs this many points for normals and a pose.
constexpr int kMinVoxels = 10;
// Neighbours a normal is estimated from (at least).
constexpr int kMinNormalNeighbours = 4;
// The short ICP every pose hypothesis gets before the best are refined:
// cluster points, iterations.
constexpr int kCoarsePoints = 60;
constexpr int kCoarseIterations = 6;
// ICP correspondences and surface distances look this far at least (m).
constexpr double kMinCorrespondenceRadius = 0.024;
// A model sample stands for the surface within the distance to its
// kPatchNeighbours-th nearest other sample.
constexpr int kPatchNeighbours = 6;

// The sensor's depth noise at `range`: sigma_0 + k max(0, range - z_0)^2.
double NoiseSigma(const RecognitionOptions& o, double range) {
  const double beyond = std::max(0.0, range - o.noise_reference_range);
  return o.noise_sigma + o.noise_quadratic * beyond * beyond;
}

std::vector<Eigen::Vector3f> ToFloat(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points) {
  std::vector<Eigen::Vector3f> out(static_cast<std::size_t>(points.cols()));
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    out[static_cast<std::size_t>(i)] = points.col(i).cast<float>();
  }
  return out;
}

// Principal extents (full lengths of the PCA box), decreasing.
Eigen::Vector3d SortedExtents(const Eigen::Ref<const Eigen::Matrix3Xd>& pts) {
  Eigen::Vector3d e = 2.0 * ComputePrincipalAxes(pts).box_half_extents;
  std::sort(e.data(), e.data() + 3, std::greater<double>());
  return e;
}

// The nearest of `points` (bucketed in `grid`) to q within the grid's cell
// edge h: its index, or -1. Exact, since every point within h of q lies in
// q's cell or one of its 26 neighbours.
int Nearest(const CellGrid& grid, const std::vector<Eigen::Vector3f>& points,
            const Eigen::Vector3f& q, float* squared_distance) {
  const Eigen::Vector3i c = grid.Cell(q);
  const float h2 = static_cast<float>(grid.h() * grid.h());
  float best = h2;
  int best_index = -1;
  for (int dx = -1; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dz = -1; dz <= 1; ++dz) {
        grid.ForEachIn(c + Eigen::Vector3i(dx, dy, dz), [&](int i) {
          const float d2 =
              (points[static_cast<std::size_t>(i)] - q).squaredNorm();
          if (d2 <= best) {
            best = d2;
            best_index = i;
          }
        });
      }
    }
  }
  *squared_distance = best;
  return best_index;
}

// True if some point p of the grid within its cell edge h of q (lateral
// radius) is within `normal_distance` of q along the unit normal n.
bool AnyOnTangentPlane(const CellGrid& grid,
                       const std::vector<Eigen::Vector3f>& points,
                       const Eigen::Vector3f& q, const Eigen::Vector3f& n,
                       float normal_distance) {
  const Eigen::Vector3i c = grid.Cell(q);
  const float h2 = static_cast<float>(grid.h() * grid.h());
  bool found = false;
  for (int dx = -1; dx <= 1 && !found; ++dx) {
    for (int dy = -1; dy <= 1 && !found; ++dy) {
      for (int dz = -1; dz <= 1 && !found; ++dz) {
        grid.ForEachIn(c + Eigen::Vector3i(dx, dy, dz), [&](int i) {
          const Eigen::Vector3f d = points[static_cast<std::size_t>(i)] - q;
          if (d.squaredNorm() <= h2 && std::abs(n.dot(d)) <= normal_distance) {
            found = true;
          }
        });
      }
    }
  }
  return found;
}

// `count` rotations spread evenly over SO(3): the super-Fibonacci spiral
// (Alexa 2022), deterministic.
std::vector<Eigen::Matrix3d> SpreadRotations(int count) {
  constexpr double kPhi = 1.4142135623730951;  // sqrt(2)
  constexpr double kPsi = 1.533751168755204;   // root of x^4 = x + 4
  constexpr double kTwoPi = 6.283185307179586;
  std::vector<Eigen::Matrix3d> out;
  for (int i = 0; i < count; ++i) {
    const double s = i + 0.5;
    const double r = std::sqrt(s / count);
    const double big_r = std::sqrt(1.0 - s / count);
    const double alpha = kTwoPi * s / kPhi;
    const double beta = kTwoPi * s / kPsi;
    const Eigen::Quaterniond q(r * std::sin(alpha), r * std::cos(alpha),
                               big_r * std::sin(beta), big_r * std::cos(beta));
    out.push_back(q.normalized().toRotationMatrix());
  }
  return out;
}

// Voxel centroids of `points` bucketed in `grid` (one per occupied cell),
// and, if `normals` is non-null, the normalised mean of their normals.
void VoxelCentroids(const CellGrid& grid,
                    const std::vector<Eigen::Vector3f>& points,
                    const Eigen::Matrix3Xd* normals, Eigen::Matrix3Xd* out,
                    Eigen::Matrix3Xd* out_normals) {
  out->resize(3, static_cast<Eigen::Index>(grid.occupied()));
  if (normals != nullptr) {
    out_normals->resize(3, static_cast<Eigen::Index>(grid.occupied()));
  }
  Eigen::Index k = 0;
  grid.ForEachCell(
      [&](const Eigen::Vector3i&, const int* first, const int* last) {
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        Eigen::Vector3d normal_sum = Eigen::Vector3d::Zero();
        for (const int* i = first; i != last; ++i) {
          sum += points[static_cast<std::size_t>(*i)].cast<double>();
          if (normals != nullptr) normal_sum += normals->col(*i);
        }
        out->col(k) = sum / static_cast<double>(last - first);
        if (normals != nullptr) {
          // Opposite normals in one voxel (a thin wall) cancel: keep the first.
          out_normals->col(k) = normal_sum.norm() > 1e-6
                                    ? Eigen::Vector3d(normal_sum.normalized())
                                    : normals->col(*first);
        }
        ++k;
      });
}

// Unit normals at `at` from the PCA of the points of `grid` within its cell
// edge h (the smallest principal direction), oriented so that they point
// towards `viewpoint` (for a cluster) or away from it (for a model, with
// its centroid as the viewpoint: `outward`). Points with too few
// neighbours get the direction towards (away from) the viewpoint.
Eigen::Matrix3Xd EstimateNormals(const CellGrid& grid,
                                 const std::vector<Eigen::Vector3f>& points,
                                 const Eigen::Matrix3Xd& at,
                                 const Eigen::Vector3d& viewpoint,
                                 bool outward) {
  Eigen::Matrix3Xd normals(3, at.cols());
  const double h2 = grid.h() * grid.h();
  for (Eigen::Index i = 0; i < at.cols(); ++i) {
    const Eigen::Vector3d q = at.col(i);
    const Eigen::Vector3i c = grid.Cell(q.cast<float>());
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
    int count = 0;
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          grid.ForEachIn(c + Eigen::Vector3i(dx, dy, dz), [&](int j) {
            const Eigen::Vector3d p =
                points[static_cast<std::size_t>(j)].cast<double>();
            if ((p - q).squaredNorm() > h2) return;
            sum += p;
            outer += p * p.transpose();
            ++count;
          });
        }
      }
    }
    Eigen::Vector3d towards = viewpoint - q;
    if (outward) towards = -towards;
    Eigen::Vector3d n = towards.normalized();
    if (count >= kMinNormalNeighbours) {
      const Eigen::Vector3d mean = sum / count;
      const Eigen::Matrix3d cov = outer / count - mean * mean.transpose();
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
      n = eig.eigenvectors().col(0);
      if (n.dot(towards) < 0.0) n = -n;
    }
    normals.col(i) = n;
  }
  return normals;
}

// Points and normals as the N x 6 float matrix of OpenCV's surface_matching.
cv::Mat ToPpfCloud(const Eigen::Matrix3Xd& points,
                   const Eigen::Matrix3Xd& normals) {
  cv::Mat cloud(static_cast<int>(points.cols()), 6, CV_32F);
  for (int i = 0; i < cloud.rows; ++i) {
    float* row = cloud.ptr<float>(i);
    for (int k = 0; k < 3; ++k) {
      row[k] = static_cast<float>(points(k, i));
      row[3 + k] = static_cast<float>(normals(k, i));
    }
  }
  return cloud;
}

Eigen::Isometry3d FromCv(const cv::Matx44d& m) {
  Eigen::Matrix4d e;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) e(r, c) = m(r, c);
  }
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  // Re-orthonormalise (OpenCV averages quaternions of clustered poses).
  pose.linear() = Eigen::Quaterniond(Eigen::Matrix3d(e.topLeftCorner<3, 3>()))
                      .normalized()
                      .toRotationMatrix();
  pose.translation() = e.topRightCorner<3, 1>();
  return pose;
}

// One model, prepared for recognition.
struct ModelData {
  RecognitionModel model;               // normals filled
  Eigen::Vector3d extents;              // principal extents, decreasing
  double diagonal = 0.0;                // |extents|
  double step = 0.0;                    // sampling_step_relative x diagonal
  std::vector<Eigen::Vector3f> points;  // float copy of points_O
  std::unique_ptr<CellGrid> grid;       // cell edge = correspondence radius
  double spacing = 0.0;  // mean distance of a sample to its nearest other
  // Per sample: the radius of the surface patch it stands for, the
  // distance to its kPatchNeighbours-th nearest other sample (at most the
  // grid radius): random samples leave gaps of a few spacings.
  std::vector<float> patch_radius;
  Eigen::Matrix3Xd coverage_points_O;  // voxel centroids (edge `step`)
  Eigen::Matrix3Xd coverage_normals_O;
  std::unique_ptr<cv::ppf_match_3d::PPF3DDetector> detector;
  std::unique_ptr<std::mutex> mutex;  // PPF3DDetector::match is not const
};

// The distance of x_O to the model surface: the larger of its distance to
// the tangent plane of the nearest sample and its distance to that sample
// less the sample's patch radius (the surface near a sample is the disc of
// that radius on its tangent plane); -1 if no sample is within the grid
// radius.
double SurfaceDistanceTo(const ModelData& m, const Eigen::Vector3d& x_O) {
  float d2 = 0.0f;
  const int j = Nearest(*m.grid, m.points, x_O.cast<float>(), &d2);
  if (j < 0) return -1.0;
  const double d = std::sqrt(static_cast<double>(d2));
  return std::max(
      std::abs(m.model.normals_O.col(j).dot(x_O - m.model.points_O.col(j))),
      d - static_cast<double>(m.patch_radius[static_cast<std::size_t>(j)]));
}

// The score of one alignment.
struct Score {
  Eigen::Isometry3d pose_CO = Eigen::Isometry3d::Identity();
  double fitness = 0.0;
  double inlier_fraction = 0.0;
  double coverage = 0.0;
  double rms = 0.0;
};

}  // namespace

struct Recognizer::Impl {
  RecognitionOptions options;
  std::vector<std::unique_ptr<ModelData>> models;

  std::vector<Eigen::Matrix3d> start_rotations;  // SpreadRotations

  // Point-to-plane ICP of the cluster points `source_C` onto the model,
  // from pose_CO, at most `iterations` steps; correspondences beyond
  // max(2 tau, min(grid radius, 3 rms)) are dropped after the first step.
  // Returns the refined pose.
  Eigen::Isometry3d Icp(const ModelData& m, const Eigen::Matrix3Xd& source_C,
                        Eigen::Isometry3d pose_CO, int iterations,
                        double tau) const;
  // Share of `points_C` within tau of the model surface at pose_CO, and
  // the rms of those distances.
  double InlierFraction(const ModelData& m, const Eigen::Matrix3Xd& points_C,
                        const Eigen::Isometry3d& pose_CO, double tau,
                        double* rms) const;
  Score Evaluate(const ModelData& m, const Eigen::Matrix3Xd& cluster_C,
                 const CellGrid& cluster_grid,
                 const std::vector<Eigen::Vector3f>& cluster_f,
                 const Eigen::Vector3d& viewpoint_C,
                 const Eigen::Isometry3d& pose_CO, double tau) const;
  // Distance between model a at pose a and model b at pose b: the larger
  // of the two one-way 95th percentiles of the closest-point distances
  // (each capped at the other's grid radius).
  double PlacedDistance(int a, const Eigen::Isometry3d& pose_a, int b,
                        const Eigen::Isometry3d& pose_b) const;
};

Eigen::Isometry3d Recognizer::Impl::Icp(const ModelData& m,
                                        const Eigen::Matrix3Xd& source_C,
                                        Eigen::Isometry3d pose_CO,
                                        int iterations, double tau) const {
  const double radius = m.grid->h();
  double threshold = radius;
  const double stop = 1e-5 * m.diagonal;
  for (int it = 0; it < iterations; ++it) {
    const Eigen::Isometry3d pose_OC = pose_CO.inverse();
    Eigen::Matrix<double, 6, 6> ata = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> atb = Eigen::Matrix<double, 6, 1>::Zero();
    double sum2 = 0.0;
    int used = 0;
    for (Eigen::Index i = 0; i < source_C.cols(); ++i) {
      const Eigen::Vector3d x = pose_OC * Eigen::Vector3d(source_C.col(i));
      float d2 = 0.0f;
      const int j = Nearest(*m.grid, m.points, x.cast<float>(), &d2);
      if (j < 0 || std::sqrt(d2) > threshold) continue;
      const Eigen::Vector3d n = m.model.normals_O.col(j);
      const double r = n.dot(x - m.model.points_O.col(j));
      Eigen::Matrix<double, 6, 1> a;
      a << x.cross(n), n;
      ata += a * a.transpose();
      atb -= a * r;
      sum2 += r * r;
      ++used;
    }
    if (used < 6) break;
    const Eigen::Matrix<double, 6, 1> delta = ata.ldlt().solve(atb);
    if (!delta.allFinite()) break;
    Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
    const double angle = delta.head<3>().norm();
    if (angle > 0.0) {
      step.linear() =
          Eigen::AngleAxisd(angle, delta.head<3>() / angle).toRotationMatrix();
    }
    step.translation() = delta.tail<3>();
    // x_O' = step * x_O for cluster points: pose_OC' = step * pose_OC.
    pose_CO = (step * pose_OC).inverse();
    const double rms = std::sqrt(sum2 / used);
    threshold = std::max(2.0 * tau, std::min(radius, 3.0 * rms));
    if (delta.tail<3>().norm() + angle * m.diagonal < stop) break;
  }
  return pose_CO;
}

double Recognizer::Impl::InlierFraction(const ModelData& m,
                                        const Eigen::Matrix3Xd& points_C,
                                        const Eigen::Isometry3d& pose_CO,
                                        double tau, double* rms) const {
  const Eigen::Isometry3d pose_OC = pose_CO.inverse();
  int inliers = 0;
  double sum2 = 0.0;
  for (Eigen::Index i = 0; i < points_C.cols(); ++i) {
    const double d =
        SurfaceDistanceTo(m, pose_OC * Eigen::Vector3d(points_C.col(i)));
    if (d >= 0.0 && d <= tau) {
      ++inliers;
      sum2 += d * d;
    }
  }
  if (rms != nullptr) *rms = inliers > 0 ? std::sqrt(sum2 / inliers) : 0.0;
  return points_C.cols() > 0 ? static_cast<double>(inliers) /
                                   static_cast<double>(points_C.cols())
                             : 0.0;
}

Score Recognizer::Impl::Evaluate(const ModelData& m,
                                 const Eigen::Matrix3Xd& score_C,
                                 const CellGrid& cluster_grid,
                                 const std::vector<Eigen::Vector3f>& cluster_f,
                                 const Eigen::Vector3d& viewpoint_C,
                                 const Eigen::Isometry3d& pose_CO,
                                 double tau) const {
  Score s;
  s.pose_CO = pose_CO;
  s.inlier_fraction = InlierFraction(m, score_C, pose_CO, tau, &s.rms);

  // Visible model samples: facing the viewpoint, then a z-buffer on a grid
  // perpendicular to the line of sight through the model's origin.
  const Eigen::Index nc = m.coverage_points_O.cols();
  const Eigen::Matrix3Xd p_C =
      (pose_CO.linear() * m.coverage_points_O).colwise() +
      pose_CO.translation();
  const Eigen::Matrix3Xd n_C = pose_CO.linear() * m.coverage_normals_O;
  Eigen::Vector3d e3 = pose_CO.translation() - viewpoint_C;
  const double range = e3.norm();
  if (!(range > 0.0)) return s;
  e3 /= range;
  const Eigen::Vector3d e1 = e3.unitOrthogonal();
  const Eigen::Vector3d e2 = e3.cross(e1);
  const double cell = 2.0 * m.step;
  std::vector<int> facing;
  std::vector<Eigen::Vector3d> image;  // (u, w, depth)
  for (Eigen::Index i = 0; i < nc; ++i) {
    const Eigen::Vector3d d = p_C.col(i) - viewpoint_C;
    const double length = d.norm();
    if (!(length > 0.0)) continue;
    if (-n_C.col(i).dot(d) / length <= options.coverage_min_cosine) continue;
    const double depth = d.dot(e3);
    if (!(depth > 0.0)) continue;
    facing.push_back(static_cast<int>(i));
    image.emplace_back(d.dot(e1) / depth * range, d.dot(e2) / depth * range,
                       depth);
  }
  if (facing.empty()) return s;
  Eigen::Vector2d lo(image[0].x(), image[0].y());
  Eigen::Vector2d hi = lo;
  for (const Eigen::Vector3d& q : image) {
    lo = lo.cwiseMin(q.head<2>());
    hi = hi.cwiseMax(q.head<2>());
  }
  const int cols = static_cast<int>((hi.x() - lo.x()) / cell) + 1;
  const int rows = static_cast<int>((hi.y() - lo.y()) / cell) + 1;
  std::vector<double> front(static_cast<std::size_t>(cols) * rows,
                            std::numeric_limits<double>::infinity());
  const auto bin = [&](const Eigen::Vector3d& q) {
    const int c = std::min(cols - 1, static_cast<int>((q.x() - lo.x()) / cell));
    const int r = std::min(rows - 1, static_cast<int>((q.y() - lo.y()) / cell));
    return static_cast<std::size_t>(r) * cols + c;
  };
  for (const Eigen::Vector3d& q : image) {
    double& f = front[bin(q)];
    f = std::min(f, q.z());
  }
  const double depth_tolerance = 3.0 * m.step;
  int visible = 0;
  int covered = 0;
  for (std::size_t k = 0; k < facing.size(); ++k) {
    if (image[k].z() > front[bin(image[k])] + depth_tolerance) continue;
    ++visible;
    if (AnyOnTangentPlane(
            cluster_grid, cluster_f, p_C.col(facing[k]).cast<float>(),
            n_C.col(facing[k]).cast<float>(), static_cast<float>(tau))) {
      ++covered;
    }
  }
  s.coverage = visible > 0 ? static_cast<double>(covered) / visible : 0.0;
  s.fitness = std::min(s.inlier_fraction, s.coverage);
  return s;
}

double Recognizer::Impl::PlacedDistance(int a, const Eigen::Isometry3d& pose_a,
                                        int b,
                                        const Eigen::Isometry3d& pose_b) const {
  // The 95th percentile of the distances from the samples of one to the
  // other: a part that only one surface has (a mug's handle, a tenth of
  // its area) shows, where a mean would hide it.
  const auto one_way = [&](const ModelData& from, const Eigen::Isometry3d& pf,
                           const ModelData& to, const Eigen::Isometry3d& pt) {
    const Eigen::Isometry3d to_from = pt.inverse() * pf;
    std::vector<double> d(
        static_cast<std::size_t>(from.coverage_points_O.cols()));
    for (Eigen::Index i = 0; i < from.coverage_points_O.cols(); ++i) {
      float d2 = 0.0f;
      const Eigen::Vector3d x =
          to_from * Eigen::Vector3d(from.coverage_points_O.col(i));
      const int j = Nearest(*to.grid, to.points, x.cast<float>(), &d2);
      d[static_cast<std::size_t>(i)] =
          j < 0 ? to.grid->h() : std::sqrt(static_cast<double>(d2));
    }
    if (d.empty()) return 0.0;
    const std::size_t k = (d.size() - 1) * 95 / 100;
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k),
                     d.end());
    return d[k];
  };
  const ModelData& ma = *models[static_cast<std::size_t>(a)];
  const ModelData& mb = *models[static_cast<std::size_t>(b)];
  return std::max(one_way(ma, pose_a, mb, pose_b),
                  one_way(mb, pose_b, ma, pose_a));
}

bool RecognitionOptions::IsValid(std::string* why) const {
  std::ostringstream out;
  out.precision(17);
  const auto finite = [](double v) { return std::isfinite(v); };
  if (!(finite(gate_max_size_ratio) && gate_max_size_ratio >= 1.0)) {
    out << "gate_max_size_ratio must be finite and >= 1, got "
        << gate_max_size_ratio;
  } else if (!(gate_min_extent_ratio >= 0.0 && gate_min_extent_ratio <= 1.0)) {
    out << "gate_min_extent_ratio must be in [0, 1], got "
        << gate_min_extent_ratio;
  } else if (!(finite(noise_sigma) && noise_sigma >= 0.0)) {
    out << "noise_sigma must be finite and >= 0, got " << noise_sigma;
  } else if (!(finite(noise_quadratic) && noise_quadratic >= 0.0)) {
    out << "noise_quadratic must be finite and >= 0, got " << noise_quadratic;
  } else if (!(finite(noise_reference_range) && noise_reference_range >= 0.0)) {
    out << "noise_reference_range must be finite and >= 0, got "
        << noise_reference_range;
  } else if (max_cluster_points < 100) {
    out << "max_cluster_points must be >= 100, got " << max_cluster_points;
  } else if (!(sampling_step_relative >= 0.01 &&
               sampling_step_relative <= 0.2)) {
    out << "sampling_step_relative must be in [0.01, 0.2], got "
        << sampling_step_relative;
  } else if (!(ppf_sampling_step_relative >= 0.02 &&
               ppf_sampling_step_relative <= 0.25)) {
    out << "ppf_sampling_step_relative must be in [0.02, 0.25], got "
        << ppf_sampling_step_relative;
  } else if (ppf_angles < 4) {
    out << "ppf_angles must be >= 4, got " << ppf_angles;
  } else if (!(ppf_reference_fraction > 0.0 && ppf_reference_fraction <= 1.0)) {
    out << "ppf_reference_fraction must be in (0, 1], got "
        << ppf_reference_fraction;
  } else if (!(ppf_scene_step_relative >= 0.02 &&
               ppf_scene_step_relative <= 0.25)) {
    out << "ppf_scene_step_relative must be in [0.02, 0.25], got "
        << ppf_scene_step_relative;
  } else if (pose_hypotheses < 0) {
    out << "pose_hypotheses must be >= 0, got " << pose_hypotheses;
  } else if (rotation_starts < 0 || rotation_starts > 10000) {
    out << "rotation_starts must be in [0, 10000], got " << rotation_starts;
  } else if (pose_hypotheses + rotation_starts < 1) {
    out << "pose_hypotheses + rotation_starts must be >= 1, got "
        << pose_hypotheses + rotation_starts;
  } else if (refined_hypotheses < 1) {
    out << "refined_hypotheses must be >= 1, got " << refined_hypotheses;
  } else if (icp_iterations < 1) {
    out << "icp_iterations must be >= 1, got " << icp_iterations;
  } else if (icp_max_points < 10) {
    out << "icp_max_points must be >= 10, got " << icp_max_points;
  } else if (score_max_points < 10) {
    out << "score_max_points must be >= 10, got " << score_max_points;
  } else if (!(finite(inlier_distance) && inlier_distance > 0.0)) {
    out << "inlier_distance must be finite and > 0, got " << inlier_distance;
  } else if (!(finite(inlier_sigmas) && inlier_sigmas > 0.0)) {
    out << "inlier_sigmas must be finite and > 0, got " << inlier_sigmas;
  } else if (!(finite(coverage_radius_relative) &&
               coverage_radius_relative > 0.0)) {
    out << "coverage_radius_relative must be finite and > 0, got "
        << coverage_radius_relative;
  } else if (!(coverage_min_cosine >= 0.0 && coverage_min_cosine < 1.0)) {
    out << "coverage_min_cosine must be in [0, 1), got " << coverage_min_cosine;
  } else if (!(min_fitness > 0.0 && min_fitness <= 1.0)) {
    out << "min_fitness must be in (0, 1], got " << min_fitness;
  } else if (!(finite(max_rms) && max_rms > 0.0)) {
    out << "max_rms must be finite and > 0, got " << max_rms;
  } else if (!(finite(max_rms_sigmas) && max_rms_sigmas > 0.0)) {
    out << "max_rms_sigmas must be finite and > 0, got " << max_rms_sigmas;
  } else if (!(ambiguity_margin >= 0.0 && ambiguity_margin <= 1.0)) {
    out << "ambiguity_margin must be in [0, 1], got " << ambiguity_margin;
  } else if (!(finite(same_shape_distance) && same_shape_distance > 0.0)) {
    out << "same_shape_distance must be finite and > 0, got "
        << same_shape_distance;
  } else if (min_points < 10) {
    out << "min_points must be >= 10, got " << min_points;
  } else {
    return true;
  }
  if (why != nullptr) *why = out.str();
  return false;
}

const char* ToString(RecognitionStatus status) {
  switch (status) {
    case RecognitionStatus::kRecognised:
      return "recognised";
    case RecognitionStatus::kNoCandidate:
      return "no_candidate";
    case RecognitionStatus::kBelowFitness:
      return "below_fitness";
    case RecognitionStatus::kAmbiguous:
      return "ambiguous";
    case RecognitionStatus::kTooFewPoints:
      return "too_few_points";
  }
  return "unknown";
}

Recognizer::Recognizer(std::vector<RecognitionModel> models,
                       RecognitionOptions options)
    : impl_(std::make_unique<Impl>()) {
  std::string why;
  if (!options.IsValid(&why)) {
    throw std::invalid_argument("Recognizer: options: " + why);
  }
  if (models.empty()) {
    throw std::invalid_argument("Recognizer: needs at least one model");
  }
  impl_->options = options;
  impl_->start_rotations = SpreadRotations(options.rotation_starts);
  for (std::size_t k = 0; k < models.size(); ++k) {
    RecognitionModel& model = models[k];
    const std::string where =
        "Recognizer: model " + std::to_string(k) + " '" + model.name + "': ";
    const Eigen::Index n = model.points_O.cols();
    if (n < kMinModelPoints) {
      throw std::invalid_argument(
          where + "needs >= " + std::to_string(kMinModelPoints) +
          " points, got " + std::to_string(n));
    }
    CheckFinitePoints(model.points_O, (where + "points_O").c_str());
    if (model.normals_O.cols() != 0 && model.normals_O.cols() != n) {
      throw std::invalid_argument(where + "normals_O has " +
                                  std::to_string(model.normals_O.cols()) +
                                  " columns, points_O " + std::to_string(n));
    }
    if (model.normals_O.cols() == n) {
      CheckFinitePoints(model.normals_O, (where + "normals_O").c_str());
      for (Eigen::Index i = 0; i < n; ++i) {
        const double norm = model.normals_O.col(i).norm();
        if (!(norm > 1e-9)) {
          throw std::invalid_argument(where + "normal " + std::to_string(i) +
                                      " is zero");
        }
        model.normals_O.col(i) /= norm;
      }
    }

    auto m = std::make_unique<ModelData>();
    m->extents = SortedExtents(model.points_O);
    m->diagonal = m->extents.norm();
    if (!(m->diagonal > 0.0)) {
      throw std::invalid_argument(where + "all points coincide");
    }
    m->step = options.sampling_step_relative * m->diagonal;
    m->points = ToFloat(model.points_O);
    if (model.normals_O.cols() == 0) {
      const CellGrid normal_grid(m->points, 2.0 * m->step);
      const Eigen::Vector3d centroid = model.points_O.rowwise().mean();
      model.normals_O = EstimateNormals(normal_grid, m->points, model.points_O,
                                        centroid, /*outward=*/true);
    }
    m->model = std::move(model);
    // The sample spacing first (on a grid of edge `step`), then the grid of
    // the correspondence searches: its edge is the ICP correspondence
    // radius, max(24 mm, 3 spacings, 2 step).
    m->grid = std::make_unique<CellGrid>(m->points, m->step);
    double spacing_sum = 0.0;
    int spacing_count = 0;
    for (std::size_t i = 0; i < m->points.size(); ++i) {
      float best = std::numeric_limits<float>::max();
      const Eigen::Vector3i c = m->grid->Cell(m->points[i]);
      for (int dx = -1; dx <= 1; ++dx) {
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dz = -1; dz <= 1; ++dz) {
            m->grid->ForEachIn(c + Eigen::Vector3i(dx, dy, dz), [&](int j) {
              if (static_cast<std::size_t>(j) == i) return;
              best = std::min(
                  best, (m->points[static_cast<std::size_t>(j)] - m->points[i])
                            .squaredNorm());
            });
          }
        }
      }
      if (best < std::numeric_limits<float>::max()) {
        spacing_sum += std::sqrt(static_cast<double>(best));
        ++spacing_count;
      }
    }
    m->spacing = spacing_count > 0 ? spacing_sum / spacing_count : m->step;
    m->grid = std::make_unique<CellGrid>(
        m->points,
        std::max({kMinCorrespondenceRadius, 3.0 * m->spacing, 2.0 * m->step}));
    m->patch_radius.resize(m->points.size());
    for (std::size_t i = 0; i < m->points.size(); ++i) {
      std::vector<float> d2;
      const Eigen::Vector3i c = m->grid->Cell(m->points[i]);
      for (int dx = -1; dx <= 1; ++dx) {
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dz = -1; dz <= 1; ++dz) {
            m->grid->ForEachIn(c + Eigen::Vector3i(dx, dy, dz), [&](int j) {
              if (static_cast<std::size_t>(j) == i) return;
              d2.push_back(
                  (m->points[static_cast<std::size_t>(j)] - m->points[i])
                      .squaredNorm());
            });
          }
        }
      }
      const float h = static_cast<float>(m->grid->h());
      float r = h;
      if (static_cast<int>(d2.size()) >= kPatchNeighbours) {
        std::nth_element(d2.begin(), d2.begin() + (kPatchNeighbours - 1),
                         d2.end());
        r = std::min(h, std::sqrt(d2[kPatchNeighbours - 1]));
      }
      m->patch_radius[i] = r;
    }
    const CellGrid coverage_grid(m->points, m->step);
    VoxelCentroids(coverage_grid, m->points, &m->model.normals_O,
                   &m->coverage_points_O, &m->coverage_normals_O);
    m->detector = std::make_unique<cv::ppf_match_3d::PPF3DDetector>(
        options.ppf_sampling_step_relative, options.ppf_sampling_step_relative,
        options.ppf_angles);
    m->detector->trainModel(ToPpfCloud(m->model.points_O, m->model.normals_O));
    m->mutex = std::make_unique<std::mutex>();
    impl_->models.push_back(std::move(m));
  }
}

Recognizer::~Recognizer() = default;
Recognizer::Recognizer(Recognizer&&) noexcept = default;
Recognizer& Recognizer::operator=(Recognizer&&) noexcept = default;

int Recognizer::num_models() const {
  return static_cast<int>(impl_->models.size());
}

const RecognitionModel& Recognizer::model(int i) const {
  if (i < 0 || i >= num_models()) {
    throw std::out_of_range("Recognizer::model: index " + std::to_string(i) +
                            " outside [0, " + std::to_string(num_models()) +
                            ")");
  }
  return impl_->models[static_cast<std::size_t>(i)]->model;
}

const RecognitionOptions& Recognizer::options() const { return impl_->options; }

RecognitionResult Recognizer::Recognize(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
    const Eigen::Vector3d& viewpoint_C) const {
  const Timer timer;
  CheckFinitePoints(points_C, "Recognizer::Recognize");
  if (!viewpoint_C.allFinite()) {
    std::ostringstream out;
    out << "Recognizer::Recognize: viewpoint is not finite (" << viewpoint_C.x()
        << ", " << viewpoint_C.y() << ", " << viewpoint_C.z() << ")";
    throw std::invalid_argument(out.str());
  }
  const RecognitionOptions& o = impl_->options;
  RecognitionResult result;
  const auto finish = [&](RecognitionStatus status, std::string reason) {
    result.status = status;
    result.reason = std::move(reason);
    result.time_ms = timer.ElapsedMs();
    return result;
  };
  if (points_C.cols() < o.min_points) {
    return finish(RecognitionStatus::kTooFewPoints,
                  std::to_string(points_C.cols()) + " points < min_points " +
                      std::to_string(o.min_points));
  }
  // At most max_cluster_points raw points, a fixed-stride subset.
  const auto subset = [](const Eigen::Ref<const Eigen::Matrix3Xd>& from,
                         int max_points) {
    const Eigen::Index n = from.cols();
    const Eigen::Index stride =
        std::max<Eigen::Index>(1, (n + max_points - 1) / max_points);
    Eigen::Matrix3Xd out(3, (n + stride - 1) / stride);
    for (Eigen::Index i = 0; i < out.cols(); ++i) {
      out.col(i) = from.col(i * stride);
    }
    return out;
  };
  const Eigen::Matrix3Xd raw_C = subset(points_C, o.max_cluster_points);
  const Eigen::Index n = raw_C.cols();

  // 1. Gate.
  const Eigen::Vector3d extents = SortedExtents(raw_C);
  const double diagonal = extents.norm();
  const Eigen::Vector3d centroid_C = raw_C.rowwise().mean();
  const double range = (centroid_C - viewpoint_C).norm();
  const double sigma = NoiseSigma(o, range);
  const double tau = std::max(o.inlier_distance, o.inlier_sigmas * sigma);
  result.noise_sigma = sigma;
  result.inlier_distance = tau;
  std::vector<int> candidates;
  for (int k = 0; k < num_models(); ++k) {
    const ModelData& m = *impl_->models[static_cast<std::size_t>(k)];
    if (diagonal <= o.gate_max_size_ratio * m.diagonal + 4.0 * sigma &&
        extents[0] >= o.gate_min_extent_ratio * m.extents[1]) {
      candidates.push_back(k);
    }
  }
  result.candidates = static_cast<int>(candidates.size());
  if (candidates.empty()) {
    std::ostringstream out;
    out.precision(3);
    out << "no model matches the cluster's extents (" << extents[0] << ", "
        << extents[1] << ", " << extents[2] << ") m";
    return finish(RecognitionStatus::kNoCandidate, out.str());
  }

  // 2. Downsample, normals towards the viewpoint.
  const double step = o.sampling_step_relative * diagonal;
  const std::vector<Eigen::Vector3f> cluster_f = ToFloat(raw_C);
  Eigen::Matrix3Xd down_C;
  {
    const CellGrid voxels(cluster_f, step);
    VoxelCentroids(voxels, cluster_f, nullptr, &down_C, nullptr);
  }
  if (down_C.cols() < kMinVoxels) {
    return finish(RecognitionStatus::kTooFewPoints,
                  std::to_string(down_C.cols()) + " voxels < " +
                      std::to_string(kMinVoxels));
  }
  // The PPF scene: coarser voxels, normals from the PCA of the raw points
  // within 2 step.
  cv::Mat scene;
  {
    const CellGrid voxels(cluster_f, o.ppf_scene_step_relative * diagonal);
    Eigen::Matrix3Xd coarse_C;
    VoxelCentroids(voxels, cluster_f, nullptr, &coarse_C, nullptr);
    const CellGrid neighbours(cluster_f, 2.0 * step);
    scene = ToPpfCloud(coarse_C, EstimateNormals(neighbours, cluster_f,
                                                 coarse_C, viewpoint_C, false));
  }
  // Coverage looks for raw points on a visible model sample's tangent
  // plane within a lateral radius of 1.5 point spacings (the spacing from
  // the surface area the voxels cover), at least tau.
  const double spacing = step * std::sqrt(static_cast<double>(down_C.cols()) /
                                          static_cast<double>(n));
  const double lateral = std::max(
      tau, o.coverage_radius_relative * std::max(spacing, 0.25 * step));
  const CellGrid cluster_grid(cluster_f, lateral);
  // ICP and the inlier fraction use raw points (voxel centroids are biased
  // inwards at edges), fixed-stride subsets.
  const Eigen::Matrix3Xd icp_C = subset(raw_C, o.icp_max_points);
  const Eigen::Matrix3Xd score_C = subset(raw_C, o.score_max_points);
  const Eigen::Matrix3Xd coarse_C = subset(raw_C, kCoarsePoints);
  const Eigen::Vector3d view_direction_C =
      range > 0.0 ? Eigen::Vector3d((centroid_C - viewpoint_C) / range)
                  : Eigen::Vector3d::UnitZ();

  // 3. Pose and score per candidate: PPF hypotheses, and starts at
  //    rotations spread over SO(3) (the model's facing samples' centroid on
  //    the cluster's), each given a short ICP; the best by inlier fraction
  //    are refined and scored.
  std::vector<Score> scores(candidates.size());
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    const ModelData& m =
        *impl_->models[static_cast<std::size_t>(candidates[c])];
    std::vector<cv::ppf_match_3d::Pose3DPtr> poses;
    {
      const std::lock_guard<std::mutex> lock(*m.mutex);
      m.detector->match(scene, poses, o.ppf_reference_fraction,
                        0.5 * o.ppf_scene_step_relative);
    }
    std::stable_sort(poses.begin(), poses.end(),
                     [](const cv::ppf_match_3d::Pose3DPtr& a,
                        const cv::ppf_match_3d::Pose3DPtr& b) {
                       return a->numVotes > b->numVotes;
                     });
    std::vector<Eigen::Isometry3d> starts;
    for (int h = 0;
         h < std::min<int>(o.pose_hypotheses, static_cast<int>(poses.size()));
         ++h) {
      starts.push_back(FromCv(poses[static_cast<std::size_t>(h)]->pose));
    }
    for (const Eigen::Matrix3d& r : impl_->start_rotations) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      int count = 0;
      for (Eigen::Index i = 0; i < m.coverage_points_O.cols(); ++i) {
        if ((r * m.coverage_normals_O.col(i)).dot(view_direction_C) < 0.0) {
          sum += m.coverage_points_O.col(i);
          ++count;
        }
      }
      Eigen::Isometry3d start = Eigen::Isometry3d::Identity();
      start.linear() = r;
      start.translation() =
          centroid_C - r * (count > 0 ? Eigen::Vector3d(sum / count)
                                      : Eigen::Vector3d::Zero());
      starts.push_back(start);
    }
    // Short ICP from every start, ranked by the inlier fraction.
    std::vector<std::pair<double, Eigen::Isometry3d>> ranked;
    for (const Eigen::Isometry3d& start : starts) {
      const Eigen::Isometry3d pose =
          impl_->Icp(m, coarse_C, start, kCoarseIterations, tau);
      ranked.emplace_back(
          impl_->InlierFraction(m, coarse_C, pose, 2.0 * tau, nullptr), pose);
    }
    std::stable_sort(
        ranked.begin(), ranked.end(),
        [](const auto& a, const auto& b) { return a.first > b.first; });
    const int tries =
        std::min<int>(o.refined_hypotheses, static_cast<int>(ranked.size()));
    for (int h = 0; h < tries; ++h) {
      const Eigen::Isometry3d pose =
          impl_->Icp(m, icp_C, ranked[static_cast<std::size_t>(h)].second,
                     o.icp_iterations, tau);
      const Score s = impl_->Evaluate(m, score_C, cluster_grid, cluster_f,
                                      viewpoint_C, pose, tau);
      if (h == 0 || s.fitness > scores[c].fitness) scores[c] = s;
    }
  }

  // 4. Decide.
  std::size_t best = 0;
  for (std::size_t c = 1; c < scores.size(); ++c) {
    if (scores[c].fitness > scores[best].fitness) best = c;
  }
  const double max_rms = std::min(o.max_rms, o.max_rms_sigmas * sigma);
  const auto accepted = [&](const Score& s) {
    return s.fitness >= o.min_fitness && s.rms <= max_rms;
  };
  const Score& sb = scores[best];
  result.best_model_index = candidates[best];
  result.pose_CO = sb.pose_CO;
  result.fitness = sb.fitness;
  result.inlier_fraction = sb.inlier_fraction;
  result.coverage = sb.coverage;
  result.rms = sb.rms;
  const std::string best_name =
      "'" +
      impl_->models[static_cast<std::size_t>(candidates[best])]->model.name +
      "'";
  if (!accepted(sb)) {
    std::ostringstream out;
    out.precision(3);
    out << "best model " << best_name << ": fitness " << sb.fitness
        << " (inliers " << sb.inlier_fraction << ", coverage " << sb.coverage
        << "), rms " << sb.rms << " m; needs fitness >= " << o.min_fitness
        << " and rms <= " << max_rms;
    return finish(RecognitionStatus::kBelowFitness, out.str());
  }
  for (std::size_t c = 0; c < scores.size(); ++c) {
    if (c == best || !accepted(scores[c])) continue;
    if (sb.fitness - scores[c].fitness >= o.ambiguity_margin) continue;
    const double distance = impl_->PlacedDistance(
        candidates[best], sb.pose_CO, candidates[c], scores[c].pose_CO);
    if (distance < o.same_shape_distance) continue;
    result.second_model_index = candidates[c];
    std::ostringstream out;
    out.precision(3);
    out << best_name << " (fitness " << sb.fitness << ") and '"
        << impl_->models[static_cast<std::size_t>(candidates[c])]->model.name
        << "' (fitness " << scores[c].fitness
        << ") fit about equally and differ by " << distance << " m";
    return finish(RecognitionStatus::kAmbiguous, out.str());
  }
  result.model_index = candidates[best];
  return finish(RecognitionStatus::kRecognised, "");
}

RecognitionModel MakeModelFromShape(std::string name, const Shape& shape,
                                    int num_points, std::uint64_t seed) {
  DSAVOID_THROW_UNLESS(num_points >= kMinModelPoints, num_points);
  SurfaceSamples samples = SampleShapeSurface(shape, num_points, seed);
  return RecognitionModel{std::move(name), std::move(samples.points),
                          std::move(samples.normals)};
}

RecognitionModel MakeModelFromMesh(std::string name, const Mesh& mesh,
                                   int num_points, std::uint64_t seed) {
  DSAVOID_THROW_UNLESS(num_points >= kMinModelPoints, num_points);
  SurfaceSamples samples = SampleMeshSurface(mesh, num_points, seed);
  return RecognitionModel{std::move(name), std::move(samples.points),
                          std::move(samples.normals)};
}

double SurfaceDistance(const RecognitionModel& model,
                       const Eigen::Isometry3d& pose_a_CO,
                       const Eigen::Isometry3d& pose_b_CO) {
  const Eigen::Matrix3Xd a =
      (pose_a_CO.linear() * model.points_O).colwise() + pose_a_CO.translation();
  const Eigen::Matrix3Xd b =
      (pose_b_CO.linear() * model.points_O).colwise() + pose_b_CO.translation();
  if (a.cols() == 0) return 0.0;
  double sum = 0.0;
  for (Eigen::Index i = 0; i < a.cols(); ++i) {
    sum +=
        std::sqrt((b.colwise() - a.col(i)).colwise().squaredNorm().minCoeff());
  }
  return sum / static_cast<double>(a.cols());
}

}  // namespace dsavoid
