#pragma once
/// @file
/// The control step of the closed loop (docs/stream.md, "The loop"): the
/// robot point x (W, m) follows the nominal DS f(t, x) toward its target,
/// modulated around the world model's newest obstacle set (paper Eq. 27
/// through WorldModel::ModulatedVelocity), speed-limited and integrated
/// with an explicit Euler step of one control period dt = 1 / robot.rate:
///
///   xdot = s M(x) f(t, x),  s = min(1, max_speed / |M f|),
///   x(t + dt) = x(t) + sigma dt xdot,
///
/// where sigma in [0, 1] is the boundary-safe fraction of the step
/// (sim/boundary_safe_step.h: no step leaves the outside of an inflated
/// envelope the point is outside of). Rules beside the paper's Table 1:
/// - no world yet (before the first frame is visible) or a world older
///   than `max_world_age`: the robot holds still (xdot = 0, "waiting");
/// - inside an inflated envelope (one appeared or grew around x): leave
///   along the outward normal of the closest one at escape.alpha, even where
///   f = 0 (at the target);
/// - saddle points and local minima: Algorithm 1 (sim/escape_controller.h,
///   with the stall test of sim/stall_detector.h) moves it along the
///   tangent of the closest inflated envelope while the modulated flow has
///   stopped on a boundary, first the short way round (away from that
///   envelope's reference point). "On a boundary" is the boundary layer:
///   Gamma <= 1 + escape.stall_gamma or a first-order distance of at most
///   `boundary_layer` (1 cm), so that a frame's jitter does not end an
///   escape along the flat face of a boxy envelope. The escape keeps
///   following that envelope (by track id) even where another one becomes
///   the closest: at the crease of two envelopes (a box on a table, the
///   paper's Fig. 8d) the second one blocks it and it turns round, instead
///   of ending there and falling back into the same basin; so does another
///   envelope that a new frame moves over the robot (which first leaves it
///   along its normal). Blocked both ways, it gives up and the robot waits
///   on the boundary;
/// - target inside an inflated envelope (target_inside): not reachable in
///   this world; no escape starts (there is no basin to leave) and the
///   robot waits on the boundary where the modulated flow stops, until the
///   envelope clears the target (the paper's second desk trial).
///
/// Step() never waits and never allocates (every buffer is sized at
/// construction; the world model's control side is wait-free). One
/// thread, the control thread, calls it.

#include <memory>
#include <string>

#include "dsavoid/core/types.h"
#include "dsavoid/io/simulation_options.h"
#include "dsavoid/io/stream_scene.h"
#include "dsavoid/library/world_model.h"

namespace dsavoid {

class Dynamics;
template <int D>
class StallDetector;
template <int D>
class EscapeController;
template <int D>
class BoundarySafeStep;

/// Options of the control step, with their defaults.
struct StreamControlOptions {
  /// The robot has reached its target when |x - target(t)| < tolerance (m,
  /// > 0).
  double tolerance = 0.01;
  /// Hold still when the newest obstacle set is older than this (s, > 0):
  /// about 15 frames of a 30 Hz camera.
  double max_world_age = 0.5;
  /// Algorithm 1 at saddle points (its options as in the simulator; the
  /// stall window is in seconds of control time).
  EscapeOptions escape;
  /// Metric boundary layer (m, finite, >= 0): the state is near an
  /// envelope, for the stall test and for a running escape, when its Gamma
  /// is at most 1 + escape.stall_gamma or its first-order distance
  /// (Gamma - 1) / |grad Gamma| to the inflated surface is at most this.
  /// The Gamma layer alone is thinner than a frame's pose jitter on boxy
  /// envelopes (Gamma there is about the 20th power of the radial scale:
  /// 1 + 0.1 lies 0.7 mm off a 0.15 m face); 1 cm is several times the
  /// jitter and well inside the inflation margins. 0: the Gamma layer
  /// alone (the simulator's).
  double boundary_layer = 0.01;
  /// Most obstacles the boundary-safe step handles (its scratch is sized
  /// once; a larger set is stepped without it, counted). >= 1.
  int max_obstacles = 256;

