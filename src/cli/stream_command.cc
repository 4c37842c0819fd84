#include "cli/stream_command.h"

#include <unistd.h>

#include <charconv>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <system_error>

#include "dsavoid/core/timer.h"
#include "dsavoid/io/input_error.h"
#include "dsavoid/io/stream_scene.h"
#include "dsavoid/library/library_perception.h"
#include "dsavoid/library/object_library.h"
#include "dsavoid/perception/recognition.h"
#include "dsavoid/plot/depth_video.h"
#include "dsavoid/plot/image.h"
#include "dsavoid/plot/stream_overview.h"
#include "dsavoid/stream/stream_figures.h"
#include "dsavoid/stream/stream_loop.h"
#include "dsavoid/stream/stream_output.h"
#include "dsavoid/stream/stream_recognition.h"

namespace dsavoid {
namespace {

namespace fs = std::filesystem;

constexpr const char* kCommandLine = "command line";
constexpr int kMaxFrames = 10000000;
constexpr const char* kDefaultScene = "configs/streams/default.yaml";

struct StreamFlags {
  std::string scene_path;
  std::string out_dir;
  bool realtime = false;
  std::string frames;
  std::string library_dir;
  bool no_depth = false;
  bool video = false;
};

[[noreturn]] void BadFlag(const std::string& flag, const std::string& problem) {
  throw InputError(kCommandLine, flag, problem);
}

int ParseFrames(const std::string& text) {
  int value = 0;
  const char* end = text.data() + text.size();
  const std::from_chars_result r = std::from_chars(text.data(), end, value);
  if (text.empty() || r.ec != std::errc() || r.ptr != end || value < 1 ||
      value > kMaxFrames) {
    BadFlag("--frames", "expected a whole number in [1, " +
                            std::to_string(kMaxFrames) + "], got '" + text +
                            "'");
  }
  return value;
}

// The folder `dir` (created), or an error naming the flag.
void MakeFolder(const std::string& dir, const std::string& flag) {
  std::error_code error;
  const fs::path path(dir);
  if (fs::exists(path, error) && !fs::is_directory(path, error)) {
    BadFlag(flag, "'" + dir + "' is not a folder");
  }
  fs::create_directories(path, error);
  if (error) BadFlag(flag, "cannot create '" + dir + "': " + error.message());
}

// The progress line on a terminal (stderr): frame, fps, clearance.
StreamObserver ProgressObserver(StreamObserver next) {
  auto timer = std::make_shared<Timer>();
  return [timer, next = std::move(next)](const StreamFrameView& view) {
    const double wall = timer->ElapsedMs() / 1e3;
    std::fprintf(stderr,
                 "\rstream: frame %d/%d  t %.2f s  %.1f frames/s  clearance "
                 "%.3f m   ",
                 view.frame + 1, view.frames, view.time,
                 wall > 0.0 ? (view.frame + 1) / wall : 0.0, view.clearance);
    std::fflush(stderr);
    if (next) next(view);
  };
}

void RunStreamCommand(const StreamFlags& flags) {
  // Flags, scene and library first: nothing is written before all are
  // known to be valid.
  StreamOptions options;
  options.realtime = flags.realtime;
  if (!flags.frames.empty()) options.frames = ParseFrames(flags.frames);
  if (flags.out_dir.empty()) BadFlag("--out", "must not be empty");
  const StreamScene scene = LoadStreamScene(flags.scene_path);
  if (!scene.robot) {
    throw InputError(flags.scene_path, "robot",
                     "missing: the closed loop needs a robot (start, target, "
                     "ds); this scene is for `dsavoid render` only");
  }
  struct Library {
    ObjectLibrary library;
    std::unique_ptr<Recognizer> recognizer;
  };
  std::optional<Library> library;
  if (!flags.library_dir.empty()) {
    std::error_code error;
    if (!fs::is_directory(flags.library_dir, error)) {
      BadFlag("--library",
              "library folder '" + flags.library_dir + "' not found");
    }
    library.emplace();
    library->library = ObjectLibrary::Load(flags.library_dir);
    if (library->library.size() == 0) {
      throw InputError(flags.library_dir, kWholeFile,
                       "the library has no entry (*.yaml)");
    }
    library->recognizer =
        std::make_unique<Recognizer>(MakeRecognitionModels(library->library));
    options.recognize = LibraryRecognizeFunction(
        library->library, *library->recognizer, scene.camera.X_WC);
  }

  MakeFolder(flags.out_dir, "--out");
  StreamObserver observer;
  if (isatty(STDERR_FILENO)) observer = ProgressObserver({});
  if (!flags.no_depth) {
    const std::string depth_dir = (fs::path(flags.out_dir) / "depth").string();
    MakeFolder(depth_dir, "--out");
    observer = DepthPngObserver(depth_dir, std::move(observer));
  }
  std::unique_ptr<plot::DepthVideoWriter> video;
  if (flags.video) {
    // Written to a temporary file, renamed at Close(): no partial video.
    video = std::make_unique<plot::DepthVideoWriter>(
        (fs::path(flags.out_dir) / "depth.avi").string(), scene.camera.width,
        scene.camera.height, scene.camera.rate);
    observer =
        DepthVideoObserver(scene.camera, video.get(), std::move(observer));
  }
  const StreamResult result = RunStream(scene, options, observer);
  if (isatty(STDERR_FILENO)) std::fprintf(stderr, "\n");
  WriteStreamOutputs(result, options.realtime, flags.out_dir);
  if (!result.snapshots.empty() && !result.trajectory.empty()) {
    plot::WritePng(plot::DrawStreamOverview(StreamOverviewOf(scene, result)),
                   (fs::path(flags.out_dir) / "overview.png").string());
  }
  if (video) video->Close();
}

void AddStreamFlags(CLI::App* cmd, StreamFlags* flags, bool demo) {
  cmd->add_option("--out", flags->out_dir,
                  demo ? "Output folder (created; default out/demo)"
                       : "Output folder (created; default out/stream)")
      ->type_name("DIR");
  if (demo) return;
  cmd->add_flag("--realtime", flags->realtime,
                "Pace the run to the wall clock (default: as fast as "
                "possible, deterministic)");
  cmd->add_option("--frames", flags->frames,
                  "Run only the first N camera frames (N / rate seconds)")
      ->type_name("N");
  cmd->add_option("--library", flags->library_dir,
                  "Object library folder: recognise its objects")
      ->type_name("DIR");
  cmd->add_flag("--no-depth", flags->no_depth,
                "Do not write the depth frames (DIR/depth/*.png)");
  cmd->add_flag("--video", flags->video,
                "Also write DIR/depth.avi: the depth frames with the "
                "envelopes' outlines (Motion-JPEG)");
}

// configs/streams/default.yaml: under the working folder, else under the
// source tree of the executable (build/bin/ -> ../../).
std::string DefaultScenePath() {
  std::error_code error;
  if (fs::exists(kDefaultScene, error)) return kDefaultScene;
  const fs::path exe = fs::read_symlink("/proc/self/exe", error);
  if (!error) {
    for (fs::path dir = exe.parent_path(); !dir.empty();
         dir = dir.parent_path()) {
      const fs::path candidate = dir / kDefaultScene;
      if (fs::exists(candidate, error)) return candidate.string();
      if (dir == dir.root_path()) break;
    }
  }
  return kDefaultScene;  // LoadStreamScene names it in its error
}

}  // namespace

void RegisterStreamCommand(CLI::App& app) {
  auto flags = std::make_shared<StreamFlags>();
  flags->out_dir = "out/stream";
  CLI::App* cmd = app.add_subcommand(
      "stream",
      "Run the closed loop on a stream scene: depth camera -> perception -> "
      "tracking -> world model -> modulated DS control, checked against the "
      "true geometry");
  cmd->add_option("scene", flags->scene_path, "Stream scene file (YAML)")
      ->required()
      ->type_name("SCENE.yaml");
  AddStreamFlags(cmd, flags.get(), false);
  cmd->callback([flags] { RunStreamCommand(*flags); });
}

void RegisterDemoCommand(CLI::App& app) {
  auto flags = std::make_shared<StreamFlags>();
  flags->out_dir = "out/demo";
  CLI::App* cmd = app.add_subcommand(
      "demo",
      "The closed loop on the default scene (configs/streams/default.yaml, "
      "the Fig. 18 desk) with the default outputs");
  AddStreamFlags(cmd, flags.get(), true);
  cmd->callback([flags] {
    StreamFlags f = *flags;
    f.scene_path = DefaultScenePath();
    RunStreamCommand(f);
  });
}

}  // namespace dsavoid
