#pragma once
// Shared helpers of the core tests: random obstacles and boundary points.

#include <memory>
#include <random>
#include <vector>

#include <Eigen/Dense>

#include "dsavoid/core/obstacle.h"
#include "dsavoid/core/polytope.h"
#include "dsavoid/core/sphere.h"
#include "dsavoid/core/superellipsoid.h"
#include "dsavoid/core/superquadric.h"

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
  if (!obstacle.uses_inflated_copy()) {
    return obstacle.center() + obstacle.rotation() * scaled;
  }
  // The inflated copy's surface along the same ray (Gamma grows along it):
  // bisection to the last bit.
  const Vec<D> ray = obstacle.rotation() * scaled;
  double lo = 0.0, hi = 1.0;
  while (obstacle.Gamma(obstacle.center() + hi * ray) <= 1.0) hi *= 2.0;
  for (int i = 0; i < 200 && lo < hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    (obstacle.Gamma(obstacle.center() + mid * ray) <= 1.0 ? lo : hi) = mid;
  }
  return obstacle.center() + lo * ray;
}

inline Eigen::VectorXd RandomDirection(int d, std::mt19937* rng) {
  std::normal_distribution<double> normal;
  Eigen::VectorXd u(d);
  for (int i = 0; i < d; ++i) u[i] = normal(*rng);
  return u.normalized();
}

// Mixed random scenes (of the culling and ignoring tests): shapes of every
// kind the core has, random poses, anisotropic eta, rho, tail effects and
// velocities.
inline std::unique_ptr<Shape> RandomMixedShape(std::mt19937* rng) {
  std::uniform_real_distribution<double> axis(0.05, 0.6);
  std::uniform_int_distribution<int> kind(0, 4);
  switch (kind(*rng)) {
    case 0:
      return std::make_unique<Sphere>(3, axis(*rng));
    case 1:
      return std::make_unique<Superellipsoid>(
          std::vector<double>{axis(*rng), axis(*rng), axis(*rng)},
          std::vector<double>{1.0, 1.0, 1.0});
    case 2: {
      std::uniform_real_distribution<double> power(0.6, 4.0);
      return std::make_unique<Superellipsoid>(
          std::vector<double>{axis(*rng), axis(*rng), axis(*rng)},
          std::vector<double>{power(*rng), power(*rng), power(*rng)},
          std::vector<double>{axis(*rng), axis(*rng), axis(*rng)},
          std::vector<double>{power(*rng), power(*rng), power(*rng)});
    }
    case 3: {
      std::uniform_real_distribution<double> eps(0.1, 1.9);
      return std::make_unique<Superquadric>(
          Eigen::Vector3d(axis(*rng), axis(*rng), axis(*rng)), eps(*rng),
          eps(*rng));
    }
    default: {  // a box as a polytope: no radial bound, never pre-filtered
      Eigen::MatrixXd normals(3, 6);
      normals << 1, -1, 0, 0, 0, 0, 0, 0, 1, -1, 0, 0, 0, 0, 0, 0, 1, -1;
      Eigen::VectorXd offsets(6);
      for (int j = 0; j < 6; ++j) offsets[j] = axis(*rng);
      return std::make_unique<Polytope>(normals, offsets);
    }
  }
}

inline std::vector<Obstacle<3>> RandomMixedScene(int K, double extent,
                                                 std::mt19937* rng) {
  std::uniform_real_distribution<double> coordinate(-extent, extent);
  std::uniform_real_distribution<double> eta(1.0, 2.0);
  std::uniform_real_distribution<double> rho(0.5, 4.0);
  std::uniform_real_distribution<double> speed(-0.3, 0.3);
  std::vector<Obstacle<3>> obstacles;
  for (int k = 0; k < K; ++k) {
    Obstacle<3> obstacle(RandomMixedShape(rng));
    obstacle.SetPose(
        Vec<3>(coordinate(*rng), coordinate(*rng), coordinate(*rng)),
        Mat<3>(RandomRotation(3, rng)));
    obstacle.set_safety_factor(Vec<3>(eta(*rng), eta(*rng), eta(*rng)));
    obstacle.set_reactivity(k % 3 == 0 ? 1.0 : rho(*rng));
    obstacle.set_tail_effect(k % 2 == 0);
    if (k % 4 == 0) {
      obstacle.set_velocity(Vec<3>(speed(*rng), speed(*rng), speed(*rng)));
    }
    obstacles.push_back(std::move(obstacle));
  }
  return obstacles;
}

}  // namespace testing
}  // namespace dsavoid
