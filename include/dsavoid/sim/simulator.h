#pragma once
/// @file
/// Integration of the modulated DS xdot = M(x) f(t, x) (paper Eq. 19 and
/// Table 1) with boundary-safe fixed steps and Algorithm 1 (escape from
/// saddle points and local minima on an obstacle boundary, paper Sec. 4).
/// The Simulator orchestrates one mechanism per header:
/// boundary_safe_step.h, rk4_stepper.h, stall_detector.h and
/// escape_controller.h; the settings are io/simulation_options.h.

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dsavoid/core/modulator.h"
#include "dsavoid/core/types.h"
#include "dsavoid/io/simulation_options.h"
#include "dsavoid/sim/boundary_safe_step.h"
#include "dsavoid/sim/dynamics.h"
#include "dsavoid/sim/escape_controller.h"
#include "dsavoid/sim/rk4_stepper.h"
#include "dsavoid/sim/stall_detector.h"

namespace dsavoid {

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
                ///< box too, or the run ended within one period of that
                ///< orbit (the longer of the two intervals between those
                ///< three starts) after the last one (the flow keeps
                ///< leading back into the same basins, e.g. between the
                ///< creases of Fig. 8d).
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
  /// Substeps the step was split into (see Rk4Stepper); 0 if not split.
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
  /// The step from this state was an Algorithm 1 step (false for the final
  /// state).
  bool escaping = false;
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
  double gamma_min = 0.0;  ///< Smallest Gamma_min over all states.
  int escapes = 0;         ///< Algorithm 1 episodes.
  long clips = 0;          ///< Steps shortened by the boundary-safe stepping.
  /// Substeps taken by the steps that were split (RK4 subdivision).
  long substeps = 0;
  StallReason stall_reason = StallReason::kNone;  ///< kNone unless stalled.
};

/// Receives every control step of Simulator::Run as it happens, e.g. to
/// record, draw or stream a trajectory. The simulator itself allocates
/// nothing to call it; what an implementation does is its own business.
template <int D>
class StepObserver {
 public:
  virtual ~StepObserver() = default;
  /// After each control step, with what it did (`info.x` is the state it
  /// started from).
  virtual void OnStep(const StepInfo<D>& info) = 0;
  /// Once at the end of the run, with Probe() at the final state (the last
  /// finite one if f turned non-finite).
  virtual void OnFinish(const StepInfo<D>& last) { (void)last; }
};

/// A StepObserver that records every state (the final one included) as
/// TrajectorySamples; it allocates as the vector grows.
template <int D>
class TrajectoryRecorder : public StepObserver<D> {
 public:
  /// Appends to *samples (not owned, must outlive the recorder).
  explicit TrajectoryRecorder(std::vector<TrajectorySample>* samples)
      : samples_(samples) {}
  void OnStep(const StepInfo<D>& info) override;
  void OnFinish(const StepInfo<D>& last) override;

 private:
  std::vector<TrajectorySample>* samples_;
};

/// Integrates the modulated DS xdot = M(x) (f(t, x) - v_o) + v_o of a
/// Modulator (Table 1) from a start state with a fixed step dt.
///
/// Each control step, from the state x at time t:
/// 1. f(t, x) and xdot(x) (ModulatedField); a non-finite f stops here.
/// 2. Algorithm 1: a running escape ends by line 7 (EscapeController); a
///    new one starts on a stall (StallDetector), unless suspended.
/// 3. The step: while escaping, x + alpha e dt; else the Euler step
///    x + dt xdot (Eq. 3) or an RK4 step split where stiff (Rk4Stepper).
///    Every step and substep is boundary-safe (BoundarySafeStep), so no
///    recorded state of a trajectory that starts outside every obstacle
///    ever has Gamma < 1, whatever dt (the paper needed dt = 0.01 s; see
///    the tests for dt = 0.05 s). A clipped escape step may turn the escape
///    round or end it. A start inside an obstacle is left by the
///    Modulator's InteriorPolicy; that obstacle is constrained from the
///    first state outside it on.
/// 4. The step is recorded for the stall tests; t advances by dt.
///
/// Obstacles may move between steps (mutable_modulator(): SetPose,
/// set_velocity), and the target too (mutable_dynamics().SetTarget).
///
/// Step() is the control step of a real-time loop: it allocates nothing
/// (Vec<D> storage is inline; the DS and Modulator allocate nothing).
/// Not thread-safe: one Simulator per thread.
template <int D>
class Simulator {
 public:
  using Vector = Vec<D>;

  /// @throws std::invalid_argument if dynamics is null, the dimensions of
  ///   the DS, the Modulator and D disagree, or the options are invalid
  ///   (message `SimulationOptions: <field>: <problem>`).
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

  /// One control step of dt from the current state (see the class
  /// comment). Allocates nothing.
  StepInfo<D> Step();

  const Vector& state() const { return x_; }
  double time() const { return t_; }
  long steps() const { return steps_; }
  int escapes() const { return escape_.escapes(); }
  long clips() const { return clips_; }
  /// Substeps taken by split steps since Reset.
  long substeps() const { return substeps_; }
  bool escaping() const { return escape_.active(); }

  /// |x - xi*| < tolerance at the current state.
  bool Reached() const;

  /// The modulated velocity at the current state and its gamma_min;
  /// `finite` false if f is not.
  StepInfo<D> Probe() const;

  /// Reset(start), then Step() until the target is reached, f turns
  /// non-finite, or `duration` has elapsed; every step goes to `observer`
  /// when non-null (OnStep, then OnFinish with the final state).
  /// @throws std::invalid_argument as Reset.
  TrajectorySummary Run(const Vector& start,
                        StepObserver<D>* observer = nullptr);

  /// Run, recording every state (the final one included) into *samples
  /// (cleared first) with a TrajectoryRecorder.
  TrajectorySummary Run(const Vector& start,
                        std::vector<TrajectorySample>* samples);

 private:
  ModulatedField<D> field() const { return {*dynamics_, modulator_}; }
  // Moves x_ by delta_ (dt seconds of an Euler or escape step), shortened
  // to its safe fraction; false (x_ kept) if the step is not finite.
  bool SafeMove(StepInfo<D>* info, double* fraction);
  // Why a trajectory that is neither reached nor non-finite ended where it
  // is (kNone: it is running).
  StallReason FinalStallReason();

  std::unique_ptr<Dynamics> dynamics_;
  Modulator<D> modulator_;
  SimulationOptions options_;

  BoundarySafeStep<D> safe_;
  Rk4Stepper<D> rk4_;
  StallDetector<D> stall_;
  EscapeController<D> escape_;

  int dimension_ = 0;
  Vector x_;
  double t0_ = 0.0;
  double t_ = 0.0;
  long steps_ = 0;
  long clips_ = 0;
  long substeps_ = 0;
  long last_unresolved_step_ = -1;  // steps_ of the last unresolved step

  // Scratch, sized once.
  mutable Vector f_;
  Vector delta_;
};

extern template class TrajectoryRecorder<2>;
extern template class TrajectoryRecorder<3>;
extern template class TrajectoryRecorder<Eigen::Dynamic>;
extern template class Simulator<2>;
extern template class Simulator<3>;
extern template class Simulator<Eigen::Dynamic>;

}  // namespace dsavoid
