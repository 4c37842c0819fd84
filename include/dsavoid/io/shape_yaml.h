#pragma once
/// @file
/// The `shape:` mapping of scene and obstacles files <-> core Shapes.
///
/// ```yaml
/// shape: {type: sphere, radius: 2}                    # r > 0
/// shape: {type: superellipsoid, axes: [1, 2], powers: [1, 1],
///         axes_negative: [3, 2], powers_negative: [2, 1]}
/// ```
///
/// superellipsoid: `axes` (d numbers > 0) and `powers` (d numbers > 1/2,
/// default all 1: an ellipsoid); `axes_negative` / `powers_negative`
/// (optional, default: the positive side) apply where x_i < 0.
///
/// Each shape type is one entry of a table in shape_yaml.cc (a reader and a
/// writer); adding a type is one new entry there.

#include <memory>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "dsavoid/core/shape.h"
#include "dsavoid/io/yaml_field.h"

namespace dsavoid {

/// Reads a `shape:` mapping of a shape in dimension `dimension`.
/// @throws SceneError naming the field (unknown type or key, wrong length,
///   value out of range, non-finite number).
std::unique_ptr<Shape> ShapeFromYaml(const YamlField& field, int dimension);

/// Writes `shape` as one flow mapping (`{type: ..., ...}`), numbers in the
/// shortest form that reads back exactly.
/// @throws std::invalid_argument if the shape type has no YAML form.
void ShapeToYaml(const Shape& shape, YAML::Emitter* out);

/// The `type` names ShapeFromYaml accepts, in table order.
std::vector<std::string> ShapeTypeNames();

/// Emits a vector of numbers as a flow list in the shortest exact form.
void EmitNumbers(const double* values, int size, YAML::Emitter* out);

}  // namespace dsavoid
