#include "dsavoid/io/ply_writer.h"

#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <utility>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/temp_dir.h"
#include "dsavoid/core/sphere.h"
#include "dsavoid/core/superellipsoid.h"
#include "dsavoid/geometry/envelope_mesh.h"
#include "dsavoid/io/input_error.h"
#include "dsavoid/io/ply_reader.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;

class FormatPlyTest : public ::testing::TestWithParam<PlyFormat> {};

TEST_P(FormatPlyTest, RoundTripsThroughThePlyReader) {
  const Obstacle<Eigen::Dynamic> ball(std::make_unique<Sphere>(3, 0.5));
  std::vector<ColouredMesh> meshes(2);
  meshes[0].mesh = SurfaceMesh(ball, 4, 6);
  meshes[0].rgb[0] = 10;
  meshes[0].rgb[1] = 20;
  meshes[0].rgb[2] = 30;
  Obstacle<Eigen::Dynamic> ellipsoid(std::make_unique<Superellipsoid>(
      std::vector<double>{1, 2, 3}, std::vector<double>{1, 1, 1}));
  ellipsoid.SetPose(Vec<Eigen::Dynamic>(Eigen::Vector3d(4, 5, 6)),
                    Mat<Eigen::Dynamic>::Identity(3, 3));
  meshes[1].mesh = SurfaceMesh(ellipsoid, 3, 5);
  ColouredPoints points;
  points.points.resize(3, 2);
  points.points << 0.1, 1e-3, 0.2, -7.25, 0.3, 1e6;
  points.rgb.resize(3, 2);
  points.rgb << 1, 4, 2, 5, 3, 6;

  const std::string bytes = FormatPly(meshes, points, GetParam());
  const PlyData data = ParsePlyData(bytes, "out.ply");
  const Eigen::Index n0 = meshes[0].mesh.vertices.cols();
  const Eigen::Index n1 = meshes[1].mesh.vertices.cols();
  ASSERT_EQ(data.vertices.cols(), n0 + n1 + 2);
  ASSERT_EQ(data.face_count(),
            meshes[0].mesh.triangles.cols() + meshes[1].mesh.triangles.cols());
  for (Eigen::Index i = 0; i < n0; ++i) {
    EXPECT_TRUE(
        data.vertices.col(i).isApprox(meshes[0].mesh.vertices.col(i), 1e-6));
    EXPECT_EQ(data.rgb(0, i), 10);
    EXPECT_EQ(data.rgb(2, i), 30);
  }
  // The points come last, exact to float precision, with their colours.
  for (int j = 0; j < 2; ++j) {
    const Eigen::Index i = n0 + n1 + j;
    for (int r = 0; r < 3; ++r) {
      EXPECT_EQ(static_cast<float>(data.vertices(r, i)),
                static_cast<float>(points.points(r, j)));
      EXPECT_EQ(data.rgb(r, i), points.rgb(r, j));
    }
  }
  // Faces of the second mesh are offset by the first mesh's vertices.
  const std::int64_t f = meshes[0].mesh.triangles.cols();
  const std::int64_t offset = data.face_offsets[f];
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(data.face_indices[offset + k],
              meshes[1].mesh.triangles(k, 0) + n0);
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, FormatPlyTest,
                         ::testing::Values(PlyFormat::kAscii,
                                           PlyFormat::kBinaryLittleEndian));

TEST(FormatPlyTest, PointsWithoutColourAreGrey) {
  ColouredPoints points;
  points.points = Eigen::Matrix3Xd::Zero(3, 1);
  const PlyData data = ParsePlyData(FormatPly({}, points), "p.ply");
  ASSERT_EQ(data.vertices.cols(), 1);
  EXPECT_EQ(data.rgb(0, 0), 128);
  EXPECT_EQ(data.face_count(), 0);
}

TEST(FormatPlyTest, RejectsBadInput) {
  ColouredPoints points;
  points.points = Eigen::Matrix3Xd::Zero(3, 2);
  points.rgb.resize(3, 1);
  EXPECT_THAT([&] { FormatPly({}, points); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("point colours must have 0 or 2 columns, got 1")));
  points.rgb.resize(3, 0);
  points.points(1, 1) = std::nan("");
  EXPECT_THAT(
      [&] { FormatPly({}, points); },
      ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("not finite")));
  points.points(1, 1) = 1e300;  // finite, but not as a float
  EXPECT_THAT([&] { FormatPly({}, points); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("not finite as a float")));
  std::vector<ColouredMesh> meshes(1);
  meshes[0].mesh.vertices = Eigen::Matrix3Xd::Zero(3, 3);
  meshes[0].mesh.triangles.resize(3, 1);
  meshes[0].mesh.triangles << 0, 1, 3;
  EXPECT_THAT([&] { FormatPly(meshes, ColouredPoints{}); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("triangle 0 has a vertex index outside [0, 3)")));
}

TEST(WritePlyTest, WritesAtomicallyAndReportsUnwritablePaths) {
  testing::TempDir dir;
  ColouredPoints points;
  points.points = Eigen::Matrix3Xd::Ones(3, 4);
  const std::string path = dir.File("cloud.ply");
  WritePly(path, {}, points);
  EXPECT_EQ(ReadPly(path).size(), 4);
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"cloud.ply"});
  const std::string missing = dir.File("no/such/folder/x.ply");
  EXPECT_THAT([&] { WritePly(missing, {}, points); },
              ::testing::ThrowsMessage<InputError>(HasSubstr(missing)));
}

}  // namespace
}  // namespace dsavoid
