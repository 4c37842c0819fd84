// `dsavoid stream` and `dsavoid demo`, run as the real binary: short runs of
// two shipped scenes end to end, and bad input.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_test_util.h"
#include "common/shared_data.h"

namespace dsavoid {
namespace {

using testing::FolderEntries;
using ::testing::HasSubstr;
using testing::ReadAll;
using testing::RunDsavoid;
using testing::RunResult;
using testing::SourceFile;
using testing::TempDir;
using Json = nlohmann::json;

// The summary keys, each present.
void ExpectSummaryKeys(const Json& s) {
  for (const char* key :
       {"scene", "frames", "control_steps", "reached", "time_to_target",
        "min_clearance_m", "penetrations", "quasi_static_violations", "tracks",
        "latency_ms", "perception_hz", "control_hz", "faults",
        "quasi_static_raw_violations"}) {
    EXPECT_TRUE(s.contains(key)) << key;
  }
  for (const char* key : {"render", "perception", "control_step_us"}) {
    ASSERT_TRUE(s["latency_ms"].contains(key)) << key;
    EXPECT_TRUE(s["latency_ms"][key].contains("median"));
    EXPECT_TRUE(s["latency_ms"][key].contains("p99"));
  }
  for (const Json& track : s["tracks"]) {
    for (const char* key : {"id", "label", "recognised", "refits", "max_eta"}) {
      EXPECT_TRUE(track.contains(key)) << key;
    }
  }
}

// One bad command line and a part of its message.
struct BadCase {
  std::string args;
  std::string message;
};

// Each case exits with 2 and one line naming its problem (a parse error
// adds the app's usage hint), and writes no `out`.
void ExpectRejected(const TempDir& dir, const std::vector<BadCase>& cases) {
  for (const BadCase& c : cases) {
    const RunResult r = RunDsavoid(dir, c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args;
    EXPECT_THAT(r.err, HasSubstr(c.message)) << c.args;
    if (c.args.find("--bogus") == std::string::npos) {
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1)
          << c.args << ": " << r.err;
    }
    EXPECT_FALSE(std::filesystem::exists(dir.File("out"))) << c.args;
  }
}

TEST(StreamCommandTest, ShortDeskRunWritesSummaryTrajectoryAndDepth) {
  TempDir dir;
  const RunResult r =
      RunDsavoid(dir, "stream '" + SourceFile("configs/streams/default.yaml") +
                          "' --out out --frames 8");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");  // no progress line: stderr is not a terminal
  const Json s = Json::parse(ReadAll(dir.File("out/summary.json")));
  ExpectSummaryKeys(s);
  EXPECT_EQ(s["frames"], 8);
  EXPECT_EQ(s["control_steps"], 133);  // 8 / 30 s at 500 Hz
  EXPECT_EQ(s["penetrations"], 0);
  EXPECT_GT(s["min_clearance_m"].get<double>(), 0.0);
  bool table = false;
  for (const Json& track : s["tracks"]) table |= track["label"] == "table";
  EXPECT_TRUE(table);
  EXPECT_EQ(FolderEntries(dir.File("out/depth")).size(), 8u);
  // The overview figure (top and side views of the run).
  // The PNG's IHDR: width and height, big endian, at bytes 16-23.
  const std::string png = ReadAll(dir.File("out/overview.png"));
  ASSERT_GT(png.size(), 24u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  const auto be32 = [&png](std::size_t at) {
    std::uint32_t v = 0;
    for (std::size_t i = 0; i < 4; ++i) {
      v = v << 8 | static_cast<unsigned char>(png[at + i]);
    }
    return v;
  };
  EXPECT_EQ(be32(16), 1600u);
  EXPECT_EQ(be32(20), 800u);
  EXPECT_EQ(FolderEntries(dir.File("out/depth")).front(), "depth_000000.png");
  const std::string csv = ReadAll(dir.File("out/trajectory.csv"));
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "t,x1,x2,x3,xdot1,xdot2,xdot3,target1,target2,target3,clearance,"
            "gamma_min,world_age,waiting,escaping");
}

TEST(StreamCommandTest, ShortThrownBallRunWithoutDepth) {
  TempDir dir;
  const RunResult r = RunDsavoid(
      dir, "stream '" + SourceFile("configs/streams/fig17_thrown_ball.yaml") +
               "' --out out --frames 6 --no-depth --video");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json s = Json::parse(ReadAll(dir.File("out/summary.json")));
  ExpectSummaryKeys(s);
  EXPECT_EQ(s["frames"], 6);
  EXPECT_EQ(s["penetrations"], 0);
  EXPECT_FALSE(std::filesystem::exists(dir.File("out/depth")));
  // summary, trajectory, overview and the video, no temporary file left.
  const std::vector<std::string> entries = FolderEntries(dir.File("out"));
  EXPECT_EQ(entries.size(), 4u);
  EXPECT_GT(std::filesystem::file_size(dir.File("out/depth.avi")), 1000u);
  EXPECT_TRUE(std::filesystem::exists(dir.File("out/overview.png")));
}

TEST(StreamCommandTest, BadInputExitsWithTwoAndWritesNothing) {
  TempDir dir;
  dir.Write("render_only.yaml",
            "objects:\n  - {name: ball, primitive: sphere, radius: 0.1}\n");
  dir.Write("broken.yaml", "camera: [1, 2\n");
  dir.Write("nan.yaml",
            "objects: []\nrobot: {start: [0, 0, .nan], target: [1, 0, 0], "
            "ds: {type: linear, gain: [1, 1, 1]}}\n");
  const std::string scene =
      "'" + SourceFile("configs/streams/default.yaml") + "'";
  ExpectRejected(
      dir,
      {
          {"stream missing.yaml --out out", "missing.yaml"},
          {"stream broken.yaml --out out", "broken.yaml"},
          {"stream render_only.yaml --out out", "render_only.yaml: robot"},
          {"stream nan.yaml --out out", "nan.yaml: robot.start"},
          {"stream " + scene + " --out out --frames 0", "--frames"},
          {"stream " + scene + " --out out --frames x", "--frames"},
          {"stream " + scene + " --out out --library nowhere", "--library"},
          {"stream " + scene + " --out out --bogus", "bogus"},
          {"stream " + scene + " --out ''", "--out"},
      });
}

TEST(StreamCommandTest, DemoHelpNamesTheDefaultScene) {
  TempDir dir;
  const RunResult r = RunDsavoid(dir, "demo --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.out, HasSubstr("configs/streams/default.yaml"));
  const RunResult bad = RunDsavoid(dir, "demo --frames 3");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(dir.File("out")));
}

// `dsavoid render --pcd` writes a sequence (clouds in W, depth PNGs beside
// them: not .pcd, ignored); `stream --replay` runs it with the scene's robot.
TEST(StreamCommandTest, ReplaysARenderedSequenceWithTheScenesRobot) {
  TempDir dir;
  const std::string scene =
      "'" + SourceFile("configs/streams/fig15_moving_target.yaml") + "'";
  const RunResult rendered =
      RunDsavoid(dir, "render " + scene + " --out seq --frames 4 --pcd");
  ASSERT_EQ(rendered.exit_code, 0) << rendered.err;
  const RunResult r =
      RunDsavoid(dir, "stream --replay seq --robot " + scene + " --out out");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json s = Json::parse(ReadAll(dir.File("out/summary.json")));
  EXPECT_EQ(s["frames"], 4);
  EXPECT_EQ(s["source"], "replay");
  EXPECT_EQ(s["ground_truth"], false);
  // No true geometry: no clearance, no penetration count (null, not 0).
  EXPECT_TRUE(s["min_clearance_m"].is_null());
  EXPECT_TRUE(s["penetrations"].is_null());
  EXPECT_TRUE(s["latency_ms"]["render"].is_null());
  EXPECT_GT(s["latency_ms"]["load"]["median"].get<double>(), 0.0);
  EXPECT_GT(s["control_steps"].get<int>(), 0);
  EXPECT_TRUE(s["reached"].is_boolean());
  bool table = false;
  for (const Json& track : s["tracks"]) table |= track["label"] == "table";
  EXPECT_TRUE(table);
  EXPECT_TRUE(std::filesystem::exists(dir.File("out/trajectory.csv")));
  EXPECT_TRUE(std::filesystem::exists(dir.File("out/overview.png")));
  EXPECT_FALSE(std::filesystem::exists(dir.File("out/depth")));
}

TEST(StreamCommandTest, ReplaysTheKinectSequenceWithoutRobot) {
  const std::filesystem::path folder =
      testing_data::SharedData("pcd/kinect_sequence");
  DSAVOID_REQUIRE_SHARED(folder);
  TempDir dir;
  const RunResult r =
      RunDsavoid(dir, "stream --replay '" + folder.string() + "' --out out");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json s = Json::parse(ReadAll(dir.File("out/summary.json")));
  for (const char* key :
       {"scene", "frames", "control_steps", "reached", "time_to_target",
        "min_clearance_m", "penetrations", "quasi_static_violations", "tracks",
        "latency_ms", "perception_hz", "control_hz", "faults"}) {
    EXPECT_TRUE(s.contains(key)) << key;
  }
  EXPECT_GT(s["perception_hz"].get<double>(), 0.0);
  EXPECT_GT(s["latency_ms"]["perception"]["median"].get<double>(), 0.0);
  EXPECT_EQ(s["frames"], 3);
  EXPECT_TRUE(s["reached"].is_null());
  EXPECT_TRUE(s["control_hz"].is_null());
  EXPECT_EQ(s["control_steps"], 0);
  EXPECT_GE(s["tracks"].size(), 4u);
  EXPECT_FALSE(std::filesystem::exists(dir.File("out/overview.png")));
}

TEST(StreamCommandTest, BadReplayInputExitsWithTwoAndWritesNothing) {
  TempDir dir;
  std::filesystem::create_directory(dir.File("empty"));
  dir.Write("empty/readme.txt", "no frames here\n");
  std::filesystem::create_directory(dir.File("bad"));
  dir.Write("bad/cloud_000.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4\n");
  dir.Write("robot.yaml",
            "robot: {start: [0, 0, 0.5], target: [0.1, 0, 0.5], ds: {type: "
            "linear, gain: [1, 1, 1]}}\n");
  dir.Write("no_robot.yaml", "duration: 2\n");
  const std::string scene =
      "'" + SourceFile("configs/streams/default.yaml") + "'";
  ExpectRejected(
      dir, {
               {"stream --replay nowhere --out out", "nowhere"},
               {"stream --replay empty --out out", "empty"},
               {"stream --replay bad --out out", "bad/cloud_000.pcd"},
               {"stream --replay bad --robot robot.yaml --out out",
                "bad/cloud_000.pcd"},
               {"stream --replay empty --robot missing.yaml --out out",
                "missing.yaml"},
               {"stream --replay empty --robot no_robot.yaml --out out",
                "no_robot.yaml: robot"},
               {"stream --replay empty --rate 0 --out out", "--rate"},
               {"stream --replay empty --rate nan --out out", "--rate"},
               {"stream --replay empty --video --out out", "--video"},
               {"stream " + scene + " --replay empty --out out", "--replay"},
               {"stream " + scene + " --robot robot.yaml --out out", "--robot"},
               {"stream " + scene + " --rate 30 --out out", "--rate"},
               {"stream --out out", "scene"},
           });
}

}  // namespace
}  // namespace dsavoid
