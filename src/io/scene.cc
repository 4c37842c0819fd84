#include "dsavoid/io/scene.h"

#include <memory>
#include <stdexcept>
#include <utility>

#include "dsavoid/core/types.h"
#include "dsavoid/io/ds_yaml.h"
#include "dsavoid/io/obstacle_yaml.h"
#include "dsavoid/io/text_file.h"
#include "dsavoid/io/yaml_field.h"

namespace dsavoid {
namespace {

using DynamicObstacle = Obstacle<Eigen::Dynamic>;

std::vector<DynamicObstacle> LoadObstaclesFrom(const YamlField& reference,
                                               const std::string& path, int d) {
  std::string text;
  try {
    text = ReadTextFile(path);
  } catch (const InputError& e) {
    reference.Fail("'" + path + "': " + e.problem());
  }
  return ParseObstacles(text, path, d);
}

ModulationOptions ReadModulation(const YamlField& field) {
  field.ExpectMap({"relevance_threshold", "interior_policy"});
  ModulationOptions options;
  const YamlField sigma = field.Child("relevance_threshold");
  if (sigma.IsDefined()) options.relevance_threshold = sigma.NumberAtLeast(0);
  const YamlField policy = field.Child("interior_policy");
  if (policy.IsDefined()) {
    const std::string name = policy.String();
    if (name == "escape_normal") {
      options.interior_policy = InteriorPolicy::kEscapeNormal;
    } else if (name == "clamp") {
      options.interior_policy = InteriorPolicy::kClamp;
    } else {
      policy.Fail("unknown policy '" + name +
                  "' (expected escape_normal or clamp)");
    }
  }
  std::string why;
  if (!options.IsValid(&why)) field.Fail(why);
  return options;
}

// Parses the keys of `simulation` (ranges are SimulationOptions::IsValid's,
// whose message names the field inside `simulation`).
SimulationSpec ReadSimulation(const YamlField& field, int d) {
  field.ExpectMap({"dt", "duration", "integrator", "starts", "tolerance",
                   "max_halvings", "escape"});
  SimulationSpec sim;
  SimulationOptions& options = sim.options;
  const auto number = [](const YamlField& parent, const char* key,
                         double* value) {
    const YamlField f = parent.Child(key);
    if (f.IsDefined()) *value = f.Number();
  };
  number(field, "dt", &options.dt);
  number(field, "duration", &options.duration);
  const YamlField integrator = field.Child("integrator");
  if (integrator.IsDefined()) {
    const std::string name = integrator.String();
    if (name == "euler") {
      options.integrator = Integrator::kEuler;
    } else if (name == "rk4") {
      options.integrator = Integrator::kRk4;
    } else {
      integrator.Fail("unknown integrator '" + name +
                      "' (expected euler or rk4)");
    }
  }
  const YamlField starts = field.Child("starts");
  if (starts.IsDefined()) {
    const int n = starts.SequenceSize();
    for (int i = 0; i < n; ++i)
      sim.starts.push_back(starts.Element(i).Vector(d));
  }
  number(field, "tolerance", &options.tolerance);
  const YamlField halvings = field.Child("max_halvings");
  if (halvings.IsDefined()) options.max_halvings = halvings.Integer();
  const YamlField escape = field.Child("escape");
  if (escape.IsDefined()) {
    escape.ExpectMap({"enabled", "alpha", "stall_speed_ratio", "stall_gamma",
                      "resume_speed_ratio", "stall_window", "chatter_ratio"});
    const YamlField enabled = escape.Child("enabled");
    if (enabled.IsDefined()) options.escape.enabled = enabled.Boolean();
    EscapeOptions& e = options.escape;
    number(escape, "alpha", &e.alpha);
    number(escape, "stall_speed_ratio", &e.stall_speed_ratio);
    number(escape, "stall_gamma", &e.stall_gamma);
    number(escape, "resume_speed_ratio", &e.resume_speed_ratio);
    number(escape, "stall_window", &e.stall_window);
    number(escape, "chatter_ratio", &e.chatter_ratio);
  }
  CheckSimulationOptions(options, field.file());
  return sim;
}

void NameUnnamed(std::vector<DynamicObstacle>* obstacles) {
  for (size_t k = 0; k < obstacles->size(); ++k) {
    DynamicObstacle& obstacle = (*obstacles)[k];
    if (obstacle.name().empty()) {
      obstacle.set_name("obstacle" + std::to_string(k));
    }
  }
}

}  // namespace

void CheckSimulationOptions(const SimulationOptions& options,
                            const std::string& file) {
  std::string why;
  if (options.IsValid(&why)) return;
  // why = "<field inside simulation>: <problem>"
  const size_t colon = why.find(": ");
  throw YamlError(file, "simulation." + why.substr(0, colon),
                   why.substr(colon + 2));
}

const char* DsTypeName(DsType type) {
  switch (type) {
    case DsType::kLinear:
      return "linear";
    case DsType::kExpression:
      return "expression";
    case DsType::kLimitCycle:
      return "limit_cycle";
    case DsType::kGmr:
      return "gmr";
  }
  return "unknown";
}

Scene ParseScene(const std::string& yaml_text, const std::string& source_name) {
  const YamlField root(ParseYamlDocument(yaml_text, source_name), source_name,
                       "");
  root.ExpectMap({"version", "description", "dimension", "ds", "obstacles_file",
                  "obstacles", "modulation", "simulation"});
  Scene scene;
  scene.source_path = source_name;

  const YamlField version = root.Child("version");
  if (version.IsDefined() && version.Integer() != 1) {
    version.Fail("only version 1 is supported, got " + version.String());
  }
  const YamlField description = root.Child("description");
  if (description.IsDefined()) scene.description = description.String();
  scene.dimension =
      root.Required("dimension").IntegerIn(2, kMaxDynamicDimension);
  const int d = scene.dimension;
  scene.ds = ReadDsSpec(root.Required("ds"), d);

  const YamlField files = root.Child("obstacles_file");
  if (files.IsDefined()) {
    std::vector<YamlField> entries;
    if (files.IsSequence()) {
      for (int i = 0; i < files.SequenceSize(); ++i) {
        entries.push_back(files.Element(i));
      }
    } else {
      entries.push_back(files);
    }
    for (const YamlField& entry : entries) {
      const std::string path = entry.String();
      if (path.empty()) entry.Fail("must not be empty");
      for (DynamicObstacle& obstacle :
           LoadObstaclesFrom(entry, ResolveRelativeTo(source_name, path), d)) {
        scene.obstacles.push_back(std::move(obstacle));
      }
    }
  }
  const YamlField inline_obstacles = root.Child("obstacles");
  if (inline_obstacles.IsDefined()) {
    for (DynamicObstacle& obstacle :
         ObstacleListFromYaml(inline_obstacles, d)) {
      scene.obstacles.push_back(std::move(obstacle));
    }
  }
  NameUnnamed(&scene.obstacles);

  const YamlField modulation = root.Child("modulation");
  if (modulation.IsDefined()) scene.modulation = ReadModulation(modulation);
  const YamlField simulation = root.Child("simulation");
  if (simulation.IsDefined()) {
    scene.simulation = ReadSimulation(simulation, d);
  }
  return scene;
}

Scene LoadScene(const std::string& path) {
  return ParseScene(ReadYamlFile(path), path);
}

}  // namespace dsavoid
