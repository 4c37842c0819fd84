#include "dsavoid/sim/stall_detector.h"

#include <algorithm>

namespace dsavoid {

template <int D>
StallDetector<D>::StallDetector(const SimulationOptions& options, int d)
    : escape_(options.escape),
      dt_(options.dt),
      tolerance_(options.tolerance),
      window_(static_cast<int>(options.WindowSteps())),
      past_x_(window_, Vector::Zero(d)),
      past_step_(window_, 0.0) {}

template <int D>
void StallDetector<D>::Reset() {
  head_ = 0;
  filled_ = 0;
  filled_all_ = 0;
}

template <int D>
void StallDetector<D>::ForgetDsMotion() {
  filled_ = 0;
}

template <int D>
void StallDetector<D>::Record(const Vector& from, const Vector& to) {
  past_x_[head_] = from;
  past_step_[head_] = (to - from).norm();
  head_ = (head_ + 1) % window_;
  filled_ = std::min(filled_ + 1, window_);
  filled_all_ = std::min(filled_all_ + 1, window_);
}

template <int D>
double StallDetector<D>::Path() const {
  double path = 0.0;
  for (int i = 0; i < window_; ++i) path += past_step_[i];
  return path;
}

template <int D>
bool StallDetector<D>::IsChattering(const Vector& x, bool with_escapes) const {
  if ((with_escapes ? filled_all_ : filled_) < window_) return false;
  // When full, head_ is the oldest entry: the state window_ steps ago.
  const double net = (x - past_x_[head_]).norm();
  // path == 0: blocked in place (every step clipped to nothing).
  return net <= escape_.chatter_ratio * Path();
}

template <int D>
bool StallDetector<D>::IsFrozen(const Vector& v) const {
  if (filled_all_ < window_) return false;
  const double expected = v.norm() * window_ * dt_;
  return expected > 0.0 && Path() <= escape_.chatter_ratio * expected;
}

template <int D>
bool StallDetector<D>::IsStall(const Vector& x, const Vector& f,
                               const Modulated<D>& m,
                               const Vector& target) const {
  return IsStall(x, f, m, target, !(m.gamma_min > 1.0 + escape_.stall_gamma));
}

template <int D>
bool StallDetector<D>::IsStall(const Vector& x, const Vector& f,
                               const Modulated<D>& m, const Vector& target,
                               bool near_boundary) const {
  if (m.closest < 0 || m.status == PointStatus::kInside) return false;
  if (!near_boundary) return false;
  const double f_norm = f.norm();
  if (!(f_norm > 0.0)) return false;
  if ((x - target).norm() < tolerance_) return false;
  return m.velocity.norm() <= escape_.stall_speed_ratio * f_norm ||
         IsChattering(x, false);
}

template class StallDetector<2>;
template class StallDetector<3>;
template class StallDetector<Eigen::Dynamic>;

}  // namespace dsavoid
