#include "dsavoid/sim/boundary_safe_step.h"

#include <algorithm>
#include <cmath>

namespace dsavoid {
namespace {

// Relative resolution of the step-length bisection.
constexpr double kBisectionResolution = 1e-12;
constexpr int kMaxBisections = 60;
// Newton steps of the round-off lift.
constexpr int kMaxLifts = 4;

}  // namespace

template <int D>
BoundarySafeStep<D>::BoundarySafeStep(int num_obstacles, int d)
    : outside_(num_obstacles, 1),
      y_(Vector::Zero(d)),
      end_(Vector::Zero(d)),
      gradient_(Vector::Zero(d)) {}

template <int D>
void BoundarySafeStep<D>::MarkOutside(const Modulator<D>& modulator,
                                      const Vector& x) {
  for (int k = 0; k < modulator.num_obstacles(); ++k) {
    outside_[k] = modulator.obstacle(k).Gamma(x) >= 1.0;
  }
}

template <int D>
bool BoundarySafeStep<D>::StaysOutside(const Modulator<D>& modulator,
                                       const Vector& y) const {
  for (int k = 0; k < modulator.num_obstacles(); ++k) {
    if (outside_[k] && modulator.obstacle(k).Gamma(y) < 1.0) return false;
  }
  return true;
}

template <int D>
double BoundarySafeStep<D>::Fraction(const Modulator<D>& modulator,
                                     const Vector& x, const Vector& delta) {
  end_ = x + delta;
  if (modulator.num_obstacles() == 0) return 1.0;
  MarkOutside(modulator, x);
  const auto ok = [&](double s) {
    y_ = x + s * delta;
    if (!StaysOutside(modulator, y_)) return false;
    y_ = x + (0.5 * s) * delta;
    return StaysOutside(modulator, y_);
  };
  if (ok(1.0)) return 1.0;
  if (LiftEnd(modulator, x, delta)) return 1.0;
  const double length = delta.norm();
  const double resolution =
      kBisectionResolution * std::max(1.0, x.cwiseAbs().maxCoeff());
  double lo = 0.0;
  double hi = 1.0;
  for (int i = 0; i < kMaxBisections && (hi - lo) * length > resolution; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (ok(mid)) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  end_ = x + lo * delta;
  return lo;
}

template <int D>
bool BoundarySafeStep<D>::LiftEnd(const Modulator<D>& modulator,
                                  const Vector& x, const Vector& delta) {
  const auto near_surface = [&](const Vector& y) {
    for (int k = 0; k < modulator.num_obstacles(); ++k) {
      if (outside_[k] &&
          !(modulator.obstacle(k).Gamma(y) >= 1.0 - kSurfaceRoundOff)) {
        return false;
      }
    }
    return true;
  };
  y_ = x + 0.5 * delta;
  end_ = x + delta;
  if (!near_surface(y_) || !near_surface(end_)) return false;
  for (int lift = 0; lift < kMaxLifts; ++lift) {
    bool outside = true;
    for (int k = 0; k < modulator.num_obstacles(); ++k) {
      if (!outside_[k]) continue;
      const double gamma =
          modulator.obstacle(k).GammaAndNormal(end_, &gradient_);
      if (gamma >= 1.0) continue;
      outside = false;
      const double slope_sq = gradient_.squaredNorm();
      if (!(gamma >= 1.0 - kSurfaceRoundOff) || !(slope_sq > 0.0) ||
          !std::isfinite(slope_sq)) {
        return false;
      }
      // A Newton step to Gamma_k = 1 + kSurfaceRoundOff.
      end_ += ((1.0 + kSurfaceRoundOff - gamma) / slope_sq) * gradient_;
    }
    if (outside) return true;
  }
  return false;
}

template class BoundarySafeStep<2>;
template class BoundarySafeStep<3>;
template class BoundarySafeStep<Eigen::Dynamic>;

}  // namespace dsavoid
