#include "cli/fit_command.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/output.h"
#include "dsavoid/core/timer.h"
#include "dsavoid/geometry/envelope_mesh.h"
#include "dsavoid/io/atomic_file.h"
#include "dsavoid/io/input_error.h"
#include "dsavoid/io/obstacle_yaml.h"
#include "dsavoid/io/ply_writer.h"
#include "dsavoid/io/point_cloud.h"
#include "dsavoid/perception/perception_config.h"
#include "dsavoid/perception/pipeline.h"
#include "dsavoid/plot/fit_figure.h"
#include "dsavoid/plot/image.h"

namespace dsavoid {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

constexpr const char* kCommandLine = "command line";

struct FitOptions {
  std::vector<std::string> clouds;
  std::string config_path;
  std::string out_path;
  std::string mesh_path;
  std::string report_path;
  std::string plot_path;
  std::string summary_path;
  std::string shard;
  int jobs = 1;
  bool mesh_ascii = false;
};

// Where one input's outputs go (empty: not written; out empty in single
// mode: stdout).
struct OutputSet {
  std::string out;
  std::string mesh;
  std::string report;
  std::string plot;
};

// --- inputs -------------------------------------------------------------

struct Shard {
  int index = 0;
  int count = 1;
};

Shard ParseShard(const std::string& text) {
  Shard shard;
  const std::size_t slash = text.find('/');
  const auto fail = [&]() {
    throw InputError(
        kCommandLine, "--shard",
        "expected I/N with integers 0 <= I < N, got '" + text + "'");
  };
  if (slash == std::string::npos) fail();
  const std::string i = text.substr(0, slash);
  const std::string n = text.substr(slash + 1);
  const auto is_number = [](const std::string& s) {
    return !s.empty() && s.size() <= 9 &&
           std::all_of(s.begin(), s.end(),
                       [](char c) { return c >= '0' && c <= '9'; });
  };
  if (!is_number(i) || !is_number(n)) fail();
  shard.index = std::stoi(i);
  shard.count = std::stoi(n);
  if (shard.count < 1 || shard.index >= shard.count) fail();
  return shard;
}

bool IsCloudFile(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext == ".pcd" || ext == ".ply";
}

// The input files (folders expanded to their *.pcd / *.ply files), sorted
// by path, duplicates removed; `batch` is set if there are several
// arguments or a folder.
std::vector<std::string> ExpandInputs(const std::vector<std::string>& args,
                                      bool* batch) {
  *batch = args.size() > 1;
  std::vector<std::string> files;
  for (const std::string& arg : args) {
    std::error_code error;
    if (fs::is_directory(arg, error)) {
      *batch = true;
      std::vector<std::string> found;
      for (const fs::directory_entry& entry :
           fs::directory_iterator(arg, error)) {
        if (IsCloudFile(entry.path()) && !entry.is_directory(error)) {
          found.push_back(entry.path().string());
        }
      }
      if (error) {
        throw InputError(arg, kWholeFile,
                         "cannot list the folder: " + error.message());
      }
      if (found.empty()) {
        throw InputError(arg, kWholeFile, "no .pcd or .ply file in the folder");
      }
      files.insert(files.end(), found.begin(), found.end());
    } else {
      files.push_back(arg);  // missing files fail when read
    }
  }
  std::sort(files.begin(), files.end());
  files.erase(std::unique(files.begin(), files.end()), files.end());
  return files;
}

// In batch mode, a flag names a folder (created if missing).
void PrepareFolder(const std::string& folder, const char* flag) {
  if (folder.empty()) return;
  if (IsStandardStream(folder)) {
    throw InputError(
        kCommandLine, flag,
        "'" + folder + "' is a stream; with several inputs it names a folder");
  }
  std::error_code error;
  if (fs::exists(folder, error) && !fs::is_directory(folder, error)) {
    throw InputError(
        kCommandLine, flag,
        "'" + folder + "' is a file; with several inputs it names a folder");
  }
  fs::create_directories(folder, error);
  if (error) {
    throw InputError(
        kCommandLine, flag,
        "cannot create the folder '" + folder + "': " + error.message());
  }
}

std::string Join(const std::string& folder, const std::string& name) {
  return folder.empty() ? std::string() : (fs::path(folder) / name).string();
}

// --- the report -----------------------------------------------------------

template <typename Derived>
Json Numbers(const Eigen::MatrixBase<Derived>& v) {
  Json array = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) array.push_back(v(i));
  return array;
}

