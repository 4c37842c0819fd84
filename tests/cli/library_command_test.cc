// `dsavoid library add/list/show`, run as the real binary.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_test_util.h"
#include "dsavoid/io/csv.h"
#include "dsavoid/io/pcd_writer.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;
using testing::RunDsavoid;
using testing::RunResult;
using testing::SourceFile;
using ::testing::StartsWith;
using testing::TempDir;
using Json = nlohmann::ordered_json;

// A full-view cloud: n points all round a ball of radius 0.05 at (1, 0, 0).
PointCloud BallCloud(int n) {
  PointCloud cloud;
  cloud.points.resize(3, n);
  for (int k = 0; k < n; ++k) {
    const double z = -1.0 + 2.0 * (k + 0.5) / n;
    const double phi = 2.399963229728653 * k;
    const double r = std::sqrt(1 - z * z);
    cloud.points.col(k) =
        Eigen::Vector3d(1, 0, 0) +
        0.05 * Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z);
  }
  cloud.width = n;
  cloud.height = 1;
  cloud.stats.points_declared = n;
  cloud.stats.points_valid = n;
  return cloud;
}

// Expects exit code 2, one line on stderr containing `message` (for a
// command-line syntax error, followed by main's usage hint), nothing on
// stdout.
void ExpectFailure(const RunResult& r, const std::string& message) {
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, StartsWith("dsavoid: "));
  EXPECT_THAT(r.err, HasSubstr(message));
  const std::string hint = "Run 'dsavoid --help' for usage.\n";
  const bool with_hint =
      r.err.size() > hint.size() &&
      r.err.compare(r.err.size() - hint.size(), hint.size(), hint) == 0;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), with_hint ? 2 : 1)
      << r.err;
  EXPECT_EQ(r.out, "");
}

TEST(LibraryCommandTest, AddFromAMeshListAndShow) {
  TempDir dir;
  std::filesystem::create_directory(dir.File("lib"));
  const RunResult add = RunDsavoid(dir, "library add --name can --mesh '" +
                                            SourceFile("data/meshes/can.off") +
                                            "' --dir lib --points 500");
  ASSERT_EQ(add.exit_code, 0) << add.err;
  EXPECT_THAT(add.out, HasSubstr("name: can"));
  EXPECT_EQ(testing::FolderEntries(dir.File("lib")),
            (std::vector<std::string>{"can.yaml", "can_points.csv"}));
  EXPECT_EQ(ReadPointsCsv(dir.File("lib/can_points.csv"), 6).cols(), 500);
  EXPECT_THAT(testing::ReadAll(dir.File("lib/can.yaml")),
              HasSubstr("dsavoid library add --name can --mesh"));

  const RunResult list = RunDsavoid(dir, "library list --dir lib");
  ASSERT_EQ(list.exit_code, 0) << list.err;
  EXPECT_THAT(list.out, HasSubstr("can superquadric 0.07"));
  EXPECT_THAT(list.out, HasSubstr(" - points\n"));

  const RunResult json =
      RunDsavoid(dir, "library list --dir lib --format json");
  ASSERT_EQ(json.exit_code, 0) << json.err;
  const Json parsed = Json::parse(json.out);
  ASSERT_EQ(parsed["entries"].size(), 1u);
  EXPECT_EQ(parsed["entries"][0]["name"], "can");
  EXPECT_EQ(parsed["entries"][0]["descriptor"], "points");
  // The can is 6.8 cm wide and 10.2 cm tall; its envelope a bit more.
  const double height = parsed["entries"][0]["size"][2].get<double>();
  EXPECT_GT(height, 0.102);
  EXPECT_LT(height, 0.12);

  const RunResult show = RunDsavoid(
      dir, "library show can --dir lib --figure can.png --format json");
  ASSERT_EQ(show.exit_code, 0) << show.err;
  EXPECT_EQ(Json::parse(show.out)["name"], "can");
  EXPECT_GT(std::filesystem::file_size(dir.File("can.png")), 1000u);
}

TEST(LibraryCommandTest, AddFromAFullViewCloud) {
  TempDir dir;
  std::filesystem::create_directory(dir.File("lib"));
  WritePcd(BallCloud(2000), dir.File("ball.pcd"));
  const RunResult add = RunDsavoid(
      dir, "library add --name ball --cloud ball.pcd --dir lib --points 400");
  ASSERT_EQ(add.exit_code, 0) << add.err;
  const Eigen::MatrixXd samples =
      ReadPointsCsv(dir.File("lib/ball_points.csv"), 6);
  ASSERT_EQ(samples.cols(), 400);
  // O is centred on the ball: the samples are about 5 cm from its origin,
  // their normals radial.
  for (Eigen::Index k = 0; k < samples.cols(); ++k) {
    const Eigen::Vector3d p = samples.block<3, 1>(0, k);
    EXPECT_NEAR(p.norm(), 0.05, 0.003);
    EXPECT_GT(p.normalized().dot(samples.block<3, 1>(3, k)), 0.98);
  }
  // Existing: refused, untouched; --force replaces it.
  const std::string before = testing::ReadAll(dir.File("lib/ball.yaml"));
  ExpectFailure(RunDsavoid(dir,
                           "library add --name ball --cloud ball.pcd "
                           "--dir lib --points 300"),
                "lib/ball.yaml: (file): library entry 'ball' exists (--force "
                "replaces it)");
  EXPECT_EQ(testing::ReadAll(dir.File("lib/ball.yaml")), before);
  const RunResult forced = RunDsavoid(
      dir,
      "library add --name ball --cloud ball.pcd --dir lib --points 300 "
      "--force");
  ASSERT_EQ(forced.exit_code, 0) << forced.err;
  EXPECT_EQ(ReadPointsCsv(dir.File("lib/ball_points.csv"), 6).cols(), 300);
}

