#include "dsavoid/io/scene.h"

#include <cmath>
#include <memory>
#include <stdexcept>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include "dsavoid/core/rotation.h"
#include "dsavoid/core/types.h"
#include "dsavoid/io/atomic_file.h"
#include "dsavoid/io/shape_yaml.h"
#include "dsavoid/io/text_file.h"
#include "dsavoid/io/yaml_field.h"

namespace dsavoid {
namespace {

using DynamicObstacle = Obstacle<Eigen::Dynamic>;

// Relative tolerance of the symmetry check of GMR covariances.
constexpr double kSymmetryTolerance = 1e-9;

// Runs a core call; its std::invalid_argument becomes a SceneError on
// `field` with `what` in front.
template <typename Call>
void OnField(const YamlField& field, const std::string& what,
             const Call& call) {
  try {
    call();
  } catch (const std::invalid_argument& e) {
    field.Fail(what + " (" + e.what() + ")");
  }
}

std::string Folder(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? "" : path.substr(0, slash + 1);
}

std::string Resolve(const std::string& base_file, const std::string& path) {
  if (!path.empty() && path[0] == '/') return path;
  return Folder(base_file) + path;
}

int ReadDimension(const YamlField& field) {
  const int d = field.Integer();
  if (d < 2 || d > kMaxDynamicDimension) {
    field.Fail("must be between 2 and " + std::to_string(kMaxDynamicDimension) +
               ", got " + std::to_string(d));
  }
  return d;
}

// 2-D: an angle in radians; 3-D: a quaternion [w, x, y, z]; any d: a
// rotation matrix as d rows.
Eigen::MatrixXd ReadOrientation(const YamlField& field, int d) {
  Eigen::MatrixXd R;
  if (field.IsScalar()) {
    if (d != 2) {
      field.Fail("an angle is only valid in 2-D; give " +
                 std::string(d == 3 ? "a quaternion [w, x, y, z] or " : "") +
                 "a rotation matrix as " + std::to_string(d) + " rows");
    }
    R = Rotation2D(field.Number());
    return R;
  }
  if (!field.IsSequence()) {
    field.Fail(d == 2   ? "must be an angle in radians or a 2x2 matrix"
               : d == 3 ? "must be a quaternion [w, x, y, z] or a 3x3 matrix"
                        : "must be a rotation matrix as " + std::to_string(d) +
                              " rows");
  }
  const bool rows_given =
      field.SequenceSize() > 0 && field.Element(0).IsSequence();
  if (d == 3 && !rows_given) {
    const Eigen::VectorXd q = field.Vector(4);
    OnField(field,
            "quaternion [w, x, y, z] must have norm 1, got norm " +
                FormatNumber(q.norm()),
            [&] { R = RotationFromQuaternion(q[0], q[1], q[2], q[3]); });
    return R;
  }
  if (!rows_given) {
    field.Fail(d == 2 ? "must be an angle in radians or a 2x2 matrix"
                      : "must be a rotation matrix as " + std::to_string(d) +
                            " rows of " + std::to_string(d) + " numbers");
  }
  R = field.Matrix(d, d);
  OnField(field, "is not a rotation matrix (orthonormal, det +1)",
          [&] { ValidateRotation(R); });
  return R;
}

DynamicObstacle ReadObstacle(const YamlField& field, int d) {
  field.ExpectMap({"name", "center", "orientation", "shape", "safety_factor",
                   "reactivity", "tail_effect", "velocity"});
  DynamicObstacle obstacle(ShapeFromYaml(field.Required("shape"), d));

  const YamlField name = field.Child("name");
  if (name.IsDefined()) {
    const std::string text = name.String();
    if (text.empty()) name.Fail("must not be empty");
    obstacle.set_name(text);
  }

  const YamlField center_field = field.Required("center");
  const Vec<Eigen::Dynamic> center = center_field.Vector(d);
  Mat<Eigen::Dynamic> R = Mat<Eigen::Dynamic>::Identity(d, d);
  const YamlField orientation = field.Child("orientation");
  if (orientation.IsDefined()) R = ReadOrientation(orientation, d);
  OnField(field, "invalid pose", [&] { obstacle.SetPose(center, R); });

  const YamlField eta = field.Child("safety_factor");
  if (eta.IsDefined()) {
    if (eta.IsScalar()) {
      obstacle.set_safety_factor(eta.NumberAtLeast(1.0));
    } else {
      const Vec<Eigen::Dynamic> values = eta.ScalarOrVector(d);
      for (int i = 0; i < d; ++i) eta.Element(i).NumberAtLeast(1.0);
      obstacle.set_safety_factor(values);
    }
  }
  const YamlField rho = field.Child("reactivity");
  if (rho.IsDefined()) obstacle.set_reactivity(rho.NumberAbove(0.0));
  const YamlField tail = field.Child("tail_effect");
  if (tail.IsDefined()) obstacle.set_tail_effect(tail.Boolean());
  const YamlField velocity = field.Child("velocity");
  if (velocity.IsDefined()) {
    const Vec<Eigen::Dynamic> v = velocity.Vector(d);
    obstacle.set_velocity(v);
  }
  return obstacle;
}

// Appends the obstacles of a YAML `obstacles:` list.
void ReadObstacleList(const YamlField& list, int d,
                      std::vector<DynamicObstacle>* obstacles) {
  const int count = list.SequenceSize();
  for (int k = 0; k < count; ++k) {
    obstacles->push_back(ReadObstacle(list.Element(k), d));
  }
}

// An obstacles document: `obstacles:` and optionally `dimension:`.
// `*d` = 0 takes the dimension from the file.
std::vector<DynamicObstacle> ParseObstaclesDocument(const std::string& text,
                                                    const std::string& file,
                                                    int* d) {
  const YamlField root(ParseYamlDocument(text, file), file, "");
  root.ExpectMap({"dimension", "obstacles"});
  const YamlField dimension = root.Child("dimension");
  const YamlField list = root.Required("obstacles");
  if (dimension.IsDefined()) {
    const int file_d = ReadDimension(dimension);
    if (*d > 0 && file_d != *d) {
      dimension.Fail("must match the scene dimension " + std::to_string(*d) +
                     ", got " + std::to_string(file_d));
    }
    *d = file_d;
  }
  if (*d == 0) {
    // No dimension anywhere: the first obstacle's center gives it.
    if (list.SequenceSize() == 0) {
      list.Fail("is empty, and no dimension is given");
    }
    const YamlField first = list.Element(0);
    first.ExpectMap({"name", "center", "orientation", "shape", "safety_factor",
                     "reactivity", "tail_effect", "velocity"});
    const YamlField center = first.Required("center");
    const int n = center.Vector().size();
    if (n < 2 || n > kMaxDynamicDimension) {
      center.Fail("must have between 2 and " +
                  std::to_string(kMaxDynamicDimension) + " numbers, got " +
                  std::to_string(n));
    }
    *d = n;
  }
  std::vector<DynamicObstacle> obstacles;
  ReadObstacleList(list, *d, &obstacles);
  return obstacles;
}

std::vector<DynamicObstacle> LoadObstaclesFrom(const YamlField& reference,
                                               const std::string& path, int d) {
  std::string text;
  try {
    text = ReadTextFile(path);
  } catch (const InputError& e) {
    reference.Fail("'" + path + "': " + e.problem());
  }
  return ParseObstaclesDocument(text, path, &d);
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
      if (gain.IsDefined() == matrix.IsDefined()) {
        field.Fail(
            "linear ds needs exactly one of gain (diagonal of A) or "
            "matrix (rows of A)");
      }
      ds.matrix = gain.IsDefined()
                      ? Eigen::MatrixXd(gain.ScalarOrVector(d).asDiagonal())
                      : matrix.Matrix(d, d);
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

// The orientation in its most readable exact form (see ReadOrientation).
void EmitOrientation(const Mat<Eigen::Dynamic>& R, YAML::Emitter* out) {
  const int d = static_cast<int>(R.rows());
  if (d == 2) {
    *out << FormatNumber(std::atan2(R(1, 0), R(0, 0)));
    return;
  }
  if (d == 3) {
    const Eigen::Matrix3d R3 = R;
    Eigen::Quaterniond q(R3);
    q.normalize();
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    const double wxyz[4] = {q.w(), q.x(), q.y(), q.z()};
    EmitNumbers(wxyz, 4, out);
    return;
  }
  *out << YAML::BeginSeq;
  for (int r = 0; r < d; ++r) {
    const Eigen::VectorXd row = R.row(r).transpose();
    EmitNumbers(row.data(), d, out);
  }
  *out << YAML::EndSeq;
}

}  // namespace

void CheckSimulationOptions(const SimulationOptions& options,
                            const std::string& file) {
  std::string why;
  if (options.IsValid(&why)) return;
  // why = "<field inside simulation>: <problem>"
  const size_t colon = why.find(": ");
  throw SceneError(file, "simulation." + why.substr(0, colon),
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
  scene.dimension = ReadDimension(root.Required("dimension"));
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
    ReadObstacleList(inline_obstacles, d, &scene.obstacles);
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
    throw SceneError(e.file(), e.field(), e.problem());
  }
  return ParseScene(text, path);
}

std::vector<DynamicObstacle> LoadObstacles(const std::string& path,
                                           int dimension) {
  std::string text;
  try {
    text = ReadTextFile(path);
  } catch (const InputError& e) {
    throw SceneError(e.file(), e.field(), e.problem());
  }
  std::vector<DynamicObstacle> obstacles =
      ParseObstaclesDocument(text, path, &dimension);
  NameUnnamed(&obstacles);
  return obstacles;
}

std::string ObstaclesToYaml(const std::vector<DynamicObstacle>& obstacles) {
  const int d = obstacles.empty() ? 0 : obstacles.front().dimension();
  for (const DynamicObstacle& obstacle : obstacles) {
    if (obstacle.dimension() != d) {
      throw std::invalid_argument("ObstaclesToYaml: obstacles of dimensions " +
                                  std::to_string(d) + " and " +
                                  std::to_string(obstacle.dimension()));
    }
  }
  YAML::Emitter out;
  out << YAML::BeginMap;
  if (d > 0) out << YAML::Key << "dimension" << YAML::Value << d;
  out << YAML::Key << "obstacles" << YAML::Value << YAML::BeginSeq;
  for (const DynamicObstacle& obstacle : obstacles) {
    out << YAML::BeginMap;
    if (!obstacle.name().empty()) {
      out << YAML::Key << "name" << YAML::Value << obstacle.name();
    }
    out << YAML::Key << "center" << YAML::Value;
    EmitNumbers(obstacle.center().data(), d, &out);
    out << YAML::Key << "orientation" << YAML::Value;
    EmitOrientation(obstacle.rotation(), &out);
    out << YAML::Key << "shape" << YAML::Value;
    ShapeToYaml(obstacle.shape(), &out);
    out << YAML::Key << "safety_factor" << YAML::Value;
    const Vec<Eigen::Dynamic>& eta = obstacle.safety_factor();
    if ((eta.array() == eta[0]).all()) {
      out << FormatNumber(eta[0]);
    } else {
      EmitNumbers(eta.data(), d, &out);
    }
    out << YAML::Key << "reactivity" << YAML::Value
        << FormatNumber(obstacle.reactivity());
    out << YAML::Key << "tail_effect" << YAML::Value << obstacle.tail_effect();
    out << YAML::Key << "velocity" << YAML::Value;
    EmitNumbers(obstacle.velocity().data(), d, &out);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  if (!out.good()) {
    throw std::invalid_argument("ObstaclesToYaml: YAML emitter error: " +
                                out.GetLastError());
  }
  return std::string(out.c_str()) + "\n";
}

void SaveObstacles(const std::string& path,
                   const std::vector<DynamicObstacle>& obstacles) {
  WriteFileAtomically(path, ObstaclesToYaml(obstacles));
}

}  // namespace dsavoid
