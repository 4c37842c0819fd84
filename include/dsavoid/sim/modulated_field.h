#pragma once
/// @file
/// The modulated field xdot = M(x) (f(t, x) - v_o) + v_o of a nominal DS and
/// a Modulator (paper Eq. 19, 27), as one call: what every stepping
/// mechanism of the simulator evaluates.

#include "dsavoid/core/modulator.h"
#include "dsavoid/core/types.h"
#include "dsavoid/sim/dynamics.h"

namespace dsavoid {

/// A non-owning view of a DS and a Modulator (both must outlive it). Cheap
/// to build (two references); allocates nothing.
template <int D>
class ModulatedField {
 public:
  using Vector = Vec<D>;

  ModulatedField(const Dynamics& dynamics, const Modulator<D>& modulator)
      : dynamics_(dynamics), modulator_(modulator) {}

  /// f(t, x) into *f and the modulated velocity (with gamma_min, closest
  /// obstacle, status) into *m. @return false, with *m untouched, if f is
  /// not finite.
  bool Evaluate(double t, const Vector& x, Vector* f, Modulated<D>* m) const {
    dynamics_.Evaluate(t, x, *f);
    if (!f->allFinite()) return false;
    *m = modulator_.Modulate(x, *f);
    return true;
  }

  const Dynamics& dynamics() const { return dynamics_; }
  const Modulator<D>& modulator() const { return modulator_; }

 private:
  const Dynamics& dynamics_;
  const Modulator<D>& modulator_;
};

}  // namespace dsavoid
