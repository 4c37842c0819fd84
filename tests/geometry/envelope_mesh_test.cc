#include "dsavoid/geometry/envelope_mesh.h"

#include <map>
#include <memory>
#include <stdexcept>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "dsavoid/core/constants.h"
#include "dsavoid/core/sphere.h"
#include "dsavoid/core/superellipsoid.h"
#include "dsavoid/core/superquadric.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;

Obstacle<Eigen::Dynamic> Ellipsoid(const Eigen::Vector3d& axes,
                                   const Eigen::Vector3d& center,
                                   const Eigen::Matrix3d& R) {
  Obstacle<Eigen::Dynamic> obstacle(std::make_unique<Superellipsoid>(
      std::vector<double>{axes[0], axes[1], axes[2]},
      std::vector<double>{1.0, 1.0, 1.0}));
  obstacle.SetPose(Vec<Eigen::Dynamic>(center), Mat<Eigen::Dynamic>(R));
  return obstacle;
}

// Signed volume enclosed by a closed, consistently oriented mesh
// (divergence theorem): positive for outward-facing triangles.
double SignedVolume(const Mesh& mesh) {
  double volume = 0.0;
  for (Eigen::Index f = 0; f < mesh.triangles.cols(); ++f) {
    const Eigen::Vector3d a = mesh.vertices.col(mesh.triangles(0, f));
    const Eigen::Vector3d b = mesh.vertices.col(mesh.triangles(1, f));
    const Eigen::Vector3d c = mesh.vertices.col(mesh.triangles(2, f));
    volume += a.dot(b.cross(c)) / 6.0;
  }
  return volume;
}

TEST(SurfaceMeshTest, EllipsoidVerticesOnTheSurfaceClosedAndOutward) {
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())
          .toRotationMatrix();
  const Eigen::Vector3d center(0.5, -1.0, 2.0);
  const Eigen::Vector3d axes(0.3, 0.2, 0.1);
  const Obstacle<Eigen::Dynamic> obstacle = Ellipsoid(axes, center, R);
  const Mesh mesh = SurfaceMesh(obstacle, 32, 64);
  EXPECT_EQ(mesh.vertices.cols(), 31 * 64 + 2);
  EXPECT_EQ(mesh.triangles.cols(), 2 * 31 * 64);
  for (Eigen::Index i = 0; i < mesh.vertices.cols(); ++i) {
    const Eigen::Vector3d x = mesh.vertices.col(i);
    EXPECT_NEAR(obstacle.Gamma(Vec<Eigen::Dynamic>(x)), 1.0, 1e-9);
  }
  // Closed and consistently oriented: each directed edge appears once and
  // its reverse once.
  std::map<std::pair<int, int>, int> edges;
  for (Eigen::Index f = 0; f < mesh.triangles.cols(); ++f) {
    for (int k = 0; k < 3; ++k) {
      ++edges[{mesh.triangles(k, f), mesh.triangles((k + 1) % 3, f)}];
    }
  }
  for (const auto& [edge, count] : edges) {
    EXPECT_EQ(count, 1);
    EXPECT_EQ(edges.count({edge.second, edge.first}), 1u);
  }
  // Outward orientation; volume close to 4/3 pi abc (the inscribed mesh is
  // a little smaller).
  Mesh centred = mesh;
  centred.vertices.colwise() -= center;
  const double exact = 4.0 / 3.0 * kPi * axes.prod();
  EXPECT_GT(SignedVolume(centred), 0.98 * exact);
  EXPECT_LT(SignedVolume(centred), exact);
}

TEST(SurfaceMeshTest, RejectsBadArguments) {
  const Obstacle<Eigen::Dynamic> flat(std::make_unique<Sphere>(2, 1.0));
  EXPECT_THAT(
      [&] { SurfaceMesh(flat); },
      ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("3-D")));
  const Obstacle<Eigen::Dynamic> ball(std::make_unique<Sphere>(3, 1.0));
  EXPECT_THAT([&] { SurfaceMesh(ball, 1, 8); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("rings >= 2 and segments >= 3, got rings = 1")));
  EXPECT_THAT([&] { SurfaceMesh(ball, 4, 2); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("segments = 2")));
}

TEST(ShapeSurfaceMeshTest, VerticesOnTheShapeInItsFrame) {
  const Superquadric box(Eigen::Vector3d(0.3, 0.2, 0.1), 0.3, 0.5);
  const Mesh mesh = ShapeSurfaceMesh(box, 6, 10);
  ASSERT_EQ(mesh.vertices.cols(), 5 * 10 + 2);
  ASSERT_EQ(mesh.triangles.cols(), 2 * 5 * 10);
  for (Eigen::Index i = 0; i < mesh.vertices.cols(); ++i) {
    EXPECT_NEAR(box.Gamma(mesh.vertices.col(i)), 1.0, 1e-9) << i;
  }
  EXPECT_NEAR(mesh.vertices(2, 0), 0.1, 1e-12);  // north pole on +z
  EXPECT_NEAR(mesh.vertices(2, mesh.vertices.cols() - 1), -0.1, 1e-12);
  EXPECT_GT(SignedVolume(mesh), 0.0);  // outward
}

TEST(ShapeSurfaceMeshTest, ObstacleMeshIsTheShapeMeshMoved) {
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(-0.4, Eigen::Vector3d(0, 1, 1).normalized())
          .toRotationMatrix();
  const Eigen::Vector3d center(1.0, 2.0, -0.5);
  const Obstacle<Eigen::Dynamic> obstacle =
      Ellipsoid(Eigen::Vector3d(0.4, 0.3, 0.2), center, R);
  const Mesh in_shape = ShapeSurfaceMesh(obstacle.shape(), 5, 7);
  const Mesh in_world = SurfaceMesh(obstacle, 5, 7);
  EXPECT_EQ(in_world.triangles, in_shape.triangles);
  ASSERT_EQ(in_world.vertices.cols(), in_shape.vertices.cols());
  for (Eigen::Index i = 0; i < in_world.vertices.cols(); ++i) {
    const Eigen::Vector3d expected = center + R * in_shape.vertices.col(i);
    EXPECT_LT((in_world.vertices.col(i) - expected).norm(), 1e-12) << i;
  }
}

TEST(ShapeSurfaceMeshTest, RejectsBadArguments) {
  const Sphere disc(2, 1.0);
  EXPECT_THAT([&] { ShapeSurfaceMesh(disc); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("ShapeSurfaceMesh: needs a 3-D shape, got 2-D")));
  const Sphere ball(3, 1.0);
  EXPECT_THAT([&] { ShapeSurfaceMesh(ball, 3, 2); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("got rings = 3, segments = 2")));
}

}  // namespace
}  // namespace dsavoid
