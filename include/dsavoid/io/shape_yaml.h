#pragma once
/// @file
/// The `shape:` mapping of scene and obstacles files <-> core Shapes.
///
/// ```yaml
/// shape: {type: sphere, radius: 2}                    # r > 0
/// shape: {type: superellipsoid, axes: [1, 2], powers: [1, 1],
///         axes_negative: [3, 2], powers_negative: [2, 1]}
/// shape: {type: superquadric, axes: [0.1, 0.2, 0.3], eps: [0.5, 1]}  # 3-D
/// shape: {type: polytope, normals: [[1, 0], [0, 1], [-1, -1]],
///         offsets: [1, 1, 1], smoothing: 0.05}
/// ```
///
/// superellipsoid: `axes` (d numbers > 0) and `powers` (d numbers > 1/2,
/// default all 1: an ellipsoid); `axes_negative` / `powers_negative`
/// (optional, default: the positive side) apply where x_i < 0.
/// superquadric (superquadric.h, d = 3 only): `axes` a1 a2 a3 > 0, `eps`
/// e1 e2 in [0.1, 1.9].
/// polytope (polytope.h): `normals` (m >= d + 1 rows of d numbers, n_j),
/// `offsets` (m numbers b_j > 0): the planes n_j . x <= b_j around the
/// origin; `smoothing` r in [1e-4, 1], optional, default 0.05.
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
/// @throws YamlError naming the field (unknown type or key, wrong length,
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
