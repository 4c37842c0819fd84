#include "dsavoid/sim/simulator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "dsavoid/core/check.h"

namespace dsavoid {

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
void TrajectoryRecorder<D>::OnStep(const StepInfo<D>& info) {
  TrajectorySample sample;
  sample.t = info.t;
  sample.x = info.x;
  sample.v = info.velocity;
  sample.gamma_min = info.gamma_min;
  sample.escaping = info.escaping;
  samples_->push_back(std::move(sample));
}

template <int D>
void TrajectoryRecorder<D>::OnFinish(const StepInfo<D>& last) {
  OnStep(last);
  samples_->back().escaping = false;
}

namespace {

// The options, or std::invalid_argument naming the bad field.
const SimulationOptions& Validated(const SimulationOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) {
    throw std::invalid_argument("SimulationOptions: " + why);
  }
  return options;
}

// A size the mechanisms can be built with before the dimension is checked
// (the constructor body throws on a bad one).
template <int D>
int BuildDimension(const Dynamics* dynamics) {
  if (D != Eigen::Dynamic) return D;
  const int d = dynamics != nullptr ? dynamics->dimension() : 1;
  return std::clamp(d, 1, kMaxDynamicDimension);
}

}  // namespace

template <int D>
Simulator<D>::Simulator(std::unique_ptr<Dynamics> dynamics,
                        Modulator<D> modulator, SimulationOptions options)
    : dynamics_(std::move(dynamics)),
      modulator_(std::move(modulator)),
      options_(Validated(options)),
      safe_(modulator_.num_obstacles(), BuildDimension<D>(dynamics_.get())),
      rk4_(BuildDimension<D>(dynamics_.get()), options_.max_halvings),
      stall_(options_, BuildDimension<D>(dynamics_.get())),
      escape_(options_, BuildDimension<D>(dynamics_.get())) {
  DSAVOID_THROW_UNLESS(dynamics_ != nullptr);
  dimension_ = dynamics_->dimension();
  DSAVOID_THROW_UNLESS(IsSupportedDimension<D>(dimension_), dimension_, D);
  const int modulator_dimension = modulator_.dimension();
  DSAVOID_THROW_UNLESS(
      modulator_dimension == 0 || modulator_dimension == dimension_,
      modulator_dimension, dimension_);
  x_ = f_ = delta_ = Vector::Zero(dimension_);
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
  clips_ = 0;
  substeps_ = 0;
  last_unresolved_step_ = -1;
  escape_.Reset();
  stall_.Reset();
}

template <int D>
bool Simulator<D>::Reached() const {
  return (x_ - dynamics_->target()).norm() < options_.tolerance;
}

template <int D>
StepInfo<D> Simulator<D>::Probe() const {
  StepInfo<D> info;
  info.t = t_;
  info.x = x_;
  Modulated<D> m;
  info.finite = field().Evaluate(t_, x_, &f_, &m);
  if (!info.finite) {
    info.velocity = Vector::Zero(dimension_);
    info.gamma_min = modulator_.MinGamma(x_);
    return info;
  }
  info.velocity = m.velocity;
  info.gamma_min = m.gamma_min;
  info.escaping = escape_.active();
  return info;
}

template <int D>
bool Simulator<D>::SafeMove(StepInfo<D>* info, double* fraction) {
  if (!delta_.allFinite() || !(x_ + delta_).allFinite()) return false;
  *fraction = safe_.Fraction(modulator_, x_, delta_);
  info->clipped = *fraction < 1.0;
  x_ = safe_.end();  // x + s delta, or its round-off lift
  return true;
}

