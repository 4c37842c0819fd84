#include "dsavoid/sim/scene_simulation.h"

#include <memory>
#include <string>
#include <utility>

#include "dsavoid/core/obstacle.h"
#include "dsavoid/sim/make_dynamics.h"

namespace dsavoid {
namespace {

template <int D>
SceneSimulation Run(const Scene& scene, const SimulationSpec& spec,
                    std::unique_ptr<Dynamics> dynamics,
                    const SimulationProgress& progress) {
  Simulator<D> simulator(
      std::move(dynamics),
      Modulator<D>(ConvertObstacles<D>(scene.obstacles), scene.modulation),
      spec.options);
  SceneSimulation result;
  result.dimension = scene.dimension;
  const int total = static_cast<int>(spec.starts.size());
  for (int i = 0; i < total; ++i) {
    const Vec<D> start = spec.starts[i];
    std::vector<TrajectorySample> samples;
    result.summaries.push_back(simulator.Run(start, &samples));
    result.trajectories.push_back(std::move(samples));
    if (progress) progress(i + 1, total);
  }
  return result;
}

}  // namespace

SceneSimulation SimulateScene(const Scene& scene, const SimulationSpec& spec,
                              const SimulationProgress& progress) {
  const std::string& file = scene.source_path;
  const int d = scene.dimension;
  if (spec.starts.empty()) {
    throw YamlError(file, "simulation.starts",
                     "must list at least one start state, e.g. "
                     "[[-6, 0], [-6, 1.5]]");
  }
  for (size_t i = 0; i < spec.starts.size(); ++i) {
    const Eigen::VectorXd& start = spec.starts[i];
    const std::string field = "simulation.starts[" + std::to_string(i) + "]";
    if (start.size() != d) {
      throw YamlError(file, field,
                       "needs " + std::to_string(d) + " numbers, got " +
                           std::to_string(start.size()));
    }
    if (!start.allFinite()) throw YamlError(file, field, "must be finite");
  }
  CheckSimulationOptions(spec.options, file);
  std::unique_ptr<Dynamics> dynamics = MakeSceneDynamics(scene);
  switch (d) {
    case 2:
      return Run<2>(scene, spec, std::move(dynamics), progress);
    case 3:
      return Run<3>(scene, spec, std::move(dynamics), progress);
    default:
      return Run<Eigen::Dynamic>(scene, spec, std::move(dynamics), progress);
  }
}

std::unique_ptr<Dynamics> MakeSceneDynamics(const Scene& scene) {
  try {
    return MakeDynamics(scene.ds, scene.dimension);
  } catch (const DynamicsError& error) {
    throw YamlError(scene.source_path, error.field(), error.problem());
  }
}

SceneSimulation SimulateScene(const Scene& scene,
                              const SimulationProgress& progress) {
  if (!scene.simulation.has_value()) {
    throw YamlError(scene.source_path, "simulation",
                     "missing; add e.g. simulation: {dt: 0.01, duration: 20, "
                     "starts: [[-6, 0]]}");
  }
  return SimulateScene(scene, *scene.simulation, progress);
}

}  // namespace dsavoid
