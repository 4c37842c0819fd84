// `dsavoid fit`, run as the real binary on clouds made by the test.

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../perception/superquadric_sampling.h"
#include "../perception/synthetic_room.h"
#include "../perception/synthetic_scene.h"
#include "../perception/synthetic_shapes.h"
#include "cli_test_util.h"
#include "dsavoid/io/obstacle_yaml.h"
#include "dsavoid/io/pcd_writer.h"
#include "dsavoid/io/ply_reader.h"
#include "dsavoid/io/ply_writer.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;
using testing::RunDsavoid;
using testing::RunResult;
using ::testing::StartsWith;
using testing::TempDir;
using Json = nlohmann::ordered_json;  // keeps the file's key order

// A small table (8,000 points) with a box and a cylinder on it.
PointCloud SmallTable(unsigned seed) {
  testing::TableScene scene;
  scene.table_half = Eigen::Vector2d(0.4, 0.3);
  scene.table_points = 8000;
  std::vector<testing::SceneObject> objects = testing::DefaultObjects();
  objects.resize(2);
  objects[0].center_C.x() = -0.2;
  for (testing::SceneObject& o : objects) o.num_points = 800;
  scene.objects = objects;
  return testing::MakeTableScene(scene, seed);
}

// One box seen from a viewpoint, no table.
PointCloud LoneBox(unsigned seed) {
  testing::TableScene scene;
  scene.with_table = false;
  scene.outlier_fraction = 0.0;
  testing::SceneObject box;
  box.shape.half = Eigen::Vector3d(0.035, 0.045, 0.1);
  box.center_C = Eigen::Vector3d(0.0, 0.0, 0.1);
  box.yaw = 0.5;
  box.num_points = 3000;
  scene.objects = {box};
  return testing::MakeTableScene(scene, seed);
}

const char kBadPcd[] =
    "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
    "WIDTH 10\nHEIGHT 1\nPOINTS 10\nDATA ascii\n1 2 3\n";

