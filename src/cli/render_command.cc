#include "cli/render_command.h"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/flag_parse.h"
#include "cli/output.h"
#include "dsavoid/core/timer.h"
#include "dsavoid/io/input_error.h"
#include "dsavoid/io/pcd_writer.h"
#include "dsavoid/io/stream_scene.h"
#include "dsavoid/io/yaml_field.h"
#include "dsavoid/sensor/depth_png.h"
#include "dsavoid/sensor/depth_renderer.h"

namespace dsavoid {
namespace {

using Json = nlohmann::ordered_json;

constexpr int kMaxFrames = 1000000;
constexpr int kMaxThreads = 1024;

struct RenderFlags {
  std::string scene_path;
  std::string out_dir;
  std::string time;
  std::string frames;
  bool pcd = false;
  bool exact = false;
  std::string mode = "packet16";
  std::string threads = "0";
};

RayMode ParseMode(const std::string& text) {
  for (RayMode mode : {RayMode::kSingle, RayMode::kPacket4, RayMode::kPacket8,
                       RayMode::kPacket16, RayMode::kStream}) {
    if (text == RayModeName(mode)) return mode;
  }
  BadFlag("--mode",
          "expected single, packet4, packet8, packet16 or stream, "
          "got '" +
              text + "'");
}

std::string FrameName(const char* stem, int frame, bool single,
                      const char* extension) {
  if (single) return std::string(stem) + extension;
  char digits[16];
  std::snprintf(digits, sizeof(digits), "_%06d", frame);
  return std::string(stem) + digits + extension;
}

void RunRender(const RenderFlags& flags) {
  // Flags first, then the scene, then the folder: nothing is written
  // before everything is known to be valid.
  if (!flags.time.empty() && !flags.frames.empty()) {
    BadFlag("--time", "give --time or --frames, not both");
  }
  double time = 0.0;
  const bool single = !flags.time.empty();
  if (single && (!ParseFiniteNumber(flags.time, &time) || time < 0.0)) {
    BadFlag("--time",
            "expected a finite time >= 0 (s), got '" + flags.time + "'");
  }
  const int frames = flags.frames.empty()
                         ? 1
                         : static_cast<int>(ParseWholeFlag(
                               flags.frames, "--frames", 1, kMaxFrames));
  DepthRenderOptions options;
  options.mode = ParseMode(flags.mode);
  options.threads = static_cast<int>(
      ParseWholeFlag(flags.threads, "--threads", 0, kMaxThreads));
  if (flags.out_dir.empty()) BadFlag("--out", "must not be empty");
  StreamScene scene = LoadStreamScene(flags.scene_path);
  if (flags.exact) scene.camera.noise.model = CameraNoiseModel::kNone;

  std::error_code error;
  const std::filesystem::path dir(flags.out_dir);
  if (std::filesystem::exists(dir, error) &&
      !std::filesystem::is_directory(dir, error)) {
    BadFlag("--out", "'" + flags.out_dir + "' is not a folder");
  }
  std::filesystem::create_directories(dir, error);
  if (error) {
    BadFlag("--out",
            "cannot create '" + flags.out_dir + "': " + error.message());
  }

  StreamSceneRenderer renderer(scene, options);
  const DepthCamera& camera = renderer.camera();
  Json json;
  json["scene"] = scene.source_path;
  json["width"] = camera.intrinsics.width;
  json["height"] = camera.intrinsics.height;
  json["mode"] = RayModeName(options.mode);
  json["triangles"] = renderer.renderer().triangle_count();
  Json list = Json::array();
  std::vector<double> render_ms;
  DepthImage image;
  for (int k = 0; k < frames; ++k) {
    const double t = single ? time : renderer.FrameTime(k);
    const std::uint64_t seed = renderer.FrameSeed(
        single ? static_cast<int>(std::min(time * scene.camera.rate, 1e9)) : k);
    const Timer timer;
    renderer.Render(t, seed, &image);
    render_ms.push_back(timer.ElapsedMs());
    const std::string png =
        (dir / FrameName("depth", k, single, ".png")).string();
    WriteDepthPng(image, png);
    Json entry;
    entry["time"] = t;
    entry["depth"] = png;
    entry["valid_pixels"] = image.ValidCount();
    if (flags.pcd) {
      const std::string pcd =
          (dir / FrameName("cloud", k, single, ".pcd")).string();
      PcdWriteOptions pcd_options;
      pcd_options.format = PcdFormat::kBinaryCompressed;
      WritePcd(DepthImageToCloud(image, camera.intrinsics, camera.X_WC), pcd,
               pcd_options);
      entry["cloud"] = pcd;
    }
    list.push_back(entry);
  }
  json["frames"] = list;
  std::vector<double> sorted = render_ms;
  std::sort(sorted.begin(), sorted.end());
  json["render_ms"] = {{"median", sorted[sorted.size() / 2]},
                       {"max", sorted.back()}};
  WriteOutput("", json.dump(2) + "\n");
}

}  // namespace

void RegisterRenderCommand(CLI::App& app) {
  auto flags = std::make_shared<RenderFlags>();
  CLI::App* cmd = app.add_subcommand(
      "render",
      "Render depth frames of a stream scene (16-bit PNG in mm, optionally "
      "organized PCD clouds)");
  cmd->add_option("scene", flags->scene_path, "Stream scene file (YAML)")
      ->required()
      ->type_name("SCENE.yaml");
  cmd->add_option("--out", flags->out_dir, "Output folder (created)")
      ->required()
      ->type_name("DIR");
  cmd->add_option("--time", flags->time,
                  "Render the one frame at this time, s (default: frame 0)")
      ->type_name("T");
  cmd->add_option("--frames", flags->frames,
                  "Render frames 0 .. N-1 at the camera rate (default 1)")
      ->type_name("N");
  cmd->add_flag("--pcd", flags->pcd,
                "Also write each frame's organized cloud (world frame) as PCD");
  cmd->add_flag("--exact", flags->exact,
                "No sensor noise (the depth range still applies)");
  cmd->add_option("--mode", flags->mode,
                  "Ray mode: single, packet4, packet8, packet16 (default), "
                  "stream")
      ->type_name("MODE");
  cmd->add_option("--threads", flags->threads,
                  "Render threads (default 0: every core)")
      ->type_name("K");
  cmd->callback([flags] { RunRender(*flags); });
}

}  // namespace dsavoid
