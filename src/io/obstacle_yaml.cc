#include "dsavoid/io/obstacle_yaml.h"

#include <cmath>
#include <stdexcept>
#include <utility>

#include <yaml-cpp/yaml.h>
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

// Runs a core call; its std::invalid_argument becomes a YamlError on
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

void ExpectObstacleMap(const YamlField& field) {
  field.ExpectMap({"name", "center", "orientation", "shape", "safety_factor",
                   "reactivity", "tail_effect", "velocity"});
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

// The orientation in its most readable form (see ReadOrientation).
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

// The dimension of an obstacles document without one: that of the first
// obstacle's center.
int DimensionOfFirstObstacle(const YamlField& list) {
  if (list.SequenceSize() == 0) {
    list.Fail("is empty, and no dimension is given");
  }
  const YamlField first = list.Element(0);
  ExpectObstacleMap(first);
  const YamlField center = first.Required("center");
  const int n = static_cast<int>(center.Vector().size());
  if (n < 2 || n > kMaxDynamicDimension) {
    center.Fail("must have between 2 and " +
                std::to_string(kMaxDynamicDimension) + " numbers, got " +
                std::to_string(n));
  }
  return n;
}

std::string EmitterText(const YAML::Emitter& out, const char* caller) {
  if (!out.good()) {
    throw std::invalid_argument(std::string(caller) +
                                ": YAML emitter error: " + out.GetLastError());
  }
  return std::string(out.c_str()) + "\n";
}

}  // namespace

DynamicObstacle ObstacleFromYaml(const YamlField& field, int d) {
  ExpectObstacleMap(field);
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

std::vector<DynamicObstacle> ObstacleListFromYaml(const YamlField& list,
                                                  int d) {
  const int count = list.SequenceSize();
  std::vector<DynamicObstacle> obstacles;
  obstacles.reserve(count);
  for (int k = 0; k < count; ++k) {
    obstacles.push_back(ObstacleFromYaml(list.Element(k), d));
  }
  return obstacles;
}

void EmitObstacle(const DynamicObstacle& obstacle, YAML::Emitter* out) {
  const int d = obstacle.dimension();
  *out << YAML::BeginMap;
  if (!obstacle.name().empty()) {
    *out << YAML::Key << "name" << YAML::Value << obstacle.name();
  }
  *out << YAML::Key << "center" << YAML::Value;
  EmitNumbers(obstacle.center().data(), d, out);
  *out << YAML::Key << "orientation" << YAML::Value;
  EmitOrientation(obstacle.rotation(), out);
  *out << YAML::Key << "shape" << YAML::Value;
  ShapeToYaml(obstacle.shape(), out);
  *out << YAML::Key << "safety_factor" << YAML::Value;
  const Vec<Eigen::Dynamic>& eta = obstacle.safety_factor();
  if ((eta.array() == eta[0]).all()) {
    *out << FormatNumber(eta[0]);
  } else {
    EmitNumbers(eta.data(), d, out);
  }
  *out << YAML::Key << "reactivity" << YAML::Value
       << FormatNumber(obstacle.reactivity());
  *out << YAML::Key << "tail_effect" << YAML::Value << obstacle.tail_effect();
  *out << YAML::Key << "velocity" << YAML::Value;
  EmitNumbers(obstacle.velocity().data(), d, out);
  *out << YAML::EndMap;
}

DynamicObstacle ParseObstacle(const std::string& yaml_text,
                              const std::string& source_name, int dimension) {
  const YamlField root(ParseYamlDocument(yaml_text, source_name), source_name,
                       "");
  return ObstacleFromYaml(root, dimension);
}

std::string ObstacleToYaml(const DynamicObstacle& obstacle) {
  YAML::Emitter out;
  EmitObstacle(obstacle, &out);
  return EmitterText(out, "ObstacleToYaml");
}

std::vector<DynamicObstacle> ParseObstacles(const std::string& yaml_text,
                                            const std::string& source_name,
                                            int dimension) {
  const YamlField root(ParseYamlDocument(yaml_text, source_name), source_name,
                       "");
  root.ExpectMap({"dimension", "obstacles"});
  const YamlField dimension_field = root.Child("dimension");
  const YamlField list = root.Required("obstacles");
  int d = dimension;
  if (dimension_field.IsDefined()) {
    const int file_d = dimension_field.IntegerIn(2, kMaxDynamicDimension);
    if (d > 0 && file_d != d) {
      dimension_field.Fail("must match the scene dimension " +
                           std::to_string(d) + ", got " +
                           std::to_string(file_d));
    }
    d = file_d;
  }
  if (d == 0) d = DimensionOfFirstObstacle(list);
  return ObstacleListFromYaml(list, d);
}

std::vector<DynamicObstacle> LoadObstacles(const std::string& path,
                                           int dimension) {
  std::string text;
  try {
    text = ReadTextFile(path);
  } catch (const InputError& e) {
    throw YamlError(e.file(), e.field(), e.problem());
  }
  std::vector<DynamicObstacle> obstacles =
      ParseObstacles(text, path, dimension);
  for (size_t k = 0; k < obstacles.size(); ++k) {
    if (obstacles[k].name().empty()) {
      obstacles[k].set_name("obstacle" + std::to_string(k));
    }
  }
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
    EmitObstacle(obstacle, &out);
  }
  out << YAML::EndSeq << YAML::EndMap;
  return EmitterText(out, "ObstaclesToYaml");
}

void SaveObstacles(const std::string& path,
                   const std::vector<DynamicObstacle>& obstacles) {
  WriteFileAtomically(path, ObstaclesToYaml(obstacles));
}

}  // namespace dsavoid
