#include "dsavoid/io/scene.h"

#include <memory>
#include <stdexcept>
#include <utility>

#include <Eigen/Cholesky>

#include "dsavoid/core/types.h"
#include "dsavoid/io/obstacle_yaml.h"
#include "dsavoid/io/text_file.h"
#include "dsavoid/io/yaml_field.h"

namespace dsavoid {
namespace {

using DynamicObstacle = Obstacle<Eigen::Dynamic>;

// Relative tolerance of the symmetry check of GMR covariances.
constexpr double kSymmetryTolerance = 1e-9;

std::string Folder(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? "" : path.substr(0, slash + 1);
}

std::string Resolve(const std::string& base_file, const std::string& path) {
  if (!path.empty() && path[0] == '/') return path;
  return Folder(base_file) + path;
}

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

DsType ReadDsType(const YamlField& field) {
  const std::string type = field.String();
  for (DsType t : {DsType::kLinear, DsType::kExpression, DsType::kLimitCycle,
                   DsType::kGmr}) {
    if (type == DsTypeName(t)) return t;
  }
  field.Fail("unknown ds type '" + type +
             "' (expected one of: linear, expression, limit_cycle, gmr)");
}

// A symmetric positive definite matrix, or an error on `field`.
void CheckCovariance(const YamlField& field, const Eigen::MatrixXd& sigma) {
  const double scale = sigma.cwiseAbs().maxCoeff();
  const double asymmetry = (sigma - sigma.transpose()).cwiseAbs().maxCoeff();
  if (asymmetry > kSymmetryTolerance * scale) {
    field.Fail("must be symmetric, max |S - S^T| = " + FormatNumber(asymmetry));
  }
  const Eigen::LLT<Eigen::MatrixXd> llt(sigma);
  if (llt.info() != Eigen::Success || scale == 0.0) {
    field.Fail("must be positive definite");
  }
}

DsSpec ReadDs(const YamlField& field, int d) {
  if (!field.node().IsMap()) {
    field.Fail(
        "must be a mapping, e.g. {type: linear, target: [0, 0], "
        "gain: 1}");
  }
  DsSpec ds;
  ds.type = ReadDsType(field.Required("type"));
  switch (ds.type) {
    case DsType::kLinear:
      field.ExpectMap({"type", "target", "gain", "matrix"});
      break;
    case DsType::kExpression:
      field.ExpectMap({"type", "target", "expressions"});
      break;
    case DsType::kLimitCycle:
      field.ExpectMap({"type", "target", "radius", "speed"});
      break;
    case DsType::kGmr:
      field.ExpectMap({"type", "target", "priors", "means", "covariances"});
      break;
  }
  const YamlField target = field.Child("target");
  ds.target_given = target.IsDefined();
  ds.target = ds.target_given ? target.Vector(d) : Eigen::VectorXd::Zero(d);

  switch (ds.type) {
    case DsType::kLinear: {
      const YamlField gain = field.Child("gain");
      const YamlField matrix = field.Child("matrix");
      if (gain.IsDefined() && matrix.IsDefined()) {
        field.Fail(
            "linear ds takes one of gain (diagonal of A) or matrix (rows of "
            "A), not both");
      }
      // Neither: gain 1, the paper's xdot = -(x - x*).
      ds.matrix = matrix.IsDefined() ? matrix.Matrix(d, d)
                  : gain.IsDefined()
                      ? Eigen::MatrixXd(gain.ScalarOrVector(d).asDiagonal())
                      : Eigen::MatrixXd::Identity(d, d);
      break;
    }
    case DsType::kExpression: {
      const YamlField list = field.Required("expressions");
      const int n = list.SequenceSize();
      if (n != d) {
        list.Fail("must have " + std::to_string(d) +
                  " formulas (one per component), got " + std::to_string(n));
      }
      for (int i = 0; i < n; ++i) {
        const YamlField formula = list.Element(i);
        const std::string text = formula.String();
        if (text.find_first_not_of(" \t") == std::string::npos) {
          formula.Fail("must not be empty");
        }
        ds.expressions.push_back(text);
      }
      break;
    }
    case DsType::kLimitCycle: {
      const YamlField radius = field.Child("radius");
      if (radius.IsDefined()) ds.radius = radius.NumberAbove(0.0);
      const YamlField speed = field.Child("speed");
      if (speed.IsDefined()) {
        ds.speed = speed.Number();
        if (ds.speed == 0.0) speed.Fail("must not be 0");
      }
      break;
    }
    case DsType::kGmr: {
      const YamlField priors = field.Required("priors");
      ds.priors = priors.Vector();
      const int k = static_cast<int>(ds.priors.size());
      if (k == 0) priors.Fail("must have at least one component");
      for (int i = 0; i < k; ++i) priors.Element(i).NumberAbove(0.0);
      ds.means = field.Required("means").Matrix(k, 2 * d);
      const YamlField covariances = field.Required("covariances");
      const int n = covariances.SequenceSize();
      if (n != k) {
        covariances.Fail("must have " + std::to_string(k) +
                         " matrices (one per prior), got " + std::to_string(n));
      }
      for (int i = 0; i < k; ++i) {
        const YamlField sigma_field = covariances.Element(i);
        const Eigen::MatrixXd sigma = sigma_field.Matrix(2 * d, 2 * d);
        CheckCovariance(sigma_field, sigma);
        ds.covariances.push_back(sigma);
      }
      break;
    }
  }
  return ds;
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
  scene.ds = ReadDs(root.Required("ds"), d);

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
           LoadObstaclesFrom(entry, Resolve(source_name, path), d)) {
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
  std::string text;
  try {
    text = ReadTextFile(path);
  } catch (const InputError& e) {
    throw YamlError(e.file(), e.field(), e.problem());
  }
  return ParseScene(text, path);
}

}  // namespace dsavoid
