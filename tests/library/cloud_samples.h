#pragma once
// Point clouds of moving analytic obstacles for the library tests: points
// on the whole surface of an ellipsoid or a box (every side seen, as after
// merging views), with Gaussian noise.

#include <random>

#include <Eigen/Core>

#include "dsavoid/core/types.h"

namespace dsavoid {
namespace testing_clouds {

// n points on the ellipsoid of semi-axes `axes` about `center_W` (axes
// along W), noise `sigma` (m) per coordinate.
inline Eigen::Matrix3Xd Ellipsoid(const Vec<3>& center_W, const Vec<3>& axes,
                                  int n, double sigma, std::mt19937* rng) {
  std::normal_distribution<double> normal;
  std::normal_distribution<double> noise(0.0, sigma);
  Eigen::Matrix3Xd points(3, n);
  for (int j = 0; j < n; ++j) {
    Vec<3> u(normal(*rng), normal(*rng), normal(*rng));
    u.normalize();
    const Vec<3> p = center_W + axes.cwiseProduct(u);
    points.col(j) = p + Vec<3>(noise(*rng), noise(*rng), noise(*rng));
  }
  return points;
}

// n points on the faces of the box of half-sizes `half` about `center_W`.
inline Eigen::Matrix3Xd Box(const Vec<3>& center_W, const Vec<3>& half, int n,
                            double sigma, std::mt19937* rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_int_distribution<int> face(0, 5);
  std::normal_distribution<double> noise(0.0, sigma);
  Eigen::Matrix3Xd points(3, n);
  for (int j = 0; j < n; ++j) {
    Vec<3> u(unit(*rng), unit(*rng), unit(*rng));
    const int f = face(*rng);
    u[f / 2] = f % 2 == 0 ? -1.0 : 1.0;
    points.col(j) = center_W + half.cwiseProduct(u) +
                    Vec<3>(noise(*rng), noise(*rng), noise(*rng));
  }
  return points;
}

}  // namespace testing_clouds
}  // namespace dsavoid
