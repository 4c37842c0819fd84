#include "dsavoid/sim/escape_controller.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "dsavoid/core/literal_modulation.h"

namespace dsavoid {
namespace {

// Algorithm 1, line 7, with a margin for round-off at Gamma = 1 exactly.
constexpr double kExitTolerance = 1e-9;
// An escape step shortened below this fraction is blocked.
constexpr double kBlockedFraction = 0.01;

}  // namespace

template <int D>
BoundaryPoint<D> BoundaryAt(const Obstacle<D>& obstacle, const Vec<D>& x) {
  BoundaryPoint<D> b;
  b.n.resize(x.size());
  b.gamma = obstacle.GammaAndNormal(x, &b.n);
  const double slope = b.n.norm();
  if (slope > 0.0 && std::isfinite(slope)) {
    b.n /= slope;
    b.distance = (b.gamma - 1.0) / slope;
  } else {
    b.n = obstacle.rotation().col(0);  // the reference point: any direction
    b.distance = std::numeric_limits<double>::infinity();
  }
  return b;
}

template <int D>
Vec<D> UnitNormal(const Obstacle<D>& obstacle, const Vec<D>& x) {
  return BoundaryAt(obstacle, x).n;
}

template <int D>
bool TangentDirection(const Vec<D>& n, const Vec<D>& v, Vec<D>* e) {
  const double scale = v.norm();
  if (!(scale > 0.0)) return false;
  *e = v - n.dot(v) * n;
  const double norm = e->norm();
  if (!(norm > 1e-6 * scale)) return false;
  *e /= norm;
  return true;
}

template <int D>
EscapeController<D>::EscapeController(const SimulationOptions& options, int d)
    : options_(options.escape),
      dt_(options.dt),
      direction_(Vector::Zero(d)),
      start_(Vector::Zero(d)),
      lo_(Vector::Zero(d)),
      hi_(Vector::Zero(d)) {}

template <int D>
void EscapeController<D>::Reset() {
  active_ = false;
  escapes_ = 0;
  has_direction_ = false;
  flipped_ = false;
  no_escape_before_ = 0;
  repeated_ = 0;
  starts_[0] = starts_[1] = starts_[2] = -1;
  obstacle_ = -1;
  level_ = 1.0;
}

template <int D>
bool EscapeController<D>::ShouldEnd(const Vector& x, const Vector& n,
                                    const Vector& xdot, double f_norm,
                                    double gamma_min) const {
  // Left the layer where the flow does not lead back (see the header).
  if (gamma_min > 1.0 + options_.stall_gamma &&
      !((start_ - x).dot(xdot) > 0.0)) {
    return true;
  }
  const double threshold = kExitTolerance * f_norm;
  return (direction_.dot(xdot) > threshold || n.dot(xdot) > threshold) &&
         xdot.norm() >= options_.resume_speed_ratio * f_norm;
}

template <int D>
bool EscapeController<D>::ShouldEndFollowing(const Vector& x, const Vector& n,
                                             const Vector& xdot, double f_norm,
                                             double gamma, double distance,
                                             double layer) const {
  // Left the boundary layer (in Gamma and in metres; see the header).
  if (gamma > 1.0 + options_.stall_gamma && !(distance <= layer)) return true;
  // Inside the envelope it follows (which moved over the state): line 7
  // is a test of the flow outside.
  if (gamma < 1.0) return false;
  // Turned round: back through the basin first (see the header).
  if (flipped_ && !(direction_.dot(x - start_) > 0.0)) return false;
  // The flow carries on along e, or away from the boundary, at the resume
  // speed at least (a flow nearly across e, e.g. along a second envelope
  // at a crease, does not count).
  const double resume = options_.resume_speed_ratio * f_norm;
  return std::max(direction_.dot(xdot), n.dot(xdot)) >= resume;
}

template <int D>
bool EscapeController<D>::InBox(const Vector& x) const {
  const double near = options_.alpha * options_.stall_window;
  return (x.array() >= lo_.array() - near).all() &&
         (x.array() <= hi_.array() + near).all();
}

template <int D>
void EscapeController<D>::Start(long step, const Vector& x, const Vector& n,
                                const Vector& target, const Vector* center,
                                int obstacle, double level) {
  Vector e(x.size());
  bool found = has_direction_ && TangentDirection<D>(n, direction_, &e) &&
               e.dot(direction_) > 0.5;
  if (found && !flipped_ && direction_.dot(x - start_) < options_.alpha * dt_) {
    // The last escape ran its way unblocked, yet the flow led back to
    // where it began (less than one escape step ahead): that way leads back
    // into the basin. (A blocked one has already turned round.)
    e = -e;
  }
  if (!found && center != nullptr) {
    const Vector away = x - *center;
    found = TangentDirection<D>(n, away, &e);
  }
  if (!found) {
    const Vector to_target = target - x;
    found = TangentDirection<D>(n, to_target, &e);
  }
  if (!found) {
    int pivot = 0;
    n.cwiseAbs().maxCoeff(&pivot);
    const Mat<D> E = Eq14Basis<D>(n, pivot);
    e = E.col(1);
    e /= e.norm();  // |e_1| >= |n_pivot| > 0 for a unit n
  }
  repeated_ = escapes_ > 0 && InBox(x) ? repeated_ + 1 : 0;
  lo_ = escapes_ == 0 ? x : Vector(lo_.cwiseMin(x));
  hi_ = escapes_ == 0 ? x : Vector(hi_.cwiseMax(x));
  direction_ = e;
  start_ = x;
  obstacle_ = obstacle;
  level_ = level;
  has_direction_ = true;
  flipped_ = false;
  active_ = true;
  ++escapes_;
  starts_[2] = starts_[1];
  starts_[1] = starts_[0];
  starts_[0] = step;
}

template <int D>
typename EscapeController<D>::Vector EscapeController<D>::Velocity(
    const Vector& n) {
  // Keep e tangent as n turns, never flipping it.
  Vector e(n.size());
  if (TangentDirection<D>(n, direction_, &e)) direction_ = e;
  return options_.alpha * direction_;
}

template <int D>
bool EscapeController<D>::OnClipped(double s, long step, int window) {
  if (!(s < kBlockedFraction)) return false;
  // Blocked (e.g. by a second obstacle): contour the other way, or,
  // blocked both ways, give up for one window.
  if (!flipped_) {
    direction_ = -direction_;
    flipped_ = true;
    return false;
  }
  active_ = false;
  has_direction_ = false;
  no_escape_before_ = step + 1 + window;
  return true;
}

template <int D>
bool EscapeController<D>::Cycling(const Vector& x) const {
  return repeated_ >= 2 && InBox(x);
}

template <int D>
bool EscapeController<D>::InOrbit(long step) const {
  if (!Repeating() || starts_[2] < 0) return false;
  const long period =
      std::max(starts_[0] - starts_[1], starts_[1] - starts_[2]);
  return step - starts_[0] <= period;
}

#define DSAVOID_INSTANTIATE(D)                                                \
  template BoundaryPoint<D> BoundaryAt<D>(const Obstacle<D>&, const Vec<D>&); \
  template Vec<D> UnitNormal<D>(const Obstacle<D>&, const Vec<D>&);           \
  template bool TangentDirection<D>(const Vec<D>&, const Vec<D>&, Vec<D>*);   \
  template class EscapeController<D>;
DSAVOID_INSTANTIATE(2)
DSAVOID_INSTANTIATE(3)
DSAVOID_INSTANTIATE(Eigen::Dynamic)
#undef DSAVOID_INSTANTIATE

}  // namespace dsavoid
