#include "cli/stream_command.h"

#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <system_error>

#include "cli/flag_parse.h"
#include "dsavoid/core/timer.h"
#include "dsavoid/io/input_error.h"
#include "dsavoid/io/recorded_frames.h"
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
  std::string replay_dir;
  std::string robot_path;
  std::string rate;
};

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

// The object library's recognition (X_WC: the camera in W), or nothing.
struct Library {
  ObjectLibrary library;
  std::unique_ptr<Recognizer> recognizer;
};
std::optional<Library> LoadLibrary(const std::string& dir) {
  std::optional<Library> library;
  if (dir.empty()) return library;
  std::error_code error;
  if (!fs::is_directory(dir, error)) {
    BadFlag("--library", "library folder '" + dir + "' not found");
  }
  library.emplace();
  library->library = ObjectLibrary::Load(dir);
  if (library->library.size() == 0) {
    throw InputError(dir, kWholeFile, "the library has no entry (*.yaml)");
  }
  library->recognizer =
      std::make_unique<Recognizer>(MakeRecognitionModels(library->library));
  return library;
}

// `dsavoid stream --replay DIR`: recorded PCD frames through the same loop,
// no ground truth, an optional robot (docs/stream.md, "Replay").
void RunReplayCommand(const StreamFlags& flags) {
  StreamOptions options;
  options.realtime = flags.realtime;
  if (!flags.frames.empty())
    options.frames = static_cast<int>(
        ParseWholeFlag(flags.frames, "--frames", 1, kMaxFrames));
  if (flags.out_dir.empty()) BadFlag("--out", "must not be empty");
  if (flags.video) {
    BadFlag("--video",
            "not available with --replay (recorded clouds have "
            "no depth image)");
  }
  ReplayInput input;
  input.source = flags.replay_dir;
  double rate = 30.0;
  if (!flags.robot_path.empty()) {
    const StreamScene robot_file = LoadStreamRobotFile(flags.robot_path);
    input.robot = robot_file.robot;
    rate = robot_file.camera.rate;
    input.latency = robot_file.camera.latency;
  }
  if (!flags.rate.empty())
    rate = ParsePositiveFlag(flags.rate, "--rate", 1e6, "a frame rate", " Hz");
  input.rate_hz = rate;
  try {
    input.frames = ListRecordedFrames(flags.replay_dir, rate);
  } catch (const std::invalid_argument& e) {
    throw InputError(flags.replay_dir, kWholeFile, e.what());
  }
  std::optional<Library> library = LoadLibrary(flags.library_dir);
  if (library) {
    options.recognize = LibraryRecognizeFunction(
        library->library, *library->recognizer, Eigen::Isometry3d::Identity());
  }
  // The folder is made after the run (nothing is written during a replay),
  // so a frame that cannot be read leaves no output behind.
  {
    std::error_code error;
    if (fs::exists(flags.out_dir, error) &&
        !fs::is_directory(flags.out_dir, error)) {
      BadFlag("--out", "'" + flags.out_dir + "' is not a folder");
    }
  }
  StreamObserver observer;
  if (isatty(STDERR_FILENO)) observer = ProgressObserver({});
  const StreamResult result = RunReplay(input, options, observer);
  if (isatty(STDERR_FILENO)) std::fprintf(stderr, "\n");
  MakeFolder(flags.out_dir, "--out");
  WriteStreamOutputs(result, options.realtime, flags.out_dir);
  if (!result.snapshots.empty() && !result.trajectory.empty()) {
    StreamScene no_objects;
    plot::WritePng(
        plot::DrawStreamOverview(StreamOverviewOf(no_objects, result)),
        (fs::path(flags.out_dir) / "overview.png").string());
  }
}

void RunStreamCommand(const StreamFlags& flags) {
  if (!flags.replay_dir.empty()) {
    if (!flags.scene_path.empty()) {
      BadFlag("--replay", "give either a SCENE or --replay DIR, not both");
    }
    RunReplayCommand(flags);
    return;
  }
  if (flags.scene_path.empty()) {
    BadFlag("scene", "missing: give a SCENE.yaml or --replay DIR");
  }
  if (!flags.robot_path.empty()) {
    BadFlag("--robot", "only with --replay (a scene has its own robot)");
  }
  if (!flags.rate.empty()) {
    BadFlag("--rate", "only with --replay (a scene has its camera rate)");
  }
  // Flags, scene and library first: nothing is written before all are
  // known to be valid.
  StreamOptions options;
  options.realtime = flags.realtime;
  if (!flags.frames.empty())
    options.frames = static_cast<int>(
        ParseWholeFlag(flags.frames, "--frames", 1, kMaxFrames));
  if (flags.out_dir.empty()) BadFlag("--out", "must not be empty");
  const StreamScene scene = LoadStreamScene(flags.scene_path);
  if (!scene.robot) {
    throw InputError(flags.scene_path, "robot",
                     "missing: the closed loop needs a robot (start, target, "
                     "ds); this scene is for `dsavoid render` only");
  }
  std::optional<Library> library = LoadLibrary(flags.library_dir);
  if (library) {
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
  cmd->add_option("--replay", flags->replay_dir,
                  "Replay the recorded PCD frames of DIR (sorted by name; "
                  "times from names like frame_20121214T142255.814212.pcd, "
                  "else the camera rate) instead of a scene; no ground truth")
      ->type_name("DIR");
  cmd->add_option("--robot", flags->robot_path,
                  "With --replay: drive this file's robot (a stream scene or "
                  "a YAML with `robot`, objects optional) on the replayed "
                  "world model")
      ->type_name("FILE");
  cmd->add_option("--rate", flags->rate,
                  "With --replay: frame rate (Hz) for names without "
                  "timestamps (default: the --robot file's camera rate, "
                  "else 30)")
      ->type_name("HZ");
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
  cmd->add_option("scene", flags->scene_path,
                  "Stream scene file (YAML); or --replay DIR")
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
