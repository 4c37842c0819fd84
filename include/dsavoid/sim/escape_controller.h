#pragma once
/// @file
/// The Algorithm 1 escape controller (paper Sec. 4): which tangent an escape
/// follows, when it ends, when it turns round or gives up, and whether a
/// run keeps escaping from the same spots. When an escape starts is the
/// StallDetector's question; the options are EscapeOptions
/// (io/simulation_options.h).

#include "dsavoid/core/obstacle.h"
#include "dsavoid/core/types.h"
#include "dsavoid/io/simulation_options.h"

namespace dsavoid {

/// The unit outward normal n of `obstacle` at x (W frame); where the
/// gradient vanishes or is not finite (the reference point), the first axis
/// of the obstacle frame.
template <int D>
Vec<D> UnitNormal(const Obstacle<D>& obstacle, const Vec<D>& x);

/// Where x is relative to the boundary of `obstacle`: its Gamma, its unit
/// outward normal n (as UnitNormal) and the first-order distance
/// (Gamma - 1) / |grad Gamma| to the surface Gamma = 1 (units of x;
/// +infinity where the gradient vanishes or is not finite). One evaluation
/// of Gamma and its gradient.
template <int D>
struct BoundaryPoint {
  double gamma = 0.0;
  double distance = 0.0;
  Vec<D> n;
};
template <int D>
BoundaryPoint<D> BoundaryAt(const Obstacle<D>& obstacle, const Vec<D>& x);

/// The tangent part v - (n . v) n of v at the unit normal n, normalised,
/// into *e; false (e unspecified) if it is shorter than 1e-6 |v|.
template <int D>
bool TangentDirection(const Vec<D>& n, const Vec<D>& v, Vec<D>* e);

/// The state of Algorithm 1 over one trajectory.
///
/// Choice of e at Start: the previous escape's direction if it still has a
/// tangent part (so repeated stalls in one basin keep going the same way),
/// turned round if that escape was not blocked and the new stall is less
/// than one escape step (alpha dt) ahead of where it began along it (the
/// flow led back into the same basin, e.g. from the crease of a local
/// minimum next to a second obstacle); else the tangent part of (xi* - x);
/// else the first basis vector e_1 of the paper's Eq. (14) (pivot at the
/// largest |n_j|). While an escape runs, e is re-projected onto the tangent
/// plane at each step (Velocity), so the direction stays consistent as n
/// turns along the boundary. It is flipped only when the boundary-safe
/// stepping blocks it (less than 1% of the escape step is possible, e.g.
/// against a second obstacle); blocked both ways, the escape gives up and
/// no new one starts for one chatter window (a concave union such as
/// Fig. 8d is beyond Algorithm 1, as the paper's Sec. 9 says).
///
/// Cycling: each escape start is compared with the box spanned by the
/// earlier ones, grown by alpha stall_window; the run is cycling when the
/// last three escapes each began in it and the state lies in it too (the
/// flow keeps leading back into the same basins). Repeating() is the first
/// half of that test; the simulator also calls a run cycling that ended
/// within one period of such an orbit after its last start
/// (StallReason::kBoundary).
///
/// Allocates nothing (Vec<D> storage is inline). Not thread-safe.
template <int D>
class EscapeController {
 public:
  using Vector = Vec<D>;

  /// @pre options.IsValid(nullptr).
  EscapeController(const SimulationOptions& options, int d);

  /// Forgets every escape (a new trajectory).
  void Reset();

  /// An escape is running.
  bool active() const { return active_; }
  /// Escapes started since Reset.
  int escapes() const { return escapes_; }
  /// The unit tangent e of the running (or last) escape.
  const Vector& direction() const { return direction_; }
  /// The obstacle the running (or last) escape follows, as Start was given
  /// it; -1 if none since Reset.
  int obstacle() const { return obstacle_; }
  /// Gamma of that obstacle where the running (or last) escape began; 1
  /// if none since Reset.
  double level() const { return level_; }
  /// No escape may start at control step `step` (after giving up).
  bool Suspended(long step) const { return step < no_escape_before_; }

  /// Algorithm 1, line 7, for the running escape at state x with unit
  /// normal n, modulated velocity xdot, nominal speed |f| = f_norm and
  /// gamma_min: e . xdot > 0 or n . xdot > 0 (to 1e-9 |f|) with
  /// |xdot| >= resume_speed_ratio |f| (the paper's test, literally: the
  /// simulator's, hence the paper's figures); or the state has left the
  /// boundary layer (gamma_min > 1 + stall_gamma) where the flow does not
  /// lead back towards where the escape began, (start - x) . xdot <= 0.
  /// An escape along a flat face flies off tangentially at the face's
  /// (rounded) corner and leaves the layer there, while the flow still
  /// leads back along the face into the basin it left; ending there made
  /// such runs cycle between the face's two corners for good (the safety
  /// soak's separated 2-D stalls, docs/reliability.md). It goes on round
  /// the corner instead, until the paper's test or the flow releases it.
  /// Outside the layer the simulator keeps it to the obstacle it began at:
  /// e is re-projected onto that obstacle's tangent plane, each step also
  /// moves back towards the level set Gamma_min had at the start (by at
  /// most alpha dt along the normal), and the escape ends where that
  /// tangent plane no longer holds e (past a corner sharper than one
  /// step). Straight tangent steps flew off a rounded corner to Gamma 1.8,
  /// or ran out to Gamma 5.8 and back for good (docs/reliability.md).
  bool ShouldEnd(const Vector& x, const Vector& n, const Vector& xdot,
                 double f_norm, double gamma_min) const;

