#pragma once
/// @file
/// The one error type for bad input files (scene YAML, obstacles YAML, point
/// CSV, output paths). Its message always reads
/// `<file>: <field>: <problem>`, e.g.
/// `scene.yaml: obstacles[1].safety_factor: must be >= 1, got 0.5`, so the
/// CLI can print it as is after `dsavoid: `.

#include <stdexcept>
#include <string>
#include <utility>

namespace dsavoid {

/// Bad input found in a file. `field` locates it inside the file: a YAML
/// field path (`obstacles[0].shape.axes[1]`), a CSV location
/// (`line 3, column 2`), or `(file)` for the file as a whole.
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, std::string field, std::string problem)
      : std::runtime_error(file + ": " + field + ": " + problem),
        file_(std::move(file)),
        field_(std::move(field)),
        problem_(std::move(problem)) {}

  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string file_;
  std::string field_;
  std::string problem_;
};

/// Field name used for problems of a whole file (missing, unreadable).
inline constexpr const char* kWholeFile = "(file)";

}  // namespace dsavoid
