#include "dsavoid/core/superellipsoid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "dsavoid/core/check.h"

namespace dsavoid {
namespace {

void CheckSide(const std::vector<double>& axes,
               const std::vector<double>& powers, const char* axes_name,
               const char* powers_name, size_t d) {
  if (axes.size() != d || powers.size() != d) {
    throw std::invalid_argument(
        std::string("Superellipsoid: ") + axes_name + " and " + powers_name +
        " must both have " + std::to_string(d) + " entries, got " +
        std::to_string(axes.size()) + " and " + std::to_string(powers.size()));
  }
  for (size_t i = 0; i < d; ++i) {
    const double a = axes[i];
    const double p = powers[i];
    DSAVOID_THROW_UNLESS(std::isfinite(a) && a > 0 && std::isfinite(1.0 / a),
                         axes_name, i, a);
    // p > 1/2 keeps |x|^(2p) C1 and convex (see the class comment).
    DSAVOID_THROW_UNLESS(std::isfinite(p) && p > 0.5, powers_name, i, p);
  }
}

}  // namespace

Superellipsoid::Superellipsoid(std::vector<double> axes,
                               std::vector<double> powers)
    : Superellipsoid(axes, powers, axes, powers) {}

Superellipsoid::Superellipsoid(std::vector<double> axes,
                               std::vector<double> powers,
                               std::vector<double> axes_negative,
                               std::vector<double> powers_negative)
    : Shape(static_cast<int>(axes.size())) {
  const size_t d = axes.size();
  CheckSide(axes, powers, "axes", "powers", d);
  CheckSide(axes_negative, powers_negative, "axes_negative", "powers_negative",
            d);
  axes_[0] = std::move(axes);
  powers_[0] = std::move(powers);
  axes_[1] = std::move(axes_negative);
  powers_[1] = std::move(powers_negative);
  for (int s = 0; s < 2; ++s) {
    for (size_t i = 0; i < d; ++i) {
      const double two_p = 2.0 * powers_[s][i];
      terms_[s].push_back({1.0 / axes_[s][i], two_p, two_p == 2.0});
    }
  }
}

bool Superellipsoid::is_asymmetric() const {
  return axes_[0] != axes_[1] || powers_[0] != powers_[1];
}

double Superellipsoid::Gamma(
    const Eigen::Ref<const Eigen::VectorXd>& x_S) const {
  double sum = 0.0;
  const int d = dimension();
  for (int i = 0; i < d; ++i) {
    const double x = x_S[i];
    const Term& t = terms_[x < 0 ? 1 : 0][i];
    const double r = std::abs(x) * t.inv_axis;
    sum += t.quadratic ? r * r : std::pow(r, t.two_p);
  }
  return std::min(sum, kGammaMax);  // also maps +inf to kGammaMax
}

double Superellipsoid::GammaAndGradient(
    const Eigen::Ref<const Eigen::VectorXd>& x_S,
    Eigen::Ref<Eigen::VectorXd> grad_S) const {
  double sum = 0.0;
  bool finite = true;
  const int d = dimension();
  for (int i = 0; i < d; ++i) {
    const double x = x_S[i];
    const Term& t = terms_[x < 0 ? 1 : 0][i];
    const double ax = std::abs(x);
    const double r = ax * t.inv_axis;
    if (r == 0.0) {
      grad_S[i] = 0.0;  // 2p > 1: the derivative vanishes at x_i = 0
      continue;
    }
    const double term = t.quadratic ? r * r : std::pow(r, t.two_p);
    sum += term;
    // d/dx (|x|/a)^(2p) = sign(x) 2p (|x|/a)^(2p) / |x|.
    const double g = t.two_p * term / ax;
    grad_S[i] = x < 0 ? -g : g;
    finite = finite && std::isfinite(g);
  }
  if (!finite) {
    // Overflow: rebuild the gradient direction in log space,
    // log|g_i| = log(2p/a) + (2p - 1) log r, scaled by the largest entry.
    double log_max = -std::numeric_limits<double>::infinity();
    for (int i = 0; i < d; ++i) {
      const double x = x_S[i];
      if (x == 0.0) continue;
      const Term& t = terms_[x < 0 ? 1 : 0][i];
      const double lg = std::log(t.two_p * t.inv_axis) +
                        (t.two_p - 1.0) * std::log(std::abs(x) * t.inv_axis);
      log_max = std::max(log_max, lg);
      grad_S[i] = lg;
    }
    for (int i = 0; i < d; ++i) {
      const double x = x_S[i];
      if (x == 0.0) continue;
      const double g = std::exp(grad_S[i] - log_max);
      grad_S[i] = x < 0 ? -g : g;
    }
  }
  return std::min(sum, kGammaMax);
}

// On the surface every term is <= 1, so |x_i| <= a_i(x_i) and |x| <= R =
// |(max(a_i, a_i-))_i|. A point x with |x| >= R is x = t y with y on the
// surface along the same ray and t = |x| / |y| >= |x| / R >= 1; term i of
// Gamma(x) is t^(2 p_i) times term i of Gamma(y) >= t^q times it, q the
// smallest 2 p_i of either side, so Gamma(x) >= t^q Gamma(y) = t^q.
bool Superellipsoid::RadialLowerBound(double* radius, double* degree) const {
  double r2 = 0.0;
  double q = std::numeric_limits<double>::infinity();
  for (int i = 0; i < dimension(); ++i) {
    const double a = std::max(axes_[0][i], axes_[1][i]);
    r2 += a * a;
    q = std::min({q, 2.0 * powers_[0][i], 2.0 * powers_[1][i]});
  }
  *radius = std::sqrt(r2);
  *degree = q;
  return std::isfinite(*radius) && *radius > 0.0;
}

bool Superellipsoid::QuadraticWeights(
    Eigen::Ref<Eigen::VectorXd> weights) const {
  if (is_asymmetric()) return false;
  for (int i = 0; i < dimension(); ++i) {
    const Term& t = terms_[0][i];
    if (!t.quadratic) return false;
    weights[i] = t.inv_axis * t.inv_axis;
  }
  return true;
}

std::unique_ptr<Shape> Superellipsoid::Clone() const {
  return std::make_unique<Superellipsoid>(*this);
}

}  // namespace dsavoid
