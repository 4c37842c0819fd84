#pragma once
/// @file
/// The closed loop of issue 10 (docs/stream.md, "The loop"): a simulated
/// depth camera watches a stream scene; every frame goes through
/// perception, tracking and the refit cache into the world model, while a
/// controller drives the robot point to its target at its own rate on the
/// newest obstacle set, and every control step is checked against the true
/// geometry.
///
/// Threads:
/// - perception (the caller's thread): for each frame k, render
///   (StreamSceneRenderer) -> fault injection and depth sanitising ->
///   DepthImageToCloud (organized, in C) -> RunPerception (the organized
///   path; envelope fits left to the cache) -> clusters in W (objects,
///   small clusters; supporting and other planes handed over as known
///   objects with their slab envelope) -> ObjectPipeline::Process, which
///   publishes the world model's obstacle set; then the observer;
/// - control (a second thread): StreamController::Step at robot.rate and
///   GroundTruth at every step (clearance = min signed distance to the true
///   meshes; penetration = clearance < 0).
///
/// Simulated time: frame k is exposed at t_k = k / camera.rate; its obstacle
/// set becomes visible to control at v_k = t_k + camera.latency (+ an
/// injected delay; never before v_(k-1)), i.e. from control step
/// ceil(v_k rate_c) on. Without `realtime`, the run goes as fast as the
/// machine allows and is deterministic: the control thread's driver (not
/// the control step) holds control time before a step that needs a frame
/// that is not yet published, and the perception thread publishes frame k
/// only once control has finished every step before v_k. Render and
/// perception of frame k overlap the control steps before v_k. With
/// `realtime`, control steps are paced to the wall clock (t = wall time
/// since the start), frame k is rendered at wall time t_k and published
/// when its processing is done plus the latency: v_k = t_k + latency +
/// measured perception wall time (not deterministic); a frame whose
/// processing starts after the next frame's exposure is late (counted) and
/// frames already past are skipped (counted as dropped).

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dsavoid/core/obstacle.h"
#include "dsavoid/core/types.h"
#include "dsavoid/io/point_cloud.h"
#include "dsavoid/io/recorded_frames.h"
#include "dsavoid/io/stream_scene.h"
#include "dsavoid/library/object_pipeline.h"
#include "dsavoid/perception/perception_config.h"
#include "dsavoid/sensor/depth_camera.h"
#include "dsavoid/stream/stream_controller.h"

namespace dsavoid {

/// A fault injected into one frame (for tests and robustness runs).
enum class FrameFault {
  kDrop,   ///< the frame is never delivered
  kBlank,  ///< every pixel has no depth
  kNan,    ///< half the pixels NaN, 1 % +-inf, negative or zero (garbage)
  kDelay,  ///< delivered `delay` s late
};

/// "drop", "blank", "nan", "delay".
const char* ToString(FrameFault fault);

/// One injected fault.
struct InjectedFault {
  int frame = 0;  ///< frame index, >= 0
  FrameFault fault = FrameFault::kDrop;
  double delay = 0.0;  ///< s, > 0 for kDelay
};

/// Options of RunStream, with their defaults.
struct StreamOptions {
  /// Pace to the wall clock (see the file comment); false: as fast as
  /// possible, deterministic.
  bool realtime = false;
  /// Run only the first `frames` camera frames (the run then lasts
  /// frames / camera.rate s); 0: the scene's whole duration.
  int frames = 0;
  /// Perception settings (configs/perception.yaml's defaults).
  PerceptionConfig perception;
  /// Tracking, inflation, the refit cache (an object enters the
  /// controller once its track is confirmed, after 3 frames).
  ObjectPipelineOptions objects;
  /// The control step.
  StreamControlOptions control;
  /// Recognition of known objects (e.g. the object library's); empty:
  /// nothing but the planes is recognised.
  RecognizeFunction recognize;
  /// Render threads (0: every core), as DepthRenderOptions::threads.
  int render_threads = 0;
  /// Keep the robot trajectory (every `trajectory_stride`-th control step,
  /// and the last) and the per-frame obstacle snapshots in the result.
  int trajectory_stride = 1;
  bool keep_snapshots = true;
  std::vector<InjectedFault> faults;

