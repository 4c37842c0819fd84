#include "dsavoid/sensor/scene_cloud.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "dsavoid/geometry/surface_sampling.h"

namespace dsavoid {
namespace {

// Directions of the pilot draws that bound each obstacle and its area
// rejection weight.
constexpr int kPilotDraws = 512;
// Golden-section iterations of the occlusion test: the bracket shrinks to
// 0.618^40 ~ 4e-9 of the segment.
constexpr int kGoldenIterations = 40;
// The segment to the sensor starts this far (relative to its length) from
// the surface point, so a point never occludes itself.
constexpr double kSegmentStart = 1e-9;

Eigen::Vector3d RandomUnit(std::mt19937_64* rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Vector3d u;
  do {
    u = Eigen::Vector3d(normal(*rng), normal(*rng), normal(*rng));
  } while (u.squaredNorm() < 1e-12);
  return u.normalized();
}

// An obstacle's physical surface (no safety factor) in W.
struct Body {
  const Obstacle<3>* obstacle = nullptr;
  Eigen::Vector3d center;
  Eigen::Matrix3d R;
  double bound_radius = 0.0;  // every surface point is within this of center
  double weight_max = 0.0;    // bound of the area rejection weight

  double Gamma(const Eigen::Vector3d& x_W) const {
    const Eigen::Vector3d x_O = R.transpose() * (x_W - center);
    return obstacle->shape().Gamma(x_O);
  }
};

Body MakeBody(const Obstacle<3>& obstacle, std::mt19937_64* rng) {
  Body body;
  body.obstacle = &obstacle;
  body.center = obstacle.center();
  body.R = obstacle.rotation();
  Eigen::Vector3d normal;
  const auto visit = [&](const Eigen::Vector3d& u) {
    const Eigen::Vector3d p = obstacle.shape().SurfacePoint(u);
    body.bound_radius = std::max(body.bound_radius, p.norm());
    body.weight_max =
        std::max(body.weight_max, SurfaceAreaWeight(obstacle.shape(), p, &normal));
  };
  for (int axis = 0; axis < 3; ++axis) {
    visit(Eigen::Vector3d::Unit(axis));
    visit(-Eigen::Vector3d::Unit(axis));
  }
  for (int i = 0; i < kPilotDraws; ++i) visit(RandomUnit(rng));
  // The pilot sees most of the surface, not all of it: margins.
  body.bound_radius *= 1.25;
  body.weight_max *= 1.5;
  return body;
}

// Distance from `c` to the segment [a, b].
double SegmentDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                       const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a;
  const double t = std::clamp((c - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + t * ab - c).norm();
}

// True if the segment from p towards the viewpoint v enters `body`
// (Gamma < 1 somewhere on it). Gamma along a line is quasi-convex, so a
// golden-section search finds its minimum over the segment.
bool Occludes(const Body& body, const Eigen::Vector3d& p,
              const Eigen::Vector3d& v) {
  const Eigen::Vector3d a = p + kSegmentStart * (v - p);
  if (SegmentDistance(a, v, body.center) > body.bound_radius) return false;
  const auto at = [&](double t) { return body.Gamma(a + t * (v - a)); };
  if (at(0.0) < 1.0 || at(1.0) < 1.0) return true;
  constexpr double kInvPhi = 0.6180339887498949;
  double lo = 0.0;
  double hi = 1.0;
  double x1 = hi - kInvPhi * (hi - lo);
  double x2 = lo + kInvPhi * (hi - lo);
  double f1 = at(x1);
  double f2 = at(x2);
  for (int i = 0; i < kGoldenIterations; ++i) {
    if (f1 < 1.0 || f2 < 1.0) return true;
    if (f1 < f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - kInvPhi * (hi - lo);
      f1 = at(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + kInvPhi * (hi - lo);
      f2 = at(x2);
    }
  }
  return f1 < 1.0 || f2 < 1.0;
}

// True if any body other than `self` (-1: none) hides p from v.
bool Hidden(const std::vector<Body>& bodies, int self, const Eigen::Vector3d& p,
            const Eigen::Vector3d& v) {
  for (int j = 0; j < static_cast<int>(bodies.size()); ++j) {
    if (j != self && Occludes(bodies[j], p, v)) return true;
  }
  return false;
}

// The obstacle's name, or "obstacle<k>" (as scene files name them).
std::string SurfaceName(const Obstacle<3>& obstacle, int k) {
  return obstacle.name().empty() ? "obstacle" + std::to_string(k)
                                 : obstacle.name();
}

}  // namespace

bool SceneCloudOptions::IsValid(std::string* why) const {
  std::ostringstream problem;
  problem.precision(17);
  const auto xy = [](const Eigen::Vector2d& p) {
    std::ostringstream text;
    text.precision(17);
    text << "(" << p.x() << ", " << p.y() << ")";
    return text.str();
  };
  if (!viewpoint.allFinite()) {
    problem << "viewpoint must be finite, got (" << viewpoint.x() << ", "
            << viewpoint.y() << ", " << viewpoint.z() << ")";
  } else if (points_per_obstacle < 0) {
    problem << "points_per_obstacle must be >= 0, got " << points_per_obstacle;
  } else if (table_points < 0) {
    problem << "table_points must be >= 0, got " << table_points;
  } else if (!(std::isfinite(noise_sigma) && noise_sigma >= 0)) {
    problem << "noise_sigma must be finite and >= 0, got " << noise_sigma;
  } else if (!(std::isfinite(outlier_fraction) && outlier_fraction >= 0 &&
               outlier_fraction < 1)) {
    problem << "outlier_fraction must be in [0, 1), got " << outlier_fraction;
  } else if (max_draws_per_point < 1) {
    problem << "max_draws_per_point must be >= 1, got " << max_draws_per_point;
  } else if (table.has_value() &&
             !(table->min_xy.allFinite() && table->max_xy.allFinite() &&
               std::isfinite(table->height))) {
    problem << "table must be finite, got min_xy " << xy(table->min_xy)
            << ", max_xy " << xy(table->max_xy) << ", height " << table->height;
  } else if (table.has_value() && !(table->min_xy.x() < table->max_xy.x() &&
                                    table->min_xy.y() < table->max_xy.y())) {
    problem << "table needs min_xy < max_xy in x and y, got min_xy "
            << xy(table->min_xy) << ", max_xy " << xy(table->max_xy);
  } else {
    return true;
  }
  if (why != nullptr) *why = problem.str();
  return false;
}

SceneCloud SampleSceneCloud(const std::vector<Obstacle<3>>& obstacles,
                            const SceneCloudOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) {
    throw std::invalid_argument("SampleSceneCloud: options: " + why);
  }
  const Eigen::Vector3d& v = options.viewpoint;
  std::mt19937_64 rng(options.seed);