// The names in a folder, sorted.
std::vector<std::string> Entries(const std::string& folder) {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

Json ReadJson(const std::string& path) {
  return Json::parse(testing::ReadAll(path));
}

std::vector<std::string> Keys(const Json& object) {
  std::vector<std::string> keys;
  for (auto it = object.begin(); it != object.end(); ++it) {
    keys.push_back(it.key());
  }
  return keys;
}

// Width and height from a PNG's IHDR chunk.
std::pair<int, int> PngSize(const std::string& bytes) {
  EXPECT_EQ(bytes.substr(0, 8), "\x89PNG\r\n\x1a\n");
  const auto be32 = [&](std::size_t at) {
    return (static_cast<unsigned char>(bytes[at]) << 24) |
           (static_cast<unsigned char>(bytes[at + 1]) << 16) |
           (static_cast<unsigned char>(bytes[at + 2]) << 8) |
           static_cast<unsigned char>(bytes[at + 3]);
  };
  return {static_cast<int>(be32(16)), static_cast<int>(be32(20))};
}

TEST(FitCommandTest, SingleCloudWritesEveryOutput) {
  TempDir dir;
  const PointCloud cloud = SmallTable(3);
  WritePcd(cloud, dir.File("scene.pcd"));
  const RunResult r = RunDsavoid(
      dir,
      "fit --cloud scene.pcd --out obstacles.yaml --mesh envelopes.ply "
      "--report report.json --plot fit.png");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(dir.Entries(), (std::vector<std::string>{
                               "envelopes.ply", "fit.png", "obstacles.yaml",
                               "report.json", "scene.pcd"}));

  // report.json: the fields of issue 4 (then a few extras).
  const Json report = ReadJson(dir.File("report.json"));
  const std::vector<std::string> keys = Keys(report);
  ASSERT_GE(keys.size(), 6u);
  EXPECT_EQ(std::vector<std::string>(keys.begin(), keys.begin() + 6),
            (std::vector<std::string>{"input", "points_in", "points_valid",
                                      "plane", "objects", "timing_ms"}));
  EXPECT_EQ(report["input"], "scene.pcd");
  EXPECT_EQ(report["points_in"], cloud.size());
  EXPECT_EQ(report["points_valid"], cloud.size());
  ASSERT_TRUE(report["plane"].is_object());
  EXPECT_GT(report["plane"]["normal"][2].get<double>(), 0.999);
  EXPECT_EQ(report["plane"]["coverage"], 1.0);
  EXPECT_EQ(
      Keys(report["timing_ms"]),
      (std::vector<std::string>{"load", "filter", "segment", "fit", "total"}));
  for (const auto& [name, ms] : report["timing_ms"].items()) {
    EXPECT_GE(ms.get<double>(), 0.0) << name;
  }
  const Json& objects = report["objects"];
  ASSERT_EQ(objects.size(), 2u);
  for (std::size_t k = 0; k < objects.size(); ++k) {
    const Json& o = objects[k];
    const std::vector<std::string> okeys = Keys(o);
    for (const char* key : {"id", "points", "envelope", "center", "axes", "eps",
                            "coverage", "volume", "hull_volume", "volume_ratio",
                            "fit_ms", "iterations", "fallback_reason"}) {
      EXPECT_NE(std::find(okeys.begin(), okeys.end(), key), okeys.end()) << key;
    }
    EXPECT_EQ(o["id"], k);
    EXPECT_EQ(o["coverage"], 1.0);
    EXPECT_TRUE(o["envelope"] == "superquadric" || o["envelope"] == "polytope");
    EXPECT_EQ(o["center"].size(), 3u);
    EXPECT_GT(o["volume"].get<double>(), 0.0);
    EXPECT_TRUE(o["fallback_reason"].is_null() ||
                o["fallback_reason"].is_string());
  }

  // obstacles.yaml: the table and both objects, readable as an obstacles
  // file; each object's envelope holds its reported centre.
  const std::vector<Obstacle<Eigen::Dynamic>> obstacles =
      LoadObstacles(dir.File("obstacles.yaml"), 3);
  ASSERT_EQ(obstacles.size(), 3u);
  EXPECT_EQ(obstacles[0].name(), "table");
  EXPECT_EQ(obstacles[1].name(), "object0");
  for (std::size_t k = 0; k < 2; ++k) {
    Vec<Eigen::Dynamic> c(3);
    for (int i = 0; i < 3; ++i) c[i] = objects[k]["center"][i].get<double>();
    EXPECT_LT(obstacles[k + 1].Gamma(c), 1.0);
  }

  // envelopes.ply: three closed meshes plus every input point.
  const PlyData ply =
      ParsePlyData(testing::ReadAll(dir.File("envelopes.ply")), "e.ply");
  const int mesh_vertices = 3 * (23 * 48 + 2);
  EXPECT_EQ(ply.vertices.cols(), mesh_vertices + cloud.size());
  EXPECT_EQ(ply.face_count(), 3 * 2 * 23 * 48);
  EXPECT_EQ(ply.rgb.cols(), ply.vertices.cols());

  // fit.png: two panels of 800 x 640.
  EXPECT_EQ(PngSize(testing::ReadAll(dir.File("fit.png"))),
            std::make_pair(1600, 640));
}

// The obstacles file is usable by a scene (obstacles_file).
TEST(FitCommandTest, ObstaclesFileFeedsAScene) {
  TempDir dir;
  WritePcd(SmallTable(4), dir.File("scene.pcd"));
  ASSERT_EQ(
      RunDsavoid(dir, "fit --cloud scene.pcd --out obstacles.yaml").exit_code,
      0);
  dir.Write("scene.yaml",
            "dimension: 3\nds: {type: linear, target: [0, 0, 0.5], gain: 1}\n"
            "obstacles_file: obstacles.yaml\n");
  dir.Write("points.csv", "x1,x2,x3\n0.5,0.5,0.5\n");
  const RunResult r = RunDsavoid(dir,
                                 "field --scene scene.yaml --points "
                                 "points.csv");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, StartsWith("x1,x2,x3,f1,f2,f3,v1,v2,v3,gamma_min\n"));
}

