#pragma once
/// @file
/// Integration of the modulated DS xdot = M(x) f(t, x) (paper Eq. 19 and
/// Table 1) with boundary-safe fixed steps and Algorithm 1 (escape from
/// saddle points and local minima on an obstacle boundary, paper Sec. 4).

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dsavoid/core/modulator.h"
#include "dsavoid/core/types.h"
#include "dsavoid/io/scene.h"
#include "dsavoid/sim/dynamics.h"

namespace dsavoid {

/// Algorithm 1 of the paper, and when it starts.
///
/// A *stall* is a state where the modulation has stopped the motion on a
/// boundary: x is not the target (|x - xi*| >= tolerance), the closest
/// obstacle is near (Gamma_min <= 1 + stall_gamma), f != 0, and either
/// - the modulated speed is a small part of the nominal one,
///   |xdot| <= stall_speed_ratio |f|: by Eq. (20) such states surround the
///   spurious equilibria of the modulated DS (n parallel to f on
///   Gamma = 1), which the flow approaches ever more slowly (Fig. 4); or
/// - over the last stall_window seconds of DS-driven motion (escape steps
///   do not count) the state has moved a net distance of at most
///   chatter_ratio times the length of its path: it oscillates in place. This
///   happens in the crease of two overlapping obstacles (Fig. 8d), where the
///   modulated field is discontinuous, so a discrete trajectory chatters there
///   at full speed instead of slowing down.
///
/// On a stall, with `enabled`, the simulator leaves the DS and moves along a
/// unit tangent e of the closest obstacle at speed alpha,
/// x <- x + alpha e dt (Algorithm 1, line 5), until the modulated velocity
/// xdot at the new state satisfies e . xdot > 0 or n . xdot > 0 (line 7;
/// n the unit outward normal) and has picked up again,
/// |xdot| >= resume_speed_ratio |f|; or until the state has left the
/// boundary layer (Gamma_min > 1 + stall_gamma). Each such episode counts as
/// one escape. The speed condition is ours: the paper starts Algorithm 1 on
/// the boundary itself, where line 7 suffices, but a simulated stall is
/// detected slightly outside it (the flow approaches the equilibrium
/// asymptotically); just past a saddle the flow there still points mostly
/// inwards, and without the hysteresis it would stall again a few steps
/// later (Fig. 4a: 3 escapes of 1-2 steps at dt = 0.01 s instead of one).
/// At a saddle an escape then lasts until the flow along the boundary is
/// fast enough (Fig. 4a: ~0.4 s); at a local minimum it contours the
/// obstacle past the saddle that bounds the basin (Fig. 4b).
///
/// Choice of e: the previous escape's direction if it still has a tangent
/// part (so repeated stalls in one basin keep going the same way), turned
/// round if that escape was not blocked and the new stall is less than one
/// escape step (alpha dt) ahead of where it began along it (the flow led
/// back into the same basin,
/// e.g. from the crease of a local minimum next to a second obstacle), else
/// the
/// tangent part of (xi* - x), else the first basis vector e_1 of the
/// paper's Eq. (14) (pivot at the largest |n_j|). While an escape runs, e is
/// re-projected onto the tangent plane at each step, so the direction stays
/// consistent as n turns along the boundary. It is flipped only when the
/// boundary-safe stepping blocks it (less than 1% of the escape step is
/// possible, e.g. against a second obstacle); blocked both ways, the escape
/// gives up and no new one starts for stall_window seconds (a concave
/// union such as Fig. 8d is beyond Algorithm 1, as the paper's Sec. 9
/// says).
///
/// alpha trades contouring speed against drift (the paper's Sec. 4): a
/// tangent step on a convex boundary drifts outwards by ~(alpha dt)^2
/// curvature / 2, which the boundary-safe stepping never lets turn inwards.
struct EscapeOptions {
  bool enabled = true;
  /// Speed along e in scene units per second, finite and > 0.
  double alpha = 0.5;
  /// Stall when |xdot| <= stall_speed_ratio |f|; in (0, 1).
  double stall_speed_ratio = 1e-2;
  /// Stall only where Gamma_min <= 1 + stall_gamma; finite and > 0.
  double stall_gamma = 0.1;
  /// An escape ends (given line 7) once |xdot| >= resume_speed_ratio |f|;
  /// in [stall_speed_ratio, 1].
  double resume_speed_ratio = 0.1;
  /// Window of the chatter test in s, finite and > 0 (at most 10^4 steps).
  double stall_window = 0.5;
  /// Chatter when net displacement <= chatter_ratio * path length over the
  /// window; in (0, 1).
  double chatter_ratio = 0.1;

