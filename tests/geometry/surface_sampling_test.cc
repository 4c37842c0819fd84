#include "dsavoid/geometry/surface_sampling.h"

#include <cmath>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "dsavoid/core/sphere.h"
#include "dsavoid/core/superellipsoid.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;

// On a sphere, area-uniform means the share of points with z > 0.5 r is the
// cap's share of the area, (1 - 0.5) / 2 = 0.25; on an ellipsoid stretched
// along z a radial projection without the area correction would put too few
// points on the long sides.
TEST(SampleShapeSurfaceTest, AreaUniformOnTheSurfaceWithGradientNormals) {
  const Sphere sphere(3, 2.0);
  const SurfaceSamples s = SampleShapeSurface(sphere, 20000, 1);
  ASSERT_EQ(s.points.cols(), 20000);
  int cap = 0;
  for (Eigen::Index i = 0; i < s.points.cols(); ++i) {
    EXPECT_NEAR(s.points.col(i).norm(), 2.0, 1e-9);
    EXPECT_NEAR(s.normals.col(i).dot(s.points.col(i).normalized()), 1.0, 1e-9);
    cap += s.points(2, i) > 1.0;
  }
  EXPECT_NEAR(cap / 20000.0, 0.25, 0.01);

  // Box-like superellipsoid 1 x 1 x 4 (powers 8): the four long sides hold
  // about 16 / (16 + 2) of the area.
  const Superellipsoid slab({0.5, 0.5, 2.0}, {8, 8, 8});
  const SurfaceSamples b = SampleShapeSurface(slab, 20000, 2);
  Eigen::VectorXd grad(3);
  int sides = 0;
  for (Eigen::Index i = 0; i < b.points.cols(); ++i) {
    EXPECT_NEAR(slab.GammaAndGradient(b.points.col(i), grad), 1.0, 1e-6);
    EXPECT_GT(b.normals.col(i).dot(grad.normalized()), 1.0 - 1e-9);
    sides += std::abs(b.points(2, i)) < 1.8;
  }
  EXPECT_NEAR(sides / 20000.0, 0.8, 0.05);
}

TEST(SampleShapeSurfaceTest, DeterministicAndChecked) {
  const Sphere sphere(3, 1.0);
  EXPECT_EQ(SampleShapeSurface(sphere, 50, 7).points,
            SampleShapeSurface(sphere, 50, 7).points);
  EXPECT_NE(SampleShapeSurface(sphere, 50, 7).points,
            SampleShapeSurface(sphere, 50, 8).points);
  EXPECT_EQ(SampleShapeSurface(sphere, 0, 7).points.cols(), 0);
  EXPECT_THAT([&] { SampleShapeSurface(sphere, -1, 7); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("num_points >= 0")));
  const Sphere circle(2, 1.0);
  EXPECT_THAT([&] { SampleShapeSurface(circle, 5, 7); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("needs a 3-D shape, got 2-D")));
}

TEST(SampleMeshSurfaceTest, AreaWeightedTrianglesWithTheirNormals) {
  Mesh mesh;
  mesh.vertices.resize(3, 6);
  // Triangle A at z = 0, area 1, seen counter-clockwise from -z.
  mesh.vertices.col(0) = Eigen::Vector3d(0, 0, 0);
  mesh.vertices.col(1) = Eigen::Vector3d(0, 2, 0);
  mesh.vertices.col(2) = Eigen::Vector3d(1, 0, 0);
  // Triangle B at z = 1, area 3, counter-clockwise from +z.
  mesh.vertices.col(3) = Eigen::Vector3d(0, 0, 1);
  mesh.vertices.col(4) = Eigen::Vector3d(2, 0, 1);
  mesh.vertices.col(5) = Eigen::Vector3d(0, 3, 1);
  mesh.triangles.resize(3, 2);
  mesh.triangles.col(0) = Eigen::Vector3i(0, 1, 2);
  mesh.triangles.col(1) = Eigen::Vector3i(3, 4, 5);
  const SurfaceSamples s = SampleMeshSurface(mesh, 8000, 3);
  int on_b = 0;
  for (Eigen::Index i = 0; i < s.points.cols(); ++i) {
    const Eigen::Vector3d p = s.points.col(i);
    if (p.z() > 0.5) {
      ++on_b;
      EXPECT_NEAR(p.z(), 1.0, 1e-12);
      EXPECT_LE(p.x() / 2 + p.y() / 3, 1.0 + 1e-12);
      EXPECT_TRUE(s.normals.col(i).isApprox(Eigen::Vector3d::UnitZ()));
    } else {
      EXPECT_NEAR(p.z(), 0.0, 1e-12);
      EXPECT_LE(p.x() + p.y() / 2, 1.0 + 1e-12);
      EXPECT_TRUE(s.normals.col(i).isApprox(-Eigen::Vector3d::UnitZ()));
    }
  }
  EXPECT_NEAR(on_b / 8000.0, 0.75, 0.02);
}

TEST(SampleMeshSurfaceTest, RejectsBadMeshes) {
  Mesh mesh;
  mesh.vertices = Eigen::Matrix3Xd::Identity(3, 3);
  mesh.triangles.resize(3, 1);
  mesh.triangles.col(0) = Eigen::Vector3i(0, 1, 5);
  EXPECT_THAT([&] { SampleMeshSurface(mesh, 10, 1); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("triangle 0 has vertex index 5 outside [0, 3)")));
  mesh.triangles.col(0) = Eigen::Vector3i(0, 1, 1);
  EXPECT_THAT([&] { SampleMeshSurface(mesh, 10, 1); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("no triangle of positive area")));
  mesh.triangles.col(0) = Eigen::Vector3i(0, 1, 2);
  mesh.vertices(0, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT([&] { SampleMeshSurface(mesh, 10, 1); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("vertex 1 is not finite")));
  mesh.vertices(0, 1) = 0.0;
  EXPECT_THAT([&] { SampleMeshSurface(mesh, -2, 1); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("num_points >= 0")));
}

}  // namespace
}  // namespace dsavoid