// Orientation as a unit quaternion [w, x, y, z] with w >= 0.
Json Quaternion(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return Json::array({q.w(), q.x(), q.y(), q.z()});
}

// A finite number, or null (JSON has no infinity).
Json Finite(double value) {
  return std::isfinite(value) ? Json(value) : Json(nullptr);
}

Json PlaneJson(const PerceivedPlane& p) {
  Json plane;
  plane["normal"] = Numbers(p.plane.normal_C);
  plane["offset"] = p.plane.offset;
  plane["inliers"] = p.plane.num_inliers;
  plane["rms_distance"] = p.plane.rms_distance;
  plane["footprint_half_extents"] = Numbers(p.plane.half_extents);
  plane["points_in_front"] = p.plane.points_in_front;
  plane["points_behind"] = p.plane.points_behind;
  plane["envelope"] = "superellipsoid";
  plane["center"] = Numbers(p.envelope.center_C);
  plane["orientation"] = Quaternion(p.envelope.R_CO);
  plane["axes"] = Numbers(p.envelope.axes);
  plane["powers"] = Numbers(p.envelope.powers);
  plane["coverage"] = p.envelope.coverage;
  plane["volume"] = p.envelope.Volume();
  return plane;
}

Json ObjectJson(const PerceivedObject& o) {
  const EnvelopeResult& e = o.envelope;
  Json object;
  object["id"] = o.id;
  object["points"] = o.points_C.cols();
  object["envelope"] = o.obstacle ? Json(ToString(e.type)) : Json(nullptr);
  object["center"] = Numbers(e.center_C);
  object["orientation"] = Quaternion(e.R_CE);
  object["axes"] = Numbers(e.Axes());
  object["eps"] = e.superquadric
                      ? Numbers(Eigen::Vector2d(e.superquadric->eps1(),
                                                e.superquadric->eps2()))
                      : Json(nullptr);
  object["coverage"] = e.coverage;
  object["volume"] = e.volume;
  object["hull_volume"] = e.hull_volume;
  object["volume_ratio"] = Finite(e.volume_ratio);
  object["fit_ms"] = e.time_ms;
  object["iterations"] = e.fit.iterations;
  object["fit_status"] = ToString(e.fit.status);
  object["fallback_reason"] =
      e.fallback_reason.empty() ? Json(nullptr) : Json(e.fallback_reason);
  return object;
}

Json ReportJson(const std::string& input, const std::string& config_path,
                const PointCloud& cloud, const PerceptionResult& r,
                double load_ms) {
  Json report;
  report["input"] = input;
  report["points_in"] = cloud.stats.points_declared;
  report["points_valid"] = cloud.stats.points_valid;
  report["plane"] = r.plane ? PlaneJson(*r.plane) : Json(nullptr);
  Json objects = Json::array();
  for (const PerceivedObject& object : r.objects) {
    objects.push_back(ObjectJson(object));
  }
  report["objects"] = objects;
  report["timing_ms"] = {{"load", load_ms},
                         {"filter", r.timing.filter_ms},
                         {"segment", r.timing.segment_ms},
                         {"fit", r.timing.fit_ms},
                         {"total", load_ms + r.timing.total_ms}};
  report["config"] = config_path.empty() ? Json(nullptr) : Json(config_path);
  report["plane_status"] = ToString(r.plane_status);
  report["plane_message"] = r.plane_message;
  report["counts"] = {
      {"points_dropped_nonfinite", cloud.stats.points_dropped_nonfinite},
      {"out_of_range", r.counts.filter.out_of_range},
      {"after_crop", r.counts.filter.after_crop},
      {"after_voxel", r.counts.filter.after_voxel},
      {"after_outliers", r.counts.filter.after_outliers},
      {"plane_inliers", r.counts.plane_inliers},
      {"object_points", r.counts.object_points},
      {"clustered_points", r.counts.clustered_points},
      {"components", r.clustering.num_components},
      {"small_clusters", r.clustering.small_clusters},
      {"large_clusters", r.clustering.large_clusters},
      {"extra_clusters", r.clustering.extra_clusters}};
  Json other_planes = Json::array();
  for (const PerceivedPlane& plane : r.other_planes) {
    other_planes.push_back(PlaneJson(plane));
  }
  report["other_planes"] = other_planes;
  report["segmentation"] = ToString(r.path);
  report["block_size"] = r.block_size;
  return report;
}

// --- one input -------------------------------------------------------------

