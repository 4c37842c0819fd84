#include "dsavoid/sensor/ground_truth.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/temp_dir.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;

StreamScene Scene(const std::string& objects) {
  return ParseStreamScene("objects:\n" + objects, "test.yaml");
}

TEST(GroundTruthTest, BoxDistancesAreExactAndSigned) {
  const GroundTruth truth(
      Scene("  - {primitive: box, size: [1, 2, 4], position: [1, 0, 0]}\n"));
  EXPECT_TRUE(truth.IsClosed(0));
  const ObjectDistance out = truth.Nearest(Eigen::Vector3d(3, 0, 0), 0.0);
  EXPECT_EQ(out.object, 0);
  EXPECT_FALSE(out.inside);
  EXPECT_NEAR(out.distance, 1.5, 1e-12);
  EXPECT_TRUE(out.closest_W.isApprox(Eigen::Vector3d(1.5, 0, 0), 1e-12));
  // A corner: sqrt(1^2 + 1^2 + 1^2) from (1.5, 1, 2).
  EXPECT_NEAR(truth.Nearest(Eigen::Vector3d(2.5, 2, 3), 0.0).distance,
              std::sqrt(3.0), 1e-12);
  const ObjectDistance in = truth.Nearest(Eigen::Vector3d(1.1, 0, 0), 0.0);
  EXPECT_TRUE(in.inside);
  EXPECT_NEAR(in.distance, -0.4, 1e-12);
  const ObjectDistance centre = truth.Nearest(Eigen::Vector3d(1, 0, 0), 0.0);
  EXPECT_NEAR(centre.distance, -0.5, 1e-12);
}

TEST(GroundTruthTest, RotatedSphereAtItsPoseAndTime) {
  const GroundTruth truth(
      Scene("  - {primitive: sphere, radius: 0.1, position: [0, 0, 0], "
            "orientation: [0.9238795325112867, 0.3826834323650898, 0, 0], "
            "motion: {velocity: [1, 0, 0]}, appear: 1, disappear: 3}\n"));
  // Not yet there, then at x = 1 at t = 2.
  EXPECT_TRUE(truth.Distances(Eigen::Vector3d(0.5, 0, 0), 0.5).empty());
  EXPECT_EQ(truth.Nearest(Eigen::Vector3d(0.5, 0, 0), 0.5).object, -1);
  const ObjectDistance d = truth.Nearest(Eigen::Vector3d(1.5, 0, 0), 2.0);
  // The mesh lies inside the sphere by at most r (1 - cos(pi / 16)).
  EXPECT_GE(d.distance, 0.4 - 1e-12);
  EXPECT_LE(d.distance, 0.4 + 0.1 * (1.0 - std::cos(3.14159265 / 16)));
  EXPECT_TRUE(truth.Nearest(Eigen::Vector3d(1.05, 0, 0), 2.0).inside);
  EXPECT_FALSE(truth.Nearest(Eigen::Vector3d(1.2, 0, 0), 2.0).inside);
  EXPECT_TRUE(truth.Distances(Eigen::Vector3d(1, 0, 0), 3.0).empty());
}

TEST(GroundTruthTest, MugHollowIsOutsideItsWallInside) {
  const GroundTruth truth(
      Scene("  - {primitive: mug, radius: 0.04, height: 0.1, wall: 0.005}\n"));
  EXPECT_TRUE(truth.IsClosed(0));
  // In the hollow, on the axis: outside, 3.5 cm from the inner wall
  // (the inscribed 32-gon: 0.035 cos(pi / 32)).
  const ObjectDistance hollow = truth.Nearest(Eigen::Vector3d(0, 0, 0.06), 0.0);
  EXPECT_FALSE(hollow.inside);
  EXPECT_NEAR(hollow.distance, 0.035 * std::cos(3.14159265358979 / 32), 1e-9);
  // In the middle of the wall, on the -x side (away from the handle).
  const ObjectDistance wall =
      truth.Nearest(Eigen::Vector3d(-0.0375, 0, 0.05), 0.0);
  EXPECT_TRUE(wall.inside);
  EXPECT_LT(wall.distance, 0.0);
  EXPECT_GT(wall.distance, -0.0026);
  // In the bottom.
  EXPECT_TRUE(truth.Nearest(Eigen::Vector3d(0, 0, 0.002), 0.0).inside);
  // Inside the handle's tube (on +x, at mid height).
  const double handle_x = 0.04 + 0.03;
  EXPECT_TRUE(truth.Nearest(Eigen::Vector3d(handle_x, 0, 0.05), 0.0).inside);
  // Through the hole of the handle: outside.
  EXPECT_FALSE(truth.Nearest(Eigen::Vector3d(0.055, 0, 0.05), 0.0).inside);
}

TEST(GroundTruthTest, DistancesToEveryPresentObjectInOrder) {
  const GroundTruth truth(
      Scene("  - {primitive: box, size: [1, 1, 1], position: [-2, 0, 0]}\n"
            "  - {primitive: box, size: [1, 1, 1], position: [2, 0, 0], "
            "appear: 5}\n"
            "  - {primitive: box, size: [1, 1, 1], position: [0, 3, 0]}\n"));
  const std::vector<ObjectDistance> all =
      truth.Distances(Eigen::Vector3d::Zero(), 0.0);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].object, 0);
  EXPECT_EQ(all[1].object, 2);
  EXPECT_NEAR(all[0].distance, 1.5, 1e-12);
  EXPECT_NEAR(all[1].distance, 2.5, 1e-12);
  EXPECT_EQ(truth.Distances(Eigen::Vector3d::Zero(), 6.0).size(), 3u);
}

TEST(GroundTruthTest, OpenMeshIsUnsigned) {
  testing::TempDir dir;
  dir.Write("tri.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  const StreamScene scene =
      LoadStreamScene(dir.Write("s.yaml", "objects:\n  - {mesh: tri.off}\n"));
  const GroundTruth truth(scene);
  EXPECT_FALSE(truth.IsClosed(0));
  const ObjectDistance below =
      truth.Nearest(Eigen::Vector3d(0.2, 0.2, -0.5), 0.0);
  EXPECT_FALSE(below.inside);
  EXPECT_NEAR(below.distance, 0.5, 1e-12);
}

TEST(GroundTruthTest, BadInputThrows) {
  const GroundTruth truth(Scene("  - {primitive: sphere, radius: 1}\n"));
  EXPECT_THROW(truth.Nearest(Eigen::Vector3d(NAN, 0, 0), 0.0),
               std::invalid_argument);
  try {
    truth.Distances(Eigen::Vector3d::Zero(), INFINITY);
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("the point and time must be finite"));
  }
  EXPECT_THROW(truth.IsClosed(1), std::invalid_argument);
  EXPECT_THROW(truth.IsClosed(-1), std::invalid_argument);
}

}  // namespace
}  // namespace dsavoid
