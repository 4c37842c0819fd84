// `dsavoid simulate`, run as the real binary.

#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_test_util.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;
using testing::RunDsavoid;
using testing::RunResult;
using testing::TempDir;

// Fig. 4a: the asymmetric obstacle, xdot1 = -x1 + 3, xdot2 = -x2.
std::string Fig4aScene(const std::string& escape = "true") {
  return R"(dimension: 2
ds: {type: linear, target: [3, 0], gain: [1, 1]}
obstacles:
  - name: blob
    center: [0, 0]
    shape: {type: superellipsoid, axes: [1, 2], powers: [1, 1],
            axes_negative: [3, 2], powers_negative: [2, 1]}
simulation:
  dt: 0.05
  duration: 20
  integrator: rk4
  starts: [[-6, 0], [-6, 1.5]]
  escape: {enabled: )" +
         escape + R"(, alpha: 0.5}
)";
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST(SimulateCommandTest, WritesTrajectoriesAndSummary) {
  TempDir dir;
  dir.Write("scene.yaml", Fig4aScene());
  const RunResult r = RunDsavoid(
      dir, "simulate --scene scene.yaml --out traj.csv --summary sum.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "");  // no progress: stderr is not a terminal
  const nlohmann::json summary =
      nlohmann::json::parse(testing::ReadAll(dir.File("sum.json")));
  const auto& list = summary.at("trajectories");
  ASSERT_EQ(list.size(), 2u);
  long rows = 0;
  for (const auto& t : list) {
    EXPECT_TRUE(t.at("reached").get<bool>());
    EXPECT_FALSE(t.at("stalled").get<bool>());
    EXPECT_GE(t.at("gamma_min").get<double>(), 1.0);
    rows += t.at("steps").get<long>() + 1;
  }
  EXPECT_EQ(list[0].at("escapes").get<int>(), 1);
  EXPECT_EQ(list[0].at("start"), nlohmann::json::parse("[-6, 0]"));
  const std::vector<std::string> csv =
      Lines(testing::ReadAll(dir.File("traj.csv")));
  ASSERT_FALSE(csv.empty());
  EXPECT_EQ(csv[0], "traj,t,x1,x2,v1,v2,gamma_min");
  EXPECT_EQ(static_cast<long>(csv.size()) - 1, rows);
  // Gamma(-6, 0) = (6/3)^4 = 16: v1 = (1 - 1/16) 9.
  EXPECT_EQ(csv[1], "0,0,-6,0,8.4375,0,16");
  EXPECT_EQ(dir.Entries(),
            (std::vector<std::string>{"scene.yaml", "sum.json", "traj.csv"}));
}

TEST(SimulateCommandTest, SummaryToStdoutAndStallIsNotAnError) {
  TempDir dir;
  dir.Write("scene.yaml", Fig4aScene("false"));
  const RunResult r = RunDsavoid(dir, "simulate --scene scene.yaml");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json summary = nlohmann::json::parse(r.out);
  EXPECT_TRUE(summary["trajectories"][0]["stalled"].get<bool>());
  EXPECT_FALSE(summary["trajectories"][0]["reached"].get<bool>());
  EXPECT_EQ(summary["trajectories"][0]["escapes"].get<int>(), 0);
  EXPECT_EQ(dir.Entries(), (std::vector<std::string>{"scene.yaml"}));
}

TEST(SimulateCommandTest, OutputsToStandardStreams) {
  TempDir dir;
  dir.Write("scene.yaml", Fig4aScene());
  const RunResult files = RunDsavoid(
      dir, "simulate --scene scene.yaml --out traj.csv --summary sum.json");
  ASSERT_EQ(files.exit_code, 0) << files.err;
  const std::string summary = testing::ReadAll(dir.File("sum.json"));
  const std::string csv = testing::ReadAll(dir.File("traj.csv"));
  for (const char* stream : {"-", "/dev/stdout"}) {
    TempDir run;
    run.Write("scene.yaml", Fig4aScene());
    RunResult r = RunDsavoid(run, std::string("simulate --scene scene.yaml "
                                              "--out traj.csv --summary ") +
                                      stream);
    ASSERT_EQ(r.exit_code, 0) << stream << r.err;
    EXPECT_EQ(r.out, summary) << stream;
    EXPECT_EQ(r.err, "");
    EXPECT_EQ(run.Entries(),
              (std::vector<std::string>{"scene.yaml", "traj.csv"}));
    r = RunDsavoid(run, std::string("simulate --scene scene.yaml --out ") +
                            stream + " --summary /dev/stderr");
    ASSERT_EQ(r.exit_code, 0) << stream << r.err;
    EXPECT_EQ(r.out, csv) << stream;
    EXPECT_EQ(r.err, summary) << stream;
  }
}

// Exit code 2, `message` on stderr, nothing on stdout, no file created.
void ExpectFailure(const std::string& scene, const std::string& args,
                   const std::string& message) {
  TempDir dir;
  dir.Write("scene.yaml", scene);
  const RunResult r = RunDsavoid(dir, args);
  EXPECT_EQ(r.exit_code, 2) << args;
  EXPECT_THAT(r.err, HasSubstr(message)) << args;
  EXPECT_EQ(r.out, "") << args;
  EXPECT_EQ(dir.Entries(), (std::vector<std::string>{"scene.yaml"})) << args;
}

TEST(SimulateCommandTest, BadInputExitsWithTwoAndWritesNothing) {
  const std::string all =
      "simulate --scene scene.yaml --out t.csv --summary s.json";
  std::string bad_formula = Fig4aScene();
  const std::string linear = "{type: linear, target: [3, 0], gain: [1, 1]}";
  bad_formula.replace(bad_formula.find(linear), linear.size(),
                      "{type: expression, target: [3, 0], expressions: "
                      "['-x1 + 3', 'x2 +* 2']}");
  ExpectFailure(bad_formula, all,
                "dsavoid: scene.yaml: ds.expressions[1]: muParser: "
                "Unexpected operator \"*\" found at position 4 in \"x2 +* 2\"");
  ExpectFailure("dimension: 2\nds: {type: linear, gain: 1}\n", all,
                "dsavoid: scene.yaml: simulation: missing");
  ExpectFailure(
      "dimension: 2\nds: {type: linear, gain: 1}\nsimulation: {dt: 0.1}\n", all,
      "dsavoid: scene.yaml: simulation.starts: must list at least one");
  ExpectFailure(Fig4aScene(), "simulate --scene missing.yaml",
                "dsavoid: missing.yaml: (file)");
  ExpectFailure(Fig4aScene(),
                "simulate --scene scene.yaml --out no/such/t.csv --summary "
                "s.json",
                "dsavoid: no/such/t.csv: (file): cannot create");
  ExpectFailure(Fig4aScene(),
                "simulate --scene scene.yaml --out t.csv --summary "
                "no/such/s.json",
                "dsavoid: no/such/s.json: (file): cannot create");
  ExpectFailure(Fig4aScene(),
                "simulate --scene scene.yaml --out x.csv --summary x.csv",
                "dsavoid: command line: --summary: must differ from --out");
  // One stream for both (the CSV and the JSON would be mixed).
  ExpectFailure(Fig4aScene(),
                "simulate --scene scene.yaml --out - --summary /dev/stdout",
                "dsavoid: command line: --summary: must differ from --out: "
                "'/dev/stdout' and '-' are both stdout");
  ExpectFailure(Fig4aScene(), "simulate --scene scene.yaml --out -",
                "dsavoid: command line: --out: '-' is stdout, where the "
                "summary goes without --summary: give --summary a file");
  ExpectFailure(Fig4aScene(), "simulate", "--scene is required");
}

}  // namespace
}  // namespace dsavoid