TEST(FitCommandTest, ObstaclesGoToStdoutWithoutOut) {
  TempDir dir;
  WritePcd(LoneBox(5), dir.File("box.pcd"));
  const RunResult r = RunDsavoid(dir, "fit --cloud box.pcd --report r.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, StartsWith("dimension: 3\nobstacles:\n"));
  const std::string yaml = dir.Write("copy.yaml", r.out);
  EXPECT_EQ(LoadObstacles(yaml).size(), 1u);  // no table
  const Json report = ReadJson(dir.File("r.json"));
  EXPECT_TRUE(report["plane"].is_null());
  EXPECT_EQ(report["objects"].size(), 1u);
}

// A report without its timings (they differ from run to run).
Json WithoutTimings(Json report) {
  report.erase("timing_ms");
  for (Json& object : report["objects"]) object.erase("fit_ms");
  return report;
}

TEST(FitCommandTest, ReportAndObstaclesToStandardStreams) {
  TempDir dir;
  WritePcd(LoneBox(5), dir.File("box.pcd"));
  const RunResult files =
      RunDsavoid(dir, "fit --cloud box.pcd --out o.yaml --report r.json");
  ASSERT_EQ(files.exit_code, 0) << files.err;
  const Json expected = WithoutTimings(ReadJson(dir.File("r.json")));
  const std::string yaml = testing::ReadAll(dir.File("o.yaml"));
  for (const char* stream : {"-", "/dev/stdout"}) {
    TempDir run;
    WritePcd(LoneBox(5), run.File("box.pcd"));
    RunResult r = RunDsavoid(
        run,
        std::string("fit --cloud box.pcd --out o.yaml --report ") + stream);
    ASSERT_EQ(r.exit_code, 0) << stream << r.err;
    EXPECT_EQ(WithoutTimings(Json::parse(r.out)), expected) << stream;
    EXPECT_EQ(run.Entries(), (std::vector<std::string>{"box.pcd", "o.yaml"}));
    r = RunDsavoid(run, std::string("fit --cloud box.pcd --out ") + stream +
                            " --report /dev/stderr");
    ASSERT_EQ(r.exit_code, 0) << stream << r.err;
    EXPECT_EQ(r.out, yaml) << stream;
    EXPECT_EQ(WithoutTimings(Json::parse(r.err)), expected) << stream;
  }
}

// Bad input: one clear message, exit code 2, no output (an existing output
// file is left as it was).
void ExpectFailure(const std::string& args, const std::string& message,
                   bool exact = false, int lines = 1) {
  TempDir dir;
  WritePcd(LoneBox(6), dir.File("good.pcd"));
  dir.Write("bad.pcd", kBadPcd);
  dir.Write("bad.yaml", "plane: {distance_threshold: -1}\n");
  dir.Write("old.json", "old\n");
  const std::vector<std::string> before = dir.Entries();
  const RunResult r = RunDsavoid(dir, args);
  EXPECT_EQ(r.exit_code, 2) << args;
  if (exact) {
    EXPECT_EQ(r.err, message + "\n") << args;
  } else {
    EXPECT_THAT(r.err, StartsWith(message)) << args;
  }
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), lines) << r.err;
  EXPECT_EQ(r.out, "") << args;
  EXPECT_EQ(dir.Entries(), before) << args;
  EXPECT_EQ(testing::ReadAll(dir.File("old.json")), "old\n");
}

