#include "dsavoid/io/shape_yaml.h"

#include <stdexcept>

#include "dsavoid/core/sphere.h"
#include "dsavoid/core/superellipsoid.h"
#include "dsavoid/io/scene.h"

namespace dsavoid {
namespace {

// One shape type of the scene file: its `type` name, a reader of the rest of
// the mapping, and a writer that returns false if `shape` is not its type.
struct ShapeCodec {
  const char* type;
  std::unique_ptr<Shape> (*read)(const YamlField& field, int dimension);
  bool (*write)(const Shape& shape, YAML::Emitter* out);
};

// Calls a core constructor, turning its std::invalid_argument (a value the
// reader did not already check) into a SceneError on the shape field.
template <typename Make>
std::unique_ptr<Shape> Construct(const YamlField& field, const Make& make) {
  try {
    return make();
  } catch (const std::invalid_argument& e) {
    field.Fail(std::string("invalid shape: ") + e.what());
  }
}

std::vector<double> Positive(const YamlField& field, int dimension) {
  const Eigen::VectorXd values = field.Vector(dimension);
  for (int i = 0; i < dimension; ++i) field.Element(i).NumberAbove(0.0);
  return std::vector<double>(values.data(), values.data() + dimension);
}

std::vector<double> Powers(const YamlField& field, int dimension) {
  const Eigen::VectorXd values = field.Vector(dimension);
  // p > 1/2 keeps Gamma convex and C1 (see superellipsoid.h).
  for (int i = 0; i < dimension; ++i) field.Element(i).NumberAbove(0.5);
  return std::vector<double>(values.data(), values.data() + dimension);
}

// --- sphere {radius} ------------------------------------------------------

std::unique_ptr<Shape> ReadSphere(const YamlField& field, int dimension) {
  field.ExpectMap({"type", "radius"});
  const double radius = field.Required("radius").NumberAbove(0.0);
  return Construct(field,
                   [&] { return std::make_unique<Sphere>(dimension, radius); });
}

bool WriteSphere(const Shape& shape, YAML::Emitter* out) {
  const auto* sphere = dynamic_cast<const Sphere*>(&shape);
  if (sphere == nullptr) return false;
  *out << YAML::Key << "radius" << YAML::Value
       << FormatNumber(sphere->radius());
  return true;
}

// --- superellipsoid {axes, powers, axes_negative, powers_negative} ---------

std::unique_ptr<Shape> ReadSuperellipsoid(const YamlField& field,
                                          int dimension) {
  field.ExpectMap(
      {"type", "axes", "powers", "axes_negative", "powers_negative"});
  const std::vector<double> axes = Positive(field.Required("axes"), dimension);
  const YamlField powers_field = field.Child("powers");
  const std::vector<double> powers = powers_field.IsDefined()
                                         ? Powers(powers_field, dimension)
                                         : std::vector<double>(dimension, 1.0);
  const YamlField axes_negative_field = field.Child("axes_negative");
  const std::vector<double> axes_negative =
      axes_negative_field.IsDefined() ? Positive(axes_negative_field, dimension)
                                      : axes;
  const YamlField powers_negative_field = field.Child("powers_negative");
  const std::vector<double> powers_negative =
      powers_negative_field.IsDefined()
          ? Powers(powers_negative_field, dimension)
          : powers;
  return Construct(field, [&] {
    return std::make_unique<Superellipsoid>(axes, powers, axes_negative,
                                            powers_negative);
  });
}

bool WriteSuperellipsoid(const Shape& shape, YAML::Emitter* out) {
  const auto* s = dynamic_cast<const Superellipsoid*>(&shape);
  if (s == nullptr) return false;
  const int d = s->dimension();
  *out << YAML::Key << "axes" << YAML::Value;
  EmitNumbers(s->axes().data(), d, out);
  *out << YAML::Key << "powers" << YAML::Value;
  EmitNumbers(s->powers().data(), d, out);
  if (s->is_asymmetric()) {
    *out << YAML::Key << "axes_negative" << YAML::Value;
    EmitNumbers(s->axes_negative().data(), d, out);
    *out << YAML::Key << "powers_negative" << YAML::Value;
    EmitNumbers(s->powers_negative().data(), d, out);
  }
  return true;
}

// The shape types of the scene file. Add a type here.
constexpr ShapeCodec kCodecs[] = {
    {"sphere", &ReadSphere, &WriteSphere},
    {"superellipsoid", &ReadSuperellipsoid, &WriteSuperellipsoid},
};

}  // namespace

std::vector<std::string> ShapeTypeNames() {
  std::vector<std::string> names;
  for (const ShapeCodec& codec : kCodecs) names.emplace_back(codec.type);
  return names;
}

std::unique_ptr<Shape> ShapeFromYaml(const YamlField& field, int dimension) {
  if (!field.node().IsMap()) {
    field.Fail("must be a mapping with a type, e.g. {type: sphere, radius: 1}");
  }
  const std::string type = field.Required("type").String();
  for (const ShapeCodec& codec : kCodecs) {
    if (type == codec.type) return codec.read(field, dimension);
  }
  std::string known;
  for (const ShapeCodec& codec : kCodecs) {
    known += (known.empty() ? "" : ", ") + std::string(codec.type);
  }
  field.Child("type").Fail("unknown shape type '" + type +
                           "' (expected one of: " + known + ")");
}

void ShapeToYaml(const Shape& shape, YAML::Emitter* out) {
  *out << YAML::Flow << YAML::BeginMap;
  *out << YAML::Key << "type" << YAML::Value << shape.type_name();
  for (const ShapeCodec& codec : kCodecs) {
    if (shape.type_name() == codec.type && codec.write(shape, out)) {
      *out << YAML::EndMap;
      return;
    }
  }
  throw std::invalid_argument("ShapeToYaml: shape type '" + shape.type_name() +
                              "' has no YAML form");
}

void EmitNumbers(const double* values, int size, YAML::Emitter* out) {
  *out << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < size; ++i) *out << FormatNumber(values[i]);
  *out << YAML::EndSeq;
}

}  // namespace dsavoid
