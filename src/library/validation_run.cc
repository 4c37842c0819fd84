#include "dsavoid/library/validation_run.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <thread>

#include <nlohmann/json.hpp>

#include "dsavoid/io/classification.h"
#include "dsavoid/io/input_error.h"
#include "dsavoid/io/mesh_reader.h"

namespace dsavoid {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

bool IsMeshFile(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext == ".off" || ext == ".obj" || ext == ".ply";
}

Json Finite(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

int ViewNumber(const std::string& view) {
  if (view.rfind("view", 0) == 0) return std::atoi(view.c_str() + 4);
  return -1;
}

int MethodRank(const std::string& method) {
  const std::vector<std::string>& order = ValidationSummaryMethods();
  const auto it = std::find(order.begin(), order.end(), method);
  return static_cast<int>(it - order.begin());
}

}  // namespace

const std::vector<std::string>& ValidationSummaryMethods() {
  // The order ("ours_decomposed" is null in the summary until a
  // method of that name gives rows).
  static const std::vector<std::string> methods = {
      "ours", "ours_decomposed", "aabb", "pca_box", "min_obb",
      "mvee", "sphere",          "hull"};
  return methods;
}

std::vector<std::string> FindValidationMeshes(const std::string& dir,
                                              const std::string& source,
                                              const std::string& field) {
  const auto bad = [&](const std::string& problem) {
    throw InputError(source, field, problem);
  };
  std::error_code error;
  if (!fs::is_directory(dir, error)) {
    bad("'" + dir + "' is not a folder");
  }
  std::vector<std::string> files;
  fs::recursive_directory_iterator it(dir, error), end;
  if (error) bad("cannot read '" + dir + "': " + error.message());
  for (; it != end; it.increment(error)) {
    if (error) break;
    if (it->is_regular_file(error) && IsMeshFile(it->path())) {
      files.push_back(fs::relative(it->path(), dir, error).generic_string());
    }
  }
  if (error) bad("cannot read '" + dir + "': " + error.message());
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    bad("no .off, .obj or .ply mesh in '" + dir + "'");
  }
  return files;
}

std::map<std::string, std::string> LoadValidationClasses(
    const std::string& flag_path, const std::string& meshes) {
  std::string path = flag_path;
  if (path.empty()) {
    const fs::path guess = fs::path(meshes) / "classes.csv";
    std::error_code error;
    if (!fs::is_regular_file(guess, error)) return {};
    path = guess.string();
  }
  return ReadClassification(path);
}

std::vector<ValidationMethod> ValidationRunMethods(
    const SingleObjectOptions& options, int max_parts) {
  std::vector<ValidationMethod> methods = StandardValidationMethods(options);
  if (max_parts >= 2) {
    DecompositionOptions decomposition;
    decomposition.max_parts = max_parts;
    methods.insert(methods.begin() + 1,
                   DecomposedValidationMethod(options, decomposition));
  }
  return methods;
}

// The one order of the rows of a run or of merged shards.
void SortValidationRows(std::vector<ValidationRow>* rows) {
  std::stable_sort(rows->begin(), rows->end(),
                   [](const ValidationRow& a, const ValidationRow& b) {
                     if (a.mesh != b.mesh) return a.mesh < b.mesh;
                     if (a.view != b.view) {
                       return ViewNumber(a.view) < ViewNumber(b.view);
                     }
                     return MethodRank(a.method) < MethodRank(b.method);
                   });
}

