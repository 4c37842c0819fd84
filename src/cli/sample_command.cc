#include "cli/sample_command.h"

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/flag_parse.h"
#include "cli/output.h"
#include "dsavoid/io/atomic_file.h"
#include "dsavoid/io/input_error.h"
#include "dsavoid/io/pcd_writer.h"
#include "dsavoid/io/scene.h"
#include "dsavoid/sensor/scene_cloud.h"

namespace dsavoid {
namespace {

using Json = nlohmann::ordered_json;

// Flags as given (strings: every value is checked here, with one message
// format).
struct SampleFlags {
  std::string scene_path;
  std::string out_path;
  std::string summary_path;
  std::string viewpoint = "0,-1,1";
  std::string points = "2000";
  std::string table;
  std::string table_points = "20000";
  std::string noise = "0";
  std::string outliers = "0";
  std::string seed = "1";
};

// A comma-separated list of finite numbers, of a size in [min, max].
std::vector<double> ParseNumbers(const std::string& text,
                                 const std::string& flag, int min, int max,
                                 const std::string& form) {
  const auto bad = [&]() {
    BadFlag(flag, "expected " + form + ", got '" + text + "'");
  };
  if (text.empty() || text.back() == ',') bad();
  std::vector<double> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    const char* begin = item.c_str();
    char* end = nullptr;
    const double value = std::strtod(begin, &end);
    if (item.empty() || end == begin || *end != '\0') bad();
    if (!std::isfinite(value)) {
      BadFlag(flag, "values must be finite numbers, got '" + text + "'");
    }
    values.push_back(value);
  }
  const int n = static_cast<int>(values.size());
  if (n < min || n > max) bad();
  return values;
}

double ParseNumber(const std::string& text, const std::string& flag) {
  return ParseNumbers(text, flag, 1, 1, "a number")[0];
}

SceneCloudOptions ParseOptions(const SampleFlags& flags) {
  SceneCloudOptions options;
  const std::vector<double> v =
      ParseNumbers(flags.viewpoint, "--viewpoint", 3, 3, "x,y,z");
  options.viewpoint = Eigen::Vector3d(v[0], v[1], v[2]);
  // Counts: up to 10^8 points per surface (a cloud well under 4 GiB).
  constexpr std::int64_t kMaxPoints = 100000000;
  options.points_per_obstacle =
      static_cast<int>(ParseWholeFlag(flags.points, "--points", 0, kMaxPoints));
  options.table_points = static_cast<int>(
      ParseWholeFlag(flags.table_points, "--table-points", 0, kMaxPoints));
  if (!flags.table.empty()) {
    const std::vector<double> t =
        ParseNumbers(flags.table, "--table", 4, 5, "xmin,ymin,xmax,ymax[,z]");
    if (!(t[0] < t[2]) || !(t[1] < t[3])) {
      BadFlag("--table", "expected xmin < xmax and ymin < ymax, got '" +
                             flags.table + "'");
    }
    TableRectangle table;
    table.min_xy = Eigen::Vector2d(t[0], t[1]);
    table.max_xy = Eigen::Vector2d(t[2], t[3]);
    table.height = t.size() == 5 ? t[4] : 0.0;
    options.table = table;
  }
  options.noise_sigma = ParseNumber(flags.noise, "--noise");
  if (options.noise_sigma < 0) {
    BadFlag("--noise", "must be >= 0 (metres), got '" + flags.noise + "'");
  }
  options.outlier_fraction = ParseNumber(flags.outliers, "--outliers");
  if (!(options.outlier_fraction >= 0 && options.outlier_fraction < 1)) {
    BadFlag("--outliers",
            "must be in [0, 1) (a fraction of all points), got '" +
                flags.outliers + "'");
  }
  options.seed = static_cast<std::uint64_t>(
      ParseWholeFlag(flags.seed, "--seed", 0, std::int64_t{1} << 62));
  return options;
}

Json SummaryJson(const SceneCloud& s) {
  Json json;
  json["points"] = s.cloud.size();
  json["outliers"] = s.outliers;
  json["status"] = s.status == SceneCloudStatus::kOk ? "ok" : "partial";
  json["message"] = s.message;
  Json surfaces = Json::array();
  for (const SurfaceSampleStats& stats : s.surfaces) {
    Json entry;
    entry["name"] = stats.name;
    entry["requested"] = stats.requested;
    entry["points"] = stats.kept;
    entry["draws"] = stats.draws;
    entry["back_facing"] = stats.back_facing;
    entry["occluded"] = stats.occluded;
    surfaces.push_back(entry);
  }
  json["surfaces"] = surfaces;
  const Eigen::Vector3d& v = s.cloud.viewpoint_origin;
  json["viewpoint"] = Json::array({v.x(), v.y(), v.z()});
  return json;
}

void RunSample(const SampleFlags& flags) {
  if (flags.out_path == flags.summary_path) {
    BadFlag("--summary",
            "must differ from --out, both are '" + flags.out_path + "'");
  }
  const SceneCloudOptions options = ParseOptions(flags);
  const Scene scene = LoadScene(flags.scene_path);
  if (scene.dimension != 3) {
    throw InputError(scene.source_path, "dimension",
                     "dsavoid sample needs a 3-D scene, got " +
                         std::to_string(scene.dimension));
  }
  const std::vector<Obstacle<3>> obstacles =
      ConvertObstacles<3>(scene.obstacles);
  // Outputs opened before the work: a bad path fails first.
  AtomicFile out(flags.out_path);
  std::optional<AtomicFile> summary;
  if (!flags.summary_path.empty()) summary.emplace(flags.summary_path);

  SceneCloud sampled;
  try {
    sampled = SampleSceneCloud(obstacles, options);
  } catch (const std::invalid_argument& e) {
    // The only option the scene can make invalid.
    BadFlag("--viewpoint", e.what());
  }
  PcdWriteOptions pcd;
  pcd.format = PcdFormat::kBinaryCompressed;
  out.Write(FormatPcd(sampled.cloud, pcd));
  const std::string json = SummaryJson(sampled).dump(2) + "\n";
  if (summary.has_value()) summary->Write(json);
  out.Commit();
  if (summary.has_value()) {
    summary->Commit();
  } else {
    WriteOutput("", json);
  }
  if (sampled.status != SceneCloudStatus::kOk) {
    std::cerr << "dsavoid: sample: warning: " << sampled.message << "\n";
  }
}

}  // namespace