  /// True if usable; otherwise `why` says which field is wrong.
  bool IsValid(std::string* why) const;
};

/// Fixed-step integration settings (defaults as the scene's `simulation`).
struct SimulationOptions {
  /// Step dt in s, finite and > 0.
  double dt = 0.01;
  /// Simulated time per trajectory in s, finite and > 0.
  double duration = 20.0;
  /// Explicit Euler (Eq. 3: x_{t+1} = x_t + xdot_t dt) or classic RK4.
  Integrator integrator = Integrator::kRk4;
  /// A trajectory has reached the target when |x - xi*| < tolerance
  /// (scene units, finite and > 0); it stops there.
  double tolerance = 0.01;
  /// RK4 step subdivision (see Simulator): a step whose stages disagree is
  /// split into halves, recursively, at most max_halvings times (substeps
  /// no shorter than dt / 2^max_halvings); in [0, 20], 0 turns it off.
  int max_halvings = 6;
  EscapeOptions escape;

  /// True if usable; otherwise `why` says which field is wrong.
  bool IsValid(std::string* why) const;
};

/// The options of a scene's `simulation` key (starts are not options).
SimulationOptions ToSimulationOptions(const SimulationSpec& spec);

/// How a trajectory ended.
enum class TrajectoryStatus {
  kReached,    ///< |x - xi*| < tolerance.
  kStalled,    ///< At the end of `duration`, stalled on a boundary (see
               ///< EscapeOptions; the chatter test then also counts escape
               ///< steps, and a state that moved a path of at most
               ///< chatter_ratio |xdot| stall_window is stalled too), still
               ///< in an Algorithm 1 escape, or unresolved away from the
               ///< boundaries (see StallReason).
  kRunning,    ///< At the end of `duration`, neither (moving, a limit
               ///< cycle, another attractor of the DS, ...).
  kNonFinite,  ///< f(t, x) was not finite (e.g. log of a negative number);
               ///< the trajectory stops at the last finite state.
};

/// "reached", "stalled", "running", "non_finite".
const char* TrajectoryStatusName(TrajectoryStatus status);

/// Why a trajectory is kStalled.
enum class StallReason {
  kNone,        ///< Not stalled.
  kBoundary,    ///< Stalled on a boundary (Gamma_min <= 1 + stall_gamma: see
                ///< EscapeOptions), still in an Algorithm 1 escape, or
                ///< cycling: the last three escapes each began within
                ///< alpha stall_window of the box spanned by the earlier
                ///< escape starts, and the final state lies in that grown
                ///< box too (the flow keeps leading back into the
                ///< same basins, e.g. between the creases of Fig. 8d).
  kUnresolved,  ///< Away from every boundary, the state stopped moving
                ///< (over the last stall_window, a path at most
                ///< chatter_ratio times |xdot| stall_window long, or a net
                ///< displacement at most chatter_ratio times the path)
                ///< while the RK4 stages still disagreed at the finest
                ///< substep: the field is too stiff there for dt.
};

/// "none", "boundary", "unresolved".
const char* StallReasonName(StallReason reason);

/// What one control step did. `x`, `t`, `velocity` and `gamma_min` describe
/// the state the step started from.
template <int D>
struct StepInfo {
  double t = 0.0;
  Vec<D> x;
  /// The velocity the step followed: the modulated xdot at (t, x), or
  /// alpha e while escaping (RK4 then moves by its weighted mean instead).
  Vec<D> velocity;
  double gamma_min = 0.0;       ///< min_k Gamma_k(x); +inf without obstacles.
  bool finite = true;           ///< false: f was not finite, the state is kept.
  bool clipped = false;         ///< The step was shortened to stay outside.
  bool escaping = false;        ///< The step was an Algorithm 1 step.
  bool escape_started = false;  ///< A new escape began at this state.
  /// Substeps the step was split into (see Simulator); 0 if not split.
  int substeps = 0;
  /// The step was split to the finest substep and its stages still
  /// disagreed there.
  bool unresolved = false;
};

/// One recorded state of a trajectory (W frame, scene units, s).
struct TrajectorySample {
  double t = 0.0;
  Eigen::VectorXd x;
  Eigen::VectorXd v;  ///< Velocity followed from this state (see StepInfo).
  double gamma_min = 0.0;
};

/// The outcome of one trajectory (the `dsavoid simulate` summary).
struct TrajectorySummary {
  Eigen::VectorXd start;
  Eigen::VectorXd final_state;
  TrajectoryStatus status = TrajectoryStatus::kRunning;
  bool reached = false;    ///< status == kReached.
  bool stalled = false;    ///< status == kStalled.
  double time = 0.0;       ///< Time of the final state, s.
  long steps = 0;          ///< Integration steps taken.
  double min_gamma = 0.0;  ///< Smallest Gamma_min over all states.
  int escapes = 0;         ///< Algorithm 1 episodes.
  long clips = 0;          ///< Steps shortened by the boundary-safe stepping.
  /// Substeps taken by the steps that were split (RK4 subdivision).
  long substeps = 0;
  StallReason stall_reason = StallReason::kNone;  ///< kNone unless stalled.
};

/// Integrates the modulated DS xdot = M(x) (f(t, x) - v_o) + v_o of a
/// Modulator (Table 1) from a start state with a fixed step dt.
///
/// Boundary-safe stepping: a step from x to x + Delta is accepted when, for
/// every obstacle k with Gamma_k(x) >= 1, both Gamma_k(x + Delta) >= 1 and
/// Gamma_k(x + Delta / 2) >= 1 (the midpoint catches a step that would jump
/// across a thin obstacle). Otherwise the step counts as a clip: an RK4
/// step is first replaced by the Euler step dt xdot(x) (on a boundary the
/// modulated velocity is tangent, Theorem 2, so the Euler step slides along
/// a convex obstacle where RK4's error can point inwards and block every
/// fraction of its own step), and the step is then shortened to
/// x + s Delta, with s the largest fraction found by bisection (to 1e-12
/// relative) that passes the test; time still advances by dt. Hence no
/// recorded state of a trajectory that starts
/// outside every obstacle ever has Gamma < 1, whatever dt (the paper
/// needed dt = 0.01 s; see the tests for dt = 0.05 s). A start inside an
/// obstacle is left by the Modulator's InteriorPolicy; that obstacle is
/// constrained from the first state outside it on.
///
/// RK4 step subdivision: the stages k1..k4 of a step from x over h are
/// consistent when |k1 + 2 k2 + 2 k3 + k4| >= 1/2 (|k1| + 2 |k2| + 2 |k3|
/// + |k4|): for a field that is smooth at the scale of the step they are
/// nearly parallel and the ratio is ~1. Where the field is stiff at that
/// scale (e.g. a thin boundary layer: a superquadric with e1 = 0.1 has
/// Gamma ~ r^20, so Gamma falls from 1.45 to 1 within ~1 mm; a stage point
/// then lands inside the obstacle, where the InteriorPolicy pushes back),
/// the stages cancel and the weighted mean becomes a spurious fixed point
/// of the RK4 map: the state freezes although xdot(x) is large. A step
/// with inconsistent stages (and not an escape step) is therefore split:
/// the interval is integrated by substeps of h / 2, each checked the same
/// way and halved again, down to dt / 2^max_halvings; after a consistent
/// substep the size doubles back where it is aligned. Each substep is
/// boundary-safe on its own (as below). The substeps count in
/// TrajectorySummary::substeps; a step still inconsistent at the finest
/// substep is `unresolved` (StepInfo). The time still advances by dt per
/// step; a step whose stages agree is exactly the classic RK4 step.
///
/// Step() is the control step of a real-time loop: it allocates nothing
/// (Vec<D> storage is inline; the DS and Modulator allocate nothing).
/// Not thread-safe: one Simulator per thread.
template <int D>
class Simulator {
 public:
  using Vector = Vec<D>;

