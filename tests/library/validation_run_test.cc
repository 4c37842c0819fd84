// The validation run over a folder (library/validation_run.h): finding the
// meshes, their classes, the parallel run, the row order and the summary.

#include "dsavoid/library/validation_run.h"

#include <atomic>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/temp_dir.h"
#include "dsavoid/geometry/primitive_mesh.h"
#include "dsavoid/io/input_error.h"
#include "dsavoid/io/ply_writer.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;

// The mesh as a PLY file in the folder.
void WriteMesh(const TempDir& dir, const std::string& name, const Mesh& mesh) {
  WritePly(dir.File(name), {ColouredMesh{mesh}}, ColouredPoints{});
}

std::string Message(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(FindValidationMeshesTest, FindsMeshFilesAtAnyDepthSorted) {
  const TempDir dir;
  std::filesystem::create_directories(dir.File("db/0"));
  dir.Write("b.OFF", "x");
  dir.Write("db/0/a.ply", "x");
  dir.Write("c.obj", "x");
  dir.Write("notes.txt", "x");
  EXPECT_EQ(FindValidationMeshes(dir.path(), "src", "field"),
            (std::vector<std::string>{"b.OFF", "c.obj", "db/0/a.ply"}));
}

TEST(FindValidationMeshesTest, NamesTheInputInItsErrors) {
  const TempDir dir;
  EXPECT_EQ(
      Message([&] {
        FindValidationMeshes(dir.File("none"), "command line", "--meshes");
      }),
      "command line: --meshes: '" + dir.File("none") + "' is not a folder");
  EXPECT_THAT(Message([&] { FindValidationMeshes(dir.path(), "py", "dir"); }),
              HasSubstr("py: dir: no .off, .obj or .ply mesh in"));
}

TEST(LoadValidationClassesTest, ReadsCsvClaAndTheDefaultFile) {
  const TempDir dir;
  EXPECT_TRUE(LoadValidationClasses("", dir.path()).empty());
  dir.Write("classes.csv", "model,class,extra\r\nm1,Box,1\n\nm2,Can\n");
  const auto csv = LoadValidationClasses("", dir.path());
  EXPECT_EQ(csv.size(), 2u);
  EXPECT_EQ(csv.at("m1"), "Box");
  EXPECT_EQ(csv.at("m2"), "Can");
  const std::string cla =
      dir.Write("x.cla", "PSB 1\n2 3\n\nmug 0 2\n4\n7\n\nlamp 0 1\n9\n");
  const auto labels = LoadValidationClasses(cla, dir.path());
  EXPECT_EQ(labels.at("m4"), "mug");
  EXPECT_EQ(labels.at("m7"), "mug");
  EXPECT_EQ(labels.at("m9"), "lamp");
}

TEST(LoadValidationClassesTest, RejectsMalformedFiles) {
  const TempDir dir;
  const std::string csv = dir.Write("c.csv", "name,label\n");
  EXPECT_EQ(Message([&] { LoadValidationClasses(csv, ""); }),
            csv + ": line 1: expected the header model,class");
  dir.Write("c.csv", "model,class\nm1\n");
  EXPECT_EQ(Message([&] { LoadValidationClasses(csv, ""); }),
            csv + ": line 2: expected model,class");
  const std::string cla = dir.Write("c.cla", "PSB 1\n1 1\nmug 0 x\n");
  EXPECT_EQ(Message([&] { LoadValidationClasses(cla, ""); }),
            cla + ": (file): expected a model count, found 'x'");
  EXPECT_THROW(LoadValidationClasses(dir.File("none.csv"), ""), InputError);
}

TEST(ValidationSummaryMethodsTest, TheIssuesOrder) {
  EXPECT_EQ(
      ValidationSummaryMethods(),
      (std::vector<std::string>{"ours", "ours_decomposed", "aabb", "pca_box",
                                "min_obb", "mvee", "sphere", "hull"}));
}

TEST(SortValidationRowsTest, MeshThenViewNumberThenMethodOrder) {
  std::vector<ValidationRow> rows(5);
  rows[0] = {"b", "", "view10", "aabb"};
  rows[1] = {"b", "", "view2", "hull"};
  rows[2] = {"b", "", "view2", "ours"};
  rows[3] = {"a", "", "full", "mine"};
  rows[4] = {"a", "", "full", "ours_decomposed"};
  SortValidationRows(&rows);
  std::vector<std::string> order;
  for (const ValidationRow& r : rows)
    order.push_back(r.mesh + r.view + r.method);
  EXPECT_EQ(order, (std::vector<std::string>{"afullours_decomposed",
                                             "afullmine", "bview2ours",
                                             "bview2hull", "bview10aabb"}));
}

TEST(ValidationRunSettingsJsonTest, EverySettingInOrderFromTheOptions) {
  ValidationOptions options;
  options.views = 3;
  options.points = 700;
  options.size = 0.25;
  options.seed = 42;
  options.mesh_vertices = false;
  SingleObjectOptions ours;
  ours.outliers.enabled = true;
  ours.envelope.max_volume_ratio = 1.5;
  ours.envelope.noise_margin = 0.003;
  ours.envelope.superquadric_factor = 1.2;
  const nlohmann::ordered_json run = nlohmann::ordered_json::parse(
      ValidationRunSettingsJson("/meshes/./psb/", options, ours, 4));
  std::vector<std::string> keys;
  for (const auto& item : run.items()) keys.push_back(item.key());
  EXPECT_EQ(keys, (std::vector<std::string>{
                      "meshes_dir", "views", "points", "size", "seed",
                      "outliers", "max_volume_ratio", "noise_margin",
                      "superquadric_factor", "max_parts", "mesh_vertices"}));
  EXPECT_EQ(run["meshes_dir"], "/meshes/psb/");
  EXPECT_EQ(run["views"], 3);
  EXPECT_EQ(run["points"], 700);
  EXPECT_EQ(run["size"], 0.25);
  EXPECT_EQ(run["seed"], 42);
  EXPECT_EQ(run["outliers"], true);
  EXPECT_EQ(run["max_volume_ratio"], 1.5);
  EXPECT_EQ(run["noise_margin"], 0.003);
  EXPECT_EQ(run["superquadric_factor"], 1.2);
  EXPECT_EQ(run["max_parts"], 4);
  EXPECT_EQ(run["mesh_vertices"], false);
  // A relative folder is made absolute.
  const nlohmann::json relative =
      nlohmann::json::parse(ValidationRunSettingsJson("psb", {}, {}, 0));
  EXPECT_EQ(relative["meshes_dir"],
            (std::filesystem::current_path() / "psb").string());
  EXPECT_EQ(relative["views"], 0);
  EXPECT_EQ(relative["mesh_vertices"], true);
}

TEST(ValidateMeshFilesTest, MeasuresGoodMeshesSkipsBadOnesOnThreads) {
  const TempDir dir;
  WriteMesh(dir, "m1.ply", BoxMesh({0.3, 0.2, 0.1}));
  WriteMesh(dir, "m2.ply", SphereMesh(0.1, 8, 16));
  dir.Write("bad.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
  const std::vector<std::string> files =
      FindValidationMeshes(dir.path(), "test", "dir");
  ValidationOptions options;
  options.points = 400;
  const std::vector<ValidationMethod> methods =
      ValidationRunMethods(SingleObjectOptions{}, 3);
  ASSERT_EQ(methods.size(), 8u);
  EXPECT_EQ(methods[1].name, "ours_decomposed");
  std::atomic<int> calls{0};
  const ValidationRunResult one =
      ValidateMeshFiles(dir.path(), files, methods, options, {{"m2", "Ball"}},
                        1, [&](std::size_t, std::size_t) { ++calls; });
  EXPECT_EQ(calls, 3);
  EXPECT_EQ(one.meshes, 2);
  ASSERT_EQ(one.skipped.size(), 1u);
  EXPECT_EQ(one.skipped[0].file, "bad.off");
  EXPECT_THAT(one.skipped[0].reason, HasSubstr("7"));
  ASSERT_EQ(one.rows.size(), 16u);
  EXPECT_EQ(one.rows[0].mesh, "m1");
  EXPECT_EQ(one.rows[0].method, "ours");
  EXPECT_EQ(one.rows[8].label, "Ball");
  EXPECT_EQ(one.files.at("m2"), "m2.ply");
  // Threads change nothing but the fit times.
  const ValidationRunResult three = ValidateMeshFiles(
      dir.path(), files, methods, options, {{"m2", "Ball"}}, 3);
  ASSERT_EQ(three.rows.size(), one.rows.size());
  for (std::size_t k = 0; k < one.rows.size(); ++k) {
    EXPECT_EQ(three.rows[k].method, one.rows[k].method);
    EXPECT_EQ(three.rows[k].coverage, one.rows[k].coverage);
    EXPECT_EQ(three.rows[k].volume, one.rows[k].volume);
  }

  const nlohmann::json summary = nlohmann::json::parse(
      ValidationSummaryJson(one, R"({"views": 0, "points": 400})"));
  EXPECT_EQ(summary["meshes"], 2);
  EXPECT_EQ(summary["closed_meshes"], 2);
  EXPECT_EQ(summary["skipped"][0]["file"], "bad.off");
  EXPECT_EQ(summary["methods"]["ours"]["rows"], 2);
  EXPECT_TRUE(summary["methods"].contains("hull"));
  EXPECT_EQ(summary["files"]["m1"], "m1.ply");
  EXPECT_EQ(summary["run"]["points"], 400);
  EXPECT_THROW(ValidationSummaryJson(one, "[1, 2]"), std::invalid_argument);
  EXPECT_THROW(ValidationSummaryJson(one, "{oops"), std::invalid_argument);
}

}  // namespace
}  // namespace dsavoid
