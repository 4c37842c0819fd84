// The standard bounding volumes: known answers on boxes, cylinders and
// spheres, and containment of every point.

#include "dsavoid/perception/bounding_volumes.h"

#include <cmath>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "dsavoid/core/constants.h"
#include "dsavoid/geometry/primitive_mesh.h"

namespace dsavoid {
namespace {

Eigen::Matrix3d SomeRotation() {
  return Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())
      .toRotationMatrix();
}

// The vertices of a box of `size` turned by R and moved by t.
Eigen::Matrix3Xd BoxPoints(const Eigen::Vector3d& size,
                           const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  return (R * BoxMesh(size).vertices).colwise() + t;
}

void ExpectAllInside(const Obstacle<3>& obstacle, const Eigen::Matrix3Xd& p) {
  for (Eigen::Index i = 0; i < p.cols(); ++i) {
    EXPECT_LE(obstacle.Gamma(p.col(i)), 1.0 + 1e-9) << "point " << i;
  }
}

TEST(BoundingVolumesTest, BoxesOfATurnedBox) {
  const Eigen::Vector3d size(0.4, 0.2, 0.1);
  const Eigen::Matrix3Xd p =
      BoxPoints(size, SomeRotation(), Eigen::Vector3d(1, -2, 3));
  const double volume = size.prod();
  const BoundingBox aabb = AxisAlignedBox(p);
  EXPECT_GT(aabb.Volume(), 1.5 * volume);
  EXPECT_NEAR(PcaBox(p).Volume() / volume, 1.0, 1e-9);
  const BoundingBox obb = MinimumVolumeBox(p);
  EXPECT_NEAR(obb.Volume() / volume, 1.0, 1e-3);
  ExpectAllInside(ToObstacle(aabb), p);
  ExpectAllInside(ToObstacle(obb), p);
}

TEST(BoundingVolumesTest, EllipsoidAndSphereOfACube) {
  // Both are the circumscribed sphere: radius sqrt(3)/2 of the unit cube,
  // volume pi sqrt(3) / 2 times the cube's.
  const Eigen::Matrix3Xd p = BoxPoints(Eigen::Vector3d::Ones(), SomeRotation(),
                                       Eigen::Vector3d(0.5, 0, 0));
  const double expected = kPi * std::sqrt(3.0) / 2.0;
  const BoundingEllipsoid e = MinimumVolumeEllipsoid(p, {1e-7, 100000});
  EXPECT_NEAR(e.Volume() / expected, 1.0, 1e-3);
  const BoundingSphere s = MinimumEnclosingSphere(p);
  EXPECT_NEAR(s.Volume() / expected, 1.0, 1e-9);
  EXPECT_NEAR((s.center_C - Eigen::Vector3d(0.5, 0, 0)).norm(), 0.0, 1e-9);
  ExpectAllInside(ToObstacle(e), p);
  ExpectAllInside(ToObstacle(s), p);
}

TEST(BoundingVolumesTest, EllipsoidOfACylinder) {
  // The John ellipsoid of a disk x segment: semi-axes sqrt(3/2) r and
  // sqrt(3) h/2, volume sqrt(3) times the cylinder's (a 256-gon here).
  const double r = 0.1, h = 0.5;
  const Mesh mesh = CylinderMesh(r, h, 256);
  const BoundingEllipsoid e =
      MinimumVolumeEllipsoid(mesh.vertices, {1e-7, 100000});
  EXPECT_NEAR(e.Volume() / (kPi * r * r * h * std::sqrt(3.0)), 1.0, 2e-3);
  ExpectAllInside(ToObstacle(e), mesh.vertices);
}

TEST(BoundingVolumesTest, EveryRandomPointInside) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  Eigen::Matrix3Xd p(3, 500);
  for (Eigen::Index i = 0; i < p.cols(); ++i) {
    p.col(i) = Eigen::Vector3d(3 * normal(rng), normal(rng), 0.3 * normal(rng));
  }
  ExpectAllInside(ToObstacle(MinimumVolumeEllipsoid(p)), p);
  ExpectAllInside(ToObstacle(MinimumEnclosingSphere(p)), p);
  ExpectAllInside(ToObstacle(MinimumVolumeBox(p)), p);
  ExpectAllInside(ToObstacle(PcaBox(p)), p);
}

TEST(BoundingVolumesTest, RejectsBadInput) {
  EXPECT_THROW(AxisAlignedBox(Eigen::Matrix3Xd(3, 0)), std::invalid_argument);
  Eigen::Matrix3Xd p = Eigen::Matrix3Xd::Random(3, 10);
  p(1, 4) = std::nan("");
  EXPECT_THROW(MinimumEnclosingSphere(p), std::invalid_argument);
  Eigen::Matrix3Xd flat = Eigen::Matrix3Xd::Random(3, 10);
  flat.row(2).setZero();
  EXPECT_THROW(MinimumVolumeEllipsoid(flat), std::invalid_argument);
}

}  // namespace
}  // namespace dsavoid
