#include "dsavoid/sim/scene_simulation.h"

#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "common/shared_data.h"
#include "sim_test_utils.h"

namespace dsavoid {
namespace {

using ::dsavoid::testing::ErrorOf;

// Fig. 4a as a scene file.
constexpr const char* kFig4a = R"(
dimension: 2
ds: {type: linear, target: [3, 0], gain: [1, 1]}
obstacles:
  - name: blob
    center: [0, 0]
    shape: {type: superellipsoid, axes: [1, 2], powers: [1, 1],
            axes_negative: [3, 2], powers_negative: [2, 1]}
simulation:
  dt: 0.05
  duration: 20
  integrator: euler
  starts: [[-6, 0], [-6, 1.5], [4, 3]]
  tolerance: 0.01
  escape: {enabled: ESCAPE, alpha: 0.5}
)";

std::string Fig4a(bool escape) {
  std::string text = kFig4a;
  text.replace(text.find("ESCAPE"), 6, escape ? "true" : "false");
  return text;
}

TEST(SceneSimulationTest, Fig4aSceneWithAndWithoutAlgorithm1) {
  int calls = 0;
  const SceneSimulation on = SimulateScene(
      ParseScene(Fig4a(true), "fig4a.yaml"), [&](int done, int total) {
        EXPECT_EQ(done, ++calls);
        EXPECT_EQ(total, 3);
      });
  EXPECT_EQ(calls, 3);
  ASSERT_EQ(on.summaries.size(), 3u);
  ASSERT_EQ(on.trajectories.size(), 3u);
  EXPECT_EQ(on.dimension, 2);
  for (const TrajectorySummary& s : on.summaries) {
    EXPECT_TRUE(s.reached);
    EXPECT_GE(s.gamma_min, 1.0);
  }
  EXPECT_EQ(on.summaries[0].escapes, 1);
  EXPECT_EQ(on.trajectories[0].front().x, on.summaries[0].start);
  EXPECT_EQ(on.trajectories[0].back().x, on.summaries[0].final_state);

  const SceneSimulation off =
      SimulateScene(ParseScene(Fig4a(false), "fig4a.yaml"));
  EXPECT_TRUE(off.summaries[0].stalled);
  EXPECT_TRUE(off.summaries[1].reached);  // off the axis: no saddle
}

// Fig. 8d: the runs caught in the creases of the connected discs keep
// escaping from the same spots (Algorithm 1 cannot leave a concave union,
// paper Sec. 9). A run there is reported stalled, not running, unless it
// is on its way between those spots at the end; the two outer runs pass.
TEST(SceneSimulationTest, Fig8dCreasesAreStallsNotRuns) {
  const SceneSimulation run = SimulateScene(LoadScene(
      std::string(DSAVOID_SOURCE_DIR) + "/configs/scenes/fig08d.yaml"));
  ASSERT_EQ(run.summaries.size(), 9u);
  int stalled = 0;
  for (size_t k = 0; k < run.summaries.size(); ++k) {
    const TrajectorySummary& s = run.summaries[k];
    EXPECT_GE(s.gamma_min, 1.0);
    const bool outer = k == 7 || k == 8;
    EXPECT_EQ(s.escapes > 0, !outer) << k;
    if (s.stalled) {
      ++stalled;
      EXPECT_EQ(s.stall_reason, StallReason::kBoundary) << k;
    }
  }
  EXPECT_GE(stalled, 6);
}

TEST(SceneSimulationTest, SevenDimensionalSceneUsesDynamicSize) {
  const Scene scene = ParseScene(R"(
dimension: 7
ds: {type: linear, target: [0, -1.5, 0, 0, 0, 0, 0], gain: 1}
obstacles:
  - center: [0, -1.1, 0, 0, 0, 0, 0]
    shape: {type: superellipsoid, axes: [10, 0.1, 10, 10, 10, 10, 10],
            powers: [2, 2, 2, 2, 2, 2, 2]}
    safety_factor: 1.2
simulation: {dt: 0.05, duration: 30, starts: [[0.5, -1.3, 0, 0, 0, 0, 0]]}
)",
                                 "fig19.yaml");
  const SceneSimulation result = SimulateScene(scene);
  EXPECT_EQ(result.dimension, 7);
  EXPECT_TRUE(result.summaries[0].reached);
  EXPECT_GE(result.summaries[0].gamma_min, 1.0);
}

