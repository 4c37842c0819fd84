#include "dsavoid/perception/fit_soak.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <random>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <Eigen/Geometry>

#include "dsavoid/core/polytope.h"
#include "dsavoid/core/superquadric.h"
#include "dsavoid/geometry/surface_sampling.h"
#include "dsavoid/perception/single_object.h"

namespace dsavoid {
namespace {

// Round-off allowed above Gamma = 1 for a point to count as covered.
constexpr double kCoverTolerance = 1e-9;

double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}
bool Coin(std::mt19937_64& rng, double p) {
  return std::bernoulli_distribution(p)(rng);
}

// Signed power used by the superquadric's parametric form.
double SignedPow(double c, double e) {
  return std::copysign(std::pow(std::abs(c), e), c);
}

struct Cloud {
  Eigen::Matrix3Xd object;  // the object's points (noise included), in C
  int outliers = 0;         // appended after the object's points
  Eigen::Matrix3Xd all;     // object points, then the outliers
  std::string what;
  bool superquadric = false;
  bool partial = false;
  bool edge_dense = false;   // sampled denser along edges than on faces
  bool noisy = false;        // sensor noise added to the object's points
  double true_volume = 0.0;  // superquadric objects only
};

Cloud MakeCloud(std::int64_t k, const FitSoakOptions& options) {
  const auto u = static_cast<std::uint64_t>(k);
  std::seed_seq seq{static_cast<std::uint32_t>(options.seed),
                    static_cast<std::uint32_t>(options.seed >> 32),
                    static_cast<std::uint32_t>(u),
                    static_cast<std::uint32_t>(u >> 32), 0xf17u};
  std::mt19937_64 rng(seq);
  Cloud cloud;
  std::ostringstream what;
  // The object in its frame S.
  const Eigen::Vector3d axes(Uniform(rng, 0.02, 0.25), Uniform(rng, 0.02, 0.25),
                             Uniform(rng, 0.02, 0.25));
  std::unique_ptr<Shape> shape;
  bool edge_dense = false;
  cloud.superquadric = Coin(rng, 0.6);
  double e1 = 1.0, e2 = 1.0;
  if (cloud.superquadric) {
    e1 = Uniform(rng, kSuperquadricEpsMin, kSuperquadricEpsMax);
    e2 = Uniform(rng, kSuperquadricEpsMin, kSuperquadricEpsMax);
    auto sq = std::make_unique<Superquadric>(axes, e1, e2);
    cloud.true_volume = sq->Volume();
    shape = std::move(sq);
    edge_dense = Coin(rng, 0.5);
    what << "superquadric axes " << axes.transpose() << " eps " << e1 << " "
         << e2;
  } else {
    // A box cut by up to 6 random planes (sharp: the least smoothing).
    const int extra = std::uniform_int_distribution<int>(0, 6)(rng);
    Eigen::Matrix3Xd normals(3, 6 + extra);
    Eigen::VectorXd offsets(6 + extra);
    for (int i = 0; i < 3; ++i) {
      normals.col(2 * i) = Eigen::Vector3d::Unit(i);
      normals.col(2 * i + 1) = -Eigen::Vector3d::Unit(i);
      offsets(2 * i) = axes[i] * Uniform(rng, 0.5, 1.0);
      offsets(2 * i + 1) = axes[i] * Uniform(rng, 0.5, 1.0);
    }
    for (int j = 6; j < 6 + extra; ++j) {
      normals.col(j) = RandomUnitVector(&rng);
      offsets(j) = axes.minCoeff() * Uniform(rng, 0.4, 1.0);
    }
    shape = std::make_unique<Polytope>(normals, offsets, kMinPolytopeSmoothing);
    what << "polytope of " << 6 + extra << " planes, half sizes "
         << axes.transpose();
  }
  // Surface samples in S.
  Eigen::Matrix3Xd points_S(3, options.points);
  Eigen::Matrix3Xd normals_S(3, options.points);
  if (edge_dense) {
    // Uniform in the parameters (eta, omega): dense along edges and corners.
    for (int i = 0; i < options.points; ++i) {
      const double eta = Uniform(rng, -M_PI / 2, M_PI / 2);
      const double omega = Uniform(rng, -M_PI, M_PI);
      const Eigen::Vector3d p(axes[0] * SignedPow(std::cos(eta), e1) *
                                  SignedPow(std::cos(omega), e2),
                              axes[1] * SignedPow(std::cos(eta), e1) *
                                  SignedPow(std::sin(omega), e2),
                              axes[2] * SignedPow(std::sin(eta), e1));
      Eigen::Vector3d dir = p.norm() > 1e-12 ? Eigen::Vector3d(p.normalized())
                                             : Eigen::Vector3d::UnitZ();
      const Eigen::Vector3d on = shape->SurfacePoint(dir);
      Eigen::Vector3d n;
      SurfaceAreaWeight(*shape, on, &n);
      points_S.col(i) = on;
      normals_S.col(i) = n;
    }
    what << ", edge-dense";
  } else {
    const SurfaceSamples s = SampleShapeSurface(
        *shape, options.points, static_cast<std::uint64_t>(rng()));
    points_S = s.points;
    normals_S = s.normals;
    what << ", area-uniform";
  }
  // Pose in C: the sensor at the origin looking along +z.
  // A uniform rotation: a normalised Gaussian quaternion (from this
  // cloud's stream; Eigen's UnitRandom would use std::rand).
  std::normal_distribution<double> gauss(0.0, 1.0);
  Eigen::Quaterniond q(gauss(rng), gauss(rng), gauss(rng), gauss(rng));
  q.normalize();
  const Eigen::Matrix3d R = q.toRotationMatrix();
  const Eigen::Vector3d center(Uniform(rng, -0.3, 0.3), Uniform(rng, -0.3, 0.3),
                               Uniform(rng, 0.6, 2.0));
  cloud.partial = Coin(rng, 0.5);
  const double sigma = std::array<double, 3>{
      0.0, 0.0005, 0.002}[std::uniform_int_distribution<int>(0, 2)(rng)];
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Eigen::Vector3d> kept;
  kept.reserve(options.points);
  for (int i = 0; i < options.points; ++i) {
    const Eigen::Vector3d p = center + R * points_S.col(i);
    const Eigen::Vector3d n = R * normals_S.col(i);
    // A convex object hides exactly its back faces.
    if (cloud.partial && n.dot(-p) <= 0.0) continue;
    kept.push_back(
        p + sigma * Eigen::Vector3d(normal(rng), normal(rng), normal(rng)));
  }
  cloud.object.resize(3, static_cast<Eigen::Index>(kept.size()));
  for (std::size_t i = 0; i < kept.size(); ++i) cloud.object.col(i) = kept[i];
  const double outlier_fraction = std::array<double, 3>{
      0.0, 0.1, 0.2}[std::uniform_int_distribution<int>(0, 2)(rng)];
  cloud.outliers =
      static_cast<int>(std::lround(outlier_fraction * kept.size()));
  cloud.all.resize(3, cloud.object.cols() + cloud.outliers);
  cloud.all.leftCols(cloud.object.cols()) = cloud.object;
  if (cloud.object.cols() > 0) {
    const Eigen::Vector3d lo = cloud.object.rowwise().minCoeff();
    const Eigen::Vector3d hi = cloud.object.rowwise().maxCoeff();
    const Eigen::Vector3d mid = 0.5 * (lo + hi), half = 0.6 * (hi - lo);
    for (int i = 0; i < cloud.outliers; ++i) {
      cloud.all.col(cloud.object.cols() + i) =
          mid + Eigen::Vector3d(Uniform(rng, -1, 1) * half[0],
                                Uniform(rng, -1, 1) * half[1],
                                Uniform(rng, -1, 1) * half[2]);
    }
  }
  what << (cloud.partial ? ", partial view" : ", full view") << ", noise "
       << sigma << " m, " << cloud.outliers << " outliers, "
       << cloud.object.cols() << " object points";
  cloud.what = what.str();
  cloud.edge_dense = edge_dense;
  cloud.noisy = sigma > 0.0;
  return cloud;
}

bool FiniteShape(const EnvelopeResult& e) {
  if (!e.center_C.allFinite() || !e.R_CE.allFinite()) return false;
  if (e.superquadric) {
    return e.superquadric->axes().allFinite() &&
           std::isfinite(e.superquadric->eps1()) &&
           std::isfinite(e.superquadric->eps2());
  }
  if (e.polytope) {
    return e.polytope->normals().allFinite() &&
           e.polytope->offsets().allFinite();
  }
  return false;
}

void Fail(FitSoakCounts* counts, std::int64_t k, const char* kind,
          std::string detail) {
  ++counts->failure_count;
  if (static_cast<int>(counts->failures.size()) < FitSoakCounts::kMaxFailures) {
    counts->failures.push_back({k, kind, std::move(detail)});
  }
}

}  // namespace