  /// @throws std::invalid_argument if dynamics is null, the dimensions of
  ///   the DS, the Modulator and D disagree, or the options are invalid.
  Simulator(std::unique_ptr<Dynamics> dynamics, Modulator<D> modulator,
            SimulationOptions options = {});

  int dimension() const { return dimension_; }
  const SimulationOptions& options() const { return options_; }
  const Dynamics& dynamics() const { return *dynamics_; }
  /// To move the target (SetTarget) between steps.
  Dynamics& mutable_dynamics() { return *dynamics_; }
  const Modulator<D>& modulator() const { return modulator_; }
  /// To move obstacles between steps.
  Modulator<D>& mutable_modulator() { return modulator_; }

  /// Starts a trajectory at `start` (size d, finite) at time t0, clearing
  /// the counters and any running escape.
  /// @throws std::invalid_argument on a wrong size or non-finite entries.
  void Reset(const Vector& start, double t0 = 0.0);

  /// One control step of dt from the current state (see the class comment
  /// and EscapeOptions). Allocates nothing.
  StepInfo<D> Step();

  const Vector& state() const { return x_; }
  double time() const { return t_; }
  long steps() const { return steps_; }
  int escapes() const { return escapes_; }
  long clips() const { return clips_; }
  /// Substeps taken by split steps since Reset.
  long substeps() const { return substeps_; }
  bool escaping() const { return escaping_; }

