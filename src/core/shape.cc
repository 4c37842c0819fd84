#include "dsavoid/core/shape.h"

#include <cmath>

#include "dsavoid/core/check.h"
#include "dsavoid/core/types.h"

namespace dsavoid {

Shape::Shape(int dimension) : dimension_(dimension) {
  DSAVOID_THROW_UNLESS(dimension >= 2 && dimension <= kMaxDynamicDimension,
                       dimension);
}

bool Shape::QuadraticWeights(Eigen::Ref<Eigen::VectorXd>) const {
  return false;
}

bool Shape::RadialLowerBound(double*, double*) const { return false; }

std::unique_ptr<Shape> Shape::InflatedCopy(const Eigen::VectorXd& eta) const {
  DSAVOID_THROW_UNLESS(eta.size() == dimension(), eta.size(), dimension());
  return nullptr;
}

Eigen::VectorXd Shape::SurfacePoint(
    const Eigen::Ref<const Eigen::VectorXd>& u_S) const {
  DSAVOID_THROW_UNLESS(u_S.size() == dimension(), u_S.size(), dimension());
  const double norm = u_S.norm();
  DSAVOID_THROW_UNLESS(std::isfinite(norm) && norm > 0, norm);
  const Eigen::VectorXd u = u_S / norm;
  // Gamma is monotone along the ray (Shape contract): bracket, then bisect.
  double lo = 0.0;
  double hi = 1.0;
  Eigen::VectorXd p = hi * u;
  for (int i = 0; i < 2000 && Gamma(p) < 1.0; ++i) {
    lo = hi;
    hi *= 2.0;
    p = hi * u;
  }
  for (int i = 0; i < 200 && hi - lo > 1e-13 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    p = mid * u;
    (Gamma(p) < 1.0 ? lo : hi) = mid;
  }
  return hi * u;
}

}  // namespace dsavoid