// The surface meshes of the envelopes, in C: the plane's first (if any),
// then each object's with an envelope, in order; `colours` gets the
// matching colours.
std::vector<Mesh> EnvelopeMeshes(const PerceptionResult& result,
                                 std::vector<plot::Rgb>* colours) {
  std::vector<Mesh> meshes;
  colours->clear();
  if (result.plane) {
    meshes.push_back(SurfaceMesh(result.plane->envelope.ToObstacle("table")));
    colours->push_back(plot::kTableColour);
  }
  for (const PerceivedPlane& plane : result.other_planes) {
    meshes.push_back(SurfaceMesh(plane.envelope.ToObstacle("plane")));
    colours->push_back(plot::kTableColour);
  }
  for (const PerceivedObject& object : result.objects) {
    if (!object.obstacle) continue;
    meshes.push_back(SurfaceMesh(*object.obstacle));
    colours->push_back(plot::ObjectColour(object.id));
  }
  return meshes;
}

// The fit figure's data: the filtered cloud with its labels, the envelope
// meshes, and the plane frame.
plot::FitFigureData FitFigureOf(const PerceptionResult& result,
                                std::vector<Mesh> meshes,
                                std::vector<plot::Rgb> colours,
                                const std::string& title) {
  static_assert(kLabelPlane == plot::kFitLabelPlane &&
                    kLabelUnassigned == plot::kFitLabelUnassigned,
                "perception and plot labels agree");
  plot::FitFigureData data;
  data.points_C = result.filtered_points_C;
  data.labels = result.labels;
  data.meshes_C = std::move(meshes);
  data.colours = std::move(colours);
  if (result.plane) {
    data.plane = plot::FitFigurePlane{result.plane->plane.R_CP,
                                      result.plane->plane.origin_C};
  }
  data.title = title;
  return data;
}

struct Outcome {
  std::string input;
  OutputSet outputs;
  bool ok = false;
  std::string error;
  int objects = 0;
  bool plane = false;
  double total_ms = 0.0;
};

// Writes every output of one input, or none: all go to temporary files
// first and are renamed only once all are complete.
void CommitOutputs(
    const std::vector<std::pair<std::string, std::string>>& files) {
  std::vector<std::unique_ptr<AtomicFile>> pending;
  for (const auto& [path, contents] : files) {
    pending.push_back(std::make_unique<AtomicFile>(path));
    pending.back()->Write(contents);
  }
  for (const std::unique_ptr<AtomicFile>& file : pending) file->Commit();
}

// Processes one input; throws on any failure (nothing written then).
Outcome ProcessInput(const std::string& input, const OutputSet& outputs,
                     const PerceptionConfig& config,
                     const std::string& config_path, bool stdout_obstacles,
                     bool mesh_ascii) {
  const Timer timer;
  const PointCloud cloud = ReadPointCloud(input);
  const double load_ms = timer.ElapsedMs();
  const PerceptionResult result = RunPerception(cloud, config);
  if (result.status != PerceptionStatus::kOk) {
    throw std::runtime_error(input + ": " + result.message);
  }
  std::vector<std::pair<std::string, std::string>> files;
  const std::string obstacles_yaml = ObstaclesToYaml(result.Obstacles());
  if (!outputs.out.empty()) files.emplace_back(outputs.out, obstacles_yaml);
  std::vector<plot::Rgb> colours;
  std::vector<Mesh> meshes;
  if (!outputs.mesh.empty() || !outputs.plot.empty()) {
    meshes = EnvelopeMeshes(result, &colours);
  }
  if (!outputs.mesh.empty()) {
    std::vector<ColouredMesh> coloured(meshes.size());
    for (std::size_t k = 0; k < meshes.size(); ++k) {
      coloured[k].mesh = meshes[k];
      coloured[k].rgb[0] = colours[k].r;
      coloured[k].rgb[1] = colours[k].g;
      coloured[k].rgb[2] = colours[k].b;
    }
    ColouredPoints points{cloud.points, cloud.rgb};
    files.emplace_back(outputs.mesh,
                       FormatPly(coloured, points,
                                 mesh_ascii ? PlyFormat::kAscii
                                            : PlyFormat::kBinaryLittleEndian));
  }
  if (!outputs.plot.empty()) {
    const plot::Image image = plot::RenderFitFigure(FitFigureOf(
        result, meshes, colours, fs::path(input).filename().string()));
    const std::vector<std::uint8_t> png = plot::EncodePng(image);
    files.emplace_back(outputs.plot, std::string(png.begin(), png.end()));
  }
  if (!outputs.report.empty()) {
    files.emplace_back(
        outputs.report,
        ReportJson(input, config_path, cloud, result, load_ms).dump(2) + "\n");
  }
  CommitOutputs(files);
  if (stdout_obstacles) WriteOutput("", obstacles_yaml);

  Outcome outcome;
  outcome.input = input;
  outcome.outputs = outputs;
  outcome.ok = true;
  outcome.objects = static_cast<int>(result.objects.size());
  outcome.plane = result.plane.has_value();
  outcome.total_ms = timer.ElapsedMs();
  return outcome;
}

