#include "dsavoid/sim/boundary_safe_step.h"

#include <algorithm>

namespace dsavoid {
namespace {

// Relative resolution of the step-length bisection.
constexpr double kBisectionResolution = 1e-12;
constexpr int kMaxBisections = 60;

}  // namespace

template <int D>
BoundarySafeStep<D>::BoundarySafeStep(int num_obstacles, int d)
    : outside_(num_obstacles, 1), y_(Vector::Zero(d)) {}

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
  if (modulator.num_obstacles() == 0) return 1.0;
  MarkOutside(modulator, x);
  const auto ok = [&](double s) {
    y_ = x + s * delta;
    if (!StaysOutside(modulator, y_)) return false;
    y_ = x + (0.5 * s) * delta;
    return StaysOutside(modulator, y_);
  };
  if (ok(1.0)) return 1.0;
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
  return lo;
}

template class BoundarySafeStep<2>;
template class BoundarySafeStep<3>;
template class BoundarySafeStep<Eigen::Dynamic>;

}  // namespace dsavoid
