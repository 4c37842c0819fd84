#include "dsavoid/geometry/primitive_mesh.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "dsavoid/core/constants.h"
#include "dsavoid/geometry/mesh_topology.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;

// Every part closed and outward (positive volume).
void ExpectClosedParts(const Mesh& mesh, size_t parts) {
  const std::vector<Mesh> components = SplitComponents(mesh);
  ASSERT_EQ(components.size(), parts);
  for (const Mesh& part : components) {
    EXPECT_TRUE(IsClosed(part));
    EXPECT_GT(SignedVolume(part), 0.0);
  }
}

TEST(PrimitiveMeshTest, BoxIsClosedWithItsVolumeAndExtent) {
  const Mesh box = BoxMesh(Eigen::Vector3d(1.0, 2.0, 3.0));
  EXPECT_EQ(box.vertices.cols(), 8);
  EXPECT_EQ(box.triangles.cols(), 12);
  ExpectClosedParts(box, 1);
  EXPECT_NEAR(SignedVolume(box), 6.0, 1e-12);
  EXPECT_NEAR(box.vertices.row(2).maxCoeff(), 1.5, 1e-12);
  EXPECT_NEAR(box.vertices.row(0).minCoeff(), -0.5, 1e-12);
}

TEST(PrimitiveMeshTest, CylinderVolumeIsThePolygonPrism) {
  const int n = 64;
  const Mesh cylinder = CylinderMesh(0.5, 2.0, n);
  ExpectClosedParts(cylinder, 1);
  const double polygon_area = 0.5 * n * 0.25 * std::sin(2.0 * kPi / n);
  EXPECT_NEAR(SignedVolume(cylinder), polygon_area * 2.0, 1e-12);
  EXPECT_NEAR(cylinder.vertices.row(2).minCoeff(), -1.0, 1e-12);
}

TEST(PrimitiveMeshTest, SphereVerticesOnTheSphereVolumeClose) {
  const Mesh sphere = SphereMesh(0.2, 32, 64);
  ExpectClosedParts(sphere, 1);
  EXPECT_NEAR(sphere.vertices.colwise().norm().maxCoeff(), 0.2, 1e-12);
  EXPECT_NEAR(sphere.vertices.colwise().norm().minCoeff(), 0.2, 1e-12);
  const double exact = 4.0 / 3.0 * kPi * 0.008;
  EXPECT_NEAR(SignedVolume(sphere), exact, 0.02 * exact);
}

TEST(PrimitiveMeshTest, MugIsCupAndHandleEachClosed) {
  const MugSize size;
  const Mesh mug = MugMesh(size);
  ExpectClosedParts(mug, 2);
  const std::vector<Mesh> parts = SplitComponents(mug);
  // The cup's volume is the wall: outer cylinder minus the hollow.
  const double area = [&](double r) {
    const int n = size.segments;
    return 0.5 * n * r * r * std::sin(2.0 * kPi / n);
  }(1.0);
  const double r = size.radius;
  const double ri = size.radius - size.wall;
  const double wall_volume =
      area * (r * r * size.height - ri * ri * (size.height - size.wall));
  EXPECT_NEAR(SignedVolume(parts[0]), wall_volume, 1e-12);
  // The handle sticks out on +x, within the height.
  EXPECT_GT(parts[1].vertices.row(0).maxCoeff(),
            size.radius + size.handle_radius);
  EXPECT_LT(parts[1].vertices.row(2).maxCoeff(), size.height);
  EXPECT_GT(parts[1].vertices.row(2).minCoeff(), 0.0);
  EXPECT_NEAR(mug.vertices.row(2).minCoeff(), 0.0, 1e-12);
}

TEST(PrimitiveMeshTest, GlassHasNoHandle) {
  MugSize size;
  size.handle = false;
  ExpectClosedParts(MugMesh(size), 1);
}

TEST(PrimitiveMeshTest, LampHasBaseArmAndShade) {
  const LampSize size;
  const Mesh lamp = LampMesh(size);
  ExpectClosedParts(lamp, 3);
  EXPECT_NEAR(lamp.vertices.row(2).minCoeff(), 0.0, 1e-12);
  // The shade hangs at the top of the tilted arm, on +x.
  const double top = 0.5 * size.base_height +
                     size.arm_length * std::cos(size.arm_tilt) +
                     0.2 * size.shade_height;
  EXPECT_NEAR(lamp.vertices.row(2).maxCoeff(), top, 1e-9);
  EXPECT_GT(lamp.vertices.row(0).maxCoeff(),
            size.arm_length * std::sin(size.arm_tilt));
}

TEST(PrimitiveMeshTest, BadSizesThrowNamingTheValue) {
  const auto message = [](const auto& make) {
    try {
      make();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  EXPECT_THAT(message([] { BoxMesh(Eigen::Vector3d(1.0, 0.0, 1.0)); }),
              HasSubstr("BoxMesh: size.y must be finite and > 0, got 0"));
  EXPECT_THAT(message([] { BoxMesh(Eigen::Vector3d(NAN, 1.0, 1.0)); }),
              HasSubstr("size.x must be finite"));
  EXPECT_THAT(message([] { CylinderMesh(-1.0, 1.0); }),
              HasSubstr("CylinderMesh: radius must be finite and > 0"));
  EXPECT_THAT(message([] { CylinderMesh(1.0, 1.0, 2); }),
              HasSubstr("segments must be >= 3, got 2"));
  EXPECT_THAT(message([] { SphereMesh(INFINITY); }),
              HasSubstr("SphereMesh: radius"));
  EXPECT_THAT(message([] { SphereMesh(1.0, 1); }),
              HasSubstr("rings must be >= 2, got 1"));
  MugSize mug;
  mug.wall = mug.radius;
  EXPECT_THAT(message([&] { MugMesh(mug); }),
              HasSubstr("MugMesh: wall must be < radius"));
  mug = MugSize();
  mug.handle_radius = 0.06;
  EXPECT_THAT(message([&] { MugMesh(mug); }),
              HasSubstr("handle_radius + handle_thickness must be < height"));
  mug = MugSize();
  mug.handle_thickness = 0.0;
  EXPECT_THAT(message([&] { MugMesh(mug); }),
              HasSubstr("handle_thickness must be finite and > 0, got 0"));
  LampSize lamp;
  lamp.arm_tilt = 2.0;
  EXPECT_THAT(message([&] { LampMesh(lamp); }),
              HasSubstr("LampMesh: arm_tilt must be in [0, pi/2)"));
  lamp = LampSize();
  lamp.arm_radius = 1.0;
  EXPECT_THAT(message([&] { LampMesh(lamp); }),
              HasSubstr("arm_radius must be < base_radius"));
  lamp = LampSize();
  lamp.segments = 0;
  EXPECT_THAT(message([&] { LampMesh(lamp); }),
              HasSubstr("segments must be >= 3"));
}

TEST(PrimitiveMeshTest, AppendMeshRenumbers) {
  Mesh mesh = BoxMesh(Eigen::Vector3d::Ones());
  AppendMesh(BoxMesh(Eigen::Vector3d::Ones()), &mesh);
  EXPECT_EQ(mesh.vertices.cols(), 16);
  EXPECT_EQ(mesh.triangles.cols(), 24);
  EXPECT_EQ(mesh.triangles.rightCols(12).minCoeff(), 8);
  EXPECT_EQ(SplitComponents(mesh).size(), 2u);
}

}  // namespace
}  // namespace dsavoid
