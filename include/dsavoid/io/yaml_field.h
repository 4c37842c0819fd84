#pragma once
/// @file
/// Strict, path-aware reading of YAML values for every YAML config (scene,
/// obstacles and perception files), and YamlError, the one error type of
/// them all (yaml_error.h). Every accessor either returns a valid value or
/// throws YamlError
/// `<file>: <field path>: <problem>`, e.g.
/// `scene.yaml: obstacles[1].shape.axes[0]: must be > 0, got -1`.
///
/// Rules: numbers are plain YAML scalars that parse completely as a finite
/// double (`.nan`, `.inf`, `1e999`, quoted strings and words are rejected);
/// booleans are `true` / `false`; mappings may not repeat a key, and
/// ExpectMap rejects keys not in the allowed list.

#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <Eigen/Core>

#include "dsavoid/io/yaml_error.h"

namespace dsavoid {

/// A YAML node together with where it sits: the file and the field path
/// (`obstacles[2].shape.radius`; empty for the document root).
class YamlField {
 public:
  YamlField(YAML::Node node, std::string file, std::string path);

  const YAML::Node& node() const { return node_; }
  const std::string& file() const { return file_; }
  /// The field path, or "(document)" for the root.
  std::string path() const;

  /// True if the key exists (a child of a mapping; even if its value is
  /// null, which the typed accessors then reject).
  bool IsDefined() const { return node_.IsDefined(); }

  /// Child `key` of this mapping (possibly undefined; see IsDefined).
  /// @throws YamlError if this is not a mapping.
  YamlField Child(const std::string& key) const;
  /// Child `key`, which must exist.
  /// @throws YamlError "required key is missing" naming the child path.
  YamlField Required(const std::string& key) const;
  /// Element `index` of this sequence.
  YamlField Element(int index) const;

  /// Checks this is a mapping with unique keys, all in `allowed`.
  /// @throws YamlError naming the first unknown or repeated key.
  void ExpectMap(std::initializer_list<const char*> allowed) const;
  /// Number of elements of this sequence.
  /// @throws YamlError if this is not a sequence.
  int SequenceSize() const;
  bool IsSequence() const { return node_.IsSequence(); }
  bool IsScalar() const { return node_.IsScalar(); }

  /// A finite number.
  double Number() const;
  /// A finite number > `bound`.
  double NumberAbove(double bound) const;
  /// A finite number >= `bound`.
  double NumberAtLeast(double bound) const;
  /// An integer (no fraction, no exponent).
  int Integer() const;
  /// An integer in [min, max] ("must be between <min> and <max>, got <n>").
  int IntegerIn(int min, int max) const;
  bool Boolean() const;
  /// A scalar as written (quoted or not).
  std::string String() const;

  /// A sequence of finite numbers; `size` >= 0 requires that length.
  Eigen::VectorXd Vector(int size = -1) const;
  /// A scalar (repeated `size` times) or a sequence of `size` numbers.
  Eigen::VectorXd ScalarOrVector(int size) const;
  /// A list of `rows` rows of `cols` finite numbers each (-1: any, but
  /// every row the same length).
  Eigen::MatrixXd Matrix(int rows, int cols) const;

  /// Throws YamlError(file, path, problem).
  [[noreturn]] void Fail(const std::string& problem) const;

 private:
  YAML::Node node_;
  std::string file_;
  std::string path_;
};

/// The shortest decimal form of `value` that reads back exactly (17
/// significant digits at most), e.g. "0.1", "-3", "1e-300", "inf".
std::string FormatNumber(double value);

/// Parses `text` completely as a finite double: optional sign, digits, point,
/// exponent (no hex, no nan/inf, no surrounding text).
/// @return false if it is not such a number.
bool ParseFiniteNumber(std::string_view text, double* value);

/// The text of the YAML file `path`.
/// @throws YamlError `<path>: (file): cannot read: <reason>`.
std::string ReadYamlFile(const std::string& path);

/// `path` as named from inside the file `base_file`: unchanged if absolute,
/// else relative to the folder of `base_file`.
std::string ResolveRelativeTo(const std::string& base_file,
                              const std::string& path);

/// Parses a YAML document.
/// @throws YamlError `<file>: line L, column C: YAML syntax error: ...`.
YAML::Node ParseYamlDocument(const std::string& text, const std::string& file);

}  // namespace dsavoid
