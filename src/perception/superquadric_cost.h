#pragma once
// Private to the perception stage (Ceres appears only in its .cc files and
// here): the cost functor of the superquadric fit and the rotation
// manifold it is optimised on.

#include <cmath>
#include <vector>

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <ceres/sized_cost_function.h>

#include <Eigen/Core>
#include <Eigen/Dense>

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
// The residual and Jacobian above for one point, without Ceres' cost
// function interface: SuperquadricRadialCost is one residual block of it,
// SuperquadricRadialCosts holds one per fit point in a single block.
// Evaluate follows ceres::CostFunction::Evaluate for parameter blocks
// (shape, t, R) and one residual; it fails (returns false) on invalid shape
// parameters or a non-finite F.
class SuperquadricRadialTerm {
 public:
  explicit SuperquadricRadialTerm(const Eigen::Vector3d& point)
      : point_(point) {}

  // kept: the caller knows that the last call was at the same parameters
  // (skips the comparison).
  bool Evaluate(double const* const* parameters, double* residual,
                double** jacobians, bool kept = false) const;

  static constexpr int kNumParameters =
      kShapeBlockSize + kTranslationSize + kRotationSize;

 private:
  // What Evaluate computes before the Jacobian, at `parameters`.
  struct Terms {
    enum Kind { kInvalid, kCentre, kNotFinite, kOk };
    double parameters[kNumParameters];  // the key, if `keyed`
    bool keyed = false;
    Kind kind = kInvalid;
    Eigen::Vector3d v, q;  // p - t, R^T (p - t)
    double norm_q, log_u[3], tx, ty, sum_xy, log_sum, g, tz, f, log_f, phi;
  };
  // Fills terms_ for `parameters` unless it holds them already (or kept).
  void Update(double const* const* parameters, bool kept) const;
  // Fills the terms of all its points at once (vectorised logarithms and
  // exponentials) and evaluates them with `kept`; it keeps the parameters
  // once for all of them, so their terms carry no key (`keyed` false).
  friend class SuperquadricRadialCosts;

  Eigen::Vector3d point_;
  mutable Terms terms_;
  mutable bool have_terms_ = false;
};

// One point's radial residual as a Ceres residual block (Ceres evaluates
// one block at a time and each block owns its functor, so the kept terms
// need no lock).
class SuperquadricRadialCost final
    : public ceres::SizedCostFunction<1, kShapeBlockSize, kTranslationSize,
                                      kRotationSize> {
 public:
  explicit SuperquadricRadialCost(const Eigen::Vector3d& point)
      : term_(point) {}

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    return term_.Evaluate(parameters, residuals, jacobians);
  }

 private:
  SuperquadricRadialTerm term_;
};

// The radial residuals of the first `num_points` columns of `points` under
// the Cauchy loss rho(s) = b ln(1 + s / b), b = loss_scale^2, as ONE
// residual block of num_points + 1 residuals (parameter blocks shape, t,
// R). It gives Levenberg-Marquardt what one block per point with a
// ceres::CauchyLoss gives: Ceres' loss correction for a loss with
// rho'' <= 0 (all of Cauchy's) scales residual i and its Jacobian row by
// sqrt(rho'(r_i^2)) (Triggs et al.), so residual i here is
// sqrt(rho'(r_i^2)) r_i and row i the same multiple of the point's row.
// The cost of that vector alone would be sum rho'(s_i) s_i / 2 instead of
// sum rho(s_i) / 2, so the last residual is
//   sqrt(sum rho(s_i) - sum rho'(s_i) s_i)     (>= 0: ln(1 + x) >= x/(1+x))
// with a zero Jacobian row: the cost is sum rho(s_i) / 2 (to rounding), and
// the gradient, the Gauss-Newton matrix and the model cost change are those
// of the per-point blocks. What it saves is Ceres' per-block work (a
// virtual call, a loss evaluation, the manifold products, validity checks)
// for every point at every evaluation. The logarithms and exponentials of
// all points are taken at once (Eigen's vectorised log and exp, within an
// ulp or two of std::log and std::exp). Fails if any point's term fails.
class SuperquadricRadialCosts final : public ceres::CostFunction {
 public:
  SuperquadricRadialCosts(const Eigen::Matrix3Xd& points, int num_points,
                          double loss_scale);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  static constexpr int kNumParameters = SuperquadricRadialTerm::kNumParameters;
  // Fills every term's kept values at `parameters`.
  void UpdateAll(double const* const* parameters) const;

  std::vector<SuperquadricRadialTerm> terms_;
  // Work arrays of UpdateAll, one entry per point.
  mutable Eigen::ArrayXd u_[3], log_u_[3], t_[3], sum_, log_sum_, g_, f_,
      log_f_, phi_, work_;
  ceres::CauchyLoss loss_;
  // Kept with the parameters of the last complete evaluation: rho(r_i^2)
  // and sqrt(rho'(r_i^2)) of each point.
  mutable std::vector<double> rho0_, scale_;
  mutable double kept_parameters_[kNumParameters];
  mutable bool have_kept_ = false;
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
