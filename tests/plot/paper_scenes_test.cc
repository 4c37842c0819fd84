// Every scene of configs/scenes/ (the paper's examples) loads, and its
// simulation never leaves a state with Gamma < 1, with finite values only.
// Uses the sim stage (linked to this test by cmake/stages.cmake).

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "dsavoid/io/scene.h"
#include "dsavoid/sim/scene_simulation.h"

namespace dsavoid {
namespace {

std::vector<std::string> SceneFiles() {
  std::vector<std::string> files;
  const std::filesystem::path dir =
      std::filesystem::path(DSAVOID_SOURCE_DIR) / "configs" / "scenes";
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() == ".yaml") {
      files.push_back(entry.path().string());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

class PaperSceneTest : public ::testing::TestWithParam<std::string> {};

TEST_P(PaperSceneTest, LoadsAndStaysOutsideEveryObstacle) {
  const Scene scene = LoadScene(GetParam());
  ASSERT_TRUE(scene.simulation.has_value()) << GetParam();
  const SceneSimulation run = SimulateScene(scene);
  ASSERT_EQ(run.summaries.size(), scene.simulation->starts.size());
  for (size_t k = 0; k < run.summaries.size(); ++k) {
    const TrajectorySummary& summary = run.summaries[k];
    EXPECT_NE(summary.status, TrajectoryStatus::kNonFinite)
        << GetParam() << ", start " << k;
    EXPECT_GE(summary.gamma_min, 1.0) << GetParam() << ", start " << k;
    for (const TrajectorySample& sample : run.trajectories[k]) {
      ASSERT_TRUE(sample.x.allFinite()) << GetParam() << ", start " << k;
      ASSERT_GE(sample.gamma_min, 1.0)
          << GetParam() << ", start " << k << ", t = " << sample.t;
    }
  }
}

TEST_P(PaperSceneTest, StaysOutsideAtFiveTimesTheStep) {
  // The paper needed dt = 0.01 s to stay out; boundary-safe steps do at
  // dt = 0.05 s.
  const Scene scene = LoadScene(GetParam());
  ASSERT_TRUE(scene.simulation.has_value());
  SimulationSpec spec = *scene.simulation;
  spec.options.dt = 0.05;
  const SceneSimulation run = SimulateScene(scene, spec);
  for (size_t k = 0; k < run.summaries.size(); ++k) {
    EXPECT_GE(run.summaries[k].gamma_min, 1.0) << GetParam() << ", start " << k;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Scenes, PaperSceneTest, ::testing::ValuesIn(SceneFiles()),
    [](const ::testing::TestParamInfo<std::string>& info) {
      return std::filesystem::path(info.param).stem().string();
    });

TEST(PaperScenesTest, AllPaperFiguresHaveAScene) {
  const std::vector<std::string> files = SceneFiles();
  const auto has = [&](const std::string& stem) {
    return std::any_of(files.begin(), files.end(), [&](const std::string& f) {
      return std::filesystem::path(f).stem() == stem;
    });
  };
  for (const char* stem :
       {"fig01a",  "fig01b", "fig03a",  "fig03b",  "fig03c",  "fig03d",
        "fig04a",  "fig04b", "fig05a",  "fig05b",  "fig05c",  "fig06a",
        "fig06b",  "fig06c", "fig07a",  "fig07b",  "fig08a",  "fig08b",
        "fig08c",  "fig08d", "table2a", "table2b", "table2c", "table2d",
        "table2e", "fig19",  "fig20"}) {
    EXPECT_TRUE(has(stem)) << stem;
  }
}

}  // namespace
}  // namespace dsavoid
