#pragma once
/// @file
/// Boundary-safe stepping: how much of a step keeps a state outside every
/// obstacle it is outside of.

#include <vector>

#include "dsavoid/core/modulator.h"
#include "dsavoid/core/types.h"

namespace dsavoid {

/// A step from x to x + Delta is *safe* when, for every obstacle k with
/// Gamma_k(x) >= 1, both Gamma_k(x + Delta) >= 1 and
/// Gamma_k(x + Delta / 2) >= 1 (the midpoint catches a step that would jump
/// across a thin obstacle). An unsafe step is shortened to x + s Delta, with
/// s the largest fraction found by bisection (to 1e-12 relative to
/// max(1, |x|_inf)) that is safe. Hence no state reached from outside every
/// obstacle ever has Gamma < 1, whatever the step. An obstacle that
/// contains x is not constrained (the InteriorPolicy leads out of it).
///
/// Round-off at the surface: a step whose end lies inside marked obstacles
/// by round-off only, 1 - kSurfaceRoundOff <= Gamma_k < 1 (its midpoint
/// too), is not shortened: its end is lifted out along grad Gamma_k by
/// Newton steps to Gamma_k >= 1 (a move of about 1e-12 / |grad Gamma_k|;
/// end() is the lifted point). On a flat face, e.g. of a polytope, a
/// state on the surface (Gamma = 1 to the last bit, where every clipped
/// step ends) otherwise finds every step along the face "inside" by an ulp
/// or two, so the flow along the face and Algorithm 1's tangent escape
/// (both exactly on the surface in exact arithmetic) are blocked both ways
/// and the trajectory stalls there for good (the safety soak's separated
/// 2-D stalls, docs/reliability.md).
///
/// Holds scratch sized once per Modulator (its obstacle count): Fraction
/// and StaysOutside allocate nothing. Not thread-safe.
template <int D>
class BoundarySafeStep {
 public:
  using Vector = Vec<D>;

  /// Scratch for `num_obstacles` obstacles in dimension d.
  BoundarySafeStep(int num_obstacles, int d);

  /// Records which obstacles x is outside of (Gamma_k(x) >= 1): the ones
  /// StaysOutside checks.
  void MarkOutside(const Modulator<D>& modulator, const Vector& x);

  /// True if y is outside every obstacle marked by the last MarkOutside.
  bool StaysOutside(const Modulator<D>& modulator, const Vector& y) const;

  /// Gamma_k below 1 by at most this is inside by round-off only (see the
  /// class).
  static constexpr double kSurfaceRoundOff = 1e-12;

  /// MarkOutside(x), then the largest safe fraction s in [0, 1] of delta
  /// (1 if the whole step is safe, or safe after the round-off lift of its
  /// end); end() is then the state to move to.
  double Fraction(const Modulator<D>& modulator, const Vector& x,
                  const Vector& delta);

  /// The end of the step of the last Fraction call: x + s delta, or the
  /// lifted end x + delta (see the class).
  const Vector& end() const { return end_; }

 private:
  // The end x + delta lifted out of the obstacles it lies inside by
  // round-off only, into end_; false if that does not give a safe step.
  bool LiftEnd(const Modulator<D>& modulator, const Vector& x,
               const Vector& delta);

  std::vector<char> outside_;  // Gamma_k(x) >= 1 at the step start
  Vector y_;
  Vector end_;
  Vector gradient_;
};

extern template class BoundarySafeStep<2>;
extern template class BoundarySafeStep<3>;
extern template class BoundarySafeStep<Eigen::Dynamic>;

}  // namespace dsavoid