void RegisterSampleCommand(CLI::App& app) {
  auto flags = std::make_shared<SampleFlags>();
  CLI::App* cmd = app.add_subcommand(
      "sample",
      "Sample the point cloud a range sensor sees of a 3-D scene (visible "
      "surfaces, depth noise, outliers) into a PCD file");
  cmd->add_option("--scene", flags->scene_path, "Scene file (YAML, 3-D)")
      ->required()
      ->type_name("S.yaml");
  cmd->add_option("--out", flags->out_path,
                  "Point cloud PCD (binary_compressed, VIEWPOINT = sensor)")
      ->required()
      ->type_name("cloud.pcd");
  cmd->add_option("--summary", flags->summary_path,
                  "Summary JSON: points per surface (default: stdout)")
      ->type_name("sum.json");
  cmd->add_option("--viewpoint", flags->viewpoint,
                  "Sensor position in the scene frame, metres (default "
                  "0,-1,1)")
      ->type_name("x,y,z");
  cmd->add_option("--points", flags->points,
                  "Visible points per obstacle (default 2000)")
      ->type_name("N");
  cmd->add_option("--table", flags->table,
                  "Table top: the rectangle [xmin, xmax] x [ymin, ymax] at "
                  "height z (default 0), seen from above (default: none)")
      ->type_name("xmin,ymin,xmax,ymax[,z]");
  cmd->add_option("--table-points", flags->table_points,
                  "Visible points on the table (default 20000)")
      ->type_name("M");
  cmd->add_option("--noise", flags->noise,
                  "Depth noise sigma along the viewing rays, metres "
                  "(default 0)")
      ->type_name("s");
  cmd->add_option("--outliers", flags->outliers,
                  "Outliers as a fraction of all points, in [0, 1) "
                  "(default 0)")
      ->type_name("f");
  cmd->add_option("--seed", flags->seed, "Random seed (default 1)")
      ->type_name("k");
  cmd->callback([flags] { RunSample(*flags); });
}

}  // namespace dsavoid