std::string FitSoakOptions::Validate() const {
  std::ostringstream out;
  if (clouds < 0) {
    out << "FitSoakOptions: clouds: must be >= 0, got " << clouds;
  } else if (points < 50 || points > 100000) {
    out << "FitSoakOptions: points: must be in [50, 100000], got " << points;
  } else if (shard_count < 1 || shard_index < 0 || shard_index >= shard_count) {
    out << "FitSoakOptions: shard: expected 0 <= index < count, got "
        << shard_index << "/" << shard_count;
  } else if (max_threads < 0) {
    out << "FitSoakOptions: max_threads: must be >= 0, got " << max_threads;
  }
  return out.str();
}

void FitSoakCounts::Add(const FitSoakCounts& o) {
  clouds += o.clouds;
  superquadric_objects += o.superquadric_objects;
  polytope_objects += o.polytope_objects;
  edge_dense += o.edge_dense;
  partial_views += o.partial_views;
  noisy += o.noisy;
  with_outliers += o.with_outliers;
  superquadric_envelopes += o.superquadric_envelopes;
  polytope_envelopes += o.polytope_envelopes;
  object_points += o.object_points;
  uncovered_points += o.uncovered_points;
  uncovered_clouds += o.uncovered_clouds;
  uncovered_superquadric_clouds += o.uncovered_superquadric_clouds;
  uncovered_polytope_clouds += o.uncovered_polytope_clouds;
  object_points_removed += o.object_points_removed;
  outliers_injected += o.outliers_injected;
  outliers_removed += o.outliers_removed;
  non_finite += o.non_finite;
  no_envelope += o.no_envelope;
  exceptions += o.exceptions;
  max_object_gamma = std::max(max_object_gamma, o.max_object_gamma);
  max_volume_ratio_true =
      std::max(max_volume_ratio_true, o.max_volume_ratio_true);
  sum_log_volume_ratio_true += o.sum_log_volume_ratio_true;
  volume_ratio_count += o.volume_ratio_count;
  fit_ms += o.fit_ms;
  failure_count += o.failure_count;
  failures.insert(failures.end(), o.failures.begin(), o.failures.end());
  std::sort(failures.begin(), failures.end(),
            [](const FitSoakFailure& a, const FitSoakFailure& b) {
              return a.cloud < b.cloud;
            });
  if (static_cast<int>(failures.size()) > kMaxFailures) {
    failures.resize(kMaxFailures);
  }
}

