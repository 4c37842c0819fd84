#include "dsavoid/plot/slice.h"

#include <algorithm>
#include <cmath>
#include <list>
#include <utility>

#include "dsavoid/core/check.h"

namespace dsavoid {
namespace plot {

bool SliceView::IsValid(std::string* why) const {
  const auto fail = [why](const std::string& message) {
    if (why != nullptr) *why = message;
    return false;
  };
  const int d = dimension();
  if (d < 2) return fail("slice point must have >= 2 components");
  if (axis_x < 0 || axis_x >= d || axis_y < 0 || axis_y >= d) {
    return fail("axes " + std::to_string(axis_x + 1) + "," +
                std::to_string(axis_y + 1) + " out of range 1.." +
                std::to_string(d));
  }
  if (axis_x == axis_y) {
    return fail("the two plotted axes must differ, got " +
                std::to_string(axis_x + 1) + " twice");
  }
  if (!point.allFinite()) return fail("slice point must be finite");
  return true;
}

Eigen::VectorXd SliceView::Lift(const Eigen::Vector2d& p) const {
  Eigen::VectorXd x = point;
  x[axis_x] = p.x();
  x[axis_y] = p.y();
  return x;
}

Eigen::Vector2d SliceView::Project(
    const Eigen::Ref<const Eigen::VectorXd>& x) const {
  return {x[axis_x], x[axis_y]};
}

namespace {

constexpr double kTwoPi = 6.283185307179586;

// Distance along p0 + t u where g crosses 1, for g(p0) < 1.
double RayCrossing(const GammaFunction& g, const SliceView& view,
                   const Eigen::Vector2d& p0, const Eigen::Vector2d& u,
                   double scale) {
  double lo = 0.0;
  double hi = 0.01 * scale;
  int doublings = 0;
  while (g(view.Lift(p0 + hi * u)) < 1.0 && doublings < 80) {
    lo = hi;
    hi *= 2.0;
    ++doublings;
  }
  for (int i = 0; i < 60 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (g(view.Lift(p0 + mid * u)) < 1.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

std::vector<Eigen::Vector2d> SliceOutline(const GammaFunction& g,
                                          const SliceView& view,
                                          const Eigen::Vector2d& hint,
                                          const PlotRange& search,
                                          int num_points) {
  std::string why;
  if (!view.IsValid(&why)) throw std::invalid_argument("SliceOutline: " + why);
  if (!search.IsValid(&why)) {
    throw std::invalid_argument("SliceOutline: " + why);
  }
  DSAVOID_THROW_UNLESS(hint.allFinite(), hint.x(), hint.y());
  DSAVOID_THROW_UNLESS(num_points >= 8, num_points);

  // Interior point: the lowest of the hint and a grid, then pattern search.
  constexpr int kGrid = 48;
  Eigen::Vector2d best = hint;
  double best_g = g(view.Lift(hint));
  for (int i = 0; i < kGrid; ++i) {
    for (int j = 0; j < kGrid; ++j) {
      const Eigen::Vector2d p(
          search.x_min + (i + 0.5) * search.width() / kGrid,
          search.y_min + (j + 0.5) * search.height() / kGrid);
      const double value = g(view.Lift(p));
      if (value < best_g) {
        best_g = value;
        best = p;
      }
    }
  }
  const double scale = std::max(search.width(), search.height());
  double step = scale / kGrid;
  for (int iter = 0; iter < 400 && step > 1e-9 * scale; ++iter) {
    bool moved = false;
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        if (dx == 0 && dy == 0) continue;
        const Eigen::Vector2d p = best + step * Eigen::Vector2d(dx, dy);
        const double value = g(view.Lift(p));
        if (value < best_g) {
          best_g = value;
          best = p;
          moved = true;
        }
      }
    }
    if (!moved) step *= 0.5;
  }
  if (!(best_g < 1.0)) return {};

  // Rays at uniform angles, then angles halved where the outline has gaps
  // (long thin slices would otherwise lose their ends).
  struct Sample {
    double angle;
    Eigen::Vector2d point;
  };
  const auto sample = [&](double angle) {
    const Eigen::Vector2d u(std::cos(angle), std::sin(angle));
    return Sample{angle, best + RayCrossing(g, view, best, u, scale) * u};
  };
  std::list<Sample> samples;
  for (int k = 0; k < num_points; ++k) {
    samples.push_back(sample(kTwoPi * k / num_points));
  }
  const double max_gap = scale / 400.0;
  const size_t max_samples = static_cast<size_t>(num_points) * 16;
  for (int pass = 0; pass < 12 && samples.size() < max_samples; ++pass) {
    bool refined = false;
    for (auto it = samples.begin(); it != samples.end();) {
      auto next = std::next(it);
      const bool wrap = next == samples.end();
      const Sample& b = wrap ? samples.front() : *next;
      const double gap = (b.point - it->point).norm();
      if (gap > max_gap && samples.size() < max_samples) {
        const double angle_b = wrap ? b.angle + kTwoPi : b.angle;
        samples.insert(next, sample(0.5 * (it->angle + angle_b)));
        refined = true;
      }
      it = next;
    }
    if (!refined) break;
  }
  std::vector<Eigen::Vector2d> outline;
  outline.reserve(samples.size());
  for (const Sample& s : samples) outline.push_back(s.point);
  return outline;
}

ObstacleOutline OutlineObstacle(const Obstacle<Eigen::Dynamic>& obstacle,
                                const SliceView& view, const PlotRange& search,
                                int num_points) {
  DSAVOID_THROW_UNLESS(obstacle.dimension() == view.dimension(),
                       obstacle.dimension(), view.dimension());
  const Eigen::VectorXd center = obstacle.center();
  const Eigen::MatrixXd R = obstacle.rotation();
  const Shape& shape = obstacle.shape();
  const GammaFunction body = [&](const Eigen::VectorXd& x) {
    const Eigen::VectorXd local = R.transpose() * (x - center);
    return shape.Gamma(local);
  };
  const Eigen::Vector2d hint = view.Project(center);
  ObstacleOutline out;
  out.body = SliceOutline(body, view, hint, search, num_points);
  const bool inflated = (obstacle.safety_factor().array() != 1.0).any();
  if (inflated) {
    const GammaFunction margin = [&](const Eigen::VectorXd& x) {
      return obstacle.Gamma(x);
    };
    out.margin = SliceOutline(margin, view, hint, search, num_points);
  }
  return out;
}

}  // namespace plot
}  // namespace dsavoid