  /// True if usable; otherwise `why` (if non-null) names the bad field.
  bool IsValid(std::string* why) const;
};

/// Median and 99th percentile of a latency.
struct LatencyStats {
  double median = 0.0;
  double p99 = 0.0;
  double max = 0.0;
  int count = 0;
};

/// Per track: what it was and how often it was fitted.
struct StreamTrack {
  int id = -1;
  /// The recognised name, "table" / "plane<k>" for planes, "small" for a
  /// small cluster (its enclosing ellipsoid, never fitted), else "object".
  std::string label;
  bool recognised = false;  ///< a library object (not a plane)
  bool plane = false;
  int refits = 0;
  /// Largest safety factor eta over its axes and frames.
  double max_eta = 1.0;
  int frames = 0;  ///< frames it was observed in
  /// Why it was fitted: a new track, points outside the cached envelope,
  /// a changed extent.
  int fits_new = 0;
  int fits_not_covered = 0;
  int fits_extent_changed = 0;
  /// The last observation: frame time (s) and filtered position (W), and
  /// the true object nearest to that position then ("" if none).
  double last_time = 0.0;
  Vec<3> position_W = Vec<3>::Zero();
  std::string nearest_object;
};

/// One kept control step.
struct TrajectorySample {
  double t = 0.0;
  Vec<3> x = Vec<3>::Zero();
  Vec<3> xdot = Vec<3>::Zero();
  Vec<3> target = Vec<3>::Zero();
  /// Signed distance to the nearest true object (m; +inf if none).
  double clearance = 0.0;
  int nearest_object = -1;
  double gamma_min = 0.0;
  double world_age = 0.0;
  bool waiting = false;
  bool escaping = false;
};

/// The published obstacles after one frame.
struct ObstacleSnapshot {
  int frame = 0;
  double time = 0.0;     ///< exposure time t_k, s
  double visible = 0.0;  ///< v_k, s
  std::vector<Obstacle<3>> obstacles;
  std::vector<int> track_ids;
};

/// The true poses at one frame.
struct TruePoses {
  int frame = 0;
  double time = 0.0;
  /// Per scene object (scene order): present at t, and X_WO.
  std::vector<bool> present;
  std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>>
      X_WO;
};

/// Faults met, each counted (the loop keeps going).
struct StreamFaults {
  int dropped_frames = 0;  ///< never delivered (injected or skipped)
  int late_frames = 0;     ///< delivered after their due time
  int empty_frames = 0;    ///< no valid depth: the world is held, not fed
  int corrupt_frames = 0;  ///< held +-inf, negative or zero depths
  std::int64_t invalid_pixels = 0;  ///< those depths, set to no return
  int perception_failures = 0;      ///< RunPerception or Process threw
  /// Times the robot found itself inside an inflated envelope when a new
  /// obstacle set arrived (an object appearing inside the safety margin).
  int inside_margin = 0;
  std::int64_t inside_steps = 0;   ///< control steps inside one
  std::int64_t waiting_steps = 0;  ///< held still: no or stale world
  std::int64_t unguarded_steps = 0;
};

/// What the observer sees of one frame (perception thread).
struct StreamFrameView {
  int frame = 0;
  double time = 0.0;
  /// As delivered (after faults); null in a replay (RunReplay).
  const DepthImage* depth = nullptr;
  /// The frame's cloud in C (simulated: made from `depth`; replay: as
  /// read); empty (0 points) for a frame with no depth.
  const PointCloud* cloud = nullptr;
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  /// The obstacle set published after this frame.
  const std::vector<Obstacle<3>>* obstacles = nullptr;
  /// Frames of the run (delivered or not).
  int frames = 0;
  /// The robot's true clearance (m) at the newest control step and its
  /// time (s), as the control thread last reported them.
  double clearance = 0.0;
  double control_time = 0.0;
};

/// Called on the perception thread once per delivered frame.
using StreamObserver = std::function<void(const StreamFrameView& view)>;

/// Everything a run measured.
struct StreamResult {
  /// The scene file, or the replayed folder.
  std::string scene;
  /// A replay of recorded clouds (RunReplay).
  bool replay = false;
  /// False in a replay: no true geometry, so min_clearance_m is NaN, the
  /// trajectory's clearance NaN and penetrations not measured (0).
  bool ground_truth = true;
  /// False for a replay without a robot: no control thread, no control
  /// step (control_steps 0, trajectory empty, final_distance NaN).
  bool has_robot = true;
  double duration = 0.0;  ///< simulated, s
  int frames = 0;         ///< frames delivered and processed
  long control_steps = 0;
  bool reached = false;
  /// First time the target was reached (after it stopped moving), s; NaN
  /// if never.
  double time_to_target = 0.0;
  double final_distance = 0.0;  ///< |x - target| at the end, m
  double min_clearance_m = 0.0;
  std::int64_t penetrations = 0;  ///< control steps with clearance < 0
  /// (obstacle, control step) pairs violating the quasi-static assumption
  /// (library/quasi_static.h: ratio above max_ratio with an approach speed
  /// above 2 sigma of its track's velocity), and above max_ratio at all
  /// (raw: the tracks' velocity noise included).
  std::int64_t quasi_static_violations = 0;
  std::int64_t quasi_static_raw_violations = 0;
  int escapes = 0;
  /// Control steps whose target lay inside an inflated envelope (not
  /// reachable in the world model; the robot waits, no escape starts), and
  /// whether it did at the last step: a run that ends so did not stall,
  /// its target was unreachable.
  std::int64_t target_unreachable_steps = 0;
  bool target_unreachable = false;
  std::vector<StreamTrack> tracks;
  /// Wall times: render (ms), perception (ms: sanitise, cloud,
  /// RunPerception, clusters, Process), the control step (us: Step only).
  LatencyStats render_ms;
  /// Replay: reading each PCD file (ms; count 0 in a simulated run).
  LatencyStats load_ms;
  LatencyStats perception_ms;
  LatencyStats control_step_us;
  LatencyStats ground_truth_us;
  /// The perception's parts (wall ms): depth image to cloud, RunPerception
  /// (segmentation), ObjectPipeline::Process, and of that the fits.
  LatencyStats cloud_ms;
  LatencyStats segment_ms;
  LatencyStats process_ms;
  LatencyStats fit_ms;
  /// CPU time of the perception thread per part, s (render: the calling
  /// thread's share; the renderer's TBB workers are not counted).
  double render_cpu_s = 0.0;
  double load_cpu_s = 0.0;  ///< replay: reading the files
  double segment_cpu_s = 0.0;
  double process_cpu_s = 0.0;
  /// Envelope fits over the run.
  int fits = 0;
  /// Achieved wall rates: frames per second of perception-thread time
  /// (render, or in a replay the file reading, included), control steps per
  /// second of control-thread time.
  double perception_hz = 0.0;
  double control_hz = 0.0;
  double wall_s = 0.0;  ///< the whole run
  /// CPU time of each thread, s (the machine may be shared).
  double perception_cpu_s = 0.0;
  double control_cpu_s = 0.0;
  StreamFaults faults;
  std::vector<TrajectorySample> trajectory;
  std::vector<ObstacleSnapshot> snapshots;
  std::vector<TruePoses> true_poses;
  /// Object names of the scene (for true_poses).
  std::vector<std::string> object_names;
};

/// Runs the loop (see the file comment) until the scene's duration (or
/// options.frames frames) is over. Like RunReplay, it first calls
/// KeepFrameMemory() (frame_memory.h): glibc's mmap and trim thresholds
/// are raised for the whole process, once, unless the environment set
/// them.
/// @throws std::invalid_argument if the scene has no robot or the options
///   are invalid; DynamicsError for a bad robot DS. Faults inside the loop
///   are counted, not thrown.
StreamResult RunStream(const StreamScene& scene, const StreamOptions& options,
                       const StreamObserver& observer = {});

/// A recorded sequence to replay (RunReplay).
struct ReplayInput {
  /// The frames, in order (ListRecordedFrames): strictly increasing times
  /// >= 0, s. Each file is read when its turn comes.
  std::vector<RecordedFrame> frames;
  /// The folder (StreamResult::scene; messages).
  std::string source;
  /// The robot driven on the world model of the replayed frames (W = the
  /// clouds' frame C); none: perception, library and tracking only.
  std::optional<RobotSpec> robot;
  /// The camera rate, Hz, > 0: the run ends one period after the last
  /// frame is visible, t_last + latency + 1 / rate_hz (with options.frames,
  /// frame N - 1 is the last).
  double rate_hz = 30.0;
  /// Exposure to delivery, s, >= 0: frame k is visible to control at
  /// t_k + latency.
  double latency = 0.0;
};

/// Replays recorded clouds through the loop of RunStream: the same
/// perception (organized clouds take the organized segmentation path,
/// others the unorganized one; the sensor is each file's VIEWPOINT
/// origin), the same recognition (options.recognize), tracking, refit cache
/// and world model, and, if input.robot, the same control thread at
/// robot.rate on the latest world model, in the same simulated time (frame
/// k at input.frames[k].time_s). W is the clouds' frame. No ground truth:
/// StreamResult::ground_truth is false. Injected faults apply as in
/// RunStream (kDrop, kDelay; kBlank empties the cloud; kNan has no effect
/// on a cloud).
/// @throws std::invalid_argument if input has no frame, non-increasing or
///   non-finite times, a bad rate or latency, or the options are invalid;
///   CloudError naming the file if a frame cannot be read (the run stops
///   there: recorded data is input, not a sensor fault).
StreamResult RunReplay(const ReplayInput& input, const StreamOptions& options,
                       const StreamObserver& observer = {});

}  // namespace dsavoid
