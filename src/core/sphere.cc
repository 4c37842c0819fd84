#include "dsavoid/core/sphere.h"

#include <algorithm>
#include <cmath>

#include "dsavoid/core/check.h"

namespace dsavoid {

Sphere::Sphere(int dimension, double radius)
    : Shape(dimension), radius_(radius), inv_r2_(1.0 / (radius * radius)) {
  DSAVOID_THROW_UNLESS(std::isfinite(radius) && radius > 0, radius);
  DSAVOID_THROW_UNLESS(std::isfinite(inv_r2_), radius);
}

double Sphere::Gamma(const Eigen::Ref<const Eigen::VectorXd>& x_S) const {
  return std::min(x_S.squaredNorm() * inv_r2_, kGammaMax);
}

double Sphere::GammaAndGradient(const Eigen::Ref<const Eigen::VectorXd>& x_S,
                                Eigen::Ref<Eigen::VectorXd> grad_S) const {
  grad_S = (2.0 * inv_r2_) * x_S;
  if (!grad_S.allFinite()) {
    // Same direction, scaled down: only the direction is used.
    grad_S = x_S / x_S.cwiseAbs().maxCoeff();
  }
  return Gamma(x_S);
}

// Gamma = (|x| / r)^2 exactly.
bool Sphere::RadialLowerBound(double* radius, double* degree) const {
  *radius = radius_;
  *degree = 2.0;
  return true;
}

bool Sphere::QuadraticWeights(Eigen::Ref<Eigen::VectorXd> weights) const {
  weights.setConstant(inv_r2_);
  return true;
}

std::unique_ptr<Shape> Sphere::Clone() const {
  return std::make_unique<Sphere>(*this);
}

}  // namespace dsavoid
