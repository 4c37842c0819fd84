#pragma once
// Synthetic clusters for the perception tests: points with outward normals
// on boxes, cylinders and superquadrics, posed, with noise, outliers and
// single-view visibility.

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Dense>

#include "dsavoid/core/constants.h"
#include "dsavoid/core/superquadric.h"

namespace dsavoid {
namespace testing {

// Points and outward unit normals in the object frame O.
struct Sample {
  Eigen::Matrix3Xd points;
  Eigen::Matrix3Xd normals;
};

// The true object: one of three kinds, in the object frame O.
struct TrueShape {
  enum Kind { kBox, kCylinder, kSuperquadric } kind = kBox;
  Eigen::Vector3d half = Eigen::Vector3d::Ones();  // box/cylinder (r, r, h/2)
  double eps1 = 1.0, eps2 = 1.0;                   // superquadric only

  double Volume() const {
    switch (kind) {
      case kBox:
        return 8.0 * half.prod();
      case kCylinder:
        return kPi * half[0] * half[0] * 2.0 * half[2];
      case kSuperquadric:
        return Superquadric(half, eps1, eps2).Volume();
    }
    return 0.0;
  }
};

inline Eigen::Vector3d RandomUnit(std::mt19937* rng) {
  std::normal_distribution<double> normal;
  Eigen::Vector3d u(normal(*rng), normal(*rng), normal(*rng));
  return u.normalized();
}

// n points on the surface (area-uniform for boxes and cylinders, radial
// projection of uniform directions for superquadrics).
inline Sample SampleSurface(const TrueShape& shape, int n, std::mt19937* rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Sample s;
  s.points.resize(3, n);
  s.normals.resize(3, n);
  const Eigen::Vector3d& h = shape.half;
  if (shape.kind == TrueShape::kBox) {
    const double area[3] = {h[1] * h[2], h[0] * h[2], h[0] * h[1]};
    std::discrete_distribution<int> face(
        {area[0], area[0], area[1], area[1], area[2], area[2]});
    for (int i = 0; i < n; ++i) {
      const int f = face(*rng);
      const int axis = f / 2;
      const double sign = f % 2 == 0 ? 1.0 : -1.0;
      Eigen::Vector3d p(h[0] * unit(*rng), h[1] * unit(*rng),
                        h[2] * unit(*rng));
      p[axis] = sign * h[axis];
      s.points.col(i) = p;
      s.normals.col(i) = sign * Eigen::Vector3d::Unit(axis);
    }
  } else if (shape.kind == TrueShape::kCylinder) {
    const double r = h[0];
    const double side = 2 * kPi * r * 2 * h[2];
    const double cap = kPi * r * r;
    std::discrete_distribution<int> part({side, cap, cap});
    std::uniform_real_distribution<double> angle(0, 2 * kPi);
    std::uniform_real_distribution<double> unit01(0.0, 1.0);
    for (int i = 0; i < n; ++i) {
      const int k = part(*rng);
      const double a = angle(*rng);
      if (k == 0) {
        s.points.col(i) = Eigen::Vector3d(r * std::cos(a), r * std::sin(a),
                                          h[2] * unit(*rng));
        s.normals.col(i) = Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
      } else {
        const double rr = r * std::sqrt(unit01(*rng));
        const double z = k == 1 ? h[2] : -h[2];
        s.points.col(i) =
            Eigen::Vector3d(rr * std::cos(a), rr * std::sin(a), z);
        s.normals.col(i) = Eigen::Vector3d(0, 0, k == 1 ? 1.0 : -1.0);
      }
    }
  } else {
    const Superquadric sq(h, shape.eps1, shape.eps2);
    Eigen::VectorXd g(3);
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d p = sq.SurfacePoint(RandomUnit(rng));
      sq.GammaAndGradient(p, g);
      s.points.col(i) = p;
      s.normals.col(i) = g.normalized();
    }
  }
  return s;
}

// A posed cluster in frame C: x_C = center_C + R_CO x_O.
struct Cluster {
  Eigen::Matrix3Xd points_C;
  Eigen::Vector3d center_C;
  Eigen::Matrix3d R_CO;
  int num_outliers = 0;
};

struct ClusterSpec {
  TrueShape shape;
  int num_points = 2000;
  double noise_sigma = 0.0;       // absolute, along random directions
  double outlier_fraction = 0.0;  // replaced by uniform points in 1.3 x box
  bool partial = false;           // keep only points facing the viewpoint
  Eigen::Vector3d viewpoint_C = Eigen::Vector3d::Zero();
};

inline Eigen::Matrix3d RandomRotation3(std::mt19937* rng) {
  std::normal_distribution<double> normal;
  Eigen::Quaterniond q(normal(*rng), normal(*rng), normal(*rng), normal(*rng));
  return q.normalized().toRotationMatrix();
}

inline Cluster MakeCluster(const ClusterSpec& spec,
                           const Eigen::Vector3d& center_C,
                           const Eigen::Matrix3d& R_CO, std::mt19937* rng) {
  Cluster c;
  c.center_C = center_C;
  c.R_CO = R_CO;
  // Oversample for partial views, then keep the visible ones.
  const int n_surface = static_cast<int>(
      std::lround(spec.num_points * (1.0 - spec.outlier_fraction)));
  std::vector<Eigen::Vector3d> points;
  while (static_cast<int>(points.size()) < n_surface) {
    const Sample s = SampleSurface(spec.shape, n_surface, rng);
    for (int i = 0;
         i < s.points.cols() && static_cast<int>(points.size()) < n_surface;
         ++i) {
      const Eigen::Vector3d p = center_C + R_CO * s.points.col(i);
      const Eigen::Vector3d n = R_CO * s.normals.col(i);
      if (spec.partial && n.dot(spec.viewpoint_C - p) <= 0.0) continue;
      points.push_back(p);
    }
  }
  std::normal_distribution<double> noise(0.0, spec.noise_sigma);
  for (Eigen::Vector3d& p : points) {
    if (spec.noise_sigma > 0) p += noise(*rng) * RandomUnit(rng);
  }
  std::uniform_real_distribution<double> unit(-1.3, 1.3);
  const int n_out = spec.num_points - n_surface;
  for (int i = 0; i < n_out; ++i) {
    const Eigen::Vector3d h = spec.shape.half;
    points.push_back(center_C + R_CO * Eigen::Vector3d(h[0] * unit(*rng),
                                                       h[1] * unit(*rng),
                                                       h[2] * unit(*rng)));
  }
  c.num_outliers = n_out;
  std::shuffle(points.begin(), points.end(), *rng);
  c.points_C.resize(3, static_cast<int>(points.size()));
  for (size_t i = 0; i < points.size(); ++i) c.points_C.col(i) = points[i];
  return c;
}

}  // namespace testing
}  // namespace dsavoid
