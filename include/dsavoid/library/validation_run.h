#pragma once
/// @file
/// A validation run over a folder of meshes (`dsavoid validate`, the Python
/// `dsavoid.validate`): find the meshes, read their classes, validate each
/// mesh (ValidateMesh, validation.h) on several threads, sort the rows and
/// summarise them as summary.json. The CLI adds its flags, the shards, the
/// report and the figures on top.

#include <cstddef>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "dsavoid/library/validation.h"
#include "dsavoid/perception/single_object.h"

namespace dsavoid {

/// The mesh files (.off, .obj, .ply, any case) under `dir`, at any depth,
/// relative to it (generic separators), sorted.
/// @throws InputError `<source>: <field>: <problem>` if `dir` is not a
///   folder, cannot be read or holds no mesh (the caller names the input:
///   "command line", "--meshes" for the CLI).
std::vector<std::string> FindValidationMeshes(const std::string& dir,
                                              const std::string& source,
                                              const std::string& field);

/// The class of each mesh (by file stem) from `path` (ReadClassification,
/// io/classification.h): the benchmark's .cla (`PSB 1`, counts, per class
/// `name parent count` and its model ids `m<id>`) or a CSV
/// `model,class[,...]` with that header. An empty `path` reads
/// `meshes_dir`/classes.csv if it exists, else gives no classes.
/// @throws InputError naming the file and line on a malformed file.
std::map<std::string, std::string> LoadValidationClasses(
    const std::string& path, const std::string& meshes_dir);

/// The methods of a run: StandardValidationMethods(ours), with
/// "ours_decomposed" (DecomposedValidationMethod, up to `max_parts` parts)
/// second when max_parts >= 2.
std::vector<ValidationMethod> ValidationRunMethods(
    const SingleObjectOptions& ours, int max_parts);

/// The methods of summary.json and report.md, in the summary's order:
/// ours, ours_decomposed, aabb, pca_box, min_obb, mvee, sphere, hull.
const std::vector<std::string>& ValidationSummaryMethods();

/// Sorts rows by mesh, then view number ("full" first), then method in the
/// summary's order (ValidationSummaryMethods; others last). Stable.
void SortValidationRows(std::vector<ValidationRow>* rows);

/// A mesh left out of a run, and why.
struct ValidationSkip {
  std::string file;  ///< relative to the meshes folder
  std::string reason;
};

/// The outcome of ValidateMeshFiles.
struct ValidationRunResult {
  std::vector<ValidationRow> rows;      ///< sorted (SortValidationRows)
  std::vector<ValidationSkip> skipped;  ///< in file order
  int meshes = 0;                       ///< meshes measured
  /// Measured meshes: name (file stem) -> file relative to the folder.
  std::map<std::string, std::string> files;
};

/// Called after each mesh with the meshes done and failed so far (from
/// the worker threads, one at a time is not guaranteed).
using ValidationProgress =
    std::function<void(std::size_t done, std::size_t failed)>;

/// ValidateMesh on each of `files` (relative to `meshes_dir`) with
/// `methods` and `options`, `jobs` meshes at a time (>= 1; at most one
/// thread per file). A mesh that cannot be read or measured is skipped with
/// its error. Rows get the class of their mesh from `classes`.
ValidationRunResult ValidateMeshFiles(
    const std::string& meshes_dir, const std::vector<std::string>& files,
    const std::vector<ValidationMethod>& methods,
    const ValidationOptions& options,
    const std::map<std::string, std::string>& classes, int jobs,
    const ValidationProgress& progress = {});

/// The settings of a run that decide its rows, as a JSON object's text
/// with these keys in this order: `meshes_dir` (made absolute and normal),
/// `views`, `points`, `size` (m), `seed` (of `options`), `outliers`
/// (ours.outliers.enabled), `max_volume_ratio`, `noise_margin` (m),
/// `superquadric_factor` (of ours.envelope), `max_parts`, `mesh_vertices`
/// (of `options`). summary.json's `run` begins with them (`dsavoid
/// validate` and the Python `dsavoid.validate` add the shard, jobs and
/// times), and shards merge only if they agree on every one. The values
/// are taken as given (the callers check them).
std::string ValidationRunSettingsJson(const std::string& meshes_dir,
                                      const ValidationOptions& options,
                                      const SingleObjectOptions& ours,
                                      int max_parts);

/// summary.json's text: `meshes`, `skipped` [{`file`, `reason`}],
/// `closed_meshes`, `methods` {per method in the summary's order: null
/// without rows, else `median_volume_ratio`, `p90_volume_ratio`,
/// `min_coverage`, `median_hausdorff`, `median_fit_ms`,
/// `median_volume_ratio_mesh` (non-finite values null), `rows`}, `files`
/// {name: file}, `run` (`run_json`, a JSON object's text, as given).
/// @throws std::invalid_argument if run_json is not a JSON object.
std::string ValidationSummaryJson(const ValidationRunResult& result,
                                  const std::string& run_json);

}  // namespace dsavoid
