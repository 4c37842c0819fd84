#pragma once
/// @file
/// The settings of a simulation (the scene's `simulation` key, the
/// Simulator's options): one struct per concept, each with one IsValid and
/// one set of limits. The scene reader parses them and adds the field path
/// to IsValid's message; the Simulator checks them again at construction.

#include <string>

namespace dsavoid {

/// Integrator of the simulation.
enum class Integrator {
  kEuler,  ///< Explicit Euler (paper Eq. 3: x_{t+1} = x_t + xdot_t dt).
  kRk4,    ///< Classic fourth-order Runge-Kutta, split where stiff.
};

/// Algorithm 1 of the paper (escape from saddle points and local minima on
/// an obstacle boundary, Sec. 4), and when it starts; the mechanism is
/// described in sim/escape_controller.h and sim/stall_detector.h.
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
///   chatter_ratio times the length of its path: it oscillates in place.
///   This happens in the crease of two overlapping obstacles (Fig. 8d),
///   where the modulated field is discontinuous, so a discrete trajectory
///   chatters there at full speed instead of slowing down.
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
  /// Window of the chatter test in s, finite and > 0; with the step dt it
  /// must span 2 to 10^4 steps (see SimulationOptions::IsValid).
  double stall_window = 0.5;
  /// Chatter when net displacement <= chatter_ratio * path length over the
  /// window; in (0, 1).
  double chatter_ratio = 0.1;

  /// True if usable; otherwise `why` (if non-null) reads
  /// `<field>: <problem>`, e.g. `alpha: must be finite and > 0, got 0`.
  bool IsValid(std::string* why) const;
};

/// Fixed-step integration settings, with the scene's defaults.
struct SimulationOptions {
  /// Step dt in s, finite, > 0 and <= duration.
  double dt = 0.01;
  /// Simulated time per trajectory in s, finite and > 0; at most
  /// kMaxSteps steps of dt.
  double duration = 20.0;
  Integrator integrator = Integrator::kRk4;
  /// A trajectory has reached the target when |x - xi*| < tolerance
  /// (scene units, finite and > 0); it stops there.
  double tolerance = 0.01;
  /// RK4 step subdivision (sim/rk4_stepper.h): a step whose stages disagree
  /// is split into halves, recursively, at most max_halvings times
  /// (substeps no shorter than dt / 2^max_halvings); in [0, kMaxHalvings],
  /// 0 turns it off.
  int max_halvings = 6;
  EscapeOptions escape;

  /// Longest run: duration / dt above this is a typo (dt in ms?), not a run.
  static constexpr double kMaxSteps = 1e8;
  /// Largest max_halvings.
  static constexpr int kMaxHalvings = 20;
  /// Shortest and longest chatter window, in steps.
  static constexpr long kMinWindowSteps = 2;
  static constexpr long kMaxWindowSteps = 10000;

  /// Steps of a run: ceil(duration / dt) (to 1e-9 of a step).
  long MaxSteps() const;
  /// Steps of the chatter window: ceil(escape.stall_window / dt) (to 1e-9
  /// of a step).
  long WindowSteps() const;

  /// True if usable; otherwise `why` (if non-null) reads
  /// `<field>: <problem>` with the field path inside `simulation`, e.g.
  /// `escape.alpha: must be finite and > 0, got 0`.
  bool IsValid(std::string* why) const;
};

}  // namespace dsavoid