TEST(FitCommandTest, BadInputFails) {
  const std::string outs =
      " --out o.yaml --mesh m.ply --report old.json --plot p.png";
  ExpectFailure("fit --cloud bad.pcd" + outs, "dsavoid: bad.pcd: ");
  ExpectFailure("fit --cloud missing.pcd" + outs,
                "dsavoid: missing.pcd: (file): expected an existing regular "
                "file, found No such file or directory",
                true);
  ExpectFailure("fit --cloud good.pcd --config bad.yaml" + outs,
                "dsavoid: bad.yaml: plane.distance_threshold: must be > 0, "
                "got -1",
                true);
  ExpectFailure("fit --cloud good.pcd --config none.yaml" + outs,
                "dsavoid: none.yaml: (file): ");
  ExpectFailure("fit --cloud good.pcd --jobs 0" + outs,
                "dsavoid: command line: --jobs: must be >= 1, got 0", true);
  ExpectFailure("fit --cloud good.pcd --shard 2/2" + outs,
                "dsavoid: command line: --shard: expected I/N with integers "
                "0 <= I < N, got '2/2'",
                true);
  ExpectFailure("fit --cloud good.pcd --shard x" + outs,
                "dsavoid: command line: --shard: expected I/N");
  ExpectFailure("fit --cloud good.pcd --summary s.json" + outs,
                "dsavoid: command line: --summary: only with several inputs "
                "or a folder (batch mode)",
                true);
  ExpectFailure("fit --cloud good.pcd --out no/such/dir/o.yaml",
                "dsavoid: no/such/dir/o.yaml: (file): ");
  // CLI11's own errors add a usage hint.
  ExpectFailure("fit --out o.yaml", "dsavoid: command line: ", false, 2);
}

