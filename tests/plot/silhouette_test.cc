#include "plot/silhouette.h"

#include <cmath>
#include <memory>

#include <gtest/gtest.h>

#include "dsavoid/core/polytope.h"
#include "dsavoid/core/sphere.h"
#include "dsavoid/geometry/envelope_mesh.h"

namespace dsavoid {
namespace plot {
namespace {

// A box cut by a slanted plane, with an anisotropic eta: eta is applied as
// an inflated copy, not as the scaling of Eq. 21 (which would leave the
// corner of the cut outside).
Obstacle<3> SlantedPolytope() {
  Eigen::MatrixXd normals(3, 7);
  normals << 1, -1, 0, 0, 0, 0, 1,  //
      0, 0, 1, -1, 0, 0, 1,         //
      0, 0, 0, 0, 1, -1, 0;
  Eigen::VectorXd offsets(7);
  offsets << 0.5, 0.5, 0.3, 0.3, 0.2, 0.2, 0.6;
  Obstacle<3> obstacle(std::make_unique<Polytope>(normals, offsets, 0.05));
  obstacle.set_safety_factor(Eigen::Vector3d(1.5, 1.0, 1.2));
  const double a = 0.4;
  Eigen::Matrix3d R;
  R << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  obstacle.SetPose(Eigen::Vector3d(0.2, -0.1, 0.4), R);
  return obstacle;
}

TEST(InflatedSurfaceMeshTest, ScaledVerticesWhereEtaIsTheScaling) {
  Obstacle<3> sphere(std::make_unique<Sphere>(3, 0.5));
  sphere.set_safety_factor(Eigen::Vector3d(1.2, 1.1, 1.3));
  sphere.SetPose(Eigen::Vector3d(1, 2, 3), Eigen::Matrix3d::Identity());
  ASSERT_FALSE(sphere.uses_inflated_copy());
  const Mesh surface = ShapeSurfaceMesh(sphere.shape(), 8, 12);
  const Mesh mesh = InflatedSurfaceMesh(sphere, surface);
  ASSERT_EQ(mesh.vertices.cols(), surface.vertices.cols());
  for (Eigen::Index i = 0; i < mesh.vertices.cols(); ++i) {
    const Eigen::Vector3d expected =
        sphere.center() +
        sphere.safety_factor().cwiseProduct(surface.vertices.col(i));
    EXPECT_EQ(mesh.vertices.col(i), expected) << "vertex " << i;
  }
}

// The picture is the envelope the controller keeps out of: every vertex on
// its Gamma = 1, and the true body inside it (before, the mesh was eta .*
// the body, and the corner of the cut lay outside the drawn envelope).
TEST(InflatedSurfaceMeshTest, VerticesOnTheInflatedCopyThatContainsTheBody) {
  const Obstacle<3> obstacle = SlantedPolytope();
  ASSERT_TRUE(obstacle.uses_inflated_copy());
  const Mesh surface = ShapeSurfaceMesh(obstacle.shape(), 16, 32);
  const Mesh mesh = InflatedSurfaceMesh(obstacle, surface);
  ASSERT_EQ(mesh.vertices.cols(), surface.vertices.cols());
  ASSERT_EQ(mesh.triangles, surface.triangles);
  int scaled_outside = 0;
  for (Eigen::Index i = 0; i < mesh.vertices.cols(); ++i) {
    EXPECT_NEAR(obstacle.Gamma(mesh.vertices.col(i)), 1.0, 1e-9)
        << "vertex " << i;
    const Eigen::Vector3d body =
        obstacle.center() + obstacle.rotation() * surface.vertices.col(i);
    EXPECT_LE(obstacle.Gamma(body), 1.0 + 1e-9) << "vertex " << i;
    const Eigen::Vector3d scaled =
        obstacle.center() +
        obstacle.rotation() *
            obstacle.safety_factor().cwiseProduct(surface.vertices.col(i));
    if (obstacle.Gamma(scaled) > 1.0 + 1e-6) ++scaled_outside;
  }
  // The old picture (eta .* body) is not that envelope.
  EXPECT_GT(scaled_outside, 0);
}

}  // namespace
}  // namespace plot
}  // namespace dsavoid
