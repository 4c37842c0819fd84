#pragma once
/// @file
/// Classic RK4 steps of the modulated field, split where the field is stiff
/// at the scale of the step, each (sub)step boundary-safe.

#include "dsavoid/core/types.h"
#include "dsavoid/sim/boundary_safe_step.h"
#include "dsavoid/sim/modulated_field.h"

namespace dsavoid {

/// What one RK4 control step did.
struct Rk4StepResult {
  bool finite = true;       ///< false: f was not finite; the state is kept.
  bool clipped = false;     ///< A (sub)step was shortened to stay outside.
  int substeps = 0;         ///< Substeps of a split step; 0 if not split.
  bool unresolved = false;  ///< Stages still disagreed at the finest size.
};

/// RK4 with step subdivision.
///
/// The stages k1..k4 of a step from y over h are *consistent* when
/// |k1 + 2 k2 + 2 k3 + k4| >= 1/2 (|k1| + 2 |k2| + 2 |k3| + |k4|): for a
/// field that is smooth at the scale of the step they are nearly parallel
/// and the ratio is ~1. Where the field is stiff at that scale (e.g. a thin
/// boundary layer: a superquadric with e1 = 0.1 has Gamma ~ r^20, so Gamma
/// falls from 1.45 to 1 within ~1 mm; a stage point then lands inside the
/// obstacle, where the InteriorPolicy pushes back), the stages cancel and
/// the weighted mean becomes a spurious fixed point of the RK4 map: the
/// state freezes although xdot(y) is large. A step with inconsistent stages
/// is therefore split: the interval is integrated by substeps of h / 2,
/// each checked the same way and halved again, down to
/// dt / 2^max_halvings; after a consistent substep the size doubles back
/// where it is aligned. A step still inconsistent at the finest substep is
/// `unresolved`. Time advances by dt per control step; a step whose stages
/// agree is exactly the classic RK4 step.
///
/// Stages inside an obstacle: a step from a state outside every obstacle
/// whose stage point y + h k3 (or y + h/2 k_i) lands inside one samples the
/// Modulator's InteriorPolicy, which pushes outwards at full nominal speed,
/// not the flow the state follows. Such stages can cancel the inward part
/// of the step exactly and make the weighted mean a fixed point of the RK4
/// map at a state where xdot is far from zero (it may even pass the
/// consistency test, the interior velocity dominating the sum), so the
/// state would sit still for the rest of the run. These stages are
/// therefore treated as inconsistent (the step is split), and at the finest
/// substep (or unsplit, max_halvings = 0) the substep is the boundary-safe
/// Euler step h k1 instead: it follows xdot, slides along the boundary
/// (Theorem 2) and always makes progress unless xdot itself stops it.
///
/// Each (sub)step is boundary-safe (BoundarySafeStep): when it is not, it
/// counts as clipped, it is first replaced by the Euler step h k1 (on a
/// boundary the modulated velocity is tangent, Theorem 2, so the Euler step
/// slides along a convex obstacle where RK4's error can point inwards and
/// block every fraction of its own step), and that is shortened to its
/// safe fraction.
///
/// Scratch is sized once: Step allocates nothing. Not thread-safe.
template <int D>
class Rk4Stepper {
 public:
  using Vector = Vec<D>;

  /// @pre 0 <= max_halvings <= SimulationOptions::kMaxHalvings.
  Rk4Stepper(int d, int max_halvings);

  /// Advances *x over [t, t + dt]; `at_x` is the modulation at (t, *x)
  /// (its velocity is k1).
  Rk4StepResult Step(const ModulatedField<D>& field, BoundarySafeStep<D>* safe,
                     double t, double dt, const Modulated<D>& at_x, Vector* x);

 private:
  enum class StageCheck { kConsistent, kInconsistent, kInside, kNonFinite };

  // Stages over h from (t, y) with k1_ given; the increment into delta_.
  // kInside: a stage point lies inside an obstacle although y does not
  // (`y_inside`: y is inside one).
  StageCheck Stages(const ModulatedField<D>& field, double t, const Vector& y,
                    double h, bool y_inside);
  // Integrates [t, t + dt] from *x by split substeps.
  bool Split(const ModulatedField<D>& field, BoundarySafeStep<D>* safe,
             double t, double dt, bool x_inside, Vector* x,
             Rk4StepResult* result);
  // Moves *y by the step of h that `check` allows (the stages' increment,
  // or the Euler step h k1 where stages landed inside), shortened to stay
  // outside; records unresolved and clipped. False if it is not finite.
  bool Advance(const Modulator<D>& modulator, BoundarySafeStep<D>* safe,
               StageCheck check, double h, Vector* y, Rk4StepResult* result);
  // The safe fraction of delta_ (h seconds) from y; on a clip, delta_
  // becomes the Euler step h k1_ first.
  double SafeFraction(const Modulator<D>& modulator, BoundarySafeStep<D>* safe,
                      const Vector& y, double h, bool* clipped);

  int max_halvings_ = 0;
  Vector f_, k1_, k2_, k3_, k4_, z_, delta_;
};

extern template class Rk4Stepper<2>;
extern template class Rk4Stepper<3>;
extern template class Rk4Stepper<Eigen::Dynamic>;

}  // namespace dsavoid