TEST(SceneSimulationTest, YamlErrorsNameFileAndField) {
  std::string bad = Fig4a(true);
  const std::string linear = "{type: linear, target: [3, 0], gain: [1, 1]}";
  bad.replace(bad.find(linear), linear.size(),
              "{type: expression, expressions: [\"-x1 + 3\", \"x2 ++\"]}");
  EXPECT_EQ(
      ErrorOf<YamlError>([&] { SimulateScene(ParseScene(bad, "bad.yaml")); }),
      "bad.yaml: ds.expressions[1]: muParser: an operator lacks its "
      "operand in \"x2 ++\"");
  const std::string no_simulation = R"(
dimension: 2
ds: {type: linear, target: [3, 0], gain: 1}
)";
  EXPECT_EQ(ErrorOf<YamlError>(
                [&] { SimulateScene(ParseScene(no_simulation, "s.yaml")); }),
            "s.yaml: simulation: missing; add e.g. simulation: {dt: 0.01, "
            "duration: 20, starts: [[-6, 0]]}");
  EXPECT_EQ(ErrorOf<YamlError>([&] {
              SimulateScene(ParseScene(no_simulation + "simulation: {dt: 0.1}",
                                       "s.yaml"));
            }),
            "s.yaml: simulation.starts: must list at least one start state, "
            "e.g. [[-6, 0], [-6, 1.5]]");
  const Scene scene = ParseScene(Fig4a(true), "f.yaml");
  SimulationSpec spec = *scene.simulation;
  spec.starts[1] = Eigen::VectorXd::Zero(3);
  EXPECT_EQ(ErrorOf<YamlError>([&] { SimulateScene(scene, spec); }),
            "f.yaml: simulation.starts[1]: needs 2 numbers, got 3");
  spec = *scene.simulation;
  spec.options.dt = -1;
  EXPECT_EQ(ErrorOf<YamlError>([&] { SimulateScene(scene, spec); }),
            "f.yaml: simulation.dt: must be finite and > 0, got -1");
}

// Every start of a scene of ../shared/regressions (where `dsavoid simulate`
// once froze or failed to escape) reaches its target with both integrators
// (the scene's own RK4 at dt 0.05, and Euler), never entering an obstacle.
// Skipped when absent, failed under DSAVOID_REQUIRE_DATA=1.
void ExpectEveryStartReaches(const std::string& name, int max_escapes) {
  const std::string path = testing_data::Regression(name).string();
  DSAVOID_REQUIRE_SHARED(path);
  const Scene scene = LoadScene(path);
  for (Integrator integrator : {Integrator::kRk4, Integrator::kEuler}) {
    SimulationSpec spec = *scene.simulation;
    spec.options.integrator = integrator;
    const SceneSimulation run = SimulateScene(scene, spec);
    for (size_t i = 0; i < run.summaries.size(); ++i) {
      const TrajectorySummary& s = run.summaries[i];
      EXPECT_EQ(s.status, TrajectoryStatus::kReached)
          << name << (integrator == Integrator::kRk4 ? " rk4" : " euler")
          << " start " << i << ": " << TrajectoryStatusName(s.status) << " at "
          << s.final_state.transpose() << ", " << s.escapes << " escapes, "
          << s.substeps << " substeps";
      EXPECT_LE(s.escapes, max_escapes) << name << " start " << i;
      EXPECT_GE(s.gamma_min, 1.0) << name << " start " << i;
    }
  }
}

// RK4 at dt 0.05 froze at Gamma_min 1.133, speed 0.60, for the rest of the
// run: its fourth stage landed inside o5, whose interior policy pushed back
// (issue 8).
TEST(SceneSimulationTest, RegressionRk4FreezeReaches) {
  ExpectEveryStartReaches("rk4_freeze_2d.yaml", 1);
}

// A flat slab between the starts and the target: RK4 at dt 0.05 ended
// stalled on the top face (or frozen in front of it) after escapes that ran
// to both edges and came back (issue 8).
TEST(SceneSimulationTest, RegressionRk4FlatFaceReaches) {
  ExpectEveryStartReaches("rk4_flat_face_2d.yaml", 1);
}

}  // namespace
}  // namespace dsavoid
