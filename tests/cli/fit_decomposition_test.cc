// `dsavoid fit --max-parts N` and fit.decomposition (convex decomposition
// of concave objects), run as the real binary on an L-shaped block.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../perception/concave_shapes.h"
#include "cli_test_util.h"
#include "dsavoid/io/obstacle_yaml.h"
#include "dsavoid/io/pcd_writer.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;
using testing::RunDsavoid;
using testing::RunResult;
using testing::TempDir;
using Json = nlohmann::ordered_json;

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

class FitDecompositionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    PointCloud cloud;
    cloud.points = testing::SampleBoxUnion(testing::LShape(), 3000, 21);
    points_ = cloud.points;
    WritePcd(cloud, dir_.File("l.pcd"));
  }

  // Every point of the L inside at least one obstacle of the file.
  void ExpectEnclosed(const std::string& obstacles_path) {
    const std::vector<Obstacle<Eigen::Dynamic>> obstacles =
        LoadObstacles(obstacles_path, 3);
    for (Eigen::Index i = 0; i < points_.cols(); ++i) {
      double gamma = HUGE_VAL;
      for (const auto& o : obstacles) {
        gamma = std::min(gamma, o.Gamma(Eigen::VectorXd(points_.col(i))));
      }
      ASSERT_LE(gamma, 1.0) << "point " << i;
    }
  }

  TempDir dir_;
  Eigen::Matrix3Xd points_;
};

TEST_F(FitDecompositionTest, SingleObjectPartsAreObstaclesAndReported) {
  const RunResult r =
      RunDsavoid(dir_, "fit --cloud '" + dir_.File("l.pcd") +
                           "' --single --view full --max-parts 4 --out '" +
                           dir_.File("o.yaml") + "' --report '" +
                           dir_.File("r.json") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<Obstacle<Eigen::Dynamic>> obstacles =
      LoadObstacles(dir_.File("o.yaml"), 3);
  ASSERT_GE(obstacles.size(), 2u);
  for (std::size_t k = 0; k < obstacles.size(); ++k) {
    EXPECT_EQ(obstacles[k].name(), "object0_part" + std::to_string(k));
  }
  ExpectEnclosed(dir_.File("o.yaml"));
  const Json report = Json::parse(testing::ReadAll(dir_.File("r.json")));
  const Json& d = report["objects"][0]["decomposition"];
  EXPECT_TRUE(d["decomposed"].get<bool>());
  EXPECT_EQ(d["coverage"].get<double>(), 1.0);
  EXPECT_LT(d["union_over_hull"].get<double>(), 1.0);
  EXPECT_LT(d["union_volume"].get<double>(), d["whole_volume"].get<double>());
  ASSERT_EQ(d["parts"].size(), obstacles.size());
  for (std::size_t k = 0; k < obstacles.size(); ++k) {
    EXPECT_EQ(d["parts"][k]["object"].get<int>(), 0);
    EXPECT_EQ(d["parts"][k]["part"].get<std::size_t>(), k);
    EXPECT_EQ(d["parts"][k]["name"].get<std::string>(), obstacles[k].name());
    EXPECT_EQ(d["parts"][k]["coverage"].get<double>(), 1.0);
  }
}

TEST_F(FitDecompositionTest, SceneModeFromTheConfig) {
  WriteText(dir_.File("c.yaml"),
            "version: 1\nplane: {enabled: false}\n"
            "fit: {decomposition: {max_parts: 4}}\n");
  const RunResult r = RunDsavoid(
      dir_, "fit --cloud '" + dir_.File("l.pcd") + "' --config '" +
                dir_.File("c.yaml") + "' --out '" + dir_.File("o.yaml") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<Obstacle<Eigen::Dynamic>> obstacles =
      LoadObstacles(dir_.File("o.yaml"), 3);
  ASSERT_GE(obstacles.size(), 2u);
  EXPECT_EQ(obstacles[0].name(), "object0_part0");
  EXPECT_EQ(obstacles[1].name(), "object0_part1");
}

TEST_F(FitDecompositionTest, OnePartIsByteIdenticalToNoFlag) {
  for (const std::string mode : {" --single", ""}) {
    const std::string base = "fit --cloud '" + dir_.File("l.pcd") + "'" + mode;
    ASSERT_EQ(RunDsavoid(dir_, base + " --out '" + dir_.File("a.yaml") +
                                   "' --report '" + dir_.File("a.json") + "'")
                  .exit_code,
              0);
    ASSERT_EQ(
        RunDsavoid(dir_, base + " --max-parts 1 --out '" + dir_.File("b.yaml") +
                             "' --report '" + dir_.File("b.json") + "'")
            .exit_code,
        0);
    EXPECT_EQ(testing::ReadAll(dir_.File("a.yaml")),
              testing::ReadAll(dir_.File("b.yaml")));
    Json a = Json::parse(testing::ReadAll(dir_.File("a.json")));
    Json b = Json::parse(testing::ReadAll(dir_.File("b.json")));
    // Timings differ from run to run; everything else must not.
    for (Json* j : {&a, &b}) {
      j->erase("timing_ms");
      if (j->contains("single")) (*j)["single"].erase("timing_ms");
      for (Json& o : (*j)["objects"]) {
        EXPECT_FALSE(o.contains("decomposition"));
        o.erase("fit_ms");
      }
    }
    EXPECT_EQ(a.dump(), b.dump());
  }
}

TEST_F(FitDecompositionTest, RejectsBadMaxParts) {
  for (const char* bad : {"0", "65", "2.5", "x", "-1", "''"}) {
    const RunResult r = RunDsavoid(
        dir_, "fit --cloud '" + dir_.File("l.pcd") + "' --max-parts " + bad +
                  " --out '" + dir_.File("bad.yaml") + "'");
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_THAT(r.err, HasSubstr("--max-parts: expected an integer in [1, "
                                 "64], got '"))
        << bad;
    EXPECT_FALSE(std::filesystem::exists(dir_.File("bad.yaml"))) << bad;
  }
}

TEST_F(FitDecompositionTest, RejectsBadConfig) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"max_parts: 0", "fit.decomposition.max_parts: must be between 1 and 64"},
      {"max_parts: 100",
       "fit.decomposition.max_parts: must be between 1 and 64"},
      {"max_parts: 2.5", "fit.decomposition.max_parts"},
      {"min_gain: 0", "fit.decomposition.min_gain"},
      {"overlap_ratio: -1", "fit.decomposition.overlap_ratio"},
      {"min_part_points: 2", "fit.decomposition.min_part_points"},
      {"parts: 2", "fit.decomposition.parts"},
  };
  for (const auto& [entry, message] : cases) {
    WriteText(dir_.File("c.yaml"),
              "version: 1\nfit: {decomposition: {" + entry + "}}\n");
    const RunResult r =
        RunDsavoid(dir_, "fit --cloud '" + dir_.File("l.pcd") + "' --config '" +
                             dir_.File("c.yaml") + "' --out '" +
                             dir_.File("bad.yaml") + "'");
    EXPECT_EQ(r.exit_code, 2) << entry;
    EXPECT_THAT(r.err, HasSubstr("c.yaml: " + message)) << entry;
    EXPECT_FALSE(std::filesystem::exists(dir_.File("bad.yaml"))) << entry;
  }
}

}  // namespace
}  // namespace dsavoid