  std::vector<Body> bodies;
  bodies.reserve(obstacles.size());
  for (const Obstacle<3>& obstacle : obstacles) {
    bodies.push_back(MakeBody(obstacle, &rng));
    const double gamma = bodies.back().Gamma(v);
    if (!(gamma >= 1.0)) {
      std::ostringstream message;
      message << "viewpoint (" << v.x() << ", " << v.y() << ", " << v.z()
              << ") is inside obstacle '"
              << SurfaceName(obstacle, static_cast<int>(bodies.size()) - 1)
              << "' (Gamma = " << gamma << " < 1)";
      throw std::invalid_argument(message.str());
    }
  }

  SceneCloud result;
  std::vector<Eigen::Vector3d> points;
  std::vector<int> labels;
  std::uniform_real_distribution<double> unit01(0.0, 1.0);

  // Obstacle surfaces.
  for (int k = 0; k < static_cast<int>(bodies.size()); ++k) {
    const Body& body = bodies[k];
    SurfaceSampleStats stats;
    stats.name = SurfaceName(*body.obstacle, k);
    stats.requested = options.points_per_obstacle;
    const long max_draws = static_cast<long>(options.max_draws_per_point) *
                           std::max(stats.requested, 1);
    Eigen::Vector3d normal_O;
    while (stats.kept < stats.requested && stats.draws < max_draws) {
      const Eigen::Vector3d p_O =
          body.obstacle->shape().SurfacePoint(RandomUnit(&rng));
      const double w = SurfaceAreaWeight(body.obstacle->shape(), p_O, &normal_O);
      if (unit01(rng) * body.weight_max > w) continue;  // area rejection
      ++stats.draws;
      const Eigen::Vector3d p = body.center + body.R * p_O;
      if ((body.R * normal_O).dot(v - p) <= 0.0) {
        ++stats.back_facing;
        continue;
      }
      if (Hidden(bodies, k, p, v)) {
        ++stats.occluded;
        continue;
      }
      points.push_back(p);
      labels.push_back(k);
      ++stats.kept;
    }
    result.surfaces.push_back(stats);
  }

