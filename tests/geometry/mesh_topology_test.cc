#include "dsavoid/geometry/mesh_topology.h"

#include <gtest/gtest.h>

#include "dsavoid/geometry/primitive_mesh.h"

namespace dsavoid {
namespace {

TEST(MeshTopologyTest, BoxIsClosedAnOpenBoxIsNot) {
  Mesh box = BoxMesh(Eigen::Vector3d::Ones());
  EXPECT_TRUE(IsClosed(box));
  Mesh open = box;
  open.triangles.conservativeResize(3, 11);
  EXPECT_FALSE(IsClosed(open));
  EXPECT_FALSE(IsClosed(Mesh()));
}

TEST(MeshTopologyTest, InconsistentOrientationIsNotClosed) {
  Mesh box = BoxMesh(Eigen::Vector3d::Ones());
  std::swap(box.triangles(1, 0), box.triangles(2, 0));
  EXPECT_FALSE(IsClosed(box));
}

TEST(MeshTopologyTest, DegenerateTriangleIsNotClosed) {
  Mesh box = BoxMesh(Eigen::Vector3d::Ones());
  box.triangles(1, 0) = box.triangles(0, 0);
  EXPECT_FALSE(IsClosed(box));
}

TEST(MeshTopologyTest, FlipNegatesVolume) {
  Mesh box = BoxMesh(Eigen::Vector3d(1.0, 2.0, 0.5));
  EXPECT_NEAR(SignedVolume(box), 1.0, 1e-12);
  FlipTriangles(&box);
  EXPECT_NEAR(SignedVolume(box), -1.0, 1e-12);
  EXPECT_TRUE(IsClosed(box));
}

TEST(MeshTopologyTest, SplitKeepsOnlyUsedVerticesInOrder) {
  Mesh mesh = BoxMesh(Eigen::Vector3d::Ones());
  Mesh second = BoxMesh(Eigen::Vector3d::Constant(2.0));
  AppendMesh(second, &mesh);
  // An unused vertex between nothing.
  mesh.vertices.conservativeResize(3, 17);
  mesh.vertices.col(16).setZero();
  const std::vector<Mesh> parts = SplitComponents(mesh);
  ASSERT_EQ(parts.size(), 2u);
  EXPECT_EQ(parts[0].vertices.cols(), 8);
  EXPECT_NEAR(SignedVolume(parts[0]), 1.0, 1e-12);
  EXPECT_NEAR(SignedVolume(parts[1]), 8.0, 1e-12);
  EXPECT_TRUE(SplitComponents(Mesh()).empty());
}

}  // namespace
}  // namespace dsavoid
