#pragma once
// Private to the perception stage (Ceres appears only in its .cc files and
// here): the cost functor of the superquadric fit and the rotation
// manifold it is optimised on.

#include <cmath>

#include <ceres/manifold.h>
#include <ceres/sized_cost_function.h>

#include <Eigen/Core>

namespace dsavoid {
namespace internal {

// Parameter block sizes of SuperquadricRadialCost.
inline constexpr int kShapeBlockSize = 5;   // a1, a2, a3, e1, e2
inline constexpr int kTranslationSize = 3;  // t: centre in the fit frame
inline constexpr int kRotationSize = 9;     // R (column-major 3x3)

// Radial (Euclidean, along the ray from the centre) distance of one point p
// to the superquadric surface with pose (t, R), x = t + R q:
//
//   q = R^T (p - t),   F(q) = ((|q1|/a1)^(2/e2) + (|q2|/a2)^(2/e2))^(e2/e1)
//                              + (|q3|/a3)^(2/e1),
//   residual = |q| (1 - F(q)^(-e1/2)),
//
// because the surface point on the ray through q is q F^(-e1/2) (F is
// homogeneous of degree 2/e1 in q). It is negative inside and, unlike the
// algebraic F^e1 - 1, measured in length units and unbiased by the axes
// (Whaite and Ferrie; Gross and Boult, "radial Euclidean distance").
//
// The Jacobian is analytic: with Phi = F^(e1/2), T_x = (|q1|/a1)^(2/e2),
// A = T_x + T_y, G = A^(e2/e1), T_z = (|q3|/a3)^(2/e1),
//   d residual / d theta = (|q| / Phi) d ln(Phi) / d theta,
//   d ln Phi / d theta = (1/2) (d e1/d theta) ln F + (e1/2) F_theta / F,
//   F_a1 = -(2/e1) G (T_x/A) / a1,   F_a3 = -(2/e1) T_z / a3,
//   F_e1 = -(e2/e1^2) G ln A - (2/e1^2) T_z ln(|q3|/a3),
//   F_e2 = G (ln A / e1 - 2/(e1 e2) (T_x ln(|q1|/a1) + T_y ln(|q2|/a2)) / A),
//   F_q1 = (2/e1) G (T_x/A) / q1,    F_q3 = (2/e1) T_z / q3,
//   d residual / dq = (q/|q|)(1 - 1/Phi) + (|q| / Phi)(e1/2) grad_q F / F,
//   d residual / dt = -R d residual / dq,
//   d residual / dR_ji = (d residual / dq_i) (p - t)_j.
// Where a coordinate vanishes every term that carries it tends to 0 (the
// exponents 2/e > 1), and those terms are set to 0 explicitly: autodiff
// through pow(0, .) would give NaN here.
//
// The ten logarithms and exponentials of F and Phi are kept with the
// parameters they were computed at: Levenberg-Marquardt evaluates the
// residual alone at a candidate step and, once the step is taken, the
// residual and Jacobian at the same parameters, which then reuse them (the
// same values, bit for bit). Ceres evaluates one residual block at a time
// and each block owns its functor, so the cache needs no lock.
class SuperquadricRadialCost final
    : public ceres::SizedCostFunction<1, kShapeBlockSize, kTranslationSize,
                                      kRotationSize> {
 public:
  explicit SuperquadricRadialCost(const Eigen::Vector3d& point)
      : point_(point) {}

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  static constexpr int kNumParameters =
      kShapeBlockSize + kTranslationSize + kRotationSize;
  // What Evaluate computes before the Jacobian, at `parameters`.
  struct Terms {
    enum Kind { kInvalid, kCentre, kNotFinite, kOk };
    double parameters[kNumParameters];
    Kind kind = kInvalid;
    Eigen::Vector3d v, q;  // p - t, R^T (p - t)
    double norm_q, log_u[3], tx, ty, sum_xy, log_sum, g, tz, f, log_f, phi;
  };
  // Fills terms_ for `parameters` unless it holds them already.
  void Update(double const* const* parameters) const;

  Eigen::Vector3d point_;
  mutable Terms terms_;
  mutable bool have_terms_ = false;
};

// The size prior of the surface fit (SuperquadricFitOptions::size_weight):
// one residual on the shape block (a1, a2, a3, e1, e2),
//
//   residual = w (a1 a2 a3)^(1/3),
//   d residual / d a_i = residual / (3 a_i),  d residual / d e_j = 0.
//
// Evaluate fails (returns false) unless every axis is > 0.
class SizePriorCost final
    : public ceres::SizedCostFunction<1, kShapeBlockSize> {
 public:
  explicit SizePriorCost(double weight) : weight_(weight) {}

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double* a = parameters[0];
    if (!(a[0] > 0 && a[1] > 0 && a[2] > 0)) return false;
    residuals[0] = weight_ * std::cbrt(a[0] * a[1] * a[2]);
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      for (int i = 0; i < 3; ++i) {
        jacobians[0][i] = residuals[0] / (3.0 * a[i]);
      }
      jacobians[0][3] = jacobians[0][4] = 0.0;
    }
    return true;
  }

 private:
  double weight_;
};

// SO(3) stored as a column-major 3x3 matrix: Plus(R, delta) = R Exp(delta),
// Minus(S, R) = Log(R^T S) (tangent space at R, body frame).
class RotationMatrixManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 9; }
  int TangentSize() const override { return 3; }
  bool Plus(const double* x, const double* delta,
            double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x,
             double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

// The shape block (a1, a2, a3, e1, e2) as a manifold that keeps each entry
// x_i inside its open interval (lo_i, hi_i) without solver bounds (bound
// constraints make Levenberg-Marquardt crawl once an exponent sits on its
// bound, as the box and cylinder exponents do):
//   Plus(x, delta)_i = S_i(S_i^-1(x_i) + delta_i),
//   S_i(t) = lo_i + (hi_i - lo_i) / (1 + e^-t).
class ShapeManifold final : public ceres::Manifold {
 public:
  // Axes in (axis_lo, axis_hi), exponents in (eps_lo, eps_hi).
  ShapeManifold(double axis_lo, double axis_hi, double eps_lo, double eps_hi)
      : lo_{axis_lo, axis_lo, axis_lo, eps_lo, eps_lo},
        hi_{axis_hi, axis_hi, axis_hi, eps_hi, eps_hi} {}
  int AmbientSize() const override { return 5; }
  int TangentSize() const override { return 5; }
  bool Plus(const double* x, const double* delta,
            double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x,
             double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;

 private:
  double lo_[5];
  double hi_[5];
};

}  // namespace internal
}  // namespace dsavoid