// A folder of three clouds, one malformed: the good ones get their outputs,
// the bad one is reported and the batch still exits with 2.
TEST(FitCommandTest, BatchReportsFailuresAndGoesOn) {
  TempDir dir;
  std::filesystem::create_directory(dir.File("in"));
  WritePcd(SmallTable(7), dir.File("in/a.pcd"));
  dir.Write("in/b_bad.pcd", kBadPcd);
  const PointCloud box = LoneBox(8);
  WritePly(dir.File("in/c.ply"), {}, ColouredPoints{box.points, {}});
  dir.Write("in/notes.txt", "not a cloud\n");
  const RunResult r = RunDsavoid(
      dir,
      "fit --cloud in --out out --report reports --mesh meshes --plot plots "
      "--jobs 2 --summary summary.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_THAT(r.err, HasSubstr("dsavoid: in/b_bad.pcd: "));
  EXPECT_THAT(r.err, HasSubstr("dsavoid: fit: 1 of 3 inputs failed"));
  EXPECT_EQ(Entries(dir.File("out")),
            (std::vector<std::string>{"a.yaml", "c.yaml"}));
  EXPECT_EQ(Entries(dir.File("reports")),
            (std::vector<std::string>{"a.json", "c.json"}));
  EXPECT_EQ(Entries(dir.File("meshes")),
            (std::vector<std::string>{"a.ply", "c.ply"}));
  EXPECT_EQ(Entries(dir.File("plots")),
            (std::vector<std::string>{"a.png", "c.png"}));
  const Json summary = ReadJson(dir.File("summary.json"));
  EXPECT_EQ(summary["processed"], 3);
  EXPECT_EQ(summary["succeeded"], 2);
  EXPECT_EQ(summary["failed"], 1);
  EXPECT_EQ(summary["jobs"], 2);
  const Json& files = summary["files"];
  ASSERT_EQ(files.size(), 3u);
  EXPECT_EQ(files[0]["input"], "in/a.pcd");
  EXPECT_EQ(files[0]["status"], "ok");
  EXPECT_EQ(files[0]["objects"], 2);
  EXPECT_EQ(files[0]["outputs"]["report"], "reports/a.json");
  EXPECT_EQ(files[1]["input"], "in/b_bad.pcd");
  EXPECT_EQ(files[1]["status"], "failed");
  EXPECT_THAT(files[1]["error"].get<std::string>(),
              StartsWith("in/b_bad.pcd: "));
  EXPECT_EQ(files[2]["input"], "in/c.ply");
  EXPECT_EQ(files[2]["status"], "ok");
  EXPECT_GE(files[2]["objects"].get<int>(), 1);
  EXPECT_EQ(ReadJson(dir.File("reports/c.json"))["input"], "in/c.ply");
}

// --shard I/N splits the sorted inputs k mod N == I; the shards together
// process each input once. Without --summary the summary goes to stdout.
TEST(FitCommandTest, ShardsSplitTheSortedInputs) {
  TempDir dir;
  // Given out of order, as several files.
  for (const char* name : {"c", "a", "d", "b"}) {
    WritePcd(LoneBox(9), dir.File(std::string(name) + ".pcd"));
  }
  std::set<std::string> seen;
  const std::vector<std::vector<std::string>> expected = {{"a.pcd", "c.pcd"},
                                                          {"b.pcd", "d.pcd"}};
  for (int shard = 0; shard < 2; ++shard) {
    const RunResult r = RunDsavoid(
        dir, "fit --cloud c.pcd a.pcd d.pcd b.pcd --report r --shard " +
                 std::to_string(shard) + "/2");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err, "");  // no progress bar: stderr is not a terminal
    const Json summary = Json::parse(r.out);
    EXPECT_EQ(summary["inputs_total"], 4);
    EXPECT_EQ(summary["shard"]["index"], shard);
    EXPECT_EQ(summary["shard"]["count"], 2);
    std::vector<std::string> inputs;
    for (const Json& file : summary["files"]) {
      inputs.push_back(file["input"]);
      EXPECT_TRUE(seen.insert(file["input"]).second);
    }
    EXPECT_EQ(inputs, expected[shard]);
  }
  EXPECT_EQ(seen.size(), 4u);
  EXPECT_EQ(Entries(dir.File("r")),
            (std::vector<std::string>{"a.json", "b.json", "c.json", "d.json"}));
  // A shard with nothing to do is not an error.
  const RunResult empty =
      RunDsavoid(dir, "fit --cloud a.pcd b.pcd --shard 3/4");
  EXPECT_EQ(empty.exit_code, 0) << empty.err;
  EXPECT_EQ(Json::parse(empty.out)["processed"], 0);
}

