#pragma once
/// @file
/// Hyper-sphere obstacle (paper Sec. 3.1, Eqs. 4-6).

#include "dsavoid/core/shape.h"

namespace dsavoid {

/// A d-dimensional hyper-sphere of radius r about the reference point:
///
///   Gamma(x) = (x^T x) / r^2,
///
/// the boundary function for which Table 1 reduces to the modulation matrix
/// of Eq. (6): lambda_1 = 1 - r^2 / x^T x (Eq. 33).
class Sphere final : public Shape {
 public:
  /// @param dimension d, 2 <= d <= 16.
  /// @param radius r in scene units, finite and > 0.
  /// @throws std::invalid_argument on a bad dimension or radius.
  Sphere(int dimension, double radius);

  double radius() const { return radius_; }

  std::string type_name() const override { return "sphere"; }
  double Gamma(const Eigen::Ref<const Eigen::VectorXd>& x_S) const override;
  double GammaAndGradient(const Eigen::Ref<const Eigen::VectorXd>& x_S,
                          Eigen::Ref<Eigen::VectorXd> grad_S) const override;
  std::unique_ptr<Shape> Clone() const override;
  bool RadialLowerBound(double* radius, double* degree) const override;
  bool QuadraticWeights(Eigen::Ref<Eigen::VectorXd> weights) const override;

 private:
  double radius_;
  double inv_r2_;
};

}  // namespace dsavoid