FitSoakCounts RunFitSoakCloud(std::int64_t k, const FitSoakOptions& options) {
  const std::string problem = options.Validate();
  if (!problem.empty()) throw std::invalid_argument(problem);
  if (k < 0) {
    throw std::invalid_argument("RunFitSoakCloud: cloud must be >= 0, got " +
                                std::to_string(k));
  }
  FitSoakCounts counts;
  ++counts.clouds;
  Cloud cloud;
  try {
    cloud = MakeCloud(k, options);
  } catch (const std::exception& e) {
    ++counts.exceptions;
    Fail(&counts, k, "exception", std::string("making the cloud: ") + e.what());
    return counts;
  }
  ++(cloud.superquadric ? counts.superquadric_objects
                        : counts.polytope_objects);
  if (cloud.edge_dense) ++counts.edge_dense;
  if (cloud.partial) ++counts.partial_views;
  if (cloud.noisy) ++counts.noisy;
  if (cloud.outliers > 0) ++counts.with_outliers;
  counts.outliers_injected += cloud.outliers;
  const Eigen::Index n_object = cloud.object.cols();
  counts.object_points += n_object;
  if (n_object == 0) return counts;  // nothing visible (cannot happen)
  SingleObjectResult result;
  try {
    SingleObjectOptions fit_options;  // the defaults of `fit --single`
    result = FitSingleObject(cloud.all, fit_options);
  } catch (const std::exception& e) {
    ++counts.exceptions;
    Fail(&counts, k, "exception", cloud.what + ": " + e.what());
    return counts;
  }
  counts.fit_ms += result.timing.total_ms;
  const EnvelopeResult& env = result.envelope;
  if (!env.superquadric && !env.polytope) {
    ++counts.no_envelope;
    Fail(&counts, k, "no_envelope", cloud.what);
    return counts;
  }
  ++(env.superquadric ? counts.superquadric_envelopes
                      : counts.polytope_envelopes);
  if (!FiniteShape(env)) {
    ++counts.non_finite;
    Fail(&counts, k, "non_finite", cloud.what);
    return counts;
  }
  for (int i : result.outliers.indices) {
    if (i < n_object) {
      ++counts.object_points_removed;
    } else {
      ++counts.outliers_removed;
    }
  }
  const Shape& shape = env.shape();
  long outside = 0;
  long outside_removed = 0;  // of those, left out as outliers
  double worst = 0.0;
  for (Eigen::Index i = 0; i < n_object; ++i) {
    const Eigen::Vector3d x_E =
        env.R_CE.transpose() * (cloud.object.col(i) - env.center_C);
    const double g = shape.Gamma(x_E);
    worst = std::max(worst, std::isfinite(g) ? g : 1e300);
    if (!(g <= 1.0 + kCoverTolerance)) {
      ++outside;
      if (result.outliers.mask[static_cast<std::size_t>(i)]) ++outside_removed;
    }
  }
  counts.max_object_gamma = worst;
  counts.uncovered_points += outside;
  if (outside > 0) {
    ++counts.uncovered_clouds;
    ++(cloud.superquadric ? counts.uncovered_superquadric_clouds
                          : counts.uncovered_polytope_clouds);
    std::ostringstream detail;
    detail << cloud.what << ": " << outside
           << " object points outside (" << outside_removed
           << " of them left out as outliers), largest Gamma " << worst
           << ", " << result.outliers.count << " left out as outliers";
    Fail(&counts, k, "not_covered", detail.str());
  }
  if (cloud.superquadric && !cloud.partial && cloud.outliers == 0 &&
      cloud.true_volume > 0 && env.volume > 0) {
    const double ratio = env.volume / cloud.true_volume;
    counts.max_volume_ratio_true = ratio;
    counts.sum_log_volume_ratio_true = std::log(ratio);
    counts.volume_ratio_count = 1;
  }
  return counts;
}

FitSoakCounts RunFitSoak(const FitSoakOptions& options) {
  const std::string problem = options.Validate();
  if (!problem.empty()) throw std::invalid_argument(problem);
  const std::int64_t first = options.shard_index;
  const std::int64_t stride = options.shard_count;
  const std::int64_t mine = first < options.clouds
                                ? (options.clouds - first + stride - 1) / stride
                                : 0;
  tbb::enumerable_thread_specific<FitSoakCounts> partial;
  auto body = [&] {
    tbb::parallel_for(std::int64_t{0}, mine, [&](std::int64_t i) {
      partial.local().Add(RunFitSoakCloud(first + i * stride, options));
    });
  };
  if (options.max_threads > 0) {
    tbb::task_arena arena(options.max_threads);
    arena.execute(body);
  } else {
    body();
  }
  FitSoakCounts total;
  for (const FitSoakCounts& c : partial) total.Add(c);
  return total;
}

}  // namespace dsavoid
