#pragma once
/// @file
/// Superquadric obstacle in 3-D (Barr's inside-outside function), the shape
/// fitted to point-cloud clusters by the perception stage (issue 4).

#include <memory>
#include <string>

#include <Eigen/Core>

#include "dsavoid/core/shape.h"

namespace dsavoid {

/// Smallest exponent eps accepted by Superquadric (see the class comment).
inline constexpr double kSuperquadricEpsMin = 0.1;
/// Largest exponent eps accepted by Superquadric (see the class comment).
inline constexpr double kSuperquadricEpsMax = 1.9;

/// Volume of the superquadric with `axes` and exponents eps1, eps2 (the
/// formula of Superquadric), without constructing one or checking ranges.
double SuperquadricVolume(const Eigen::Vector3d& axes, double eps1,
                          double eps2);

/// The boundary function, in the shape frame S (x, y, z):
///
///   Gamma(x) = F(x) = ((|x|/a1)^(2/e2) + (|y|/a2)^(2/e2))^(e2/e1)
///                     + (|z|/a3)^(2/e1),
///
/// with axes a1, a2, a3 > 0 (scene units) and exponents e1 (along z) and
/// e2 (in the x-y plane). e = 1 is round, e -> 0 square, e = 2 a diamond.
/// For e1 = e2 = 1/p, F = sum_i (|x_i|/a_i)^(2p): the paper's
/// superellipsoid of Sec. 3.2 with power p (Superellipsoid).
///
/// Shape contract (Shape), with r = 2/e2 and q = 2/e1:
/// - F is positively homogeneous of degree q: F(t x) = t^q F(x), so
///   Gamma(0) = 0 and Gamma grows strictly along every ray.
/// - Convexity: g(x, y) = ((|x|/a1)^r + (|y|/a2)^r)^(1/r) is a norm iff
///   r >= 1, and F = g^q + (|z|/a3)^q is then convex iff q >= 1 (t^q is
///   convex and increasing on t >= 0). So F is convex iff e1 <= 2 and
///   e2 <= 2.
/// - C1: (|z|/a3)^q is C1 across z = 0 iff q > 1; g is differentiable off
///   the z axis, across x = 0 or y = 0, iff r > 1 (dg/dx ~ |x|^(r-1)); on
///   the z axis g^q is C1 because q > 1 (its gradient is O(g^(q-1)) -> 0).
///   So F is C1 iff e1 < 2 and e2 < 2; at e = 2 it has creases.
/// The exact condition is therefore 0 < e1, e2 < 2. The constructor
/// enforces the tighter kSuperquadricEpsMin <= e <= kSuperquadricEpsMax
/// ([0.1, 1.9]): near 2 the gradient is barely continuous (Holder exponent
/// 2/e - 1 -> 0), near 0 the exponents 2/e (up to 20 here) make F
/// numerically a box with no usable smoothness.
///
/// Volume (Jaklic et al., with the Beta function B):
///   V = 2 a1 a2 a3 e1 e2 B(e1/2 + 1, e1) B(e2/2, e2/2).
///
/// Evaluation is overflow-safe: F and its gradient are computed at the point
/// rescaled to max_i |x_i|/a_i = 1 and scaled back by homogeneity, so F is
/// exact wherever it is below kGammaMax (clamped above). Where the largest
/// gradient entry is outside [1e-150, 1e150] (far outside, or deep inside
/// near the origin), so that its squared norm would over- or underflow, a
/// positive multiple of the gradient is returned instead. No NaN at the origin
/// or on the coordinate planes (the gradient components vanish there). Gamma
/// and GammaAndGradient throw std::invalid_argument on vectors that do not have
/// 3 entries.
class Superquadric final : public Shape {
 public:
  /// @param axes a1, a2, a3 in scene units: finite, > 0, with finite 1/a.
  /// @param eps1 e1 in [kSuperquadricEpsMin, kSuperquadricEpsMax].
  /// @param eps2 e2 in [kSuperquadricEpsMin, kSuperquadricEpsMax].
  /// @throws std::invalid_argument on a value out of range.
  Superquadric(const Eigen::Vector3d& axes, double eps1, double eps2);

  const Eigen::Vector3d& axes() const { return axes_; }
  double eps1() const { return eps1_; }
  double eps2() const { return eps2_; }

  /// Volume enclosed by Gamma = 1 (formula above), in scene units cubed.
  double Volume() const;

  /// The radial gauge Phi(x) = F(x)^(e1/2), positively homogeneous of
  /// degree 1 (Phi(t x) = t Phi(x)): the surface point on the ray through
  /// x_S is x_S / Phi(x_S), and scaling the axes by s puts x_S on the
  /// surface for s = Phi(x_S). Overflow-safe and not clamped: with
  /// u_i = |x_i| / a_i = L w_i, max w = 1,
  ///   Phi = L ((w1^r + w2^r)^(q/r) + w3^q)^(1/q),  q = 2/e1, r = 2/e2.
  /// Phi(0) = 0.
  double RadialGauge(const Eigen::Vector3d& x_S) const;

  /// The same shape with every axis multiplied by `scale`; its Gamma is
  /// scale^(-2/e1) Gamma(x) (F is homogeneous in the axes).
  /// @throws std::invalid_argument unless scale is finite and > 0, and the
  ///   scaled axes are valid.
  Superquadric Scaled(double scale) const;

  std::string type_name() const override { return "superquadric"; }
  double Gamma(const Eigen::Ref<const Eigen::VectorXd>& x_S) const override;
  double GammaAndGradient(const Eigen::Ref<const Eigen::VectorXd>& x_S,
                          Eigen::Ref<Eigen::VectorXd> grad_S) const override;
  std::unique_ptr<Shape> Clone() const override;
  bool RadialLowerBound(double* radius, double* degree) const override;

 private:
  // Gamma, and the gradient if `grad` is non-null (size 3).
  double Evaluate(const Eigen::Ref<const Eigen::VectorXd>& x_S,
                  double* grad) const;

  Eigen::Vector3d axes_;
  Eigen::Vector3d inv_axes_;
  double eps1_;
  double eps2_;
  double q_;  // 2 / e1
  double r_;  // 2 / e2
};

}  // namespace dsavoid