  /// Line 7 for an escape that follows one envelope among others (the
  /// closed loop's, stream/stream_controller.h), at state x with unit
  /// normal n, Gamma gamma and first-order distance `distance` = (gamma -
  /// 1) / |grad Gamma| (m) of that envelope, modulated velocity xdot and
  /// nominal speed |f| = f_norm. It ends when the state has left that
  /// envelope's boundary layer: gamma > 1 + stall_gamma and distance >
  /// `layer` (m, >= 0; 0: the Gamma layer alone). The metric layer is what
  /// keeps an escape along the flat face of a boxy envelope going: there
  /// Gamma is a high power of the radial scale (about 20 for eps = 0.1),
  /// so 1 + stall_gamma lies well under a millimetre off the surface and a
  /// frame's pose jitter alone crosses it. Or it ends when the flow
  /// carries on along e or away from the boundary at the resume speed,
  /// max(e . xdot, n . xdot) >= resume_speed_ratio |f|: the paper's
  /// e . xdot > 0 or n . xdot > 0, robust at a crease, where the flow runs
  /// along the second envelope nearly across e. Two more cases keep it
  /// going: gamma < 1 (the envelope moved over the state with a new frame;
  /// line 7 is a test of the flow outside), and, after it has turned round
  /// (blocked), a state not yet past where it began along e
  /// (e . (x - start) <= 0): until then the flow along e is the one leading
  /// back into the basin it left.
  bool ShouldEndFollowing(const Vector& x, const Vector& n, const Vector& xdot,
                          double f_norm, double gamma, double distance,
                          double layer) const;

  /// Starts an escape at control step `step` (>= 0, increasing over a
  /// trajectory) at x with unit normal n of the closest obstacle, toward
  /// `target` if no earlier direction applies (see the class). With a
  /// `center` (the obstacle's reference point), where no earlier direction
  /// applies e is first the tangent part of (x - center): the short way
  /// round a convex envelope (its silhouette is nearer on the side away
  /// from its centre), and only then the tangent part of (xi* - x) and
  /// e_1. At an equilibrium on a boundary (paper Eq. 20) the nominal flow
  /// is along the normal, so for a linear DS the tangent part of (xi* - x)
  /// vanishes there and its direction is round-off; the closed loop's
  /// choice (stream/stream_controller.h). The simulator passes none (the
  /// paper's figures). `obstacle` names the obstacle the escape follows in
  /// the caller's numbering (the simulator's index, the closed loop's track
  /// id; >= 0, or -1 for none) and `level` is its Gamma at x: the level set
  /// an escape going on outside the boundary layer keeps to (ShouldEnd).
  void Start(long step, const Vector& x, const Vector& n, const Vector& target,
             const Vector* center = nullptr, int obstacle = -1,
             double level = 1.0);
  /// Ends the running escape.
  void End() { active_ = false; }

  /// The escape velocity alpha e at a state with unit normal n, after
  /// re-projecting e onto its tangent plane. @pre active().
  Vector Velocity(const Vector& n);

  /// The escape step of control step `step` was shortened to the fraction s
  /// of itself; `window` is the chatter window in steps. Below 1% it is
  /// blocked: the first time e turns round, the second time the escape
  /// gives up (ends, forgets its direction, suspends new escapes for
  /// `window` steps). @return true if the escape ended.
  bool OnClipped(double s, long step, int window);

  /// The run is cycling at x (see the class).
  bool Cycling(const Vector& x) const;
  /// The last three escapes each began in the grown box of the earlier
  /// escape starts (Cycling without the test of the state).
  bool Repeating() const { return repeated_ >= 2; }
  /// Repeating, and control step `step` lies within one period of the
  /// orbit after its last start (the longer of the last two intervals
  /// between starts): the orbit seen mid-way, the state having left the
  /// box of starts for the next round.
  bool InOrbit(long step) const;

 private:
  bool InBox(const Vector& x) const;

  EscapeOptions options_;
  double dt_ = 0.0;
  bool active_ = false;
  int escapes_ = 0;
  bool has_direction_ = false;
  bool flipped_ = false;       // the running escape was blocked once
  long no_escape_before_ = 0;  // control step before which none starts
  Vector direction_;           // unit tangent e of the current/last escape
  Vector start_;               // the state where that escape began
  int obstacle_ = -1;          // the obstacle it follows (caller's key)
  double level_ = 1.0;         // that obstacle's Gamma at start_
  // The box spanned by every escape start of the run, and how many
  // escapes in a row began inside it (grown by alpha stall_window).
  Vector lo_, hi_;
  int repeated_ = 0;
  // Control steps of the last three escape starts, the latest first (-1:
  // none).
  long starts_[3] = {-1, -1, -1};
};

extern template class EscapeController<2>;
extern template class EscapeController<3>;
extern template class EscapeController<Eigen::Dynamic>;

}  // namespace dsavoid