TEST(LibraryCommandTest, ShowsTheShippedLibrary) {
  TempDir dir;
  const std::string lib = "--dir '" + SourceFile("configs/library") + "'";
  const RunResult list = RunDsavoid(dir, "library list " + lib);
  ASSERT_EQ(list.exit_code, 0) << list.err;
  EXPECT_THAT(list.out,
              HasSubstr("mug superellipsoid 0.1x0.13x0.1 - envelope"));
  EXPECT_THAT(list.out,
              HasSubstr("box superellipsoid 0.184x0.46x0.54 eta=2.5,1.5,1.2"));
  const RunResult show = RunDsavoid(dir, "library show mug " + lib);
  ASSERT_EQ(show.exit_code, 0) << show.err;
  EXPECT_THAT(show.out, HasSubstr("axes_negative: [0.05, 0.08, 0.05]"));
}

TEST(LibraryCommandTest, BadInputFailsWithOneMessageAndNoFile) {
  TempDir dir;
  std::filesystem::create_directory(dir.File("lib"));
  WritePcd(BallCloud(2000), dir.File("ball.pcd"));
  WritePcd(BallCloud(50), dir.File("few.pcd"));
  dir.Write("bad.pcd", "VERSION 0.7\nFIELDS x y z\n");
  dir.Write("bad.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n");
  const std::string mesh =
      " --mesh '" + SourceFile("data/meshes/can.off") + "'";
  struct Case {
    std::string args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"library", "command line: A subcommand is required"},
      {"library add --cloud ball.pcd --dir lib", "--name is required"},
      {"library add --name 'a b' --cloud ball.pcd --dir lib",
       "command line: --name: must be 1 to 64 characters"},
      {"library add --name ../x --cloud ball.pcd --dir lib",
       "command line: --name: must be"},
      {"library add --name a --dir lib",
       "command line: --cloud/--mesh: give exactly one of --cloud and --mesh"},
      {"library add --name a --cloud ball.pcd --dir lib" + mesh,
       "give exactly one of --cloud and --mesh"},
      {"library add --name a --cloud ball.pcd --dir nope",
       "command line: --dir: library folder 'nope' not found"},
      {"library add --name a --cloud ball.pcd --dir lib --points 5",
       "command line: --points: must be between 100 and 1000000, got 5"},
      {"library add --name a --cloud ball.pcd --dir lib --points x",
       "--points"},
      {"library add --name a --cloud missing.pcd --dir lib", "missing.pcd"},
      {"library add --name a --cloud bad.pcd --dir lib", "bad.pcd"},
      {"library add --name a --cloud few.pcd --dir lib",
       "few.pcd: (file): has 50 valid points, at least 100 are needed"},
      {"library add --name a --mesh bad.off --dir lib", "bad.off"},
      {"library list --dir nope", "--dir: library folder 'nope' not found"},
      {"library list --dir lib --format xml",
       "--format: must be one of text, json, got 'xml'"},
      {"library show cup --dir lib",
       "lib: (file): no library entry named 'cup' (entries: none)"},
      {"library show --dir lib", "name is required"},
      {"library show mug --dir '" + SourceFile("configs/library") +
           "' --format text",
       "--format: must be one of yaml, json, got 'text'"},
      {"library show mug --dir '" + SourceFile("configs/library") +
           "' --figure -",
       "--figure: must be a file"},
      {"library show mug --dir '" + SourceFile("configs/library") +
           "' --figure nope/m.png",
       "nope/m.png"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    ExpectFailure(RunDsavoid(dir, c.args), c.message);
    EXPECT_TRUE(std::filesystem::is_empty(dir.File("lib")));
  }
  // A broken entry in the folder: list and show name the file and field.
  dir.Write("lib/cup.yaml",
            "name: cup\nenvelope: {center: [0, 0, 0], shape: "
            "{type: sphere, radius: -1}}\n");
  ExpectFailure(RunDsavoid(dir, "library list --dir lib"),
                "lib/cup.yaml: envelope.shape.radius: must be > 0, got -1");
  ExpectFailure(RunDsavoid(dir, "library show cup --dir lib"),
                "lib/cup.yaml: envelope.shape.radius:");
}

}  // namespace
}  // namespace dsavoid
