#pragma once
/// @file
/// Stall and chatter detection: when Algorithm 1 starts, and whether a
/// trajectory that did not reach its target has stopped (see EscapeOptions
/// in io/simulation_options.h for the definitions).

#include <vector>

#include "dsavoid/core/modulator.h"
#include "dsavoid/core/types.h"
#include "dsavoid/io/simulation_options.h"

namespace dsavoid {

/// Remembers the last W = options.WindowSteps() control steps (their start
/// states and lengths, in ring buffers sized once) and answers the stall
/// questions of EscapeOptions:
/// - chatter: the net displacement over the window is at most
///   chatter_ratio times the path length (path 0: blocked in place);
/// - frozen: the path over the window is at most chatter_ratio times the
///   path |v| W dt the velocity v at the state would give;
/// - stall: near a boundary (Gamma_min <= 1 + stall_gamma), f != 0, not at
///   the target, and slow (|xdot| <= stall_speed_ratio |f|) or chattering.
/// The chatter window of DS-driven motion restarts when an escape ends
/// (ForgetDsMotion); the whole-run window does not. Allocates nothing after
/// construction. Not thread-safe.
template <int D>
class StallDetector {
 public:
  using Vector = Vec<D>;

  /// @pre options.IsValid(nullptr).
  StallDetector(const SimulationOptions& options, int d);

  /// Forgets every recorded step.
  void Reset();
  /// Forgets the DS-driven window (an escape just ended).
  void ForgetDsMotion();
  /// Records a step from `from` to `to`.
  void Record(const Vector& from, const Vector& to);

  /// Window length W in steps (2..10^4).
  int window() const { return window_; }

  /// The state x has oscillated in place over the last window: of DS-driven
  /// motion only, or of every step if `with_escapes`. False until the
  /// window is full.
  bool IsChattering(const Vector& x, bool with_escapes) const;
  /// Over the last window the state moved a path of at most
  /// chatter_ratio |v| W dt (v: the velocity at the state); false until the
  /// window is full or if v = 0.
  bool IsFrozen(const Vector& v) const;
  /// The stall test at x with nominal velocity f and modulation m, for a
  /// DS with target `target`.
  bool IsStall(const Vector& x, const Vector& f, const Modulated<D>& m,
               const Vector& target) const;
  /// The same test with the caller's "near a boundary" in place of
  /// Gamma_min <= 1 + stall_gamma (the closed loop's metric boundary
  /// layer, stream/stream_controller.h).
  bool IsStall(const Vector& x, const Vector& f, const Modulated<D>& m,
               const Vector& target, bool near_boundary) const;

 private:
  double Path() const;

  EscapeOptions escape_;
  double dt_ = 0.0;
  double tolerance_ = 0.0;
  int window_ = 2;
  int head_ = 0;
  int filled_ = 0;      // steps recorded since the last ForgetDsMotion
  int filled_all_ = 0;  // steps recorded since Reset
  std::vector<Vector> past_x_;
  std::vector<double> past_step_;
};

extern template class StallDetector<2>;
extern template class StallDetector<3>;
extern template class StallDetector<Eigen::Dynamic>;

}  // namespace dsavoid