// On a terminal (script(1) provides one), batch mode draws a progress bar
// on stderr.
TEST(FitCommandTest, ProgressBarOnATerminal) {
  if (std::system("command -v script > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "no script(1) to provide a terminal";
  }
  TempDir dir;
  WritePcd(LoneBox(11), dir.File("a.pcd"));
  WritePcd(LoneBox(12), dir.File("b.pcd"));
  const std::string command = "cd '" + dir.path() + "' && script -qec \"'" +
                              testing::DsavoidBinary() +
                              "' fit --cloud a.pcd b.pcd --summary s.json\" "
                              "/dev/null > tty.txt";
  ASSERT_EQ(std::system(command.c_str()), 0);
  const std::string tty = testing::ReadAll(dir.File("tty.txt"));
  EXPECT_THAT(tty, HasSubstr("] 1/2"));
  EXPECT_THAT(tty, HasSubstr("[##############################] 2/2"));
  EXPECT_EQ(ReadJson(dir.File("s.json"))["succeeded"], 2);
}

TEST(FitCommandTest, BatchRejectsCollidingNamesAndEmptyFolders) {
  TempDir dir;
  std::filesystem::create_directory(dir.File("x"));
  std::filesystem::create_directory(dir.File("y"));
  std::filesystem::create_directory(dir.File("empty"));
  WritePcd(LoneBox(10), dir.File("x/s.pcd"));
  WritePcd(LoneBox(10), dir.File("y/s.pcd"));
  const RunResult collide = RunDsavoid(dir, "fit --cloud x y --report r");
  EXPECT_EQ(collide.exit_code, 2);
  EXPECT_EQ(collide.err,
            "dsavoid: command line: --cloud: inputs 'x/s.pcd' and 'y/s.pcd' "
            "would write outputs of the same name 's'\n");
  EXPECT_FALSE(std::filesystem::exists(dir.File("r")));
  const RunResult empty = RunDsavoid(dir, "fit --cloud empty");
  EXPECT_EQ(empty.exit_code, 2);
  EXPECT_EQ(empty.err,
            "dsavoid: empty: (file): no .pcd or .ply file in the folder\n");
  dir.Write("file.txt", "x");
  const RunResult not_folder =
      RunDsavoid(dir, "fit --cloud x --report file.txt");
  EXPECT_EQ(not_folder.exit_code, 2);
  EXPECT_EQ(not_folder.err,
            "dsavoid: command line: --report: 'file.txt' is a file; with "
            "several inputs it names a folder\n");
  // A stream is no folder; the batch summary can stream.
  const RunResult stream = RunDsavoid(dir, "fit --cloud x --report -");
  EXPECT_EQ(stream.exit_code, 2);
  EXPECT_EQ(stream.err,
            "dsavoid: command line: --report: '-' is a stream; with several "
            "inputs it names a folder\n");
  const RunResult summary =
      RunDsavoid(dir, "fit --cloud x --summary /dev/stdout");
  EXPECT_EQ(summary.exit_code, 0) << summary.err;
  EXPECT_EQ(Json::parse(summary.out)["succeeded"], 1);
}

// An organized PCD (a depth image of a room) takes the grid path: the
// floor as the table, the table top and both walls as thin slabs, the three
// boxes as objects.
TEST(FitCommandTest, OrganizedRoomGivesItsWallsAsSlabs) {
  TempDir dir;
  WritePcd(testing_room::MakeRoom(7).cloud, dir.File("room.pcd"));
  const RunResult r = RunDsavoid(
      dir, "fit --cloud room.pcd --out obstacles.yaml --report report.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json report = ReadJson(dir.File("report.json"));
  EXPECT_EQ(report["segmentation"], "organized");
  EXPECT_GE(report["block_size"].get<int>(), 1);
  ASSERT_TRUE(report["plane"].is_object());
  ASSERT_EQ(report["other_planes"].size(), 3u);
  for (const Json& plane : report["other_planes"]) {
    EXPECT_LT(plane["axes"][2].get<double>(), 0.06);  // half thickness
    EXPECT_EQ(plane["coverage"], 1.0);
  }
  EXPECT_EQ(report["objects"].size(), 3u);
  const std::vector<Obstacle<Eigen::Dynamic>> obstacles =
      LoadObstacles(dir.File("obstacles.yaml"), 3);
  ASSERT_EQ(obstacles.size(), 7u);
  EXPECT_EQ(obstacles[0].name(), "table");
  EXPECT_EQ(obstacles[1].name(), "plane1");
  EXPECT_EQ(obstacles[3].name(), "plane3");
  EXPECT_EQ(obstacles[4].name(), "object0");
}

}  // namespace
}  // namespace dsavoid

// --- fit --single (issue 11) ------------------------------------------------

