#pragma once
// Synthetic objects and single views of them for the recognition tests and
// bench: a box, a cylinder, a mug-like cylinder with a handle (asymmetric,
// not convex), the paper's Fig. 9 drawer and mug; unknown objects (a sphere,
// boxes of other sizes). A view keeps the surface points whose normal faces
// the viewpoint and that no other part of the object hides (only the mug's
// body hides anything: its handle), with depth noise along the viewing ray.

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "dsavoid/core/constants.h"
#include "dsavoid/core/superellipsoid.h"
#include "dsavoid/geometry/surface_sampling.h"
#include "dsavoid/perception/recognition.h"
#include "synthetic_shapes.h"

namespace dsavoid {
namespace testing {

// An object of the tests, in its frame O (metres).
struct TestObject {
  std::string name;
  // n area-uniform surface points with outward normals.
  std::function<Sample(int n, std::mt19937* rng)> sample;
  // True if the segment from the surface point x_O towards the viewpoint
  // v_O is blocked by another part of the object (default: never, convex).
  std::function<bool(const Eigen::Vector3d& x_O, const Eigen::Vector3d& v_O)>
      hidden;
  double diagonal = 0.0;  // of its bounding box, for view distances
};

inline TestObject BoxObject(std::string name, const Eigen::Vector3d& half) {
  TestObject o;
  o.name = std::move(name);
  TrueShape shape;
  shape.kind = TrueShape::kBox;
  shape.half = half;
  o.sample = [shape](int n, std::mt19937* rng) {
    return SampleSurface(shape, n, rng);
  };
  o.diagonal = 2.0 * half.norm();
  return o;
}

inline TestObject CylinderObject(std::string name, double radius,
                                 double half_height) {
  TestObject o;
  o.name = std::move(name);
  TrueShape shape;
  shape.kind = TrueShape::kCylinder;
  shape.half = Eigen::Vector3d(radius, radius, half_height);
  o.sample = [shape](int n, std::mt19937* rng) {
    return SampleSurface(shape, n, rng);
  };
  o.diagonal = 2.0 * shape.half.norm();
  return o;
}

// A core Shape's surface (SampleShapeSurface), seeded from rng.
inline TestObject ShapeObject(std::string name,
                              std::shared_ptr<const Shape> shape,
                              double diagonal) {
  TestObject o;
  o.name = std::move(name);
  o.sample = [shape](int n, std::mt19937* rng) {
    const SurfaceSamples s = SampleShapeSurface(*shape, n, (*rng)());
    return Sample{s.points, s.normals};
  };
  o.diagonal = diagonal;
  return o;
}

// The paper's Fig. 9 drawer: (x1/0.4)^4 + (x2/0.4)^8 + (x3/0.6)^4 = 1.
inline std::shared_ptr<const Shape> Fig9Drawer() {
  return std::make_shared<Superellipsoid>(std::vector<double>{0.4, 0.4, 0.6},
                                          std::vector<double>{2, 4, 2});
}

// The paper's Fig. 9 mug: (x/0.05)^4 + (y/0.05)^8 + (z/0.05)^4 for y > 0,
// (x/0.05)^4 + (y/0.08)^2 + (z/0.05)^4 otherwise.
inline std::shared_ptr<const Shape> Fig9Mug() {
  return std::make_shared<Superellipsoid>(
      std::vector<double>{0.05, 0.05, 0.05}, std::vector<double>{2, 4, 2},
      std::vector<double>{0.05, 0.08, 0.05}, std::vector<double>{2, 1, 2});
}

// A mug: a closed cylinder (radius 0.04, height 0.1, axis z) and a handle,
// the outer half of a torus in the xz plane centred at (0.04, 0, 0), major
// radius 0.03, tube radius 0.007; handle points inside the body are
// dropped. The body hides what is behind it.
inline TestObject HandleMugObject(std::string name) {
  constexpr double kR = 0.04, kH = 0.05, kMajor = 0.03, kTube = 0.007;
  TestObject o;
  o.name = std::move(name);
  TrueShape body;
  body.kind = TrueShape::kCylinder;
  body.half = Eigen::Vector3d(kR, kR, kH);
  const double body_area = 2 * kPi * kR * 2 * kH + 2 * kPi * kR * kR;
  const double handle_area = kPi * kMajor * 2 * kPi * kTube;  // half torus
  o.sample = [=](int n, std::mt19937* rng) {
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    std::vector<Eigen::Vector3d> pts, nrm;
    const Sample b = SampleSurface(body, n, rng);
    int next_body = 0;
    while (static_cast<int>(pts.size()) < n) {
      if (u01(*rng) * (body_area + handle_area) < body_area) {
        pts.push_back(b.points.col(next_body));
        nrm.push_back(b.normals.col(next_body));
        next_body = (next_body + 1) % n;
        continue;
      }
      // Torus: theta around the major circle (outer half), phi around the
      // tube; area density (kMajor + kTube cos phi), by rejection.
      const double theta = kPi * (u01(*rng) - 0.5);
      const double phi = 2 * kPi * u01(*rng);
      if (u01(*rng) * (kMajor + kTube) > kMajor + kTube * std::cos(phi)) {
        continue;
      }
      const Eigen::Vector3d radial(std::cos(theta), 0.0, std::sin(theta));
      const Eigen::Vector3d normal =
          std::cos(phi) * radial + std::sin(phi) * Eigen::Vector3d::UnitY();
      const Eigen::Vector3d p =
          Eigen::Vector3d(kR, 0, 0) + kMajor * radial + kTube * normal;
      if (p.head<2>().norm() < kR) continue;  // inside the body
      pts.push_back(p);
      nrm.push_back(normal);
    }
    Sample s;
    s.points.resize(3, n);
    s.normals.resize(3, n);
    for (int i = 0; i < n; ++i) {
      s.points.col(i) = pts[static_cast<std::size_t>(i)];
      s.normals.col(i) = nrm[static_cast<std::size_t>(i)];
    }
    return s;
  };
  // Does the segment x -> v pass through the body cylinder (shrunk by a
  // hair so that body points do not hide themselves)?
  o.hidden = [=](const Eigen::Vector3d& x, const Eigen::Vector3d& v) {
    const double r = kR * 0.999, h = kH * 0.999;
    const Eigen::Vector3d d = v - x;
    double t0 = 1e-9, t1 = 1.0;
    // Slab |z| <= h.
    if (std::abs(d.z()) < 1e-15) {
      if (std::abs(x.z()) > h) return false;
    } else {
      double a = (-h - x.z()) / d.z(), c = (h - x.z()) / d.z();
      if (a > c) std::swap(a, c);
      t0 = std::max(t0, a);
      t1 = std::min(t1, c);
    }
    if (t0 > t1) return false;
    // Infinite cylinder x^2 + y^2 <= r^2.
    const double qa = d.x() * d.x() + d.y() * d.y();
    const double qb = 2 * (x.x() * d.x() + x.y() * d.y());
    const double qc = x.x() * x.x() + x.y() * x.y() - r * r;
    if (qa < 1e-15) return qc <= 0.0;
    const double disc = qb * qb - 4 * qa * qc;
    if (disc < 0) return false;
    const double s0 = (-qb - std::sqrt(disc)) / (2 * qa);
    const double s1 = (-qb + std::sqrt(disc)) / (2 * qa);
    return std::max(t0, s0) <= std::min(t1, s1);
  };
  o.diagonal = 2.0 * Eigen::Vector3d(kR + kMajor / 2 + kTube, kR, kH).norm();
  return o;
}

// The library of the tests: box, can (cylinder), handle mug, Fig. 9 drawer,
// Fig. 9 mug.
inline std::vector<TestObject> LibraryObjects() {
  return {BoxObject("box", Eigen::Vector3d(0.15, 0.10, 0.05)),
          CylinderObject("can", 0.05, 0.10), HandleMugObject("handle_mug"),
          ShapeObject("fig9_drawer", Fig9Drawer(),
                      2.0 * Eigen::Vector3d(0.4, 0.4, 0.6).norm()),
          ShapeObject("fig9_mug", Fig9Mug(),
                      Eigen::Vector3d(0.1, 0.13, 0.1).norm())};
}

// Objects not in the library.
inline std::vector<TestObject> UnknownObjects() {
  return {ShapeObject("sphere_r0.06",
                      std::make_shared<Superellipsoid>(
                          std::vector<double>{0.06, 0.06, 0.06},
                          std::vector<double>{1, 1, 1}),
                      0.24),
          BoxObject("small_box", Eigen::Vector3d(0.05, 0.04, 0.03)),
          BoxObject("big_box", Eigen::Vector3d(0.25, 0.2, 0.15)),
          CylinderObject("thin_tube", 0.02, 0.12)};
}

// A recognition model of `object` from `n` of its surface samples.
inline RecognitionModel ModelOf(const TestObject& object, int n,
                                unsigned seed) {
  std::mt19937 rng(seed);
  Sample s = object.sample(n, &rng);
  return RecognitionModel{object.name, std::move(s.points),
                          std::move(s.normals)};
}

// A view of `object` at pose_CO from viewpoint_C: up to num_points visible
// surface points with depth noise sigma (metres) along the viewing ray.
inline Eigen::Matrix3Xd View(const TestObject& object,
                             const Eigen::Isometry3d& pose_CO,
                             const Eigen::Vector3d& viewpoint_C,
                             int num_points, double sigma, std::mt19937* rng) {
  const Eigen::Vector3d v_O = pose_CO.inverse() * viewpoint_C;
  std::vector<Eigen::Vector3d> kept;
  for (int round = 0; round < 50 && static_cast<int>(kept.size()) < num_points;
       ++round) {
    const Sample s = object.sample(num_points, rng);
    for (Eigen::Index i = 0;
         i < s.points.cols() && static_cast<int>(kept.size()) < num_points;
         ++i) {
      const Eigen::Vector3d p = s.points.col(i);
      if (s.normals.col(i).dot(v_O - p) <= 0.0) continue;
      if (object.hidden && object.hidden(p, v_O)) continue;
      kept.push_back(pose_CO * p);
    }
  }
  std::normal_distribution<double> noise(0.0, sigma);
  Eigen::Matrix3Xd points(3, static_cast<Eigen::Index>(kept.size()));
  for (std::size_t i = 0; i < kept.size(); ++i) {
    const Eigen::Vector3d ray = (kept[i] - viewpoint_C).normalized();
    points.col(static_cast<Eigen::Index>(i)) =
        kept[i] + (sigma > 0 ? noise(*rng) : 0.0) * ray;
  }
  return points;
}

// A random pose in front of a sensor at the origin looking along +z: a
// uniform random rotation, the centre at distance 0.7 + 1.2 x diagonal
// within 20 degrees of the +z axis.
inline Eigen::Isometry3d RandomViewPose(const TestObject& object,
                                        std::mt19937* rng) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = RandomRotation3(rng);
  const double tilt = 20.0 * kPi / 180.0 * std::sqrt(u01(*rng));
  const double azimuth = 2 * kPi * u01(*rng);
  const Eigen::Vector3d direction(std::sin(tilt) * std::cos(azimuth),
                                  std::sin(tilt) * std::sin(azimuth),
                                  std::cos(tilt));
  pose.translation() = (0.7 + 1.2 * object.diagonal) * direction;
  return pose;
}

}  // namespace testing
}  // namespace dsavoid
