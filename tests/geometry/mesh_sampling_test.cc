#include "dsavoid/geometry/mesh_sampling.h"

#include <limits>
#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace dsavoid {
namespace {

using ::testing::HasSubstr;

// The unit square [0, 1]^2 at z = 0 as two triangles facing +z, and a third
// triangle of zero area.
Mesh SquareWithSliver() {
  Mesh mesh;
  mesh.vertices.resize(3, 5);
  mesh.vertices << 0, 1, 1, 0, 2,  //
      0, 0, 1, 1, 2,               //
      0, 0, 0, 0, 2;
  mesh.triangles.resize(3, 3);
  mesh.triangles << 0, 0, 4,  //
      1, 2, 4,                //
      2, 3, 4;
  return mesh;
}

TEST(SampleMeshSurfaceTest, PointsLieOnTheSurfaceWithItsNormal) {
  const MeshSamples samples = SampleMeshSurface(SquareWithSliver(), 4000, 3);
  ASSERT_EQ(samples.points.cols(), 4000);
  ASSERT_EQ(samples.normals.cols(), 4000);
  int lower = 0;  // below the diagonal: triangle 0
  for (Eigen::Index k = 0; k < samples.points.cols(); ++k) {
    const Eigen::Vector3d p = samples.points.col(k);
    EXPECT_GE(p.x(), 0.0);
    EXPECT_LE(p.x(), 1.0);
    EXPECT_GE(p.y(), 0.0);
    EXPECT_LE(p.y(), 1.0);
    EXPECT_EQ(p.z(), 0.0);
    EXPECT_NEAR((samples.normals.col(k) - Eigen::Vector3d::UnitZ()).norm(),
                0.0, 1e-15);
    if (p.y() < p.x()) ++lower;
  }
  // Equal areas: about half in each triangle (binomial sd = 32).
  EXPECT_NEAR(lower, 2000, 150);
  // Uniform in area: the mean is the square's centre.
  const Eigen::Vector3d mean = samples.points.rowwise().mean();
  EXPECT_NEAR(mean.x(), 0.5, 0.02);
  EXPECT_NEAR(mean.y(), 0.5, 0.02);
}

TEST(SampleMeshSurfaceTest, SameSeedSameSamples) {
  const MeshSamples a = SampleMeshSurface(SquareWithSliver(), 50, 7);
  const MeshSamples b = SampleMeshSurface(SquareWithSliver(), 50, 7);
  const MeshSamples c = SampleMeshSurface(SquareWithSliver(), 50, 8);
  EXPECT_EQ(a.points, b.points);
  EXPECT_NE(a.points, c.points);
}

TEST(SampleMeshSurfaceTest, RejectsBadInput) {
  const Mesh good = SquareWithSliver();
  EXPECT_THAT([&] { SampleMeshSurface(good, 0, 1); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("count >= 1")));
  Mesh nan = good;
  nan.vertices(0, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(SampleMeshSurface(nan, 10, 1), std::invalid_argument);
  Mesh out_of_range = good;
  out_of_range.triangles(2, 0) = 5;
  EXPECT_THROW(SampleMeshSurface(out_of_range, 10, 1), std::invalid_argument);
  Mesh flat = good;
  flat.triangles.resize(3, 1);
  flat.triangles << 4, 4, 4;
  EXPECT_THAT([&] { SampleMeshSurface(flat, 10, 1); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("total > 0")));
  Mesh empty;
  EXPECT_THROW(SampleMeshSurface(empty, 10, 1), std::invalid_argument);
}

}  // namespace
}  // namespace dsavoid
