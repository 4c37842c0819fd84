#pragma once
// Two samplings of a superquadric surface for the single-object tests:
// parametric (uniform in the angles eta, omega of the classic
// parametrisation, so dense along edges and at corners for small exponents)
// and area-uniform (triangles of a fine parametric grid picked by area, a
// uniform point in the triangle, projected radially onto the surface).

#include <cmath>
#include <random>
#include <tuple>
#include <vector>

#include <Eigen/Dense>

#include "dsavoid/core/constants.h"
#include "dsavoid/core/superquadric.h"

namespace dsavoid {
namespace testing {

enum class Sampling { kParametric, kAreaUniform };

inline const char* ToString(Sampling s) {
  return s == Sampling::kParametric ? "parametric" : "area-uniform";
}

// sign(c) |c|^e.
inline double SignedPower(double c, double e) {
  return std::copysign(std::pow(std::abs(c), e), c);
}

// The surface point at (eta, omega), eta in [-pi/2, pi/2] (latitude, along
// z), omega in [-pi, pi).
inline Eigen::Vector3d ParametricPoint(const Superquadric& sq, double eta,
                                       double omega) {
  const Eigen::Vector3d& a = sq.axes();
  const double ce = SignedPower(std::cos(eta), sq.eps1());
  return Eigen::Vector3d(a[0] * ce * SignedPower(std::cos(omega), sq.eps2()),
                         a[1] * ce * SignedPower(std::sin(omega), sq.eps2()),
                         a[2] * SignedPower(std::sin(eta), sq.eps1()));
}

// n points on the surface of `sq` (its own frame).
inline Eigen::Matrix3Xd SampleSuperquadric(const Superquadric& sq, int n,
                                           Sampling sampling,
                                           std::mt19937* rng) {
  Eigen::Matrix3Xd points(3, n);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  if (sampling == Sampling::kParametric) {
    for (int i = 0; i < n; ++i) {
      const double eta = kPi * (unit(*rng) - 0.5);
      const double omega = 2.0 * kPi * (unit(*rng) - 0.5);
      points.col(i) = ParametricPoint(sq, eta, omega);
    }
    return points;
  }
  constexpr int kRings = 96, kSegments = 192;
  std::vector<Eigen::Vector3d> grid((kRings + 1) * kSegments);
  for (int i = 0; i <= kRings; ++i) {
    for (int j = 0; j < kSegments; ++j) {
      grid[i * kSegments + j] = ParametricPoint(
          sq, kPi * (double(i) / kRings - 0.5), 2.0 * kPi * j / kSegments);
    }
  }
  std::vector<Eigen::Vector3d> a, b, c;
  std::vector<double> area;
  for (int i = 0; i < kRings; ++i) {
    for (int j = 0; j < kSegments; ++j) {
      const int j1 = (j + 1) % kSegments;
      const Eigen::Vector3d& p00 = grid[i * kSegments + j];
      const Eigen::Vector3d& p01 = grid[i * kSegments + j1];
      const Eigen::Vector3d& p10 = grid[(i + 1) * kSegments + j];
      const Eigen::Vector3d& p11 = grid[(i + 1) * kSegments + j1];
      for (const auto& [x, y, z] :
           {std::make_tuple(p00, p01, p11), std::make_tuple(p00, p11, p10)}) {
        const double s = 0.5 * (y - x).cross(z - x).norm();
        if (s <= 0) continue;
        a.push_back(x);
        b.push_back(y);
        c.push_back(z);
        area.push_back(s);
      }
    }
  }
  std::discrete_distribution<int> pick(area.begin(), area.end());
  for (int i = 0; i < n; ++i) {
    const int t = pick(*rng);
    double u = unit(*rng), v = unit(*rng);
    if (u + v > 1) {
      u = 1 - u;
      v = 1 - v;
    }
    const Eigen::Vector3d p = a[t] + u * (b[t] - a[t]) + v * (c[t] - a[t]);
    points.col(i) = p / sq.RadialGauge(p);
  }
  return points;
}

}  // namespace testing
}  // namespace dsavoid
