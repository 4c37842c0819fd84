#include "dsavoid/sim/rk4_stepper.h"

#include <algorithm>

namespace dsavoid {
namespace {

// RK4 stages are consistent when |sum w_i k_i| >= this * sum w_i |k_i|.
constexpr double kMinStageAgreement = 0.5;
// A step with stages inside an obstacle must advance at least this part of
// the Euler step h k1 along k1.
constexpr double kMinProgress = 0.5;

}  // namespace

template <int D>
Rk4Stepper<D>::Rk4Stepper(int d, int max_halvings)
    : max_halvings_(max_halvings) {
  f_ = k1_ = k2_ = k3_ = k4_ = z_ = delta_ = Vector::Zero(d);
}

template <int D>
typename Rk4Stepper<D>::StageCheck Rk4Stepper<D>::Stages(
    const ModulatedField<D>& field, double t, const Vector& y, double h,
    bool y_inside) {
  Modulated<D> m;
  // A stage point inside an obstacle that y is outside of samples the
  // InteriorPolicy, not the flow outside: the stages then describe no
  // trajectory of the modulated DS.
  bool inside = false;
  z_ = y + (0.5 * h) * k1_;
  if (!field.Evaluate(t + 0.5 * h, z_, &f_, &m)) return StageCheck::kNonFinite;
  inside |= m.status == PointStatus::kInside;
  k2_ = m.velocity;
  z_ = y + (0.5 * h) * k2_;
  if (!field.Evaluate(t + 0.5 * h, z_, &f_, &m)) return StageCheck::kNonFinite;
  inside |= m.status == PointStatus::kInside;
  k3_ = m.velocity;
  z_ = y + h * k3_;
  if (!field.Evaluate(t + h, z_, &f_, &m)) return StageCheck::kNonFinite;
  inside |= m.status == PointStatus::kInside;
  k4_ = m.velocity;
  delta_ = (h / 6.0) * (k1_ + 2.0 * k2_ + 2.0 * k3_ + k4_);
  // Only where they stop the step (it advances less than half the Euler
  // step along k1): elsewhere the step stays the classic one.
  if (inside && !y_inside &&
      delta_.dot(k1_) < kMinProgress * h * k1_.squaredNorm()) {
    return StageCheck::kInside;
  }
  const double spread =
      k1_.norm() + 2.0 * k2_.norm() + 2.0 * k3_.norm() + k4_.norm();
  return delta_.norm() * 6.0 < kMinStageAgreement * h * spread
             ? StageCheck::kInconsistent
             : StageCheck::kConsistent;
}

template <int D>
double Rk4Stepper<D>::SafeFraction(const Modulator<D>& modulator,
                                   BoundarySafeStep<D>* safe, const Vector& y,
                                   double h, bool* clipped) {
  double s = safe->Fraction(modulator, y, delta_);
  if (s < 1.0) {
    *clipped = true;
    // RK4's error may point inwards where the exact flow slides along
    // the boundary, and then no fraction of the step is safe; the Euler
    // step follows the tangent there (Theorem 2) and stays outside.
    delta_ = h * k1_;
    s = safe->Fraction(modulator, y, delta_);
  }
  return s;
}

template <int D>
bool Rk4Stepper<D>::Advance(const Modulator<D>& modulator,
                            BoundarySafeStep<D>* safe, StageCheck check,
                            double h, Vector* y, Rk4StepResult* result) {
  if (check == StageCheck::kInconsistent) result->unresolved = true;
  if (check == StageCheck::kInside) delta_ = h * k1_;  // see the class
  if (!delta_.allFinite() || !(*y + delta_).allFinite()) return false;
  SafeFraction(modulator, safe, *y, h, &result->clipped);
  *y = safe->end();  // *y + s delta, or its round-off lift
  return true;
}

template <int D>
bool Rk4Stepper<D>::Split(const ModulatedField<D>& field,
                          BoundarySafeStep<D>* safe, double t0, double dt,
                          bool x_inside, Vector* x, Rk4StepResult* result) {
  // Time in units of the finest substep dt / 2^max_halvings.
  const long units = 1L << max_halvings_;
  const double unit = dt / static_cast<double>(units);
  long done = 0;
  long size = units / 2;
  Vector y = *x;        // inline storage: no allocation for D = 2, 3, <= 16
  bool have_k1 = true;  // k1_ is the field at *x, from the whole step
  bool y_inside = x_inside;
  while (done < units) {
    size = std::min(size, units - done);
    const double t = t0 + done * unit;
    const double h = size * unit;
    if (!have_k1) {
      Modulated<D> m;
      if (!field.Evaluate(t, y, &f_, &m)) return false;
      k1_ = m.velocity;
      y_inside = m.status == PointStatus::kInside;
      have_k1 = true;
    }
    const StageCheck check = Stages(field, t, y, h, y_inside);
    if (check == StageCheck::kNonFinite) return false;
    const bool consistent = check == StageCheck::kConsistent;
    if (!consistent && size > 1) {
      size /= 2;
      continue;
    }
    if (!Advance(field.modulator(), safe, check, h, &y, result)) return false;
    have_k1 = false;
    done += size;
    ++result->substeps;
    if (consistent && size < units / 2 && done % (2 * size) == 0) size *= 2;
  }
  *x = y;
  return true;
}

template <int D>
Rk4StepResult Rk4Stepper<D>::Step(const ModulatedField<D>& field,
                                  BoundarySafeStep<D>* safe, double t,
                                  double dt, const Modulated<D>& at_x,
                                  Vector* x) {
  Rk4StepResult result;
  k1_ = at_x.velocity;
  const bool x_inside = at_x.status == PointStatus::kInside;
  const StageCheck check = Stages(field, t, *x, dt, x_inside);
  if (check == StageCheck::kNonFinite) {
    result.finite = false;
    return result;
  }
  if (check != StageCheck::kConsistent && max_halvings_ > 0) {
    // The stages disagree: integrate the step by finer substeps.
    result.finite = Split(field, safe, t, dt, x_inside, x, &result);
    return result;  // *x kept if not finite
  }
  Vector y = *x;  // *x kept if the step is not finite
  result.finite = Advance(field.modulator(), safe, check, dt, &y, &result);
  if (result.finite) *x = y;
  return result;
}

template class Rk4Stepper<2>;
template class Rk4Stepper<3>;
template class Rk4Stepper<Eigen::Dynamic>;

}  // namespace dsavoid
