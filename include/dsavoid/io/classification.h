#pragma once
/// @file
/// The class of each model of a mesh benchmark (`dsavoid validate
/// --classes`, the Python `dsavoid.validate`), from one of two formats:
///
/// - CSV (`classes.csv`): a header line `model,class`, then one
///   `model,class[,...]` per line (columns after the second are ignored;
///   CRLF line ends and empty lines are tolerated; a repeated model keeps
///   its last class).
/// - The Princeton Shape Benchmark's `.cla`: `PSB 1`, then `numClasses
///   numModels`, then per class `name parent count` and its `count` model
///   ids; model id N is the mesh `mN` (the benchmark's file stems).
///   Whitespace of any kind separates the words.

#include <map>
#include <string>

namespace dsavoid {

/// The two classification formats.
enum class ClassificationFormat {
  kCsv,  ///< `model,class` with that header.
  kCla,  ///< The benchmark's `.cla`.
};

/// kCla for a path ending in `.cla` (that case only, as `validate` has
/// always read it), kCsv otherwise.
ClassificationFormat ClassificationFormatOf(const std::string& path);

/// The class of each model (by mesh file stem) in `text`, a file in
/// `format`; `path` names it in errors.
/// @throws InputError `<path>: line L: <problem>` (CSV: a line without a
///   comma, a wrong header, an empty model name) or `<path>: (file):
///   <problem>` (an empty CSV; a `.cla` without the header `PSB 1`, with a
///   count or id that is not a whole number of at most 9 digits, or that
///   ends early).
std::map<std::string, std::string> ParseClassification(
    const std::string& text, const std::string& path,
    ClassificationFormat format);

/// ParseClassification of the file at `path`, in ClassificationFormatOf(path).
/// @throws InputError as ParseClassification, or if the file cannot be read.
std::map<std::string, std::string> ReadClassification(const std::string& path);

}  // namespace dsavoid
