#include "dsavoid/io/ply_writer.h"

#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <utility>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "dsavoid/core/sphere.h"
#include "dsavoid/core/superellipsoid.h"
#include "dsavoid/io/input_error.h"
#include "dsavoid/io/ply_reader.h"
#include "temp_dir.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;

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

class FormatPlyTest : public ::testing::TestWithParam<PlyFormat> {};

TEST_P(FormatPlyTest, RoundTripsThroughThePlyReader) {
  const Obstacle<Eigen::Dynamic> ball(std::make_unique<Sphere>(3, 0.5));
  std::vector<ColouredMesh> meshes(2);
  meshes[0].mesh = SurfaceMesh(ball, 4, 6);
  meshes[0].rgb[0] = 10;
  meshes[0].rgb[1] = 20;
  meshes[0].rgb[2] = 30;
  meshes[1].mesh = SurfaceMesh(
      Ellipsoid({1, 2, 3}, {4, 5, 6}, Eigen::Matrix3d::Identity()), 3, 5);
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