  // The table top.
  if (options.table.has_value()) {
    const TableRectangle& t = *options.table;
    SurfaceSampleStats stats;
    stats.name = "table";
    stats.requested = options.table_points;
    const long max_draws = static_cast<long>(options.max_draws_per_point) *
                           std::max(stats.requested, 1);
    std::uniform_real_distribution<double> ux(t.min_xy.x(), t.max_xy.x());
    std::uniform_real_distribution<double> uy(t.min_xy.y(), t.max_xy.y());
    while (stats.kept < stats.requested && stats.draws < max_draws) {
      ++stats.draws;
      const Eigen::Vector3d p(ux(rng), uy(rng), t.height);
      if (v.z() <= t.height) {
        ++stats.back_facing;
        continue;
      }
      if (Hidden(bodies, -1, p, v)) {
        ++stats.occluded;
        continue;
      }
      points.push_back(p);
      labels.push_back(static_cast<int>(bodies.size()));
      ++stats.kept;
    }
    result.surfaces.push_back(stats);
  }

  for (const SurfaceSampleStats& s : result.surfaces) {
    if (s.kept < s.requested && result.status == SceneCloudStatus::kOk) {
      result.status = SceneCloudStatus::kPartial;
      result.message = "'" + s.name + "': " + std::to_string(s.kept) + " of " +
                       std::to_string(s.requested) + " points visible after " +
                       std::to_string(s.draws) + " draws";
    }
  }

  // Depth noise along each viewing ray.
  if (options.noise_sigma > 0.0) {
    std::normal_distribution<double> noise(0.0, options.noise_sigma);
    for (Eigen::Vector3d& p : points) {
      const Eigen::Vector3d ray = (p - v).normalized();
      p += noise(rng) * ray;
    }
  }

  // Outliers in the bounding box of the surface points.
  const std::size_t clean = points.size();
  if (options.outlier_fraction > 0.0 && clean > 0) {
    Eigen::Vector3d lo = points[0];
    Eigen::Vector3d hi = points[0];
    for (const Eigen::Vector3d& p : points) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    result.outliers = static_cast<int>(std::lround(
        options.outlier_fraction / (1.0 - options.outlier_fraction) *
        static_cast<double>(clean)));
    for (int i = 0; i < result.outliers; ++i) {
      Eigen::Vector3d p;
      for (int a = 0; a < 3; ++a) {
        p[a] = lo[a] + unit01(rng) * (hi[a] - lo[a]);
      }
      points.push_back(p);
      labels.push_back(-1);
    }
  }

  const Eigen::Index n = static_cast<Eigen::Index>(points.size());
  result.cloud.points.resize(3, n);
  result.labels.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    result.cloud.points.col(i) = points[static_cast<std::size_t>(i)];
    result.labels[i] = labels[static_cast<std::size_t>(i)];
  }
  result.cloud.width = n;
  result.cloud.height = 1;
  result.cloud.organized = false;
  result.cloud.viewpoint_origin = v;
  result.cloud.viewpoint_orientation = Eigen::Quaterniond::Identity();
  result.cloud.stats.points_declared = n;
  result.cloud.stats.points_valid = n;
  result.cloud.stats.points_dropped_nonfinite = 0;
  return result;
}

}  // namespace dsavoid
