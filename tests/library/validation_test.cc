// ValidateMesh on meshes with known answers: volume ratios of the bounding
// volumes of a box, a cylinder and a sphere, coverage 1.0 in full view, the
// rows' CSV round trip, the summary and bad meshes.

#include "dsavoid/library/validation.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "dsavoid/core/constants.h"
#include "dsavoid/geometry/mesh_topology.h"
#include "dsavoid/geometry/primitive_mesh.h"
#include "dsavoid/io/input_error.h"

namespace dsavoid {
namespace {

ValidationOptions SmallOptions() {
  ValidationOptions options;
  options.points = 1500;
  options.coverage_samples = 4000;
  options.volume_samples = 20000;
  options.hausdorff_rings = 12;
  options.hausdorff_segments = 24;
  return options;
}

// The clouds are exact mesh samples: no outliers to leave out (the outlier
// rule would drop real corner points: validate's default too).
std::vector<ValidationMethod> Methods() {
  SingleObjectOptions options;
  options.outliers.enabled = false;
  return StandardValidationMethods(options);
}

std::map<std::string, ValidationRow> ByMethod(const MeshValidation& v) {
  std::map<std::string, ValidationRow> rows;
  for (const ValidationRow& row : v.rows) rows[row.method] = row;
  return rows;
}

void ExpectFullCoverage(const MeshValidation& v) {
  for (const ValidationRow& row : v.rows) {
    EXPECT_EQ(row.coverage, 1.0) << row.method << ": " << row.note;
    EXPECT_EQ(row.parts, 1) << row.method;
    EXPECT_GE(row.hausdorff_rel, 0.0) << row.method;
  }
}

TEST(ValidationTest, MethodsInTheIssuesOrder) {
  std::vector<std::string> names;
  for (const ValidationMethod& m : StandardValidationMethods()) {
    names.push_back(m.name);
  }
  EXPECT_EQ(names,
            (std::vector<std::string>{"ours", "aabb", "pca_box", "min_obb",
                                      "mvee", "sphere", "hull"}));
}

TEST(ValidationTest, BoxKnownRatios) {
  const Mesh mesh = BoxMesh(Eigen::Vector3d(0.3, 0.2, 0.1));
  const MeshValidation v = ValidateMesh(mesh, "box", Methods(), SmallOptions());
  ASSERT_EQ(v.rows.size(), 7u);
  EXPECT_TRUE(v.closed);
  ExpectFullCoverage(v);
  auto rows = ByMethod(v);
  EXPECT_NEAR(rows["aabb"].volume_ratio, 1.0, 1e-9);
  // The principal axes of 1500 samples are a degree or two off the box's:
  // a PCA box is loose even on a box.
  EXPECT_GT(rows["pca_box"].volume_ratio, 1.0);
  EXPECT_LT(rows["pca_box"].volume_ratio, 1.3);
  EXPECT_NEAR(rows["min_obb"].volume_ratio, 1.0, 1e-3);
  EXPECT_NEAR(rows["aabb"].volume_ratio_mesh, 1.0, 1e-9);
  // Circumscribed sphere: pi/6 (a^2 + b^2 + c^2)^(3/2) / (a b c).
  const double d2 = 0.09 + 0.04 + 0.01;
  EXPECT_NEAR(rows["sphere"].volume_ratio, kPi / 6 * std::pow(d2, 1.5) / 0.006,
              1e-9);
  // MVEE of a box: sqrt(3) times its half extents, pi sqrt(3) / 2 of it.
  EXPECT_NEAR(rows["mvee"].volume_ratio, kPi * std::sqrt(3.0) / 2, 2e-3);
  // The smooth hull (ours' fallback: the 2 mm margin on each face) is
  // within 1 + smoothing (5 %) of the grown box, radially: 1.05^3 in
  // volume, plus the quasi-Monte-Carlo estimate's 2 % (measured 1.168).
  const double grown = 0.304 * 0.204 * 0.104 / 0.006;
  EXPECT_GT(rows["hull"].volume_ratio, grown);
  EXPECT_LT(rows["hull"].volume_ratio, 1.05 * 1.05 * 1.05 * 1.02 * grown);
  EXPECT_EQ(rows["hull"].volume_method, "qmc");
  EXPECT_LT(rows["ours"].volume_ratio, 1.3);
  // The box polytope's smoothing (1e-4 of the half extent) is all it
  // over-reaches.
  EXPECT_LT(rows["aabb"].hausdorff_rel, 1e-4);
  EXPECT_GT(rows["sphere"].hausdorff_rel, 0.1);
}

TEST(ValidationTest, CubeSphereOverHullIsPiSqrt3Over2) {
  const MeshValidation v = ValidateMesh(BoxMesh(Eigen::Vector3d::Ones()),
                                        "cube", Methods(), SmallOptions());
  ExpectFullCoverage(v);
  EXPECT_NEAR(ByMethod(v)["sphere"].volume_ratio, kPi * std::sqrt(3.0) / 2,
              1e-9);
}

TEST(ValidationTest, CylinderKnownRatios) {
  const double r = 0.05, h = 0.2;
  const Mesh mesh = CylinderMesh(r, h, 64);
  const double hull = SignedVolume(mesh);  // convex: its own hull
  const MeshValidation v =
      ValidateMesh(mesh, "cylinder", Methods(), SmallOptions());
  ExpectFullCoverage(v);
  auto rows = ByMethod(v);
  EXPECT_NEAR(rows["aabb"].volume_ratio, 4 * r * r * h / hull, 1e-9);
  EXPECT_NEAR(rows["sphere"].volume_ratio,
              4.0 / 3 * kPi * std::pow(r * r + h * h / 4, 1.5) / hull, 1e-9);
  // John ellipsoid of disk x segment: semi-axes sqrt(3/2) r, sqrt(3) h / 2.
  EXPECT_NEAR(rows["mvee"].volume_ratio,
              std::sqrt(3.0) * kPi * r * r * h / hull, 5e-3);
  EXPECT_NEAR(rows["min_obb"].volume_ratio, 4 * r * r * h / hull, 2e-2);
  EXPECT_LT(rows["ours"].volume_ratio, 1.3);
}

TEST(ValidationTest, SphereKnownRatios) {
  const double r = 0.1;
  const Mesh mesh = SphereMesh(r, 16, 32);
  const double hull = SignedVolume(mesh);
  const MeshValidation v =
      ValidateMesh(mesh, "sphere", Methods(), SmallOptions());
  ExpectFullCoverage(v);
  auto rows = ByMethod(v);
  EXPECT_NEAR(rows["aabb"].volume_ratio, 8 * r * r * r / hull, 1e-9);
  EXPECT_NEAR(rows["sphere"].volume_ratio, 4.0 / 3 * kPi * r * r * r / hull,
              1e-9);
  EXPECT_NEAR(rows["mvee"].volume_ratio, 4.0 / 3 * kPi * r * r * r / hull,
              2e-3);
  EXPECT_LT(rows["ours"].volume_ratio, 1.15);
}

TEST(ValidationTest, SingleViewsCoverTheObject) {
  ValidationOptions options = SmallOptions();
  options.views = 3;
  options.keep_geometry = true;
  const MeshValidation v = ValidateMesh(BoxMesh(Eigen::Vector3d(0.3, 0.2, 0.1)),
                                        "box", Methods(), options);
  ASSERT_EQ(v.rows.size(), 21u);
  ASSERT_EQ(v.geometry.size(), 3u);
  for (const ValidationRow& row : v.rows) {
    EXPECT_GT(row.points, 100) << row.view;
    EXPECT_GE(row.coverage, 0.0);
    EXPECT_LE(row.coverage, 1.0);
    if (row.method == "ours") {
      EXPECT_GE(row.coverage, 0.95) << row.view << ": " << row.note;
      // A rendered view is a depth image: a single view by construction.
      EXPECT_THAT(row.note, ::testing::HasSubstr("organized")) << row.view;
    }
  }
}

// With mesh_vertices the full-view cloud is the samples and every vertex of
// the mesh (not only its hull's): the corners of a part that are not
// corners of the whole hull are in the part's cloud, and the decomposition
// covers the whole surface.
TEST(ValidationTest, MeshVerticesJoinTheFullViewCloud) {
  const Mesh lamp = LampMesh(LampSize{});
  SingleObjectOptions ours;
  ours.outliers.enabled = false;
  DecompositionOptions decomposition;
  decomposition.max_parts = 8;
  const std::vector<ValidationMethod> methods = {
      DecomposedValidationMethod(ours, decomposition)};
  ValidationOptions options = SmallOptions();
  options.points = 1500;
  options.keep_geometry = true;
  options.mesh_vertices = false;
  const MeshValidation hull = ValidateMesh(lamp, "lamp", methods, options);
  options.mesh_vertices = true;
  const MeshValidation all = ValidateMesh(lamp, "lamp", methods, options);
  ASSERT_EQ(hull.geometry.size(), 1u);
  ASSERT_EQ(all.geometry.size(), 1u);
  EXPECT_EQ(all.geometry[0].points.cols(), 1500 + lamp.vertices.cols());
  EXPECT_LT(hull.geometry[0].points.cols(), all.geometry[0].points.cols());
  ASSERT_EQ(all.rows.size(), 1u);
  EXPECT_GE(all.rows[0].parts, 2) << all.rows[0].note;
  EXPECT_EQ(all.rows[0].coverage, 1.0) << all.rows[0].note;
  std::printf(
      "[ lamp     ] decomposed, 1500 samples: coverage %.5f with the "
      "hull's vertices, %.5f with all %ld\n",
      hull.rows[0].coverage, all.rows[0].coverage,
      static_cast<long>(lamp.vertices.cols()));
}

TEST(ValidationTest, BadMeshesThrowTheirReason) {
  const auto methods = StandardValidationMethods();
  Mesh flat;
  flat.vertices = Eigen::Matrix3Xd::Zero(3, 4);
  flat.vertices.col(1) = Eigen::Vector3d(1, 0, 0);
  flat.vertices.col(2) = Eigen::Vector3d(0, 1, 0);
  flat.vertices.col(3) = Eigen::Vector3d(1, 1, 0);
  flat.triangles.resize(3, 2);
  flat.triangles << 0, 1, 1, 3, 2, 2;
  try {
    ValidateMesh(flat, "flat", methods, SmallOptions());
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("flat"), std::string::npos)
        << e.what();
  }
  Mesh bad = BoxMesh(Eigen::Vector3d::Ones());
  bad.triangles(1, 3) = 99;
  EXPECT_THROW(ValidateMesh(bad, "bad", methods, SmallOptions()),
               std::invalid_argument);
  bad = BoxMesh(Eigen::Vector3d::Ones());
  bad.vertices(0, 2) = std::nan("");
  EXPECT_THROW(ValidateMesh(bad, "nan", methods, SmallOptions()),
               std::invalid_argument);
  EXPECT_THROW(ValidateMesh(Mesh{}, "empty", methods, SmallOptions()),
               std::invalid_argument);
  ValidationOptions options;
  options.points = 3;
  EXPECT_THROW(
      ValidateMesh(BoxMesh(Eigen::Vector3d::Ones()), "x", methods, options),
      std::invalid_argument);
}

TEST(ValidationTest, CsvRoundTripAndOrderFreeSummary) {
  MeshValidation v = ValidateMesh(CylinderMesh(0.05, 0.2, 24), "c,yl \"1\"",
                                  Methods(), SmallOptions());
  v.rows[0].label = "Mug";
  const std::string csv = FormatValidationCsv(v.rows);
  const std::vector<ValidationRow> back = ParseValidationCsv(csv, "r.csv");
  ASSERT_EQ(back.size(), v.rows.size());
  EXPECT_EQ(FormatValidationCsv(back), csv);
  EXPECT_EQ(back[0].mesh, "c,yl \"1\"");
  EXPECT_EQ(back[0].label, "Mug");
  EXPECT_EQ(back[3].volume, v.rows[3].volume);
  std::vector<ValidationRow> reversed(back.rbegin(), back.rend());
  const MethodSummary a = SummarizeMethod(v.rows, "mvee");
  const MethodSummary b = SummarizeMethod(reversed, "mvee");
  EXPECT_EQ(a.median_volume_ratio, b.median_volume_ratio);
  EXPECT_EQ(a.rows, 1);
  EXPECT_THROW(ParseValidationCsv("mesh,x\n", "r.csv"), InputError);
  EXPECT_THROW(ParseValidationCsv(csv + "a,b\n", "r.csv"), InputError);
}

TEST(ValidationTest, MedianAndQuantile) {
  EXPECT_DOUBLE_EQ(Median({3, 1, 2, 10}), 2.5);
  EXPECT_DOUBLE_EQ(Quantile({0, 10}, 0.9), 9.0);
  EXPECT_TRUE(std::isnan(Median({})));
  EXPECT_DOUBLE_EQ(Median({1, std::nan(""), 3}), 2.0);
}

}  // namespace
}  // namespace dsavoid
