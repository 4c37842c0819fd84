#pragma once
/// @file
/// Superellipsoid obstacle with optionally different axes and powers on the
/// negative side of each axis (paper Sec. 3.2, Figs. 4, 9, 13a/b, 19).

#include <vector>

#include "dsavoid/core/shape.h"

namespace dsavoid {

/// The boundary function
///
///   Gamma(x) = sum_i (|x_i| / a_i(x_i))^(2 p_i(x_i)),
///
/// with a_i(x_i), p_i(x_i) = `axes[i]`, `powers[i]` where x_i >= 0 and
/// `axes_negative[i]`, `powers_negative[i]` where x_i < 0. With equal sides
/// and p_i = 1 this is the ellipsoid of Sec. 3.2; the paper's asymmetric
/// obstacles (Fig. 4: (x1/1)^2 + (x2/2)^2 for x1 > 0, (x1/3)^4 + (x2/2)^2
/// elsewhere) are one such shape.
///
/// Every power must be > 1/2: then each term is C1 across x_i = 0 (its
/// derivative vanishes there from both sides) and convex, so Gamma meets the
/// Shape contract.
class Superellipsoid final : public Shape {
 public:
  /// Symmetric superellipsoid.
  /// @param axes a_i > 0, finite, in scene units; its size is d.
  /// @param powers p_i > 1/2, finite; same size as `axes`.
  /// @throws std::invalid_argument on sizes or values out of range.
  Superellipsoid(std::vector<double> axes, std::vector<double> powers);

  /// Asymmetric superellipsoid: the `_negative` values apply where x_i < 0.
  /// @throws std::invalid_argument on sizes or values out of range.
  Superellipsoid(std::vector<double> axes, std::vector<double> powers,
                 std::vector<double> axes_negative,
                 std::vector<double> powers_negative);

  const std::vector<double>& axes() const { return axes_[0]; }
  const std::vector<double>& powers() const { return powers_[0]; }
  const std::vector<double>& axes_negative() const { return axes_[1]; }
  const std::vector<double>& powers_negative() const { return powers_[1]; }
  /// True if any negative-side axis or power differs from the positive one.
  bool is_asymmetric() const;

  std::string type_name() const override { return "superellipsoid"; }
  double Gamma(const Eigen::Ref<const Eigen::VectorXd>& x_S) const override;
  double GammaAndGradient(const Eigen::Ref<const Eigen::VectorXd>& x_S,
                          Eigen::Ref<Eigen::VectorXd> grad_S) const override;
  std::unique_ptr<Shape> Clone() const override;
  bool RadialLowerBound(double* radius, double* degree) const override;
  bool QuadraticWeights(Eigen::Ref<Eigen::VectorXd> weights) const override;

 private:
  struct Term {
    double inv_axis;  // 1 / a_i
    double two_p;     // 2 p_i
    bool quadratic;   // 2 p_i == 2: no pow() needed
  };
  // Index 0: x_i >= 0, index 1: x_i < 0.
  std::vector<double> axes_[2];
  std::vector<double> powers_[2];
  std::vector<Term> terms_[2];
};

}  // namespace dsavoid
