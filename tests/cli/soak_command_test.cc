// `dsavoid soak`, run as the real binary.

#include <filesystem>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_test_util.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;
using testing::ReadAll;
using testing::RunDsavoid;
using testing::RunResult;
using testing::TempDir;

nlohmann::json Counts(const TempDir& dir, const std::string& file) {
  nlohmann::json counts =
      nlohmann::json::parse(ReadAll(dir.File(file)))["counts"];
  // The only entries that are measurements.
  counts.erase("cpu_seconds");
  counts.erase("max_scene_cpu_seconds");
  return counts;
}

TEST(SoakCommandTest, WritesTheCountsAndShardsMergeToTheWholeRun) {
  TempDir dir;
  RunResult r = RunDsavoid(dir, "soak --scenes 12 --starts 2 --out whole.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json whole =
      nlohmann::json::parse(ReadAll(dir.File("whole.json")));
  EXPECT_EQ(whole["format"], "dsavoid-soak-1");
  EXPECT_EQ(whole["ok"], true);
  EXPECT_EQ(whole["options"]["shard"], "0/1");
  EXPECT_EQ(whole["counts"]["trajectories"], 24);
  EXPECT_EQ(whole["counts"]["penetrations"], 0);
  EXPECT_EQ(whole["counts"]["by_dimension"]["7"], 8);
  for (int i = 0; i < 3; ++i) {
    r = RunDsavoid(dir, "soak --scenes 12 --starts 2 --shard " +
                            std::to_string(i) + "/3 --out s" +
                            std::to_string(i) + ".json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  r = RunDsavoid(dir, "soak --merge s2.json s0.json s1.json --out merged.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Counts(dir, "merged.json"), Counts(dir, "whole.json"));
  const nlohmann::json merged =
      nlohmann::json::parse(ReadAll(dir.File("merged.json")));
  EXPECT_EQ(merged["options"], whole["options"]);
}

TEST(SoakCommandTest, OneSceneAlone) {
  TempDir dir;
  const RunResult r = RunDsavoid(dir, "soak --scene 5 --starts 3");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["counts"]["scenes"], 1);
  EXPECT_EQ(j["counts"]["trajectories"], 3);
  EXPECT_EQ(j["counts"]["by_dimension"]["7"], 3);  // scene 5 mod 3 = 2: 7-D
}

TEST(SoakCommandTest, StreamSoakShardsMergeAndOneSceneIsAStreamScene) {
  TempDir dir;
  RunResult r =
      RunDsavoid(dir, "soak --stream 3 --stream-duration 0.4 --out whole.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json whole =
      nlohmann::json::parse(ReadAll(dir.File("whole.json")));
  EXPECT_EQ(whole["format"], "dsavoid-stream-soak-1");
  EXPECT_EQ(whole["ok"], true);
  EXPECT_EQ(whole["counts"]["scenes"], 3);
  EXPECT_EQ(whole["counts"]["penetrations"], 0);
  EXPECT_EQ(whole["options"]["duration_s"], 0.4);
  for (int i = 0; i < 2; ++i) {
    r = RunDsavoid(dir, "soak --stream 3 --stream-duration 0.4 --shard " +
                            std::to_string(i) + "/2 --out s" +
                            std::to_string(i) + ".json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  r = RunDsavoid(dir, "soak --merge s1.json s0.json --out merged.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Counts(dir, "merged.json"), Counts(dir, "whole.json"));
  // A shard of another kind does not merge.
  r = RunDsavoid(dir, "soak --scenes 2 --starts 1 --shard 0/2 --out f0.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunDsavoid(dir, "soak --merge s0.json f0.json --out x.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(dir.File("x.json")));
  // Scene 2 alone, and as a file `dsavoid stream` runs.
  r = RunDsavoid(dir,
                 "soak --stream 3 --stream-duration 0.4 --scene 2 "
                 "--scene-yaml scene2.yaml --out one.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(
      nlohmann::json::parse(ReadAll(dir.File("one.json")))["counts"]["scenes"],
      1);
  r = RunDsavoid(dir, "stream scene2.yaml --frames 3 --no-depth --out run");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir.File("run/summary.json")));
}

TEST(SoakCommandTest, RejectsBadFlagsAndFilesWithoutWriting) {
  TempDir dir;
  dir.Write("garbage.json", "{\"format\": 3");
  dir.Write("other.json", "{\"format\": \"something else\"}");
  RunResult r =
      RunDsavoid(dir, "soak --scenes 4 --starts 1 --shard 0/2 --out a.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const struct {
    const char* args;
    const char* message;
  } cases[] = {
      {"soak --scenes -3 --out x.json", "--scenes"},
      {"soak --scenes 1e3 --out x.json", "--scenes"},
      {"soak --starts 0 --out x.json", "--starts"},
      {"soak --duration nan --out x.json", "--duration"},
      {"soak --duration inf --out x.json", "--duration"},
      {"soak --shard 2/2 --out x.json", "--shard"},
      {"soak --jobs -1 --out x.json", "--jobs"},
      {"soak --scene x --out x.json", "--scene"},
      {"soak --merge missing.json --out x.json", "missing.json"},
      {"soak --merge garbage.json --out x.json", "garbage.json"},
      {"soak --merge other.json --out x.json", "other.json"},
      {"soak --merge a.json --out x.json", "1 of 2 shards"},
      {"soak --merge a.json a.json --out x.json", "given twice"},
      {"soak --scenes 2 --out missing_dir/x.json", "missing_dir"},
      {"soak --stream -1 --out x.json", "--stream"},
      {"soak --stream 2x --out x.json", "--stream"},
      {"soak --stream 2 --fit --out x.json", "--stream"},
      {"soak --stream 2 --stream-duration nan --out x.json",
       "--stream-duration"},
      {"soak --stream 2 --stream-duration 0 --out x.json", "--stream-duration"},
      {"soak --stream 2 --stream-duration 61 --out x.json",
       "--stream-duration"},
      {"soak --stream-duration 1 --out x.json", "--stream-duration"},
      {"soak --stream 2 --scene-yaml y.yaml --out x.json", "--scene-yaml"},
      {"soak --scene-yaml y.yaml --out x.json", "--scene-yaml"},
      {"soak --stream 2 --shard 1/1 --out x.json", "--shard"},
  };
  for (const auto& c : cases) {
    r = RunDsavoid(dir, c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args;
    EXPECT_THAT(r.err, HasSubstr(c.message)) << c.args;
    EXPECT_FALSE(std::filesystem::exists(dir.File("x.json"))) << c.args;
  }
}

}  // namespace
}  // namespace dsavoid
