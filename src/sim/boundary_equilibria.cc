#include "dsavoid/sim/boundary_equilibria.h"

#include <cmath>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

#include "dsavoid/core/check.h"
#include "dsavoid/core/constants.h"

namespace dsavoid {
namespace {

// The boundary of one obstacle, Gamma = 1, along rays from its centre.
class Boundary {
 public:
  explicit Boundary(const Obstacle<2>& obstacle) : obstacle_(obstacle) {}

  // The boundary point in direction theta (rad) about the centre, or
  // nothing if the ray never leaves the obstacle (not star-shaped there).
  std::optional<Eigen::Vector2d> Point(double theta) const {
    const Eigen::Vector2d u(std::cos(theta), std::sin(theta));
    const Eigen::Vector2d c = obstacle_.center();
    double lo = 0.0;
    double hi = 1.0;
    int grow = 0;
    while (obstacle_.Gamma(Eigen::Vector2d(c + hi * u)) < 1.0) {
      lo = hi;
      hi *= 2.0;
      if (++grow > 200) return std::nullopt;
    }
    for (int i = 0; i < 200 && hi - lo > 1e-15 * hi; ++i) {
      const double mid = 0.5 * (lo + hi);
      (obstacle_.Gamma(Eigen::Vector2d(c + mid * u)) < 1.0 ? lo : hi) = mid;
    }
    return Eigen::Vector2d(c + hi * u);
  }

 private:
  const Obstacle<2>& obstacle_;
};

// The flow at a boundary point: tangential and normal parts of f / |f|.
struct BoundaryFlow {
  bool valid = false;
  Eigen::Vector2d x = Eigen::Vector2d::Zero();
  double tangential = 0.0;  // t^T f / |f|, t the counter-clockwise tangent
  double normal = 0.0;      // n^T f / |f|, n the outward normal
};

}  // namespace

const char* BoundaryEquilibriumKindName(BoundaryEquilibriumKind kind) {
  switch (kind) {
    case BoundaryEquilibriumKind::kMinimum:
      return "minimum";
    case BoundaryEquilibriumKind::kSaddle:
      return "saddle";
    case BoundaryEquilibriumKind::kSource:
      return "source";
  }
  return "unknown";
}

bool BoundaryEquilibriaOptions::IsValid(std::string* why) const {
  std::ostringstream problem;
  if (samples < 8) {
    problem << "samples must be >= 8, got " << samples;
  } else if (!std::isfinite(time)) {
    problem << "time must be finite, got " << time;
  } else {
    return true;
  }
  if (why != nullptr) *why = problem.str();
  return false;
}

std::vector<BoundaryEquilibrium> FindBoundaryEquilibria(
    const Dynamics& dynamics, const std::vector<Obstacle<2>>& obstacles,
    const BoundaryEquilibriaOptions& options) {
  DSAVOID_THROW_UNLESS(dynamics.dimension() == 2, dynamics.dimension());
  std::string why;
  if (!options.IsValid(&why)) {
    throw std::invalid_argument("FindBoundaryEquilibria: options: " + why);
  }
  std::vector<BoundaryEquilibrium> found;
  Eigen::VectorXd x(2);
  Eigen::VectorXd f(2);
  for (size_t k = 0; k < obstacles.size(); ++k) {
    const Obstacle<2>& obstacle = obstacles[k];
    const Boundary boundary(obstacle);
    const auto flow = [&](double theta) {
      BoundaryFlow result;
      const std::optional<Eigen::Vector2d> point = boundary.Point(theta);
      if (!point) return result;
      result.x = *point;
      Eigen::Vector2d n;
      obstacle.GammaAndNormal(*point, &n);
      x = *point;
      dynamics.Evaluate(options.time, x, f);
      const double norm_f = f.norm();
      const double norm_n = n.norm();
      if (!(norm_f > 0.0) || !std::isfinite(norm_f) || !(norm_n > 0.0)) {
        return result;
      }
      n /= norm_n;
      const Eigen::Vector2d t(-n.y(), n.x());
      result.tangential = t.dot(f) / norm_f;
      result.normal = n.dot(f) / norm_f;
      result.valid = true;
      return result;
    };
    const double step = 2.0 * kPi / options.samples;
    BoundaryFlow first = flow(0.0);
    BoundaryFlow previous = first;
    for (int i = 1; i <= options.samples; ++i) {
      const double theta = i * step;
      const BoundaryFlow current = i == options.samples ? first : flow(theta);
      const bool changes =
          previous.valid && current.valid &&
          (previous.tangential >= 0.0) != (current.tangential >= 0.0);
      if (changes) {
        // Bisection on the angle for the zero of the tangential flow.
        double lo = theta - step;
        double hi = theta;
        const bool lo_positive = previous.tangential >= 0.0;
        BoundaryFlow at = current;
        for (int j = 0; j < 60; ++j) {
          const double mid = 0.5 * (lo + hi);
          const BoundaryFlow m = flow(mid);
          if (!m.valid) break;
          at = m;
          ((m.tangential >= 0.0) == lo_positive ? lo : hi) = mid;
        }
        bool inside_other = false;
        for (size_t j = 0; j < obstacles.size(); ++j) {
          if (j != k && obstacles[j].Gamma(at.x) < 1.0) inside_other = true;
        }
        const bool leaves = at.normal >= 0.0;
        if (!inside_other && !(leaves && !obstacle.tail_effect())) {
          // + before, - after: the flow along the boundary converges.
          const bool converges = lo_positive;
          const bool attracts = !leaves;
          BoundaryEquilibrium e;
          e.x_W = at.x;
          e.obstacle = static_cast<int>(k);
          e.normal_flow = at.normal;
          e.kind = converges && attracts   ? BoundaryEquilibriumKind::kMinimum
                   : converges || attracts ? BoundaryEquilibriumKind::kSaddle
                                           : BoundaryEquilibriumKind::kSource;
          found.push_back(e);
        }
      }
      previous = current;
    }
  }
  return found;
}

}  // namespace dsavoid