  /// |x - xi*| < tolerance at the current state.
  bool Reached() const;

  /// The modulated velocity at the current state, its gamma_min, and
  /// whether it is a stall (see EscapeOptions); `finite` false if f is not.
  StepInfo<D> Probe() const;

  /// Reset(start), then Step() until the target is reached, f turns
  /// non-finite, or `duration` has elapsed. Records every state (the final
  /// one included) in `samples` when non-null.
  /// @throws std::invalid_argument as Reset.
  TrajectorySummary Run(const Vector& start,
                        std::vector<TrajectorySample>* samples = nullptr);

 private:
  // f(t, x) and the modulated velocity; false if f is not finite.
  bool Field(double t, const Vector& x, Vector* f, Modulated<D>* m) const;
  bool IsStall(const Vector& x, const Vector& f, const Modulated<D>& m) const;
  // True if the state has oscillated in place over the last window (of
  // DS-driven motion only, unless with_escapes).
  bool IsChattering(const Vector& x, bool with_escapes) const;
  // True if, over the last window, the state moved a path of at most
  // chatter_ratio * |v| * window time (v: the velocity at x).
  bool IsFrozen(const Vector& v) const;
  // Classic RK4 stages over h from (t, y) with k1 = k1_ given; the
  // increment in delta_. False if f turned non-finite. *consistent: the
  // stages agree (see the class comment).
  bool Rk4(double t, const Vector& y, double h, bool* consistent);
  // Integrates [t_, t_ + dt] from x_ by split RK4 substeps into x_ (see the
  // class comment). False if f turned non-finite.
  bool SplitStep(StepInfo<D>* info);
  // Unit outward normal of obstacle k at x.
  Vector UnitNormal(int k, const Vector& x) const;
  // Tangent part of v at the unit normal n, normalised; false if tiny.
  static bool TangentDirection(const Vector& n, const Vector& v, Vector* e);
  void StartEscape(const Vector& x, int closest);
  void EndEscape();
  // Largest fraction s in [0, 1] of delta that keeps x outside (see class).
  double SafeFraction(const Vector& x, const Vector& delta) const;
  // The safe fraction of the step delta_ (h seconds) from y; sets *clipped
  // if it is below 1, and then, for an RK4 step (`rk4`), first replaces
  // delta_ by the Euler step h k1_.
  double SafeStepFraction(const Vector& y, double h, bool rk4, bool* clipped);
  bool StaysOutside(const Vector& y) const;

  std::unique_ptr<Dynamics> dynamics_;
  Modulator<D> modulator_;
  SimulationOptions options_;
  int dimension_ = 0;

  Vector x_;
  double t0_ = 0.0;
  double t_ = 0.0;
  long steps_ = 0;
  int escapes_ = 0;
  long clips_ = 0;
  long substeps_ = 0;
  long last_unresolved_step_ = -1;  // steps_ of the last unresolved step
  bool escaping_ = false;
  bool has_escape_direction_ = false;
  bool escape_flipped_ = false;  // the running escape was blocked once
  long no_escape_before_ = 0;    // steps_ before which no escape starts
  Vector escape_direction_;      // unit tangent e of the current/last escape
  Vector escape_start_;          // the state where that escape began
  // The box spanned by every escape start of the run, and how many
  // escapes in a row began inside it (grown by alpha stall_window).
  Vector escape_lo_, escape_hi_;
  int repeated_escapes_ = 0;

  // The last `window_` pre-step states and step lengths (ring buffers).
  int window_ = 1;
  int head_ = 0;
  int filled_ = 0;      // steps recorded since the last escape ended
  int filled_all_ = 0;  // steps recorded since Reset
  std::vector<Vector> past_x_;
  std::vector<double> past_step_;

  // Scratch, sized once.
  mutable std::vector<char> outside_;  // Gamma_k(x) >= 1 at the step start
  mutable Vector f_, k1_, k2_, k3_, k4_, y_, delta_, z_;
};

extern template class Simulator<2>;
extern template class Simulator<3>;
extern template class Simulator<Eigen::Dynamic>;

}  // namespace dsavoid