template <int D>
StepInfo<D> Simulator<D>::Step() {
  StepInfo<D> info;
  info.t = t_;
  info.x = x_;
  const double dt = options_.dt;
  const ModulatedField<D> modulated = field();
  Modulated<D> m;
  if (!modulated.Evaluate(t_, x_, &f_, &m)) {
    info.finite = false;
    info.velocity = Vector::Zero(dimension_);
    info.gamma_min = modulator_.MinGamma(x_);
    return info;
  }
  info.gamma_min = m.gamma_min;
  const Vector& xdot = m.velocity;

  // Algorithm 1: end a running escape (line 7), or start one on a stall.
  const bool outside_layer = m.gamma_min > 1.0 + options_.escape.stall_gamma;
  // Where an escape going on outside the layer stands on the obstacle it
  // began at (below); evaluated once for the end test and the step.
  BoundaryPoint<D> followed;
  bool have_followed = false;
  if (escape_.active()) {
    const Vector n = UnitNormal(modulator_.obstacle(m.closest), x_);
    bool end = escape_.ShouldEnd(x_, n, xdot, f_.norm(), m.gamma_min);
    if (!end && outside_layer) {
      // Going on outside the layer round the escape's obstacle: not where
      // its tangent plane no longer holds e (e along its normal, past a
      // corner sharper than one escape step).
      followed = BoundaryAt(modulator_.obstacle(escape_.obstacle()), x_);
      have_followed = true;
      delta_ = escape_.direction();  // scratch for the tangent
      end = !TangentDirection<D>(followed.n, escape_.direction(), &delta_);
    }
    if (end) {
      escape_.End();
      stall_.ForgetDsMotion();  // the chatter test looks at DS motion only
    }
  }
  if (!escape_.active() && options_.escape.enabled &&
      !escape_.Suspended(steps_) &&
      stall_.IsStall(x_, f_, m, dynamics_->target())) {
    escape_.Start(steps_, x_, UnitNormal(modulator_.obstacle(m.closest), x_),
                  dynamics_->target(), nullptr, m.closest, m.gamma_min);
    info.escape_started = true;
  }

  if (escape_.active()) {
    info.escaping = true;
    // Outside the layer: the obstacle the escape began at.
    const BoundaryPoint<D> b =
        have_followed
            ? followed
            : BoundaryAt(modulator_.obstacle(outside_layer ? escape_.obstacle()
                                                           : m.closest),
                         x_);
    delta_ = dt * escape_.Velocity(b.n);
    if (outside_layer && std::isfinite(b.distance) && b.gamma > 1.0) {
      // Left the layer and going on (EscapeController::ShouldEnd): back
      // towards the level set the escape began on, by at most one escape
      // step, so that it contours the obstacle instead of flying off along
      // the tangent of a rounded corner.
      const double to_level =
          b.distance * (b.gamma - escape_.level()) / (b.gamma - 1.0);
      delta_ -= std::min(to_level, options_.escape.alpha * dt) * b.n;
    }
    info.velocity = delta_ / dt;
    double s = 1.0;
    if (!SafeMove(&info, &s)) {
      info.finite = false;
      return info;
    }
    if (info.clipped && escape_.OnClipped(s, steps_, stall_.window())) {
      stall_.ForgetDsMotion();
    }
  } else if (options_.integrator == Integrator::kEuler) {
    info.velocity = xdot;
    delta_ = dt * xdot;  // Eq. (3)
    double s = 1.0;
    if (!SafeMove(&info, &s)) {
      info.finite = false;
      return info;
    }
  } else {
    info.velocity = xdot;
    const Rk4StepResult r = rk4_.Step(modulated, &safe_, t_, dt, m, &x_);
    info.clipped = r.clipped;
    info.substeps = r.substeps;
    info.unresolved = r.unresolved;
    if (!r.finite) {
      info.finite = false;
      return info;
    }
    substeps_ += r.substeps;
  }
  if (info.clipped) ++clips_;
  if (info.unresolved) last_unresolved_step_ = steps_;
  stall_.Record(info.x, x_);
  ++steps_;
  t_ = t0_ + steps_ * dt;  // no round-off drift over long runs
  return info;
}

template <int D>
StallReason Simulator<D>::FinalStallReason() {
  Modulated<D> m;
  field().Evaluate(t_, x_, &f_, &m);
  // At the end, escapes count in the chatter test: a trajectory that keeps
  // trying to escape from the same spot is stalled there. So is one whose
  // last escapes began where earlier ones did and that is still among
  // those spots: the flow keeps leading into the same basins.
  if (escape_.Cycling(x_)) return StallReason::kBoundary;
  // The same orbit seen mid-way: the state has left that box for the next
  // round (an escape, then the flow back), and the run ended within one
  // period of the orbit after its last start.
  if (escape_.InOrbit(steps_)) return StallReason::kBoundary;
  const bool stopped =
      stall_.IsChattering(x_, true) || stall_.IsFrozen(m.velocity);
  if (m.gamma_min <= 1.0 + options_.escape.stall_gamma) {
    if (escape_.active() || stopped ||
        stall_.IsStall(x_, f_, m, dynamics_->target())) {
      return StallReason::kBoundary;
    }
    return StallReason::kNone;
  }
  if (stopped && last_unresolved_step_ >= 0 &&
      steps_ - last_unresolved_step_ <= stall_.window()) {
    // Away from every boundary: stopped only because the finest substeps
    // still could not follow the field.
    return StallReason::kUnresolved;
  }
  return StallReason::kNone;
}

template <int D>
TrajectorySummary Simulator<D>::Run(const Vector& start,
                                    StepObserver<D>* observer) {
  Reset(start);
  TrajectorySummary summary;
  summary.start = start;
  summary.gamma_min = std::numeric_limits<double>::infinity();
  const long max_steps = options_.MaxSteps();
  bool finite = true;
  while (!Reached() && steps_ < max_steps) {
    const StepInfo<D> info = Step();
    if (!info.finite) {
      finite = false;
      break;
    }
    summary.gamma_min = std::min(summary.gamma_min, info.gamma_min);
    if (observer != nullptr) observer->OnStep(info);
  }
  // The final state (or the last finite one).
  const StepInfo<D> last = Probe();
  if (!last.finite) finite = false;
  summary.gamma_min = std::min(summary.gamma_min, last.gamma_min);
  if (observer != nullptr) observer->OnFinish(last);
  summary.final_state = x_;
  summary.time = t_;
  summary.steps = steps_;
  summary.escapes = escape_.escapes();
  summary.clips = clips_;
  summary.substeps = substeps_;
  if (!finite) {
    summary.status = TrajectoryStatus::kNonFinite;
  } else if (Reached()) {
    summary.status = TrajectoryStatus::kReached;
  } else {
    summary.stall_reason = FinalStallReason();
    summary.status = summary.stall_reason != StallReason::kNone
                         ? TrajectoryStatus::kStalled
                         : TrajectoryStatus::kRunning;
  }
  summary.reached = summary.status == TrajectoryStatus::kReached;
  summary.stalled = summary.status == TrajectoryStatus::kStalled;
  return summary;
}

template <int D>
TrajectorySummary Simulator<D>::Run(const Vector& start,
                                    std::vector<TrajectorySample>* samples) {
  samples->clear();
  TrajectoryRecorder<D> recorder(samples);
  return Run(start, &recorder);
}

template class TrajectoryRecorder<2>;
template class TrajectoryRecorder<3>;
template class TrajectoryRecorder<Eigen::Dynamic>;
template class Simulator<2>;
template class Simulator<3>;
template class Simulator<Eigen::Dynamic>;

}  // namespace dsavoid