ValidationRunResult ValidateMeshFiles(
    const std::string& meshes_dir, const std::vector<std::string>& files,
    const std::vector<ValidationMethod>& methods,
    const ValidationOptions& options,
    const std::map<std::string, std::string>& classes, int jobs_wanted,
    const ValidationProgress& progress) {
  std::vector<MeshValidation> results(files.size());
  std::vector<std::string> errors(files.size());
  std::atomic<std::size_t> next{0}, done{0}, failed{0};
  const auto worker = [&]() {
    for (std::size_t k = next++; k < files.size(); k = next++) {
      const std::string name = fs::path(files[k]).stem().string();
      try {
        results[k] =
            ValidateMesh(ReadMesh((fs::path(meshes_dir) / files[k]).string()),
                         name, methods, options);
      } catch (const std::exception& e) {
        errors[k] = e.what();
        if (errors[k].empty()) errors[k] = "unknown error";
        ++failed;
      }
      const std::size_t now = ++done;
      if (progress) progress(now, failed);
    }
  };
  const int jobs =
      std::max(1, std::min<int>(jobs_wanted, static_cast<int>(files.size())));
  std::vector<std::thread> threads;
  for (int j = 1; j < jobs; ++j) threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();

  ValidationRunResult data;
  for (std::size_t k = 0; k < files.size(); ++k) {
    if (!errors[k].empty()) {
      data.skipped.push_back({files[k], errors[k]});
      continue;
    }
    ++data.meshes;
    const auto label = classes.find(results[k].mesh);
    data.files[results[k].mesh] = files[k];
    for (ValidationRow& row : results[k].rows) {
      if (label != classes.end()) row.label = label->second;
      data.rows.push_back(std::move(row));
    }
  }
  SortValidationRows(&data.rows);
  return data;
}

std::string ValidationRunSettingsJson(const std::string& meshes_dir,
                                      const ValidationOptions& options,
                                      const SingleObjectOptions& ours,
                                      int max_parts) {
  const Json settings = {
      {"meshes_dir", fs::absolute(meshes_dir).lexically_normal().string()},
      {"views", options.views},
      {"points", options.points},
      {"size", options.size},
      {"seed", options.seed},
      {"outliers", ours.outliers.enabled},
      {"max_volume_ratio", ours.envelope.max_volume_ratio},
      {"noise_margin", ours.envelope.noise_margin},
      {"superquadric_factor", ours.envelope.superquadric_factor},
      {"max_parts", max_parts},
      {"mesh_vertices", options.mesh_vertices}};
  return settings.dump();
}

std::string ValidationSummaryJson(const ValidationRunResult& data,
                                  const std::string& run_json) {
  Json run = Json::parse(run_json, nullptr, /*allow_exceptions=*/false);
  if (!run.is_object()) {
    throw std::invalid_argument(
        "ValidationSummaryJson: run is not a JSON "
        "object");
  }
  Json json;
  json["meshes"] = data.meshes;
  Json skipped = Json::array();
  for (const ValidationSkip& s : data.skipped) {
    skipped.push_back({{"file", s.file}, {"reason", s.reason}});
  }
  json["skipped"] = skipped;
  int closed = 0;
  std::set<std::string> seen;
  for (const ValidationRow& r : data.rows) {
    if (seen.insert(r.mesh).second && r.closed) ++closed;
  }
  json["closed_meshes"] = closed;
  Json methods;
  for (const std::string& name : ValidationSummaryMethods()) {
    const MethodSummary s = SummarizeMethod(data.rows, name);
    if (s.rows == 0) {
      methods[name] = nullptr;
      continue;
    }
    methods[name] = {
        {"median_volume_ratio", Finite(s.median_volume_ratio)},
        {"p90_volume_ratio", Finite(s.p90_volume_ratio)},
        {"min_coverage", Finite(s.min_coverage)},
        {"median_hausdorff", Finite(s.median_hausdorff)},
        {"median_fit_ms", Finite(s.median_fit_ms)},
        {"median_volume_ratio_mesh", Finite(s.median_volume_ratio_mesh)},
        {"rows", s.rows}};
  }
  json["methods"] = methods;
  Json files = Json::object();
  for (const auto& [mesh, file] : data.files) files[mesh] = file;
  json["files"] = files;
  json["run"] = run;
  return json.dump(2) + "\n";
}

}  // namespace dsavoid