// --- batch ------------------------------------------------------------------

class Progress {
 public:
  Progress(std::size_t total, bool enabled)
      : total_(total), enabled_(enabled) {}

  // Prints `message` (may be empty) above the bar and redraws it.
  void Update(std::size_t done, std::size_t failed,
              const std::string& message) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (enabled_) std::cerr << "\r\033[K";
    if (!message.empty()) std::cerr << message << "\n";
    if (enabled_) {
      constexpr int kWidth = 30;
      const int filled =
          total_ == 0 ? kWidth : static_cast<int>(kWidth * done / total_);
      std::cerr << "[" << std::string(filled, '#')
                << std::string(kWidth - filled, '.') << "] " << done << "/"
                << total_;
      if (failed > 0) std::cerr << " (" << failed << " failed)";
      if (done == total_) std::cerr << "\n";
    }
    std::cerr.flush();
  }

 private:
  std::size_t total_;
  bool enabled_;
  std::mutex mutex_;
};

Json OutputsJson(const OutputSet& o) {
  const auto path = [](const std::string& p) {
    return p.empty() ? Json(nullptr) : Json(p);
  };
  return {{"out", path(o.out)},
          {"mesh", path(o.mesh)},
          {"report", path(o.report)},
          {"plot", path(o.plot)}};
}

void RunBatch(const FitOptions& options, const std::vector<std::string>& all,
              const Shard& shard, const PerceptionConfig& config) {
  std::vector<std::string> inputs;
  for (std::size_t k = 0; k < all.size(); ++k) {
    if (static_cast<int>(k % static_cast<std::size_t>(shard.count)) ==
        shard.index) {
      inputs.push_back(all[k]);
    }
  }
  // Outputs are named after the inputs: the names must not collide.
  std::vector<std::pair<std::string, std::string>> stems;
  for (const std::string& input : inputs) {
    stems.emplace_back(fs::path(input).stem().string(), input);
  }
  std::sort(stems.begin(), stems.end());
  for (std::size_t k = 1; k < stems.size(); ++k) {
    if (stems[k].first == stems[k - 1].first) {
      throw InputError(kCommandLine, "--cloud",
                       "inputs '" + stems[k - 1].second + "' and '" +
                           stems[k].second +
                           "' would write outputs of the "
                           "same name '" +
                           stems[k].first + "'");
    }
  }
  PrepareFolder(options.out_path, "--out");
  PrepareFolder(options.mesh_path, "--mesh");
  PrepareFolder(options.report_path, "--report");
  PrepareFolder(options.plot_path, "--plot");

  const Timer timer;
  std::vector<Outcome> outcomes(inputs.size());
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> done{0};
  std::atomic<std::size_t> failed{0};
  Progress progress(inputs.size(), ::isatty(STDERR_FILENO) == 1);
  const auto worker = [&]() {
    for (std::size_t k = next++; k < inputs.size(); k = next++) {
      const std::string& input = inputs[k];
      const std::string stem = fs::path(input).stem().string();
      OutputSet outputs{Join(options.out_path, stem + ".yaml"),
                        Join(options.mesh_path, stem + ".ply"),
                        Join(options.report_path, stem + ".json"),
                        Join(options.plot_path, stem + ".png")};
      std::string message;
      try {
        outcomes[k] = ProcessInput(input, outputs, config, options.config_path,
                                   false, options.mesh_ascii);
      } catch (const std::exception& e) {
        outcomes[k].input = input;
        outcomes[k].outputs = outputs;
        outcomes[k].ok = false;
        outcomes[k].error = e.what();
        message = std::string("dsavoid: ") + e.what();
        ++failed;
      }
      progress.Update(++done, failed, message);
    }
  };
  const int jobs =
      std::max(1, std::min<int>(options.jobs, static_cast<int>(inputs.size())));
  std::vector<std::thread> threads;
  for (int j = 1; j < jobs; ++j) threads.emplace_back(worker);
  worker();
  for (std::thread& thread : threads) thread.join();
  if (inputs.empty()) progress.Update(0, 0, "");

  Json summary;
  summary["inputs_total"] = all.size();
  summary["shard"] = {{"index", shard.index}, {"count", shard.count}};
  summary["processed"] = inputs.size();
  summary["succeeded"] = inputs.size() - failed;
  summary["failed"] = failed.load();
  summary["jobs"] = jobs;
  summary["wall_ms"] = timer.ElapsedMs();
  Json files = Json::array();
  for (const Outcome& o : outcomes) {
    Json file;
    file["input"] = o.input;
    file["status"] = o.ok ? "ok" : "failed";
    file["error"] = o.ok ? Json(nullptr) : Json(o.error);
    file["objects"] = o.ok ? Json(o.objects) : Json(nullptr);
    file["plane"] = o.ok ? Json(o.plane) : Json(nullptr);
    file["total_ms"] = o.ok ? Json(o.total_ms) : Json(nullptr);
    file["outputs"] = o.ok ? OutputsJson(o.outputs) : Json(nullptr);
    files.push_back(file);
  }
  summary["files"] = files;
  WriteOutput(options.summary_path, summary.dump(2) + "\n");
  if (failed > 0) {
    throw std::runtime_error("fit: " + std::to_string(failed.load()) + " of " +
                             std::to_string(inputs.size()) +
                             " inputs failed (see the messages above)");
  }
}

