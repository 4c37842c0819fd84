#include "dsavoid/stream/stream_controller.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "dsavoid/core/check.h"
#include "dsavoid/sim/boundary_safe_step.h"
#include "dsavoid/sim/dynamics.h"
#include "dsavoid/sim/escape_controller.h"
#include "dsavoid/sim/make_dynamics.h"
#include "dsavoid/sim/stall_detector.h"

namespace dsavoid {

bool StreamControlOptions::IsValid(std::string* why) const {
  const auto fail = [why](const std::string& text) {
    if (why != nullptr) *why = text;
    return false;
  };
  if (!(std::isfinite(tolerance) && tolerance > 0.0)) {
    return fail("tolerance: must be finite and > 0");
  }
  if (!(std::isfinite(max_world_age) && max_world_age > 0.0)) {
    return fail("max_world_age: must be finite and > 0");
  }
  if (!(std::isfinite(boundary_layer) && boundary_layer >= 0.0)) {
    return fail("boundary_layer: must be finite and >= 0");
  }
  if (max_obstacles < 1) return fail("max_obstacles: must be >= 1");
  std::string inner;
  if (!escape.IsValid(&inner)) return fail("escape." + inner);
  return true;
}

namespace {

SimulationOptions ControlSimulationOptions(const StreamControlOptions& options,
                                           double dt) {
  SimulationOptions sim;
  sim.dt = dt;
  sim.duration = std::max(dt, 1.0);
  sim.integrator = Integrator::kEuler;
  sim.tolerance = options.tolerance;
  sim.escape = options.escape;
  std::string why;
  if (!sim.IsValid(&why)) {
    throw std::invalid_argument("StreamController: escape options at dt = " +
                                std::to_string(dt) + " s: " + why);
  }
  return sim;
}

}  // namespace

StreamController::StreamController(const RobotSpec& robot,
                                   const StreamControlOptions& options,
                                   WorldModel* world)
    : robot_(robot), options_(options), world_(world) {
  std::string why;
  if (!options_.IsValid(&why)) {
    throw std::invalid_argument("StreamControlOptions: " + why);
  }
  DSAVOID_THROW_UNLESS(world_ != nullptr, "world");
  DSAVOID_THROW_UNLESS(std::isfinite(robot.rate) && robot.rate > 0.0,
                       robot.rate);
  DSAVOID_THROW_UNLESS(std::isfinite(robot.max_speed) && robot.max_speed > 0.0,
                       robot.max_speed);
  DSAVOID_THROW_UNLESS(robot.start.allFinite(), robot.start.transpose());
  dt_ = 1.0 / robot.rate;
  x_ = robot.start;
  dynamics_ = MakeDynamics(robot.ds, 3);
  x_dyn_ = Eigen::VectorXd::Zero(3);
  f_dyn_ = Eigen::VectorXd::Zero(3);
  target_dyn_ = RobotTarget(robot_, 0.0);
  dynamics_->SetTarget(target_dyn_);
  const SimulationOptions sim = ControlSimulationOptions(options_, dt_);
  stall_ = std::make_unique<StallDetector<3>>(sim, 3);
  escape_ = std::make_unique<EscapeController<3>>(sim, 3);
  safe_ = std::make_unique<BoundarySafeStep<3>>(options_.max_obstacles, 3);
}

StreamController::~StreamController() = default;

double StreamController::t() const { return static_cast<double>(steps_) * dt_; }

int StreamController::escapes() const { return escape_->escapes(); }

int StreamController::EscapeObstacle() const {
  const int n = world_->modulator().num_obstacles();
  for (int k = 0; k < n; ++k) {
    if (world_->obstacle_id(k) == escape_->obstacle()) return k;
  }
  return -1;
}

bool StreamController::NearBoundary(const Modulated<3>& m) const {
  if (!(m.gamma_min > 1.0 + options_.escape.stall_gamma)) return true;
  const Modulator<3>& modulator = world_->modulator();
  if (m.closest < 0 || m.closest >= modulator.num_obstacles()) return false;
  return BoundaryAt(modulator.obstacle(m.closest), x_).distance <=
         options_.boundary_layer;
}

const StreamControlStep& StreamController::Step() {
  StreamControlStep& s = step_;
  s = StreamControlStep();
  s.t = t();
  s.x = x_;
  const Vec<3> target = RobotTarget(robot_, s.t);
  s.target = target;
  if (!robot_.target_waypoints.empty()) {
    target_dyn_ = target;
    dynamics_->SetTarget(target_dyn_);
  }
  x_dyn_ = x_;
  dynamics_->Evaluate(s.t, x_dyn_, f_dyn_);
  // A DS formula may give a non-finite value: the robot then holds still.
  const bool f_finite = f_dyn_.allFinite();
  const Vec<3> f = f_finite ? Vec<3>(f_dyn_) : Vec<3>::Zero();
  const ControlStep control = world_->ModulatedVelocity(x_, f, s.t);
  const Modulated<3>& m = control.modulated;
  s.gamma_min = m.gamma_min;
  s.world_time = control.world_time;
  s.world_age = control.world_age;
  s.num_obstacles = control.num_obstacles;
  s.new_world = control.new_world;
  s.quasi_static_violations = control.quasi_static_violations;
  s.quasi_static_raw_violations = control.quasi_static_raw_violations;
  s.inside = m.gamma_min < 1.0;
  s.finite = f_finite && m.velocity.allFinite();
  // No world yet, or a stale one: hold still (see the file comment).
  s.waiting = !(control.world_age <= options_.max_world_age) || !s.finite;
  const Modulator<3>& modulator = world_->modulator();
  // Is the target inside an inflated envelope? Re-tested when the set or
  // the target changes (Gamma of each obstacle at the target).
  if (control.world_time != target_checked_world_ ||
      !robot_.target_waypoints.empty() || steps_ == 0) {
    target_checked_world_ = control.world_time;
    target_inside_ = false;
    for (int k = 0; k < modulator.num_obstacles(); ++k) {
      if (modulator.obstacle(k).Gamma(target) < 1.0) {
        target_inside_ = true;
        break;
      }
    }
  }
  s.target_inside = target_inside_ && !s.waiting;
  if (s.target_inside) ++unreachable_steps_;
  Vec<3> xdot = Vec<3>::Zero();
  if (!s.waiting) {
    xdot = m.velocity;
    const bool has_closest =
        m.closest >= 0 && m.closest < modulator.num_obstacles();
    // Algorithm 1: end a running escape (line 7) or start one on a stall.
    // A running escape follows the envelope it started on (found by its
    // track id: indices change between sets): its normal and Gamma decide
    // line 7 even where another envelope has become the closest (the
    // crease of a box on a table), so that meeting the second envelope
    // blocks the escape (it turns round) instead of ending it.
    int along = escape_->active() ? EscapeObstacle() : -1;
    // The followed envelope's boundary at x_, evaluated once per step: set
    // whenever an escape is running below.
    BoundaryPoint<3> followed;
    if (escape_->active()) {
      bool end = along < 0 || s.target_inside;
      if (!end) {
        followed = BoundaryAt(modulator.obstacle(along), x_);
        end = escape_->ShouldEndFollowing(x_, followed.n, xdot, f.norm(),
                                          followed.gamma, followed.distance,
                                          options_.boundary_layer);
      }
      if (end) {
        escape_->End();
        stall_->ForgetDsMotion();
        along = -1;
      }
    }
    // No escape toward a target inside an envelope: there is no basin to
    // leave, the robot waits on the boundary until the target is free.
    if (!escape_->active() && options_.escape.enabled && has_closest &&
        !s.target_inside && !escape_->Suspended(steps_) &&
        stall_->IsStall(x_, f, m, target, NearBoundary(m))) {
      const Obstacle<3>& closest = modulator.obstacle(m.closest);
      followed = BoundaryAt(closest, x_);
      const Vec<3> center = closest.center();
      escape_->Start(steps_, x_, followed.n, target, &center,
                     world_->obstacle_id(m.closest), followed.gamma);
      along = m.closest;
      s.escape_started = true;
    }
    // Another envelope than the one followed moved over the robot (a new
    // frame): it blocks the escape as a clipped step would (turn round,
    // or give up if already turned), and the robot first leaves it along
    // its outward normal. Going on along e would drive the robot deeper:
    // the boundary-safe step does not constrain an envelope that already
    // contains the state.
    const bool inside_other =
        escape_->active() && s.inside && has_closest && m.closest != along;
    if (inside_other && !inside_other_) {
      if (escape_->OnClipped(0.0, steps_, stall_->window())) {
        stall_->ForgetDsMotion();
      }
    }
    inside_other_ = inside_other;
    if (escape_->active() && !inside_other) {
      s.escaping = true;
      xdot = escape_->Velocity(followed.n);
      // The envelope moved over the robot (a new frame's pose jitter):
      // carry on along e and out along n at once.
      if (followed.gamma < 1.0) xdot += options_.escape.alpha * followed.n;
    } else if (s.inside && has_closest) {
      // Inside an inflated envelope (it appeared or grew around x): leave
      // along its outward normal, whatever f says (f may be 0 at the
      // target).
      xdot =
          options_.escape.alpha * UnitNormal(modulator.obstacle(m.closest), x_);
    }
    const double speed = xdot.norm();
    if (speed > robot_.max_speed) xdot *= robot_.max_speed / speed;
  } else {
    if (escape_->active()) escape_->End();
    inside_other_ = false;
  }
  s.xdot = xdot;
  const Vec<3> delta = dt_ * xdot;
  double fraction = 1.0;
  if (modulator.num_obstacles() <= options_.max_obstacles) {
    fraction = safe_->Fraction(modulator, x_, delta);
  } else {
    ++unguarded_steps_;
  }
  s.clipped = fraction < 1.0;
  if (s.escaping && s.clipped) {
    if (escape_->OnClipped(fraction, steps_, stall_->window())) {
      stall_->ForgetDsMotion();
    }
  }
  const Vec<3> from = x_;
  if (modulator.num_obstacles() <= options_.max_obstacles) {
    x_ = safe_->end();  // x + fraction delta, or its round-off lift
  } else {
    x_ += delta;
  }
  stall_->Record(from, x_);
  ++steps_;
  return s;
}

}  // namespace dsavoid
