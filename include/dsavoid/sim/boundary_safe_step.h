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

  /// MarkOutside(x), then the largest safe fraction s in [0, 1] of delta
  /// (1 if the whole step is safe).
  double Fraction(const Modulator<D>& modulator, const Vector& x,
                  const Vector& delta);

 private:
  std::vector<char> outside_;  // Gamma_k(x) >= 1 at the step start
  Vector y_;
};

extern template class BoundarySafeStep<2>;
extern template class BoundarySafeStep<3>;
extern template class BoundarySafeStep<Eigen::Dynamic>;

}  // namespace dsavoid
