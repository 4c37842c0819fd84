#include "dsavoid/io/shape_yaml.h"

#include <stdexcept>

#include "dsavoid/core/polytope.h"
#include "dsavoid/core/sphere.h"
#include "dsavoid/core/superellipsoid.h"
#include "dsavoid/core/superquadric.h"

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
// reader did not already check) into a YamlError on the shape field.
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

// --- superquadric {axes, eps} (3-D only) -----------------------------------

std::unique_ptr<Shape> ReadSuperquadric(const YamlField& field, int dimension) {
  field.ExpectMap({"type", "axes", "eps"});
  if (dimension != 3) {
    field.Child("type").Fail("superquadric needs dimension 3, got " +
                             std::to_string(dimension));
  }
  const std::vector<double> axes = Positive(field.Required("axes"), 3);
  const YamlField eps_field = field.Required("eps");
  const Eigen::VectorXd eps = eps_field.Vector(2);
  for (int i = 0; i < 2; ++i) {
    if (!(eps[i] >= kSuperquadricEpsMin && eps[i] <= kSuperquadricEpsMax)) {
      eps_field.Element(i).Fail(
          "must be in [" + FormatNumber(kSuperquadricEpsMin) + ", " +
          FormatNumber(kSuperquadricEpsMax) + "], got " + FormatNumber(eps[i]));
    }
  }
  return Construct(field, [&] {
    return std::make_unique<Superquadric>(
        Eigen::Vector3d(axes[0], axes[1], axes[2]), eps[0], eps[1]);
  });
}

bool WriteSuperquadric(const Shape& shape, YAML::Emitter* out) {
  const auto* s = dynamic_cast<const Superquadric*>(&shape);
  if (s == nullptr) return false;
  *out << YAML::Key << "axes" << YAML::Value;
  EmitNumbers(s->axes().data(), 3, out);
  const double eps[2] = {s->eps1(), s->eps2()};
  *out << YAML::Key << "eps" << YAML::Value;
  EmitNumbers(eps, 2, out);
  return true;
}

// --- polytope {normals, offsets, smoothing} --------------------------------

std::unique_ptr<Shape> ReadPolytope(const YamlField& field, int dimension) {
  field.ExpectMap({"type", "normals", "offsets", "smoothing"});
  // One row n_j per plane n_j . x <= b_j.
  const Eigen::MatrixXd rows = field.Required("normals").Matrix(-1, dimension);
  const int m = static_cast<int>(rows.rows());
  const Eigen::VectorXd offsets = field.Required("offsets").Vector(m);
  for (int j = 0; j < m; ++j) field.Child("offsets").Element(j).NumberAbove(0);
  const YamlField smoothing_field = field.Child("smoothing");
  double smoothing = kDefaultPolytopeSmoothing;
  if (smoothing_field.IsDefined()) {
    smoothing = smoothing_field.Number();
    if (!(smoothing >= kMinPolytopeSmoothing && smoothing <= 1.0)) {
      smoothing_field.Fail("must be in [" +
                           FormatNumber(kMinPolytopeSmoothing) + ", 1], got " +
                           FormatNumber(smoothing));
    }
  }
  return Construct(field, [&] {
    return std::make_unique<Polytope>(rows.transpose(), offsets, smoothing);
  });
}

bool WritePolytope(const Shape& shape, YAML::Emitter* out) {
  const auto* p = dynamic_cast<const Polytope*>(&shape);
  if (p == nullptr) return false;
  const int d = p->dimension();
  *out << YAML::Key << "normals" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (int j = 0; j < p->num_planes(); ++j) {
    const Eigen::VectorXd normal = p->normals().col(j);
    EmitNumbers(normal.data(), d, out);
  }
  *out << YAML::EndSeq;
  *out << YAML::Key << "offsets" << YAML::Value;
  EmitNumbers(p->offsets().data(), p->num_planes(), out);
  *out << YAML::Key << "smoothing" << YAML::Value
       << FormatNumber(p->smoothing());
  return true;
}

// The shape types of the scene file. Add a type here.
constexpr ShapeCodec kCodecs[] = {
    {"sphere", &ReadSphere, &WriteSphere},
    {"superellipsoid", &ReadSuperellipsoid, &WriteSuperellipsoid},
    {"superquadric", &ReadSuperquadric, &WriteSuperquadric},
    {"polytope", &ReadPolytope, &WritePolytope},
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
