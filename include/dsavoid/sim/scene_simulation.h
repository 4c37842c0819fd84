#pragma once
/// @file
/// Runs the `simulation` of a scene: one trajectory per start, with the
/// scene's DS, obstacles and modulation options (what `dsavoid simulate`
/// and the plots of trajectories use).

#include <functional>
#include <memory>
#include <vector>

#include "dsavoid/io/scene.h"
#include "dsavoid/sim/dynamics.h"
#include "dsavoid/sim/simulator.h"

namespace dsavoid {

/// The trajectories of a scene, in the order of `simulation.starts`.
struct SceneSimulation {
  int dimension = 0;
  std::vector<TrajectorySummary> summaries;
  /// Every state of each trajectory (start and final state included), as
  /// the simulator stepped through them.
  std::vector<std::vector<TrajectorySample>> trajectories;
};

/// Called after each trajectory with (trajectories done, total).
using SimulationProgress = std::function<void(int done, int total)>;

/// The nominal DS of the scene's `ds` key (MakeDynamics), in the scene's
/// dimension: what every command evaluates (`field`, `simulate`, `plot`).
/// @throws YamlError naming scene.source_path and the field of a bad DS
///   definition, e.g. `scene.yaml: ds.expressions[1]: muParser: ...`.
std::unique_ptr<Dynamics> MakeSceneDynamics(const Scene& scene);

/// Simulates every start of `spec` in `scene` (Simulator<D> with D = 2, 3
/// or Eigen::Dynamic by scene.dimension, with `spec.options`), recording
/// every state of each trajectory (TrajectoryRecorder).
/// @throws YamlError naming scene.source_path and the field: a bad DS
///   definition (`ds.expressions[0]: muParser: ...`), no start
///   (`simulation.starts`), a start of the wrong size
///   (`simulation.starts[i]`), or invalid settings (`simulation`).
SceneSimulation SimulateScene(const Scene& scene, const SimulationSpec& spec,
                              const SimulationProgress& progress = {});

/// The same with the scene's own `simulation` key.
/// @throws YamlError as above, and with field `simulation` if the scene
///   has none.
SceneSimulation SimulateScene(const Scene& scene,
                              const SimulationProgress& progress = {});

}  // namespace dsavoid
