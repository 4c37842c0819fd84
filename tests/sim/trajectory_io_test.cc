#include "dsavoid/sim/trajectory_io.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sim_test_utils.h"

namespace dsavoid {
namespace {

using ::dsavoid::testing::V;

SceneSimulation TwoTrajectories() {
  SceneSimulation s;
  s.dimension = 2;
  s.trajectories.resize(2);
  s.trajectories[0].push_back({0.0, V({-6, 0}), V({9, 0}), 5.5});
  s.trajectories[0].push_back({0.05, V({-5.55, 0}), V({0.1, -0.25}), 1.0});
  s.trajectories[1].push_back(
      {0.0, V({1, 2}), V({0, 0}), std::numeric_limits<double>::infinity()});
  TrajectorySummary a;
  a.start = V({-6, 0});
  a.final_state = V({3, 1e-17});
  a.status = TrajectoryStatus::kReached;
  a.reached = true;
  a.time = 9.75;
  a.steps = 195;
  a.gamma_min = 1.0000000001;
  a.escapes = 1;
  a.clips = 2;
  a.substeps = 16;
  TrajectorySummary b;
  b.start = V({1, 2});
  b.final_state = V({1, 2});
  b.gamma_min = std::numeric_limits<double>::infinity();
  b.status = TrajectoryStatus::kStalled;
  b.stalled = true;
  b.stall_reason = StallReason::kUnresolved;
  s.summaries = {a, b};
  return s;
}

TEST(TrajectoryIoTest, CsvHeaderAndRows) {
  const std::string csv = FormatTrajectoriesCsv(TwoTrajectories());
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "traj,t,x1,x2,v1,v2,gamma_min");
  std::getline(in, line);
  EXPECT_EQ(line, "0,0,-6,0,9,0,5.5");
  std::getline(in, line);
  EXPECT_EQ(line,
            "0,0.050000000000000003,-5.5499999999999998,0,"
            "0.10000000000000001,-0.25,1");
  std::getline(in, line);
  EXPECT_EQ(line, "1,0,1,2,0,0,inf");
  EXPECT_FALSE(std::getline(in, line));
}

TEST(TrajectoryIoTest, SummaryJsonHasTheIssueKeysInOrder) {
  const std::string text = FormatSummaryJson(TwoTrajectories().summaries);
  const nlohmann::ordered_json json = nlohmann::ordered_json::parse(text);
  ASSERT_EQ(json.size(), 1u);
  const auto& list = json.at("trajectories");
  ASSERT_EQ(list.size(), 2u);
  std::vector<std::string> keys;
  for (auto it = list[0].begin(); it != list[0].end(); ++it) {
    keys.push_back(it.key());
  }
  EXPECT_EQ(keys, (std::vector<std::string>{
                      "start", "final", "status", "reached", "stalled", "time",
                      "steps", "gamma_min", "escapes", "clips", "substeps",
                      "stall_reason"}));
  EXPECT_EQ(list[0]["status"], "reached");
  EXPECT_EQ(list[1]["status"], "stalled");
  EXPECT_EQ(list[0]["start"], nlohmann::ordered_json::parse("[-6.0, 0.0]"));
  EXPECT_EQ(list[0]["final"][1].get<double>(), 1e-17);
  EXPECT_EQ(list[0]["reached"], true);
  EXPECT_EQ(list[0]["stalled"], false);
  EXPECT_EQ(list[0]["time"].get<double>(), 9.75);
  EXPECT_EQ(list[0]["steps"].get<long>(), 195);
  EXPECT_EQ(list[0]["gamma_min"].get<double>(), 1.0000000001);  // exact
  EXPECT_EQ(list[0]["escapes"].get<int>(), 1);
  EXPECT_EQ(list[0]["clips"].get<long>(), 2);
  EXPECT_EQ(list[0]["substeps"].get<long>(), 16);
  EXPECT_TRUE(list[0]["stall_reason"].is_null());
  EXPECT_EQ(list[1]["stalled"], true);
  EXPECT_EQ(list[1]["stall_reason"], "unresolved");
  EXPECT_TRUE(list[1]["gamma_min"].is_null());
  EXPECT_EQ(list[1]["reached"], false);
  EXPECT_EQ(text.back(), '\n');
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 4);  // one per entry
}

// A non-finite trajectory is told apart from one that ran out of time.
TEST(TrajectoryIoTest, SummaryStatusOfEveryEnding) {
  std::vector<TrajectorySummary> summaries(2);
  summaries[0].status = TrajectoryStatus::kNonFinite;
  summaries[1].status = TrajectoryStatus::kRunning;
  for (TrajectorySummary& s : summaries) s.start = s.final_state = V({0, 0});
  const nlohmann::json json =
      nlohmann::json::parse(FormatSummaryJson(summaries));
  EXPECT_EQ(json["trajectories"][0]["status"], "non_finite");
  EXPECT_EQ(json["trajectories"][1]["status"], "running");
  EXPECT_EQ(json["trajectories"][0]["reached"], false);
  EXPECT_EQ(json["trajectories"][0]["stalled"], false);
}

TEST(TrajectoryIoTest, EmptySummaryIsValidJson) {
  const nlohmann::json json = nlohmann::json::parse(FormatSummaryJson({}));
  EXPECT_TRUE(json.at("trajectories").is_array());
  EXPECT_TRUE(json.at("trajectories").empty());
}

}  // namespace
}  // namespace dsavoid
