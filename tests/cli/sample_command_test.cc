// `dsavoid sample`, run as the real binary; and the whole chain of
// scripts/run.sh on the tabletop scene: sample -> fit -> simulate, checked
// against the true obstacles.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_test_util.h"
#include "dsavoid/io/obstacle_yaml.h"
#include "dsavoid/io/point_cloud.h"
#include "dsavoid/io/scene.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;
using testing::RunDsavoid;
using testing::RunResult;
using testing::TempDir;

const char kBallScene[] = R"(dimension: 3
ds: {type: linear, target: [0.5, 0, 0.1], gain: 1}
obstacles:
  - name: ball
    center: [0, 0, 0.05]
    shape: {type: sphere, radius: 0.05}
  - name: can
    center: [0.2, 0.1, 0.06]
    shape: {type: superquadric, axes: [0.03, 0.03, 0.06], eps: [0.2, 1]}
)";

std::string SourceFile(const std::string& path) {
  return std::string(DSAVOID_SOURCE_DIR) + "/" + path;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<double> Numbers(const std::string& line) {
  std::vector<double> values;
  std::stringstream in(line);
  for (std::string item; std::getline(in, item, ',');) {
    values.push_back(std::stod(item));
  }
  return values;
}

TEST(SampleCommandTest, WritesCloudAndSummary) {
  TempDir dir;
  dir.Write("scene.yaml", kBallScene);
  const RunResult r = RunDsavoid(
      dir,
      "sample --scene scene.yaml --out cloud.pcd --points 300 "
      "--table -0.3,-0.3,0.4,0.3 --table-points 1000 --viewpoint 0,-1,0.8 "
      "--noise 0.001 --outliers 0.02 --seed 3");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const nlohmann::json summary = nlohmann::json::parse(r.out);
  EXPECT_EQ(summary.at("status"), "ok");
  EXPECT_EQ(summary.at("surfaces").size(), 3u);
  EXPECT_EQ(summary.at("surfaces")[0].at("name"), "ball");
  EXPECT_EQ(summary.at("surfaces")[2].at("name"), "table");
  EXPECT_EQ(summary.at("surfaces")[1].at("points"), 300);
  const int outliers = summary.at("outliers").get<int>();
  EXPECT_EQ(outliers, static_cast<int>(std::lround(0.02 / 0.98 * 1600)));
  EXPECT_EQ(summary.at("points").get<int>(), 1600 + outliers);

  const std::string pcd = testing::ReadAll(dir.File("cloud.pcd"));
  EXPECT_THAT(pcd, HasSubstr("DATA binary_compressed"));
  EXPECT_THAT(pcd, HasSubstr("VIEWPOINT 0 -1 0.8 1 0 0 0"));
  const PointCloud cloud = ReadPointCloud(dir.File("cloud.pcd"));
  EXPECT_EQ(cloud.size(), 1600 + outliers);
  EXPECT_TRUE(cloud.viewpoint_origin.isApprox(Eigen::Vector3d(0, -1, 0.8)));
  EXPECT_EQ(dir.Entries(),
            (std::vector<std::string>{"cloud.pcd", "scene.yaml"}));

  // Same seed, same bytes; --summary to a file.
  const RunResult again = RunDsavoid(
      dir,
      "sample --scene scene.yaml --out again.pcd --points 300 "
      "--table -0.3,-0.3,0.4,0.3 --table-points 1000 --viewpoint 0,-1,0.8 "
      "--noise 0.001 --outliers 0.02 --seed 3 --summary sum.json");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(again.out, "");
  EXPECT_EQ(testing::ReadAll(dir.File("again.pcd")), pcd);
  EXPECT_EQ(nlohmann::json::parse(testing::ReadAll(dir.File("sum.json"))),
            summary);
}

TEST(SampleCommandTest, HiddenSurfaceIsAWarning) {
  TempDir dir;
  dir.Write("scene.yaml", R"(dimension: 3
ds: {type: linear, target: [0, 0, 0], gain: 1}
obstacles:
  - {name: big, center: [0, 0, 0], shape: {type: sphere, radius: 0.2}}
  - {name: hidden, center: [0, 1, 0], shape: {type: sphere, radius: 0.05}}
)");
  const RunResult r =
      RunDsavoid(dir,
                 "sample --scene scene.yaml --out c.pcd --viewpoint 0,-2,0 "
                 "--points 20 --summary s.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("dsavoid: sample: warning: 'hidden': 0 of 20"));
  const nlohmann::json s =
      nlohmann::json::parse(testing::ReadAll(dir.File("s.json")));
  EXPECT_EQ(s.at("status"), "partial");
  EXPECT_EQ(s.at("points"), 20);
}

TEST(SampleCommandTest, BadInputFails) {
  TempDir dir;
  dir.Write("scene.yaml", kBallScene);
  dir.Write("flat.yaml", "dimension: 2\nds: {type: linear, gain: 1}\n");
  struct Case {
    std::string args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"--scene scene.yaml --out c.pcd --points -1",
       "dsavoid: command line: --points: expected a whole number in [0, "
       "100000000], got '-1'"},
      {"--scene scene.yaml --out c.pcd --points 2.5",
       "--points: expected a whole number"},
      {"--scene scene.yaml --out c.pcd --table-points x",
       "--table-points: expected a whole number"},
      {"--scene scene.yaml --out c.pcd --viewpoint 1,2",
       "dsavoid: command line: --viewpoint: expected x,y,z, got '1,2'"},
      {"--scene scene.yaml --out c.pcd --viewpoint 1,nan,2",
       "--viewpoint: values must be finite numbers, got '1,nan,2'"},
      {"--scene scene.yaml --out c.pcd --viewpoint 0,0,0.05",
       "dsavoid: command line: --viewpoint: viewpoint (0, 0, 0.05) is inside "
       "obstacle 'ball' (Gamma = 0 < 1)"},
      {"--scene scene.yaml --out c.pcd --noise -0.1",
       "dsavoid: command line: --noise: must be >= 0 (metres), got '-0.1'"},
      {"--scene scene.yaml --out c.pcd --noise abc",
       "--noise: expected a number, got 'abc'"},
      {"--scene scene.yaml --out c.pcd --outliers 1",
       "dsavoid: command line: --outliers: must be in [0, 1) (a fraction of "
       "all points), got '1'"},
      {"--scene scene.yaml --out c.pcd --table 0,0,1",
       "--table: expected xmin,ymin,xmax,ymax[,z], got '0,0,1'"},
      {"--scene scene.yaml --out c.pcd --table 1,0,0,1",
       "--table: expected xmin < xmax and ymin < ymax, got '1,0,0,1'"},
      {"--scene scene.yaml --out c.pcd --seed -3",
       "--seed: expected a whole number"},
      {"--scene scene.yaml --out c.pcd --summary c.pcd",
       "--summary: must differ from --out, both are 'c.pcd'"},
      {"--scene flat.yaml --out c.pcd",
       "dsavoid: flat.yaml: dimension: dsavoid sample needs a 3-D scene, got "
       "2"},
      {"--scene missing.yaml --out c.pcd", "missing.yaml"},
      {"--scene scene.yaml --out no/such/folder/c.pcd", "cannot create"},
      {"--scene scene.yaml", "--out is required"},
  };
  for (const Case& c : cases) {
    const RunResult r = RunDsavoid(dir, "sample " + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args;
    EXPECT_THAT(r.err, HasSubstr(c.message)) << c.args;
    EXPECT_EQ(r.out, "") << c.args;
    EXPECT_EQ(dir.Entries(),
              (std::vector<std::string>{"flat.yaml", "scene.yaml"}))
        << c.args;
  }
}

// The tabletop chain of scripts/run.sh (same flags): the sampled cloud is
// fitted, the reaching motion simulated around the fitted envelopes, and
// every state is checked against the TRUE obstacles and table.
TEST(SampleCommandTest, TabletopChainClearsTheTrueObstacles) {
  TempDir dir;
  const std::string truth = SourceFile("configs/scenes/tabletop.yaml");
  RunResult r = RunDsavoid(
      dir, "sample --scene '" + truth +
               "' --out tabletop.pcd --table -0.6,-0.4,0.6,0.4 "
               "--viewpoint 0,-1,1 --noise 0.001 --outliers 0.01 --seed 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out).at("status"), "ok");
  r = RunDsavoid(dir,
                 "fit --cloud tabletop.pcd --out tabletop_obstacles.yaml "
                 "--report fit.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<Obstacle<Eigen::Dynamic>> fitted =
      LoadObstacles(dir.File("tabletop_obstacles.yaml"));
  ASSERT_EQ(fitted.size(), 4u);  // the table and the three objects
  EXPECT_EQ(fitted[0].name(), "table");

  std::filesystem::copy_file(
      SourceFile("configs/templates/tabletop_perceived.yaml"),
      dir.File("tabletop_perceived.yaml"));
  // The perceived scene runs the true scene's motion.
  const Scene perceived = LoadScene(dir.File("tabletop_perceived.yaml"));
  const Scene true_scene = LoadScene(truth);
  EXPECT_EQ(perceived.ds.target, true_scene.ds.target);
  EXPECT_EQ(perceived.ds.matrix, true_scene.ds.matrix);
  ASSERT_TRUE(perceived.simulation.has_value());
  EXPECT_EQ(perceived.simulation->starts, true_scene.simulation->starts);

  r = RunDsavoid(dir,
                 "simulate --scene tabletop_perceived.yaml --out traj.csv "
                 "--summary sum.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json sum =
      nlohmann::json::parse(testing::ReadAll(dir.File("sum.json")));
  ASSERT_EQ(sum.at("trajectories").size(), 4u);
  for (const auto& t : sum.at("trajectories")) {
    EXPECT_TRUE(t.at("reached").get<bool>()) << t.dump();
    EXPECT_GE(t.at("gamma_min").get<double>(), 1.0) << t.dump();
  }

  // Every state against the true scene.
  const std::vector<std::string> rows =
      Lines(testing::ReadAll(dir.File("traj.csv")));
  ASSERT_GT(rows.size(), 1u);
  std::string points = "x1,x2,x3\n";
  double min_z = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const std::vector<double> v = Numbers(rows[i]);  // traj,t,x1,x2,x3,...
    ASSERT_GE(v.size(), 5u);
    std::ostringstream row;
    row.precision(17);
    row << v[2] << "," << v[3] << "," << v[4] << "\n";
    points += row.str();
    min_z = std::min(min_z, v[4]);
  }
  dir.Write("points.csv", points);
  r = RunDsavoid(dir, "field --scene '" + truth +
                          "' --points points.csv --out true_field.csv");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> field =
      Lines(testing::ReadAll(dir.File("true_field.csv")));
  ASSERT_EQ(field.size(), rows.size());
  double gamma_min = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < field.size(); ++i) {
    gamma_min = std::min(gamma_min, Numbers(field[i]).back());
  }
  EXPECT_GE(gamma_min, 1.0);
  EXPECT_GT(min_z, 0.0);  // above the true table top
  RecordProperty("true_gamma_min", std::to_string(gamma_min));
  std::cout << "tabletop chain: true min Gamma " << gamma_min
            << ", lowest state z " << min_z << " m\n";
}

}  // namespace
}  // namespace dsavoid
