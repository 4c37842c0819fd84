#include "dsavoid/sim/simulator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "dsavoid/core/check.h"
#include "dsavoid/core/literal_modulation.h"

namespace dsavoid {
namespace {

// Relative resolution of the step-length bisection.
constexpr double kBisectionResolution = 1e-12;
constexpr int kMaxBisections = 60;
// Algorithm 1, line 7, with a margin for round-off at Gamma = 1 exactly.
constexpr double kExitTolerance = 1e-9;
// Longest chatter window, in steps.
constexpr double kMaxWindow = 1e4;
// An escape step shortened below this fraction is blocked.
constexpr double kBlockedFraction = 0.01;
// RK4 stages are consistent when |sum w_i k_i| >= this * sum w_i |k_i|.
constexpr double kMinStageAgreement = 0.5;
// Largest max_halvings.
constexpr int kMaxHalvings = 20;

bool Fail(std::string* why, const std::string& message) {
  if (why != nullptr) *why = message;
  return false;
}

}  // namespace

bool EscapeOptions::IsValid(std::string* why) const {
  if (!(std::isfinite(alpha) && alpha > 0.0)) {
    return Fail(why, "escape.alpha must be finite and > 0, got " +
                         std::to_string(alpha));
  }
  if (!(stall_speed_ratio > 0.0 && stall_speed_ratio < 1.0)) {
    return Fail(why, "escape.stall_speed_ratio must be in (0, 1), got " +
                         std::to_string(stall_speed_ratio));
  }
  if (!(resume_speed_ratio >= stall_speed_ratio && resume_speed_ratio <= 1.0)) {
    return Fail(why,
                "escape.resume_speed_ratio must be in [stall_speed_ratio, 1], "
                "got " +
                    std::to_string(resume_speed_ratio));
  }
  if (!(std::isfinite(stall_window) && stall_window > 0.0)) {
    return Fail(why, "escape.stall_window must be finite and > 0, got " +
                         std::to_string(stall_window));
  }
  if (!(chatter_ratio > 0.0 && chatter_ratio < 1.0)) {
    return Fail(why, "escape.chatter_ratio must be in (0, 1), got " +
                         std::to_string(chatter_ratio));
  }
  if (!(std::isfinite(stall_gamma) && stall_gamma > 0.0)) {
    return Fail(why, "escape.stall_gamma must be finite and > 0, got " +
                         std::to_string(stall_gamma));
  }
  return true;
}

bool SimulationOptions::IsValid(std::string* why) const {
  if (!(std::isfinite(dt) && dt > 0.0)) {
    return Fail(why, "dt must be finite and > 0, got " + std::to_string(dt));
  }
  if (!(std::isfinite(duration) && duration > 0.0)) {
    return Fail(why, "duration must be finite and > 0, got " +
                         std::to_string(duration));
  }
  if (duration / dt > 1e9) {
    return Fail(why, "duration / dt must be at most 1e9 steps");
  }
  if (!(std::isfinite(tolerance) && tolerance > 0.0)) {
    return Fail(why, "tolerance must be finite and > 0, got " +
                         std::to_string(tolerance));
  }
  if (!(max_halvings >= 0 && max_halvings <= kMaxHalvings)) {
    return Fail(why, "max_halvings must be in [0, 20], got " +
                         std::to_string(max_halvings));
  }
  return escape.IsValid(why);
}

SimulationOptions ToSimulationOptions(const SimulationSpec& spec) {
  SimulationOptions options;
  options.dt = spec.dt;
  options.duration = spec.duration;
  options.integrator = spec.integrator;
  options.tolerance = spec.tolerance;
  options.max_halvings = spec.max_halvings;
  options.escape.enabled = spec.escape.enabled;
  options.escape.alpha = spec.escape.alpha;
  options.escape.stall_speed_ratio = spec.escape.stall_speed_ratio;
  options.escape.stall_gamma = spec.escape.stall_gamma;
  options.escape.resume_speed_ratio = spec.escape.resume_speed_ratio;
  options.escape.stall_window = spec.escape.stall_window;
  options.escape.chatter_ratio = spec.escape.chatter_ratio;
  return options;
}

const char* TrajectoryStatusName(TrajectoryStatus status) {
  switch (status) {
    case TrajectoryStatus::kReached:
      return "reached";
    case TrajectoryStatus::kStalled:
      return "stalled";
    case TrajectoryStatus::kRunning:
      return "running";
    case TrajectoryStatus::kNonFinite:
      return "non_finite";
  }
  return "unknown";
}

const char* StallReasonName(StallReason reason) {
  switch (reason) {
    case StallReason::kNone:
      return "none";
    case StallReason::kBoundary:
      return "boundary";
    case StallReason::kUnresolved:
      return "unresolved";
  }
  return "unknown";
}

template <int D>
Simulator<D>::Simulator(std::unique_ptr<Dynamics> dynamics,
                        Modulator<D> modulator, SimulationOptions options)
    : dynamics_(std::move(dynamics)),
      modulator_(std::move(modulator)),
      options_(options) {
  DSAVOID_THROW_UNLESS(dynamics_ != nullptr);
  std::string why;
  if (!options_.IsValid(&why)) {
    throw std::invalid_argument("SimulationOptions: " + why);
  }
  dimension_ = dynamics_->dimension();
  DSAVOID_THROW_UNLESS(IsSupportedDimension<D>(dimension_), dimension_, D);
  const int modulator_dimension = modulator_.dimension();
  DSAVOID_THROW_UNLESS(
      modulator_dimension == 0 || modulator_dimension == dimension_,
      modulator_dimension, dimension_);
  const int d = dimension_;
  x_ = f_ = k1_ = k2_ = k3_ = k4_ = y_ = delta_ = z_ = Vector::Zero(d);
  escape_direction_ = escape_start_ = Vector::Zero(d);
  escape_lo_ = escape_hi_ = Vector::Zero(d);
  outside_.assign(modulator_.num_obstacles(), 1);
  const double window_steps =
      std::ceil(options_.escape.stall_window / options_.dt - 1e-9);
  window_ = static_cast<int>(std::clamp(window_steps, 2.0, kMaxWindow));
  past_x_.assign(window_, Vector::Zero(d));
  past_step_.assign(window_, 0.0);
}

template <int D>
void Simulator<D>::Reset(const Vector& start, double t0) {
  DSAVOID_THROW_UNLESS(start.size() == dimension_, start.size(), dimension_);
  DSAVOID_THROW_UNLESS(start.allFinite());
  DSAVOID_THROW_UNLESS(std::isfinite(t0), t0);
  x_ = start;
  t0_ = t0;
  t_ = t0;
  steps_ = 0;
  escapes_ = 0;
  repeated_escapes_ = 0;
  clips_ = 0;
  substeps_ = 0;
  last_unresolved_step_ = -1;
  escaping_ = false;
  has_escape_direction_ = false;
  escape_flipped_ = false;
  no_escape_before_ = 0;
  head_ = 0;
  filled_ = 0;
  filled_all_ = 0;
}

template <int D>
bool Simulator<D>::Reached() const {
  return (x_ - dynamics_->target()).norm() < options_.tolerance;
}

template <int D>
bool Simulator<D>::Field(double t, const Vector& x, Vector* f,
                         Modulated<D>* m) const {
  dynamics_->Evaluate(t, x, *f);
  if (!f->allFinite()) return false;
  *m = modulator_.Modulate(x, *f);
  return true;
}

template <int D>
bool Simulator<D>::IsStall(const Vector& x, const Vector& f,
                           const Modulated<D>& m) const {
  if (m.closest < 0 || m.status == PointStatus::kInside) return false;
  if (m.gamma_min > 1.0 + options_.escape.stall_gamma) return false;
  const double f_norm = f.norm();
  if (!(f_norm > 0.0)) return false;
  if ((x - dynamics_->target()).norm() < options_.tolerance) return false;
  return m.velocity.norm() <= options_.escape.stall_speed_ratio * f_norm ||
         IsChattering(x, false);
}

template <int D>
bool Simulator<D>::IsChattering(const Vector& x, bool with_escapes) const {
  if ((with_escapes ? filled_all_ : filled_) < window_) return false;
  double path = 0.0;
  for (int i = 0; i < window_; ++i) path += past_step_[i];
  // When full, head_ is the oldest entry: the state window_ steps ago.
  const double net = (x - past_x_[head_]).norm();
  // path == 0: blocked in place (every step clipped to nothing).
  return net <= options_.escape.chatter_ratio * path;
}

template <int D>
bool Simulator<D>::IsFrozen(const Vector& v) const {
  if (filled_all_ < window_) return false;
  double path = 0.0;
  for (int i = 0; i < window_; ++i) path += past_step_[i];
  const double expected = v.norm() * window_ * options_.dt;
  return expected > 0.0 && path <= options_.escape.chatter_ratio * expected;
}

template <int D>
bool Simulator<D>::Rk4(double t, const Vector& y, double h, bool* consistent) {
  Modulated<D> m;
  z_ = y + (0.5 * h) * k1_;
  if (!Field(t + 0.5 * h, z_, &f_, &m)) return false;
  k2_ = m.velocity;
  z_ = y + (0.5 * h) * k2_;
  if (!Field(t + 0.5 * h, z_, &f_, &m)) return false;
  k3_ = m.velocity;
  z_ = y + h * k3_;
  if (!Field(t + h, z_, &f_, &m)) return false;
  k4_ = m.velocity;
  delta_ = (h / 6.0) * (k1_ + 2.0 * k2_ + 2.0 * k3_ + k4_);
  const double spread =
      k1_.norm() + 2.0 * k2_.norm() + 2.0 * k3_.norm() + k4_.norm();
  *consistent = !(delta_.norm() * 6.0 < kMinStageAgreement * h * spread);
  return true;
}

template <int D>
double Simulator<D>::SafeStepFraction(const Vector& y, double h, bool rk4,
                                      bool* clipped) {
  double s = SafeFraction(y, delta_);
  if (s < 1.0) {
    *clipped = true;
    if (rk4) {
      // RK4's error may point inwards where the exact flow slides along
      // the boundary, and then no fraction of the step is safe; the Euler
      // step follows the tangent there (Theorem 2) and stays outside.
      delta_ = h * k1_;
      s = SafeFraction(y, delta_);
    }
  }
  return s;
}

template <int D>
bool Simulator<D>::SplitStep(StepInfo<D>* info) {
  // Time in units of the finest substep dt / 2^max_halvings.
  const long units = 1L << options_.max_halvings;
  const double unit = options_.dt / static_cast<double>(units);
  long done = 0;
  long size = units / 2;
  Vector y = x_;  // inline storage: no allocation for D = 2, 3, <= 16
  info->unresolved = false;
  bool have_k1 = true;  // k1_ is the field at x_, from the whole step
  while (done < units) {
    size = std::min(size, units - done);
    const double t = t_ + done * unit;
    const double h = size * unit;
    Modulated<D> m;
    if (!have_k1) {
      if (!Field(t, y, &f_, &m)) return false;
      k1_ = m.velocity;
      have_k1 = true;
    }
    bool consistent = true;
    if (!Rk4(t, y, h, &consistent)) return false;
    if (!consistent && size > 1) {
      size /= 2;
      continue;
    }
    if (!consistent) info->unresolved = true;
    const double s = SafeStepFraction(y, h, true, &info->clipped);
    y += s * delta_;
    have_k1 = false;
    done += size;
    ++info->substeps;
    if (consistent && size < units / 2 && done % (2 * size) == 0) size *= 2;
  }
  x_ = y;
  return true;
}

template <int D>
typename Simulator<D>::Vector Simulator<D>::UnitNormal(int k,
                                                       const Vector& x) const {
  Vector n(dimension_);
  const Obstacle<D>& obstacle = modulator_.obstacle(k);
  obstacle.GammaAndNormal(x, &n);
  const double norm = n.norm();
  if (norm > 0.0 && std::isfinite(norm)) {
    n /= norm;
  } else {
    n = obstacle.rotation().col(0);  // the reference point: any direction
  }
  return n;
}

template <int D>
bool Simulator<D>::TangentDirection(const Vector& n, const Vector& v,
                                    Vector* e) {
  const double scale = v.norm();
  if (!(scale > 0.0)) return false;
  *e = v - n.dot(v) * n;
  const double norm = e->norm();
  if (!(norm > 1e-6 * scale)) return false;
  *e /= norm;
  return true;
}

template <int D>
void Simulator<D>::StartEscape(const Vector& x, int closest) {
  const Vector n = UnitNormal(closest, x);
  Vector e(dimension_);
  bool found = has_escape_direction_ &&
               TangentDirection(n, escape_direction_, &e) &&
               e.dot(escape_direction_) > 0.5;
  if (found && !escape_flipped_ &&
      escape_direction_.dot(x - escape_start_) <
          options_.escape.alpha * options_.dt) {
    // The last escape ran its way unblocked, yet the flow led back to
    // where it began (less than one escape step ahead): that way leads back
    // into the basin. (A blocked one has already turned round.)
    e = -e;
  }
  if (!found) {
    const Vector to_target = dynamics_->target() - x;
    found = TangentDirection(n, to_target, &e);
  }
  if (!found) {
    int pivot = 0;
    n.cwiseAbs().maxCoeff(&pivot);
    const Mat<D> E = Eq14Basis<D>(n, pivot);
    e = E.col(1);
    e /= e.norm();  // |e_1| >= |n_pivot| > 0 for a unit n
  }
  // Does this escape begin among the spots earlier ones began at (the box
  // they span, grown by alpha stall_window)?
  const double near = options_.escape.alpha * options_.escape.stall_window;
  const bool again = escapes_ > 0 &&
                     (x.array() >= escape_lo_.array() - near).all() &&
                     (x.array() <= escape_hi_.array() + near).all();
  repeated_escapes_ = again ? repeated_escapes_ + 1 : 0;
  escape_lo_ = escapes_ == 0 ? x : Vector(escape_lo_.cwiseMin(x));
  escape_hi_ = escapes_ == 0 ? x : Vector(escape_hi_.cwiseMax(x));
  escape_direction_ = e;
  escape_start_ = x;
  has_escape_direction_ = true;
  escape_flipped_ = false;
  escaping_ = true;
  ++escapes_;
}

template <int D>
void Simulator<D>::EndEscape() {
  escaping_ = false;
  filled_ = 0;  // the chatter test looks at DS-driven motion only
}

template <int D>
bool Simulator<D>::StaysOutside(const Vector& y) const {
  for (int k = 0; k < modulator_.num_obstacles(); ++k) {
    if (outside_[k] && modulator_.obstacle(k).Gamma(y) < 1.0) return false;
  }
  return true;
}

template <int D>
double Simulator<D>::SafeFraction(const Vector& x, const Vector& delta) const {
  const int K = modulator_.num_obstacles();
  if (K == 0) return 1.0;
  for (int k = 0; k < K; ++k) {
    outside_[k] = modulator_.obstacle(k).Gamma(x) >= 1.0;
  }
  const auto ok = [&](double s) {
    y_ = x + s * delta;
    if (!StaysOutside(y_)) return false;
    y_ = x + (0.5 * s) * delta;
    return StaysOutside(y_);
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

template <int D>
StepInfo<D> Simulator<D>::Probe() const {
  StepInfo<D> info;
  info.t = t_;
  info.x = x_;
  Modulated<D> m;
  info.finite = Field(t_, x_, &f_, &m);
  if (!info.finite) {
    info.velocity = Vector::Zero(dimension_);
    info.gamma_min = modulator_.MinGamma(x_);
    return info;
  }
  info.velocity = m.velocity;
  info.gamma_min = m.gamma_min;
  info.escaping = escaping_;
  return info;
}

template <int D>
StepInfo<D> Simulator<D>::Step() {
  StepInfo<D> info;
  info.t = t_;
  info.x = x_;
  const double dt = options_.dt;
  Modulated<D> m;
  if (!Field(t_, x_, &f_, &m)) {
    info.finite = false;
    info.velocity = Vector::Zero(dimension_);
    info.gamma_min = modulator_.MinGamma(x_);
    return info;
  }
  info.gamma_min = m.gamma_min;
  k1_ = m.velocity;

  const EscapeOptions& escape = options_.escape;
  if (escaping_) {
    // Algorithm 1, line 7, at the state the last escape step reached.
    const Vector n = UnitNormal(m.closest, x_);
    const double threshold = kExitTolerance * f_.norm();
    const bool left_layer = m.gamma_min > 1.0 + escape.stall_gamma;
    const bool flow_carries_on =
        (escape_direction_.dot(k1_) > threshold || n.dot(k1_) > threshold) &&
        k1_.norm() >= escape.resume_speed_ratio * f_.norm();
    if (left_layer || flow_carries_on) EndEscape();
  }
  if (!escaping_ && escape.enabled && steps_ >= no_escape_before_ &&
      IsStall(x_, f_, m)) {
    StartEscape(x_, m.closest);
    info.escape_started = true;
  }

  bool split = false;
  if (escaping_) {
    // Keep e tangent as n turns, never flipping it.
    const Vector n = UnitNormal(m.closest, x_);
    Vector e(dimension_);
    if (TangentDirection(n, escape_direction_, &e)) escape_direction_ = e;
    info.velocity = escape.alpha * escape_direction_;
    delta_ = dt * info.velocity;
    info.escaping = true;
  } else {
    info.velocity = k1_;
    if (options_.integrator == Integrator::kEuler) {
      delta_ = dt * k1_;  // Eq. (3)
    } else {
      bool consistent = true;
      if (!Rk4(t_, x_, dt, &consistent)) {
        info.finite = false;
        return info;
      }
      split = !consistent && options_.max_halvings > 0;
      info.unresolved = !consistent && !split;
    }
  }
  if (split) {
    // The stages disagree: integrate the step by finer substeps.
    if (!SplitStep(&info)) {  // x_ is kept
      info.finite = false;
      return info;
    }
    if (info.clipped) ++clips_;
    substeps_ += info.substeps;
  } else if (!delta_.allFinite() || !(x_ + delta_).allFinite()) {
    info.finite = false;
    return info;
  } else {
    const bool rk4 = !info.escaping && options_.integrator == Integrator::kRk4;
    const double s = SafeStepFraction(x_, dt, rk4, &info.clipped);
    if (info.clipped) {
      ++clips_;
      x_ += s * delta_;
      if (info.escaping && s < kBlockedFraction) {
        // Blocked (e.g. by a second obstacle): contour the other way, or,
        // blocked both ways, give up for one window.
        if (!escape_flipped_) {
          escape_direction_ = -escape_direction_;
          escape_flipped_ = true;
        } else {
          EndEscape();
          has_escape_direction_ = false;
          no_escape_before_ = steps_ + 1 + window_;
        }
      }
    } else {
      x_ += delta_;
    }
  }
  if (info.unresolved) last_unresolved_step_ = steps_;
  past_x_[head_] = info.x;
  past_step_[head_] = (x_ - info.x).norm();
  head_ = (head_ + 1) % window_;
  filled_ = std::min(filled_ + 1, window_);
  filled_all_ = std::min(filled_all_ + 1, window_);
  ++steps_;
  t_ = t0_ + steps_ * dt;  // no round-off drift over long runs
  return info;
}

template <int D>
TrajectorySummary Simulator<D>::Run(const Vector& start,
                                    std::vector<TrajectorySample>* samples) {
  Reset(start);
  TrajectorySummary summary;
  summary.start = start;
  summary.min_gamma = std::numeric_limits<double>::infinity();
  const auto record = [&](const StepInfo<D>& info) {
    summary.min_gamma = std::min(summary.min_gamma, info.gamma_min);
    if (samples != nullptr) {
      TrajectorySample sample;
      sample.t = info.t;
      sample.x = info.x;
      sample.v = info.velocity;
      sample.gamma_min = info.gamma_min;
      samples->push_back(std::move(sample));
    }
  };
  if (samples != nullptr) samples->clear();
  const long max_steps =
      static_cast<long>(std::ceil(options_.duration / options_.dt - 1e-9));
  bool finite = true;
  while (!Reached() && steps_ < max_steps) {
    const StepInfo<D> info = Step();
    if (!info.finite) {
      finite = false;
      break;
    }
    record(info);
  }
  // The final state (or the last finite one).
  StepInfo<D> last = Probe();
  if (!last.finite) finite = false;
  record(last);
  summary.final_state = x_;
  summary.time = t_;
  summary.steps = steps_;
  summary.escapes = escapes_;
  summary.clips = clips_;
  summary.substeps = substeps_;
  if (!finite) {
    summary.status = TrajectoryStatus::kNonFinite;
  } else if (Reached()) {
    summary.status = TrajectoryStatus::kReached;
  } else {
    Modulated<D> m;
    Field(t_, x_, &f_, &m);
    // At the end, escapes count in the chatter test: a trajectory that
    // keeps trying to escape from the same spot is stalled there.
    // So is one whose last escapes began where earlier ones did and that
    // is still among those spots: the flow keeps leading into the same
    // basins.
    bool cycling = false;
    if (repeated_escapes_ >= 2) {
      // The final state lies in the box spanned by every escape start of
      // the run, grown by alpha stall_window.
      const double near = options_.escape.alpha * options_.escape.stall_window;
      cycling = (x_.array() >= escape_lo_.array() - near).all() &&
                (x_.array() <= escape_hi_.array() + near).all();
    }
    const bool stopped = IsChattering(x_, true) || IsFrozen(m.velocity);
    if (cycling) {
      // Between the boundary spots it keeps escaping from.
      summary.stall_reason = StallReason::kBoundary;
    } else if (m.gamma_min <= 1.0 + options_.escape.stall_gamma) {
      if (escaping_ || stopped || IsStall(x_, f_, m)) {
        summary.stall_reason = StallReason::kBoundary;
      }
    } else if (stopped && last_unresolved_step_ >= 0 &&
               steps_ - last_unresolved_step_ <= window_) {
      // Away from every boundary: stopped only because the finest
      // substeps still could not follow the field.
      summary.stall_reason = StallReason::kUnresolved;
    }
    summary.status = summary.stall_reason != StallReason::kNone
                         ? TrajectoryStatus::kStalled
                         : TrajectoryStatus::kRunning;
  }
  summary.reached = summary.status == TrajectoryStatus::kReached;
  summary.stalled = summary.status == TrajectoryStatus::kStalled;
  return summary;
}

template class Simulator<2>;
template class Simulator<3>;
template class Simulator<Eigen::Dynamic>;

}  // namespace dsavoid
