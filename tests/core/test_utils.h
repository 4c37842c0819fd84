#pragma once
// Shared helpers of the core tests: random obstacles and boundary points.

#include <memory>
#include <random>
#include <vector>

#include <Eigen/Dense>

#include "dsavoid/core/obstacle.h"
#include "dsavoid/core/superellipsoid.h"

namespace dsavoid {
namespace testing {

// A random proper rotation in dimension d (QR of a Gaussian matrix).
inline Eigen::MatrixXd RandomRotation(int d, std::mt19937* rng) {
  std::normal_distribution<double> normal;
  Eigen::MatrixXd A(d, d);
  for (int i = 0; i < d; ++i)
    for (int j = 0; j < d; ++j) A(i, j) = normal(*rng);
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(A);
  Eigen::MatrixXd Q = qr.householderQ();
  if (Q.determinant() < 0) Q.col(0) *= -1.0;
  return Q;
}

// A random asymmetric superellipsoid obstacle with random pose, anisotropic
// safety factor and reactivity.
template <int D>
Obstacle<D> RandomObstacle(int d, std::mt19937* rng) {
  std::uniform_real_distribution<double> axis(0.5, 2.0);
  std::uniform_int_distribution<int> power(1, 3);
  std::uniform_real_distribution<double> eta(1.0, 1.5);
  std::uniform_real_distribution<double> coordinate(-3.0, 3.0);
  std::vector<double> a(d), p(d), an(d), pn(d);
  for (int i = 0; i < d; ++i) {
    a[i] = axis(*rng);
    an[i] = axis(*rng);
    p[i] = power(*rng);
    pn[i] = power(*rng);
  }
  Obstacle<D> obstacle(std::make_unique<Superellipsoid>(a, p, an, pn));
  Vec<D> c(d);
  for (int i = 0; i < d; ++i) c[i] = coordinate(*rng);
  const Eigen::MatrixXd R = RandomRotation(d, rng);
  obstacle.SetPose(c, Mat<D>(R));
  Vec<D> e(d);
  for (int i = 0; i < d; ++i) e[i] = eta(*rng);
  obstacle.set_safety_factor(e);
  obstacle.set_reactivity(std::uniform_real_distribution<double>(0.5, 3)(*rng));
  return obstacle;
}

// A world point on the inflated boundary Gamma(x~) = 1 of `obstacle`, in the
// direction u (obstacle frame).
template <int D>
Vec<D> BoundaryPoint(const Obstacle<D>& obstacle, const Eigen::VectorXd& u) {
  const Eigen::VectorXd s = obstacle.shape().SurfacePoint(u);
  const Vec<D> scaled =
      s.cwiseProduct(Eigen::VectorXd(obstacle.safety_factor()));
  return obstacle.center() + obstacle.rotation() * scaled;
}

inline Eigen::VectorXd RandomDirection(int d, std::mt19937* rng) {
  std::normal_distribution<double> normal;
  Eigen::VectorXd u(d);
  for (int i = 0; i < d; ++i) u[i] = normal(*rng);
  return u.normalized();
}

}  // namespace testing
}  // namespace dsavoid
