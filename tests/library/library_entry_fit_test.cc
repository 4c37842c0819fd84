#include "dsavoid/library/library_entry_fit.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <Eigen/Geometry>

namespace dsavoid {
namespace {

using ::testing::HasSubstr;

// n points all round an ellipsoid of semi-axes `axes` centred at `c`
// (a Fibonacci sphere, scaled).
Eigen::Matrix3Xd EllipsoidCloud(int n, const Eigen::Vector3d& axes,
                                const Eigen::Vector3d& c) {
  Eigen::Matrix3Xd points(3, n);
  for (int k = 0; k < n; ++k) {
    const double z = -1.0 + 2.0 * (k + 0.5) / n;
    const double phi = 2.399963229728653 * k;
    const double r = std::sqrt(1 - z * z);
    points.col(k) = c + axes.cwiseProduct(Eigen::Vector3d(
                            r * std::cos(phi), r * std::sin(phi), z));
  }
  return points;
}

// A closed box of half sizes (a, b, c) about `center`, wound clockwise
// (inward normals) if `inward`.
Mesh BoxMesh(const Eigen::Vector3d& half, const Eigen::Vector3d& center,
             bool inward) {
  Mesh mesh;
  mesh.vertices.resize(3, 8);
  for (int k = 0; k < 8; ++k) {
    mesh.vertices.col(k) =
        center + Eigen::Vector3d(k % 2 ? half[0] : -half[0],
                                 (k / 2) % 2 ? half[1] : -half[1],
                                 k >= 4 ? half[2] : -half[2]);
  }
  mesh.triangles.resize(3, 12);
  mesh.triangles << 0, 1, 4, 5, 0, 1, 2, 3, 0, 2, 1, 3,  //
      2, 2, 5, 7, 1, 5, 6, 6, 4, 4, 3, 7,                //
      1, 3, 6, 6, 4, 4, 3, 7, 2, 6, 5, 5;
  if (inward) mesh.triangles.row(1).swap(mesh.triangles.row(2));
  return mesh;
}

TEST(EstimateNormalsTest, SphereNormalsPointOutward) {
  const Eigen::Matrix3Xd points = EllipsoidCloud(
      800, Eigen::Vector3d::Constant(0.1), Eigen::Vector3d(1, 2, 3));
  const Eigen::Matrix3Xd normals = EstimateNormals(points, 12);
  for (Eigen::Index k = 0; k < points.cols(); ++k) {
    const Eigen::Vector3d radial =
        (points.col(k) - Eigen::Vector3d(1, 2, 3)).normalized();
    EXPECT_GT(normals.col(k).dot(radial), 0.98) << k;
  }
  EXPECT_THROW(EstimateNormals(points.leftCols(5), 12), std::invalid_argument);
  EXPECT_THROW(EstimateNormals(points, 2), std::invalid_argument);
}

TEST(FitLibraryEntryTest, CloudGivesAnEnvelopeInItsOwnFrame) {
  const Eigen::Vector3d center(0.3, -0.2, 0.5);
  const Eigen::Matrix3Xd points =
      EllipsoidCloud(3000, Eigen::Vector3d(0.05, 0.04, 0.08), center);
  LibraryFitOptions options;
  options.samples = 500;
  const LibraryFitResult fit = FitLibraryEntryToCloud("egg", points, options);
  EXPECT_EQ(fit.entry.name, "egg");
  EXPECT_EQ(fit.entry.descriptor.from, DescriptorSource::kPoints);
  EXPECT_EQ(fit.entry.descriptor.points_file, "egg_points.csv");
  EXPECT_EQ(fit.entry.descriptor.points_O.cols(), 500);
  EXPECT_NEAR((fit.envelope.center_C - center).norm(), 0.0, 0.005);
  // O = E: the envelope at the origin of O encloses every sample.
  EXPECT_EQ(fit.entry.envelope_O.center(), Eigen::VectorXd::Zero(3));
  for (Eigen::Index k = 0; k < 500; ++k) {
    EXPECT_LE(fit.entry.envelope_O.Gamma(fit.entry.descriptor.points_O.col(k)),
              1.0 + 1e-9);
    EXPECT_GT(fit.entry.descriptor.normals_O.col(k).dot(
                  fit.entry.descriptor.points_O.col(k)),
              0.0);
  }
  // Placed back at the fitted pose, it encloses the input cloud.
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = fit.envelope.R_CE;
  pose.translation() = fit.envelope.center_C;
  const Obstacle<Eigen::Dynamic> placed = fit.entry.PlacedObstacle(pose, "egg");
  for (Eigen::Index k = 0; k < points.cols(); ++k) {
    EXPECT_LE(placed.Gamma(points.col(k)), 1.0 + 1e-9);
  }
  EXPECT_EQ(fit.envelope.num_virtual_points, 0);  // no completion
}

TEST(FitLibraryEntryTest, MeshNormalsAreOutwardWhateverTheWinding) {
  for (const bool inward : {false, true}) {
    const Mesh mesh = BoxMesh(Eigen::Vector3d(0.03, 0.05, 0.1),
                              Eigen::Vector3d(1, 0, 0), inward);
    LibraryFitOptions options;
    options.samples = 300;
    const LibraryFitResult fit = FitLibraryEntryToMesh("brick", mesh, options);
    const RecognitionDescriptor& d = fit.entry.descriptor;
    ASSERT_EQ(d.points_O.cols(), 300);
    for (Eigen::Index k = 0; k < d.points_O.cols(); ++k) {
      EXPECT_GT(d.normals_O.col(k).dot(d.points_O.col(k)), 0.0) << k;
    }
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = fit.envelope.R_CE;
    pose.translation() = fit.envelope.center_C;
    const Obstacle<Eigen::Dynamic> placed = fit.entry.PlacedObstacle(pose, "b");
    for (Eigen::Index k = 0; k < 8; ++k) {
      EXPECT_LE(placed.Gamma(mesh.vertices.col(k)), 1.0 + 1e-9);
    }
  }
}

TEST(FitLibraryEntryTest, RejectsBadInput) {
  const Eigen::Matrix3Xd points = EllipsoidCloud(
      300, Eigen::Vector3d::Constant(0.05), Eigen::Vector3d::Zero());
  EXPECT_THAT([&] { FitLibraryEntryToCloud("bad name", points); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("invalid entry name 'bad name'")));
  LibraryFitOptions options;
  options.samples = 10;
  EXPECT_THAT([&] { FitLibraryEntryToCloud("a", points, options); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("samples must be in [100, 1000000], got 10")));
  EXPECT_THROW(FitLibraryEntryToCloud("a", points.leftCols(50)),
               std::invalid_argument);
  Eigen::Matrix3Xd nan = points;
  nan(1, 7) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(FitLibraryEntryToCloud("a", nan), std::invalid_argument);
  EXPECT_THROW(FitLibraryEntryToMesh("a", Mesh{}), std::invalid_argument);
}

}  // namespace
}  // namespace dsavoid
