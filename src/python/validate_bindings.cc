// `dsavoid validate` in Python: envelope tightness and coverage on a folder
// of meshes, the summary.json dict and the rows.

#include <cmath>
#include <ctime>
#include <string>
#include <vector>

#include <pybind11/stl.h>
#include <nlohmann/json.hpp>

#include "dsavoid/core/timer.h"
#include "dsavoid/library/validation.h"
#include "dsavoid/library/validation_run.h"
#include "dsavoid/perception/convex_decomposition.h"
#include "dsavoid/perception/envelope_fit.h"
#include "python/bindings.h"

namespace dsavoid {
namespace python {
namespace {

py::dict RowDict(const ValidationRow& r) {
  py::dict d;
  d["mesh"] = r.mesh;
  d["class"] = r.label;
  d["view"] = r.view;
  d["method"] = r.method;
  d["points"] = r.points;
  d["parts"] = r.parts;
  d["closed"] = r.closed;
  d["volume"] = r.volume;
  d["hull_volume"] = r.hull_volume;
  d["mesh_volume"] = r.mesh_volume;
  d["volume_ratio"] = r.volume_ratio;
  d["volume_ratio_mesh"] = r.volume_ratio_mesh;
  d["coverage"] = r.coverage;
  d["hausdorff"] = r.hausdorff;
  d["hausdorff_rel"] = r.hausdorff_rel;
  d["fit_ms"] = r.fit_ms;
  d["volume_method"] = r.volume_method;
  d["note"] = r.note;
  return d;
}

py::dict Validate(const py::object& meshes_object, const py::object& views,
                  int points, int jobs, int max_parts,
                  const py::object& classes_object, double size, long long seed,
                  bool outliers, const py::object& max_volume_ratio,
                  const py::object& noise_margin, bool mesh_vertices) {
  const std::string meshes =
      py::str(py::module_::import("os").attr("fspath")(meshes_object));
  ValidationOptions options;
  if (py::isinstance<py::str>(views)) {
    if (views.cast<std::string>() != "full") {
      throw py::value_error(
          "views must be 'full' or a number of views in "
          "[1, 1000], got '" +
          views.cast<std::string>() + "'");
    }
  } else if (py::isinstance<py::int_>(views) &&
             !py::isinstance<py::bool_>(views)) {
    const long long v = views.cast<long long>();
    if (v < 1 || v > 1000) {
      throw py::value_error(
          "views must be 'full' or a number of views in "
          "[1, 1000], got " +
          std::to_string(v));
    }
    options.views = static_cast<int>(v);
  } else {
    throw py::value_error("views must be 'full' or a whole number");
  }
  if (points < 100 || points > 10000000) {
    throw py::value_error("points must be in [100, 10000000], got " +
                          std::to_string(points));
  }
  options.points = points;
  if (jobs < 1 || jobs > 256) {
    throw py::value_error("jobs must be in [1, 256], got " +
                          std::to_string(jobs));
  }
  if (max_parts == 1 || max_parts < 0 || max_parts > kMaxDecompositionParts) {
    throw py::value_error("max_parts must be 0 (off) or 2-" +
                          std::to_string(kMaxDecompositionParts) + ", got " +
                          std::to_string(max_parts));
  }
  if (!std::isfinite(size) || size < 0.0) {
    throw py::value_error(
        "size must be a finite size >= 0 (m; 0 keeps the "
        "file's units)");
  }
  options.size = size;
  if (seed < 0 || seed > 1000000000) {
    throw py::value_error("seed must be in [0, 1000000000]");
  }
  options.seed = static_cast<std::uint64_t>(seed);
  options.mesh_vertices = mesh_vertices;
  SingleObjectOptions ours;
  ours.outliers.enabled = outliers;
  if (!max_volume_ratio.is_none()) {
    const double v = max_volume_ratio.cast<double>();
    if (!std::isfinite(v) || v <= 1.0) {
      throw py::value_error("max_volume_ratio must be a finite number > 1");
    }
    ours.envelope.max_volume_ratio = v;
  }
  if (!noise_margin.is_none()) {
    const double v = noise_margin.cast<double>();
    if (!std::isfinite(v) || v < 0.0) {
      throw py::value_error("noise_margin must be a finite margin >= 0 (m)");
    }
    ours.envelope.noise_margin = v;
  }
  const std::vector<std::string> files =
      FindValidationMeshes(meshes, "validate", "meshes_dir");
  const std::string classes_path =
      classes_object.is_none()
          ? std::string()
          : std::string(py::str(
                py::module_::import("os").attr("fspath")(classes_object)));
  if (!classes_object.is_none() && classes_path.empty()) {
    throw py::value_error("classes must not be empty");
  }
  const std::map<std::string, std::string> classes =
      LoadValidationClasses(classes_path, meshes);
  const std::vector<ValidationMethod> methods =
      ValidationRunMethods(ours, max_parts);
  ValidationRunResult result;
  const Timer timer;
  const std::clock_t cpu0 = std::clock();
  const int used = std::max(1, std::min<int>(jobs, files.size()));
  {
    py::gil_scoped_release release;
    result = ValidateMeshFiles(meshes, files, methods, options, classes, used);
  }
  // The CLI's `run` object (one shard: Python does not split).
  nlohmann::ordered_json run = nlohmann::ordered_json::parse(
      ValidationRunSettingsJson(meshes, options, ours, max_parts));
  run["shard"] = "0/1";
  run["jobs"] = used;
  run["meshes_total"] = files.size();
  run["wall_s"] = timer.ElapsedMs() / 1000.0;
  run["cpu_s"] = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
  py::dict d = FromJson(ValidationSummaryJson(result, run.dump()));
  py::list rows;
  for (const ValidationRow& r : result.rows) rows.append(RowDict(r));
  d["rows"] = rows;
  return d;
}

}  // namespace

void RegisterValidate(py::module_& m) {
  m.def("validate", &Validate, py::arg("meshes_dir"), py::arg("views") = "full",
        py::arg("points") = 5000, py::arg("jobs") = 1, py::arg("max_parts") = 0,
        py::arg("classes") = py::none(), py::arg("size") = 0.3,
        py::arg("seed") = 1, py::arg("outliers") = false,
        py::arg("max_volume_ratio") = py::none(),
        py::arg("noise_margin") = py::none(), py::arg("mesh_vertices") = true,
        "`dsavoid validate` on the meshes (.off/.obj/.ply, any depth) of "
        "meshes_dir: views 'full' or N single views, `points` per cloud, "
        "`jobs` meshes at a time, `max_parts` >= 2 adds ours_decomposed, "
        "`classes` a model,class CSV or .cla (default meshes_dir/classes.csv "
        "if present), `mesh_vertices` adds every mesh vertex to a full "
        "view's cloud (False: only its hull's, --hull-vertices-only). Returns "
        "the summary.json dict "
        "(meshes, skipped, "
        "closed_meshes, methods, files, run) plus 'rows': one dict per "
        "mesh x view x method (the results.csv columns). Releases the GIL.");
}

}  // namespace python
}  // namespace dsavoid