void RunFit(const FitOptions& options) {
  if (options.jobs < 1) {
    throw InputError(kCommandLine, "--jobs",
                     "must be >= 1, got " + std::to_string(options.jobs));
  }
  const Shard shard =
      options.shard.empty() ? Shard{} : ParseShard(options.shard);
  PerceptionConfig config;
  if (!options.config_path.empty()) {
    config = LoadPerceptionConfig(options.config_path);
  }
  bool batch = false;
  const std::vector<std::string> inputs = ExpandInputs(options.clouds, &batch);
  if (batch) {
    RunBatch(options, inputs, shard, config);
    return;
  }
  if (!options.summary_path.empty()) {
    throw InputError(kCommandLine, "--summary",
                     "only with several inputs or a folder (batch mode)");
  }
  if (shard.index != 0 && !inputs.empty()) return;  // not this shard's file
  const OutputSet outputs{options.out_path, options.mesh_path,
                          options.report_path, options.plot_path};
  ProcessInput(inputs.front(), outputs, config, options.config_path,
               options.out_path.empty(), options.mesh_ascii);
}

}  // namespace

void RegisterFitCommand(CLI::App& app) {
  auto options = std::make_shared<FitOptions>();
  CLI::App* fit = app.add_subcommand(
      "fit",
      "Fit obstacle envelopes (superquadrics, convex-hull polytopes) and "
      "the supporting plane to point clouds");
  fit->add_option("--cloud", options->clouds,
                  "Point cloud(s): .pcd or .ply files, or folders of them "
                  "(several inputs or a folder: batch mode)")
      ->required()
      ->expected(1, -1)
      ->type_name("IN");
  fit->add_option("--config", options->config_path,
                  "Perception settings (YAML, see configs/perception.yaml; "
                  "default: built-in defaults)")
      ->type_name("C.yaml");
  fit->add_option("--out", options->out_path,
                  "Obstacles file for scenes (obstacles_file); default: "
                  "stdout. Batch: a folder")
      ->type_name("obstacles.yaml");
  fit->add_option("--mesh", options->mesh_path,
                  "Envelope meshes and input points (PLY). Batch: a folder")
      ->type_name("envelopes.ply");
  fit->add_option("--report", options->report_path,
                  "Report (JSON). Batch: a folder")
      ->type_name("report.json");
  fit->add_option("--plot", options->plot_path,
                  "Top and side views (PNG). Batch: a folder")
      ->type_name("fit.png");
  fit->add_option("--jobs", options->jobs,
                  "Inputs processed in parallel (batch, default 1)")
      ->type_name("J");
  fit->add_option("--shard", options->shard,
                  "Process only the inputs k (sorted by path, from 0) with "
                  "k mod N == I, 0 <= I < N")
      ->type_name("I/N");
  fit->add_option("--summary", options->summary_path,
                  "Batch summary (JSON); default: stdout")
      ->type_name("S.json");
  fit->add_flag("--mesh-ascii", options->mesh_ascii,
                "Write the PLY as ascii instead of binary");
  fit->callback([options] { RunFit(*options); });
}

}  // namespace dsavoid