namespace dsavoid {
namespace {

// A rotated superquadric sampled parametrically (dense along its edges),
// with `outliers` uniform points in its bounding box; the PCD keeps the
// default VIEWPOINT (the origin, 1 m away).
PointCloud SuperquadricCloud(int outliers, unsigned seed,
                             Eigen::Matrix3Xd* inliers = nullptr) {
  std::mt19937 rng(seed);
  const Superquadric truth(Eigen::Vector3d(0.08, 0.05, 0.11), 0.3, 0.6);
  const Eigen::Matrix3d R = testing::RandomRotation3(&rng);
  const Eigen::Vector3d center(0.1, 0.0, 1.0);
  const int n = 1600;
  PointCloud cloud;
  cloud.points.resize(3, n + outliers);
  cloud.points.leftCols(n) =
      (R * testing::SampleSuperquadric(truth, n, testing::Sampling::kParametric,
                                       &rng))
          .colwise() +
      center;
  const Eigen::Vector3d lo = cloud.points.leftCols(n).rowwise().minCoeff();
  const Eigen::Vector3d hi = cloud.points.leftCols(n).rowwise().maxCoeff();
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = n; i < n + outliers; ++i) {
    for (int k = 0; k < 3; ++k) {
      cloud.points(k, i) = lo[k] + (hi[k] - lo[k]) * u(rng);
    }
  }
  if (inliers != nullptr) *inliers = cloud.points.leftCols(n);
  cloud.width = cloud.points.cols();
  cloud.height = 1;
  return cloud;
}

TEST(FitCommandTest, SingleObjectGetsOneEnvelopeWithTheViewAndOutliers) {
  TempDir dir;
  Eigen::Matrix3Xd inliers;
  const PointCloud cloud = SuperquadricCloud(400, 21, &inliers);
  WritePcd(cloud, dir.File("object.pcd"));
  const RunResult r =
      RunDsavoid(dir,
                 "fit --single --cloud object.pcd --out o.yaml --report r.json "
                 "--mesh m.ply --plot p.png");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const Json report = ReadJson(dir.File("r.json"));
  EXPECT_EQ(report["mode"], "single");
  EXPECT_TRUE(report["plane"].is_null());
  ASSERT_EQ(report["objects"].size(), 1u);
  const Json& single = report["single"];
  EXPECT_EQ(single["view"]["mode"], "full_view");
  EXPECT_EQ(report["objects"][0]["view"]["mode"], "full_view");
  const int removed = single["outliers"]["count"].get<int>();
  EXPECT_GT(removed, 200);
  EXPECT_LE(removed, 400);
  EXPECT_EQ(single["outliers"]["indices"].size(),
            static_cast<std::size_t>(removed));
  for (const Json& i : single["outliers"]["indices"]) {
    EXPECT_GE(i.get<int>(), 1600);  // only outliers are left out
  }
  EXPECT_EQ(single["points_kept"].get<int>() + removed, cloud.size());
  EXPECT_THAT(single["outliers"]["rule"].get<std::string>(),
              HasSubstr("off the surface"));
  for (const char* key : {"load", "outliers", "view", "fit", "total"}) {
    EXPECT_GE(single["timing_ms"][key].get<double>(), 0.0) << key;
  }
  const std::vector<Obstacle<Eigen::Dynamic>> obstacles =
      LoadObstacles(dir.File("o.yaml"), 3);
  ASSERT_EQ(obstacles.size(), 1u);
  EXPECT_EQ(obstacles[0].name(), "object0");
  for (Eigen::Index i = 0; i < inliers.cols(); ++i) {
    // Float in the PCD: the point as read.
    const Eigen::Vector3d p = inliers.col(i).cast<float>().cast<double>();
    ASSERT_LE(obstacles[0].Gamma(Vec<Eigen::Dynamic>(p)), 1.0) << i;
  }
  EXPECT_TRUE(std::filesystem::exists(dir.File("m.ply")));
  EXPECT_TRUE(std::filesystem::exists(dir.File("p.png")));

  // --keep-outliers: every point inside, none reported.
  const RunResult all = RunDsavoid(
      dir, "fit --single --keep-outliers --cloud object.pcd --report a.json");
  ASSERT_EQ(all.exit_code, 0) << all.err;
  const Json kept = ReadJson(dir.File("a.json"));
  EXPECT_EQ(kept["single"]["outliers"]["count"], 0);
  EXPECT_EQ(kept["single"]["outliers"]["rule"], "disabled");
  EXPECT_GT(kept["objects"][0]["volume"].get<double>(),
            report["objects"][0]["volume"].get<double>());
}

// An organized PCD is one depth image: with --single it is a single view
// by construction, whatever the occlusion test would say.
TEST(FitCommandTest, SingleOnAnOrganizedCloudIsASingleView) {
  TempDir dir;
  WritePcd(testing_room::MakeRoom(7).cloud, dir.File("room.pcd"));
  const RunResult r =
      RunDsavoid(dir, "fit --single --cloud room.pcd --report r.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json report = ReadJson(dir.File("r.json"));
  EXPECT_EQ(report["single"]["view"]["mode"], "single_view");
  EXPECT_EQ(report["single"]["view"]["reason"], "organized: one depth image");
}

// A single view (the points facing the VIEWPOINT) is still completed;
// --view full turns that off.
TEST(FitCommandTest, SingleViewIsCompletedUnlessForcedFull) {
  TempDir dir;
  std::mt19937 rng(23);
  testing::ClusterSpec spec;
  spec.shape.kind = testing::TrueShape::kSuperquadric;
  spec.shape.half = Eigen::Vector3d(0.06, 0.05, 0.07);
  spec.partial = true;
  spec.num_points = 1500;
  PointCloud cloud;
  cloud.points = testing::MakeCluster(spec, Eigen::Vector3d(0.0, 0.0, 0.8),
                                      testing::RandomRotation3(&rng), &rng)
                     .points_C;
  cloud.width = cloud.points.cols();
  cloud.height = 1;
  WritePcd(cloud, dir.File("view.pcd"));
  const RunResult r =
      RunDsavoid(dir, "fit --single --cloud view.pcd --report r.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json report = ReadJson(dir.File("r.json"));
  EXPECT_EQ(report["single"]["view"]["mode"], "single_view");
  EXPECT_EQ(report["single"]["outliers"]["count"], 0);
  const RunResult full = RunDsavoid(
      dir, "fit --single --view full --cloud view.pcd --report f.json");
  ASSERT_EQ(full.exit_code, 0) << full.err;
  const Json forced = ReadJson(dir.File("f.json"));
  EXPECT_EQ(forced["single"]["view"]["mode"], "full_view");
  EXPECT_EQ(forced["single"]["view"]["reason"], "forced: full view");
  EXPECT_LT(forced["objects"][0]["volume"].get<double>(),
            0.7 * report["objects"][0]["volume"].get<double>());
}

TEST(FitCommandTest, SingleBadInputFails) {
  const std::string outs = " --out o.yaml --report old.json";
  ExpectFailure("fit --single --view sideways --cloud good.pcd" + outs,
                "dsavoid: command line: --view: expected auto, single or "
                "full, got 'sideways'",
                true);
  ExpectFailure("fit --view full --cloud good.pcd" + outs,
                "dsavoid: command line: --view: only with --single", true);
  ExpectFailure("fit --keep-outliers --cloud good.pcd" + outs,
                "dsavoid: command line: --keep-outliers: only with --single",
                true);
  ExpectFailure("fit --single --cloud bad.pcd" + outs, "dsavoid: bad.pcd: ");
  ExpectFailure("fit --single --cloud good.pcd --config bad.yaml" + outs,
                "dsavoid: bad.yaml: plane.distance_threshold: must be > 0, "
                "got -1",
                true);
  // A cloud with no finite point.
  TempDir dir;
  dir.Write("nan.pcd",
            "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
            "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\nnan nan nan\n"
            "nan nan nan\n");
  const RunResult r =
      RunDsavoid(dir, "fit --single --cloud nan.pcd --out o.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "dsavoid: nan.pcd: no points\n");
  EXPECT_FALSE(std::filesystem::exists(dir.File("o.yaml")));
}

}  // namespace
}  // namespace dsavoid
