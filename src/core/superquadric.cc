#include "dsavoid/core/superquadric.h"

#include <algorithm>
#include <cmath>

#include "dsavoid/core/check.h"

namespace dsavoid {
namespace {

// Outside [kSmallestGradient, kLargestGradient] (largest entry) the squared
// norm of a gradient under- or overflows, so it could not be normalised: a
// rescaled gradient is returned instead.
constexpr double kSmallestGradient = 1e-150;
constexpr double kLargestGradient = 1e150;

double Beta(double x, double y) {
  return std::exp(std::lgamma(x) + std::lgamma(y) - std::lgamma(x + y));
}

}  // namespace

Superquadric::Superquadric(const Eigen::Vector3d& axes, double eps1,
                           double eps2)
    : Shape(3), axes_(axes), eps1_(eps1), eps2_(eps2) {
  for (int i = 0; i < 3; ++i) {
    const double a = axes[i];
    DSAVOID_THROW_UNLESS(std::isfinite(a) && a > 0 && std::isfinite(1.0 / a), i,
                         a);
  }
  // 0 < e < 2 is the exact convex-and-C1 range (class comment); the bounds
  // keep a margin on both sides.
  DSAVOID_THROW_UNLESS(
      eps1 >= kSuperquadricEpsMin && eps1 <= kSuperquadricEpsMax, eps1);
  DSAVOID_THROW_UNLESS(
      eps2 >= kSuperquadricEpsMin && eps2 <= kSuperquadricEpsMax, eps2);
  inv_axes_ = axes_.cwiseInverse();
  q_ = 2.0 / eps1_;
  r_ = 2.0 / eps2_;
}

double SuperquadricVolume(const Eigen::Vector3d& axes, double eps1,
                          double eps2) {
  return 2.0 * axes.prod() * eps1 * eps2 * Beta(0.5 * eps1 + 1.0, eps1) *
         Beta(0.5 * eps2, 0.5 * eps2);
}

double Superquadric::Volume() const {
  return SuperquadricVolume(axes_, eps1_, eps2_);
}

double Superquadric::RadialGauge(const Eigen::Vector3d& x_S) const {
  const Eigen::Vector3d u = x_S.cwiseAbs().cwiseProduct(inv_axes_);
  const double L = u.maxCoeff();
  if (L == 0.0) return 0.0;
  const Eigen::Vector3d w = u / L;
  const double m = std::max(w[0], w[1]);
  // pow(1, y) = 1 exactly: one of w[0] / m, w[1] / m and one of w is 1
  // (a quotient of a number by itself), so those powers are not taken (the
  // same value, bit for bit, at a fifth of the cost of the call).
  const auto power = [](double x, double y) {
    return x == 1.0 ? 1.0 : std::pow(x, y);
  };
  double f = 0.0;
  if (m > 0.0) {
    const double sum = power(w[0] / m, r_) + power(w[1] / m, r_);
    f = power(m * power(sum, 1.0 / r_), q_);
  }
  if (w[2] > 0.0) f += power(w[2], q_);
  return L * power(f, 1.0 / q_);
}

Superquadric Superquadric::Scaled(double scale) const {
  DSAVOID_THROW_UNLESS(std::isfinite(scale) && scale > 0, scale);
  return Superquadric(scale * axes_, eps1_, eps2_);
}

double Superquadric::Evaluate(const Eigen::Ref<const Eigen::VectorXd>& x_S,
                              double* grad) const {
  const double s = x_S.cwiseAbs().maxCoeff();
  if (s == 0.0) {
    if (grad != nullptr) grad[0] = grad[1] = grad[2] = 0.0;
    return 0.0;
  }
  // u_i = |x_i| / a_i = L v_i with max_i v_i = 1. The products below stay
  // finite: |x_i| / s <= 1 and 1/a_i is finite.
  double v[3];
  for (int i = 0; i < 3; ++i) v[i] = (std::abs(x_S[i]) / s) * inv_axes_[i];
  const double lp = std::max({v[0], v[1], v[2]});
  for (double& vi : v) vi /= lp;
  const double L = s * lp;  // may be +inf; then Gamma is clamped anyway

  // F(v) and dF/dv (v >= 0, max v = 1, so F(v) is in [1, 2^(q/r) + 1]).
  double dv[3] = {0.0, 0.0, 0.0};
  double f_v = 0.0;
  const double m = std::max(v[0], v[1]);
  if (m > 0.0) {
    const double w0 = v[0] / m;
    const double w1 = v[1] / m;
    const double t0 = std::pow(w0, r_);
    const double t1 = std::pow(w1, r_);
    const double sum = t0 + t1;  // in [1, 2]
    const double sum_pow = std::pow(sum, q_ / r_);
    const double m_pow = std::pow(m, q_);
    f_v += m_pow * sum_pow;
    if (grad != nullptr) {
      // dF/dv0 = q S^(q/r - 1) w0^(r - 1) m^(q - 1); w^(r-1) -> 0 as w -> 0
      // because r > 1.
      const double common = q_ * (sum_pow / sum) * (m_pow / m);
      dv[0] = w0 > 0.0 ? common * (t0 / w0) : 0.0;
      dv[1] = w1 > 0.0 ? common * (t1 / w1) : 0.0;
    }
  }
  if (v[2] > 0.0) {
    const double tz = std::pow(v[2], q_);
    f_v += tz;
    if (grad != nullptr) dv[2] = q_ * tz / v[2];
  }

  const double gamma =
      std::isfinite(L) ? std::min(std::pow(L, q_) * f_v, kGammaMax) : kGammaMax;
  if (grad == nullptr) return gamma;

  // dGamma/dx_i = sign(x_i) L^(q-1) dF/dv_i / a_i (degree q - 1 in u).
  double g[3];
  for (int i = 0; i < 3; ++i) g[i] = dv[i] * inv_axes_[i];
  if (!(std::isfinite(g[0]) && std::isfinite(g[1]) && std::isfinite(g[2]))) {
    const double inv_max = 1.0 / inv_axes_.maxCoeff();
    for (int i = 0; i < 3; ++i) g[i] = dv[i] * (inv_axes_[i] * inv_max);
  } else {
    const double factor = std::pow(L, q_ - 1.0);
    double scaled[3];
    bool ok = std::isfinite(factor);
    double largest = 0.0;
    for (int i = 0; i < 3 && ok; ++i) {
      scaled[i] = factor * g[i];
      ok = std::isfinite(scaled[i]);
      largest = std::max(largest, std::abs(scaled[i]));
    }
    if (ok && largest >= kSmallestGradient && largest <= kLargestGradient) {
      for (int i = 0; i < 3; ++i) g[i] = scaled[i];
    }
    // Otherwise keep g: a positive multiple of the true gradient.
  }
  for (int i = 0; i < 3; ++i) grad[i] = x_S[i] < 0.0 ? -g[i] : g[i];
  return gamma;
}

double Superquadric::Gamma(const Eigen::Ref<const Eigen::VectorXd>& x_S) const {
  DSAVOID_THROW_UNLESS(x_S.size() == 3, x_S.size());
  return Evaluate(x_S, nullptr);
}

double Superquadric::GammaAndGradient(
    const Eigen::Ref<const Eigen::VectorXd>& x_S,
    Eigen::Ref<Eigen::VectorXd> grad_S) const {
  DSAVOID_THROW_UNLESS(x_S.size() == 3 && grad_S.size() == 3, x_S.size(),
                       grad_S.size());
  double g[3];
  const double gamma = Evaluate(x_S, g);
  for (int i = 0; i < 3; ++i) grad_S[i] = g[i];
  return gamma;
}

// F is positively homogeneous of degree q = 2 / e1, and on the surface
// |x| <= a1, |y| <= a2, |z| <= a3 (each of the three terms bounds one of
// them by F = 1), so with y the surface point on the ray of x,
// F(x) = (|x| / |y|)^q >= (|x| / |a|)^q.
bool Superquadric::RadialLowerBound(double* radius, double* degree) const {
  *radius = axes_.norm();
  *degree = q_;
  return true;
}

std::unique_ptr<Shape> Superquadric::Clone() const {
  return std::make_unique<Superquadric>(*this);
}

}  // namespace dsavoid
