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

#include "cli/batch.h"
#include "cli/flag_parse.h"
#include "cli/output.h"
#include "dsavoid/core/timer.h"
#include "dsavoid/geometry/envelope_mesh.h"
#include "dsavoid/io/atomic_file.h"
#include "dsavoid/io/input_error.h"
#include "dsavoid/io/obstacle_yaml.h"
#include "dsavoid/io/ply_writer.h"
#include "dsavoid/io/point_cloud.h"
#include "dsavoid/library/library_perception.h"
#include "dsavoid/library/object_library.h"
#include "dsavoid/perception/convex_decomposition.h"
#include "dsavoid/perception/perception_config.h"
#include "dsavoid/perception/pipeline.h"
#include "dsavoid/perception/single_object.h"
#include "dsavoid/plot/fit_figure.h"
#include "dsavoid/plot/image.h"

namespace dsavoid {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

struct FitOptions {
  std::vector<std::string> clouds;
  std::string config_path;
  std::string out_path;
  std::string mesh_path;
  std::string report_path;
  std::string plot_path;
  std::string summary_path;
  std::string shard;
  std::string library_dir;
  int jobs = 1;
  bool mesh_ascii = false;
  // --single: the cloud is one object (FitSingleObject).
  bool single = false;
  std::string view = "auto";
  bool keep_outliers = false;
  // --max-parts: fit.decomposition.max_parts (if given).
  std::string max_parts;
  bool max_parts_given = false;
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

// --max-parts N: an integer in [1, kMaxDecompositionParts].
int ParseMaxParts(const std::string& text) {
  const bool digits = !text.empty() && text.size() <= 9 &&
                      std::all_of(text.begin(), text.end(),
                                  [](char c) { return c >= '0' && c <= '9'; });
  const int value = digits ? std::stoi(text) : 0;
  if (!digits || value < 1 || value > kMaxDecompositionParts) {
    throw InputError(kCommandLine, "--max-parts",
                     "expected an integer in [1, " +
                         std::to_string(kMaxDecompositionParts) + "], got '" +
                         text + "'");
  }
  return value;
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

// --- the object library (--library) ---------------------------------------

// The library and its recognizer, shared by every input (Recognize is safe
// to call from several threads).
struct LibraryContext {
  std::string dir;
  ObjectLibrary library;
  std::unique_ptr<Recognizer> recognizer;
};

std::unique_ptr<LibraryContext> LoadLibraryContext(const std::string& dir) {
  auto context = std::make_unique<LibraryContext>();
  context->dir = dir;
  std::error_code error;
  if (!fs::is_directory(dir, error)) {
    throw InputError(kCommandLine, "--library",
                     "library folder '" + dir + "' not found");
  }
  context->library = ObjectLibrary::Load(dir);
  if (context->library.size() == 0) {
    throw InputError(dir, kWholeFile, "the library has no entry (*.yaml)");
  }
  context->recognizer =
      std::make_unique<Recognizer>(MakeRecognitionModels(context->library));
  return context;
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

// fit.decomposition.max_parts > 1: the parts of one object (object id,
// part index, obstacle name, envelope) and the volumes they save.
Json DecompositionJson(const PerceivedObject& o) {
  const DecomposedEnvelope& d = *o.decomposition;
  const DecompositionMetrics& m = d.decomposition.metrics;
  Json parts = Json::array();
  for (std::size_t k = 0; k < d.parts.size() && d.decomposed; ++k) {
    const EnvelopeResult& e = d.parts[k];
    Json part;
    part["object"] = o.id;
    part["part"] = k;
    part["name"] = o.part_obstacles[k].name();
    part["points"] = d.decomposition.parts[k].size();
    part["envelope"] = ToString(e.type);
    part["center"] = Numbers(e.center_C);
    part["orientation"] = Quaternion(e.R_CE);
    part["axes"] = Numbers(e.Axes());
    part["eps"] = e.superquadric
                      ? Numbers(Eigen::Vector2d(e.superquadric->eps1(),
                                                e.superquadric->eps2()))
                      : Json(nullptr);
    part["coverage"] = e.coverage;
    part["volume"] = e.volume;
    part["hull_volume"] = e.hull_volume;
    part["fallback_reason"] =
        e.fallback_reason.empty() ? Json(nullptr) : Json(e.fallback_reason);
    parts.push_back(part);
  }
  Json j;
  j["decomposed"] = d.decomposed;
  j["reason"] = d.reason.empty() ? Json(nullptr) : Json(d.reason);
  j["status"] = ToString(d.decomposition.status);
  j["parts"] = parts;
  j["coverage"] = d.coverage;
  j["union_volume"] = d.union_volume;
  j["whole_volume"] = d.whole.volume;
  j["hull_volume"] = m.hull_volume;
  j["union_over_hull"] =
      m.hull_volume > 0 ? Json(d.union_volume / m.hull_volume) : Json(nullptr);
  j["part_hull_ratio"] = m.part_hull_ratio;
  j["first_gain"] = m.first_gain;
  j["overlap"] = m.overlap;
  j["time_ms"] = d.time_ms;
  return j;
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
  object["view"] = {{"mode", ToString(o.view.mode)},
                    {"reason", o.view.reason},
                    {"occluded_fraction", o.view.occluded_fraction},
                    {"viewpoint_inside", o.view.viewpoint_inside}};
  object["outliers"] = {{"count", o.outliers.count}, {"rule", o.outliers.rule}};
  if (o.decomposition) object["decomposition"] = DecompositionJson(o);
  return object;
}

// The clusters dropped for their size: the enclosed ones one by one, the
// noise in totals.
Json SmallClustersJson(const PerceptionResult& r) {
  Json enclosed = Json::array();
  int noise_points = 0;
  double noise_extent = 0.0;
  for (std::size_t k = 0; k < r.small_clusters.size(); ++k) {
    const SmallCluster& s = r.small_clusters[k];
    if (s.noise) {
      noise_points += s.num_points;
      noise_extent = std::max(noise_extent, s.extent.maxCoeff());
      continue;
    }
    Json cluster;
    cluster["index"] = k;
    cluster["points"] = s.num_points;
    cluster["center"] = Numbers(s.center_C);
    cluster["extent"] = Numbers(s.extent);
    cluster["envelope"] = s.obstacle ? Json("superquadric") : Json(nullptr);
    if (s.envelope) {
      cluster["axes"] = Numbers(s.envelope->Axes());
      cluster["orientation"] = Quaternion(s.envelope->R_CE);
      cluster["ellipsoid_center"] = Numbers(s.envelope->center_C);
      cluster["volume"] = s.envelope->volume;
    }
    cluster["name"] = s.obstacle ? Json(s.obstacle->name()) : Json(nullptr);
    enclosed.push_back(cluster);
  }
  return {{"count", r.small_clusters.size()},
          {"enclosed", r.counts.small_enclosed},
          {"noise", r.counts.small_noise},
          {"noise_points", noise_points},
          {"noise_largest_extent", noise_extent},
          {"clusters", enclosed}};
}

// With --library: what recognition said of one object, and for a
// recognised one the library envelope instead of the (skipped) fit.
void AddRecognition(const LibraryObject& l, const PerceivedObject& o,
                    Json* object) {
  Json& j = *object;
  const RecognitionResult& r = l.recognition;
  const bool recognised = l.entry_index >= 0;
  j["recognised"] = recognised ? Json(l.entry_name) : Json(nullptr);
  if (recognised) {
    j["envelope"] = o.obstacle->shape().type_name();
    j["center"] = Numbers(o.obstacle->center());
    j["orientation"] = Quaternion(o.obstacle->rotation());
    for (const char* key :
         {"axes", "eps", "volume", "hull_volume", "volume_ratio", "fit_ms",
          "iterations", "fit_status", "fallback_reason"}) {
      j[key] = nullptr;
    }
    j["coverage"] = l.coverage;
    j["pose"] = {{"position", Numbers(l.pose_CO.translation())},
                 {"orientation", Quaternion(l.pose_CO.linear())}};
  } else {
    j["pose"] = nullptr;
  }
  j["recognition"] = {
      {"status", ToString(r.status)},
      {"fitness", r.fitness},
      {"inlier_fraction", r.inlier_fraction},
      {"coverage", r.coverage},
      {"rms", r.rms},
      {"candidates", r.candidates},
      {"time_ms", r.time_ms},
      {"reason", r.reason.empty() ? Json(nullptr) : Json(r.reason)}};
}

Json ReportJson(const std::string& input, const std::string& config_path,
                const PointCloud& cloud, const PerceptionResult& r,
                double load_ms, const LibraryPerceptionResult* library,
                const LibraryContext* context) {
  Json report;
  report["input"] = input;
  report["points_in"] = cloud.stats.points_declared;
  report["points_valid"] = cloud.stats.points_valid;
  report["plane"] = r.plane ? PlaneJson(*r.plane) : Json(nullptr);
  Json objects = Json::array();
  for (std::size_t k = 0; k < r.objects.size(); ++k) {
    Json object = ObjectJson(r.objects[k]);
    if (library != nullptr) {
      AddRecognition(library->objects[k], r.objects[k], &object);
    }
    objects.push_back(object);
  }
  report["objects"] = objects;
  report["timing_ms"] = {{"load", load_ms},
                         {"filter", r.timing.filter_ms},
                         {"segment", r.timing.segment_ms},
                         {"fit", r.timing.fit_ms},
                         {"total", load_ms + r.timing.total_ms}};
  if (library != nullptr) {
    report["timing_ms"]["recognition"] = library->recognition_ms;
    report["library"] = {{"dir", context->dir},
                         {"entries", context->library.size()},
                         {"recognised", library->recognised}};
  }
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
      {"extra_clusters", r.clustering.extra_clusters},
      {"object_outliers", r.counts.object_outliers},
      {"small_enclosed", r.counts.small_enclosed},
      {"small_noise", r.counts.small_noise}};
  report["small_clusters"] = SmallClustersJson(r);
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
    if (!object.part_obstacles.empty()) {
      for (const Obstacle<Eigen::Dynamic>& part : object.part_obstacles) {
        meshes.push_back(SurfaceMesh(part));
        colours->push_back(plot::ObjectColour(object.id));
      }
      continue;
    }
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

// --single: the cloud is one object. What FitSingleObject found, in the
// form of a scene result (one object, no plane, no clusters) for the
// outputs, with the extras of the report (`single`).
struct SingleRun {
  PerceptionResult result;
  Json report;
};

SingleRun RunSingle(const std::string& input, const PointCloud& cloud,
                    const PerceptionConfig& config, const FitOptions& options) {
  if (cloud.size() == 0) throw std::runtime_error(input + ": no points");
  SingleObjectOptions single;
  single.viewpoint_C = cloud.viewpoint_origin;
  single.view = options.view == "single" ? ViewModeChoice::kSingle
                : options.view == "full" ? ViewModeChoice::kFull
                                         : ViewModeChoice::kAuto;
  single.organized = cloud.organized;
  single.view_mode = config.fit.view_mode;
  single.outliers = config.fit.outliers;
  single.outliers.enabled = !options.keep_outliers;
  single.envelope = config.fit.envelope;
  SingleObjectResult fitted = FitSingleObject(cloud.points, single);

  SingleRun run;
  PerceptionResult& r = run.result;
  r.plane_status = PlaneStatus::kDisabled;
  r.plane_message = "--single: no plane";
  r.filtered_points_C = cloud.points;
  r.labels.assign(static_cast<std::size_t>(cloud.size()), 0);
  for (int i : fitted.outliers.indices) r.labels[i] = kLabelUnassigned;
  r.counts.input = static_cast<int>(cloud.size());
  r.counts.object_points = r.counts.input;
  r.counts.clustered_points = r.counts.input;
  r.counts.object_outliers = fitted.outliers.count;
  r.timing.fit_ms = fitted.timing.total_ms;
  r.timing.total_ms = fitted.timing.total_ms;
  PerceivedObject object;
  object.id = 0;
  object.points_C.resize(3, fitted.num_kept);
  for (Eigen::Index i = 0, k = 0; i < cloud.points.cols(); ++i) {
    if (r.labels[static_cast<std::size_t>(i)] == 0) {
      object.points_C.col(k++) = cloud.points.col(i);
    }
  }
  Obstacle<Eigen::Dynamic> obstacle =
      ConvertObstacle<Eigen::Dynamic>(fitted.envelope.MakeObstacle());
  obstacle.set_name("object0");
  object.obstacle = std::move(obstacle);
  object.envelope = std::move(fitted.envelope);
  object.view = fitted.view;
  object.outliers = fitted.outliers;
  if (config.fit.decomposition.max_parts > 1) {
    // The envelope options FitSingleObject used for the kept points (a
    // ray-completed view: its parts are completed to the whole view's back
    // plane, FitDecomposedEnvelope).
    object.decomposition = FitDecomposedEnvelope(
        object.points_C, config.fit.decomposition,
        SingleObjectEnvelopeOptions(single, fitted.view.mode));
    if (object.decomposition->decomposed) {
      for (const Obstacle<3>& part :
           DecomposedObstacles(*object.decomposition, "object0")) {
        object.part_obstacles.push_back(ConvertObstacle<Eigen::Dynamic>(part));
      }
    }
  }
  r.objects.push_back(std::move(object));

  Json& report = run.report;
  report["viewpoint"] = Numbers(single.viewpoint_C);
  report["view"] = {{"mode", ToString(fitted.view.mode)},
                    {"choice", options.view},
                    {"reason", fitted.view.reason},
                    {"occluded_fraction", fitted.view.occluded_fraction},
                    {"occlusion_margin", fitted.view.margin},
                    {"viewpoint_inside", fitted.view.viewpoint_inside}};
  report["outliers"] = {
      {"enabled", single.outliers.enabled},
      {"count", fitted.outliers.count},
      {"rule", fitted.outliers.rule},
      {"residual_threshold", fitted.outliers.residual_threshold},
      {"link_radius", fitted.outliers.link_radius},
      {"indices", fitted.outliers.indices}};
  report["points_kept"] = fitted.num_kept;
  report["timing_ms"] = {{"outliers", fitted.timing.outliers_ms},
                         {"view", fitted.timing.view_ms},
                         {"fit", fitted.timing.fit_ms},
                         {"total", fitted.timing.total_ms}};
  return run;
}

// Processes one input; throws on any failure (nothing written then).
Outcome ProcessInput(const std::string& input, const OutputSet& outputs,
                     const PerceptionConfig& config, const FitOptions& options,
                     bool stdout_obstacles, const LibraryContext* library) {
  const std::string& config_path = options.config_path;
  const bool mesh_ascii = options.mesh_ascii;
  const Timer timer;
  const PointCloud cloud = ReadPointCloud(input);
  const double load_ms = timer.ElapsedMs();
  std::optional<SingleRun> single;
  std::optional<LibraryPerceptionResult> with_library;
  if (options.single) {
    single = RunSingle(input, cloud, config, options);
  } else if (library != nullptr) {
    with_library = RunPerceptionWithLibrary(cloud, config, library->library,
                                            *library->recognizer);
  }
  const PerceptionResult result = single ? std::move(single->result)
                                  : with_library
                                      ? std::move(with_library->perception)
                                      : RunPerception(cloud, config);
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
    Json report = ReportJson(input, config_path, cloud, result, load_ms,
                             with_library ? &*with_library : nullptr, library);
    report["mode"] = single ? "single" : "scene";
    if (single) {
      report["timing_ms"]["filter"] = 0.0;
      report["timing_ms"]["segment"] = 0.0;
      single->report["timing_ms"]["load"] = load_ms;
      single->report["timing_ms"]["total"] = load_ms + result.timing.total_ms;
      report["single"] = single->report;
    }
    files.emplace_back(outputs.report, report.dump(2) + "\n");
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
              const Shard& shard, const PerceptionConfig& config,
              const LibraryContext* library) {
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
  // The summary and the folders before any fit: a bad output path fails
  // the run before it writes anything, and leaves no folder behind.
  std::optional<AtomicFile> summary_file;
  std::vector<std::string> created;
  try {
    for (const auto& [folder, flag] :
         {std::pair{&options.out_path, "--out"},
          std::pair{&options.mesh_path, "--mesh"},
          std::pair{&options.report_path, "--report"},
          std::pair{&options.plot_path, "--plot"}}) {
      std::error_code error;
      if (!folder->empty() && !fs::exists(*folder, error)) {
        created.push_back(*folder);
      }
      PrepareFolder(*folder, flag);
    }
    summary_file.emplace(options.summary_path.empty() ? "-"
                                                      : options.summary_path);
  } catch (...) {
    std::error_code error;
    for (const std::string& folder : created) fs::remove(folder, error);
    throw;
  }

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
        outcomes[k] =
            ProcessInput(input, outputs, config, options, false, library);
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
  summary_file->Write(summary.dump(2) + "\n");
  summary_file->Commit();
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
  if (options.view != "auto" && options.view != "single" &&
      options.view != "full") {
    throw InputError(
        kCommandLine, "--view",
        "expected auto, single or full, got '" + options.view + "'");
  }
  if (options.single && !options.library_dir.empty()) {
    throw InputError(kCommandLine, "--library",
                     "not with --single (the cloud is then one object to "
                     "fit, not a scene to recognise)");
  }
  if (!options.single && (options.view != "auto" || options.keep_outliers)) {
    throw InputError(kCommandLine,
                     options.keep_outliers ? "--keep-outliers" : "--view",
                     "only with --single");
  }
  const Shard shard =
      options.shard.empty() ? Shard{} : ParseShard(options.shard);
  PerceptionConfig config;
  if (!options.config_path.empty()) {
    config = LoadPerceptionConfig(options.config_path);
  }
  if (options.max_parts_given) {
    config.fit.decomposition.max_parts = ParseMaxParts(options.max_parts);
  }
  const std::unique_ptr<LibraryContext> library =
      options.library_dir.empty() ? nullptr
                                  : LoadLibraryContext(options.library_dir);
  bool batch = false;
  const std::vector<std::string> inputs = ExpandInputs(options.clouds, &batch);
  if (batch) {
    RunBatch(options, inputs, shard, config, library.get());
    return;
  }
  if (!options.summary_path.empty()) {
    throw InputError(kCommandLine, "--summary",
                     "only with several inputs or a folder (batch mode)");
  }
  if (shard.index != 0 && !inputs.empty()) return;  // not this shard's file
  const OutputSet outputs{options.out_path, options.mesh_path,
                          options.report_path, options.plot_path};
  ProcessInput(inputs.front(), outputs, config, options,
               options.out_path.empty(), library.get());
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
  fit->add_option("--library", options->library_dir,
                  "Object library folder (configs/library): clusters "
                  "recognised as an entry get its envelope and preferences "
                  "at the estimated pose instead of a fit (docs/library.md)")
      ->type_name("DIR");
  fit->add_flag("--mesh-ascii", options->mesh_ascii,
                "Write the PLY as ascii instead of binary");
  fit->add_flag("--single", options->single,
                "Each cloud is one object: no filters, no plane, no "
                "clustering; one envelope containing every point but the "
                "outliers, completed behind its visible side only if the "
                "cloud is a single view (docs/perception.md)");
  fit->add_option("--view", options->view,
                  "With --single: auto (decided from the cloud, default), "
                  "single or full")
      ->type_name("auto|single|full");
  CLI::Option* max_parts =
      fit->add_option("--max-parts", options->max_parts,
                      "Split concave objects into up to N convex parts, one "
                      "obstacle each (object<id>_part<k>); overrides "
                      "fit.decomposition.max_parts; 1: off (default)")
          ->type_name("N");
  fit->add_flag("--keep-outliers", options->keep_outliers,
                "With --single: no outlier removal (every point enclosed)");
  fit->callback([options, max_parts] {
    options->max_parts_given = max_parts->count() > 0;
    RunFit(*options);
  });
}

}  // namespace dsavoid