  /// True if usable; otherwise `why` (if non-null) names the bad field.
  bool IsValid(std::string* why) const;
};

/// What one control step did.
struct StreamControlStep {
  double t = 0.0;                  ///< control time at the step, s
  Vec<3> x = Vec<3>::Zero();       ///< state at t (before the step), W
  Vec<3> xdot = Vec<3>::Zero();    ///< commanded velocity, m/s
  Vec<3> target = Vec<3>::Zero();  ///< target at t, W
  double gamma_min = 0.0;          ///< of the inflated envelopes at x
  double world_time = 0.0;         ///< frame time of the set used, s
  double world_age = 0.0;          ///< t - world_time, s
  int num_obstacles = 0;           ///< in the set used
  bool new_world = false;          ///< a newer set than the last step's
  bool waiting = false;            ///< held still (no or stale world)
  bool escaping = false;           ///< Algorithm 1 ran this step
  bool escape_started = false;     ///< ... and started at this step
  bool clipped = false;            ///< boundary-safe fraction < 1
  bool inside = false;             ///< x inside an inflated envelope
  /// target(t) inside an inflated envelope: not reachable while it stays
  /// there; no escape starts, the robot waits on the boundary.
  bool target_inside = false;
  bool finite = true;  ///< f or xdot was finite
  /// Obstacles above max_ratio with a significant approach speed, and
  /// above it at all (ControlStep).
  int quasi_static_violations = 0;
  int quasi_static_raw_violations = 0;
};

/// The control step (see the file comment).
class StreamController {
 public:
  /// `world` must outlive the controller; only its control side is used.
  /// @throws std::invalid_argument if the options are invalid or the
  ///   robot's rate or speed limit is not finite and > 0;
  ///   DynamicsError for a bad `robot.ds`.
  StreamController(const RobotSpec& robot, const StreamControlOptions& options,
                   WorldModel* world);
  ~StreamController();
  StreamController(const StreamController&) = delete;
  StreamController& operator=(const StreamController&) = delete;

  /// One control period at the current time: evaluates, moves x, advances
  /// t by dt. Wait-free, allocation-free.
  const StreamControlStep& Step();

  /// Control time of the next step, s: steps() dt.
  double t() const;
  /// Steps taken.
  long steps() const { return steps_; }
  const Vec<3>& x() const { return x_; }
  double dt() const { return dt_; }
  /// Escapes started so far.
  int escapes() const;
  /// Steps whose obstacle set exceeded max_obstacles (stepped unguarded).
  long unguarded_steps() const { return unguarded_steps_; }
  /// Steps (not waiting) whose target was inside an inflated envelope.
  long unreachable_steps() const { return unreachable_steps_; }

 private:
  RobotSpec robot_;
  StreamControlOptions options_;
  WorldModel* world_;
  double dt_ = 0.0;
  long steps_ = 0;
  Vec<3> x_ = Vec<3>::Zero();
  Eigen::VectorXd x_dyn_;  // the Dynamics interface's sizes, allocated once
  Eigen::VectorXd f_dyn_;
  Eigen::VectorXd target_dyn_;
  std::unique_ptr<Dynamics> dynamics_;
  std::unique_ptr<StallDetector<3>> stall_;
  std::unique_ptr<EscapeController<3>> escape_;
  std::unique_ptr<BoundarySafeStep<3>> safe_;
  // The index, in the current set, of the obstacle the running escape
  // follows (its track id, EscapeController::obstacle()); -1 if it has
  // gone.
  int EscapeObstacle() const;
  // The state is in the boundary layer of the closest envelope of m
  // (StreamControlOptions::boundary_layer).
  bool NearBoundary(const Modulated<3>& m) const;

  long unguarded_steps_ = 0;
  long unreachable_steps_ = 0;
  bool target_inside_ = false;
  // The last step was escaping inside another envelope than the followed.
  bool inside_other_ = false;
  double target_checked_world_ = 0.0;
  StreamControlStep step_;
};

}  // namespace dsavoid
