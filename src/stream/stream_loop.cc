#include "dsavoid/stream/stream_loop.h"

#include <time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <utility>

#include "dsavoid/core/check.h"
#include "dsavoid/core/timer.h"
#include "dsavoid/io/pcd_reader.h"
#include "dsavoid/perception/envelope_fit.h"
#include "dsavoid/perception/organized_segmentation.h"
#include "dsavoid/perception/pipeline.h"
#include "dsavoid/sensor/depth_renderer.h"
#include "dsavoid/sensor/ground_truth.h"
#include "dsavoid/stream/frame_memory.h"

namespace dsavoid {

const char* ToString(FrameFault fault) {
  switch (fault) {
    case FrameFault::kDrop:
      return "drop";
    case FrameFault::kBlank:
      return "blank";
    case FrameFault::kNan:
      return "nan";
    case FrameFault::kDelay:
      return "delay";
  }
  return "?";
}

bool StreamOptions::IsValid(std::string* why) const {
  const auto fail = [why](const std::string& text) {
    if (why != nullptr) *why = text;
    return false;
  };
  if (frames < 0) return fail("frames: must be >= 0");
  if (render_threads < 0) return fail("render_threads: must be >= 0");
  if (trajectory_stride < 1) return fail("trajectory_stride: must be >= 1");
  std::string inner;
  if (!perception.IsValid(&inner)) return fail("perception." + inner);
  if (!objects.IsValid(&inner)) return fail("objects." + inner);
  if (!control.IsValid(&inner)) return fail("control." + inner);
  for (size_t i = 0; i < faults.size(); ++i) {
    const InjectedFault& f = faults[i];
    const std::string field = "faults[" + std::to_string(i) + "]";
    if (f.frame < 0) return fail(field + ".frame: must be >= 0");
    if (f.fault == FrameFault::kDelay &&
        !(std::isfinite(f.delay) && f.delay > 0.0)) {
      return fail(field + ".delay: must be finite and > 0");
    }
  }
  return true;
}

namespace {

using Clock = std::chrono::steady_clock;

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) +
         1e-9 * static_cast<double>(ts.tv_nsec);
}

LatencyStats Stats(std::vector<double> values) {
  LatencyStats stats;
  stats.count = static_cast<int>(values.size());
  if (values.empty()) return stats;
  std::sort(values.begin(), values.end());
  const auto at = [&](double q) {
    const size_t k = static_cast<size_t>(
        std::min<double>(static_cast<double>(values.size() - 1),
                         std::floor(q * static_cast<double>(values.size()))));
    return values[k];
  };
  stats.median = at(0.5);
  stats.p99 = at(0.99);
  stats.max = values.back();
  return stats;
}

// The schedule of one frame (see the file comment of stream_loop.h).
struct FrameSlot {
  int frame = 0;
  double time = 0.0;     // t_k
  double visible = 0.0;  // v_k
  long visible_step = 0;
  bool drop = false;
  bool blank = false;
  bool nan = false;
  bool late = false;
};

// Sets depths that are not a return (+-inf, <= 0) to NaN; returns how many.
std::int64_t SanitiseDepth(DepthImage* image) {
  std::int64_t invalid = 0;
  for (float& d : image->depth_m) {
    if (std::isnan(d)) continue;
    if (!std::isfinite(d) || d <= 0.0f) {
      d = std::numeric_limits<float>::quiet_NaN();
      ++invalid;
    }
  }
  return invalid;
}

// The kNan fault: half the pixels NaN, 1 % garbage (+inf, -inf, -1, 0),
// from a fixed-seed generator of the frame.
void CorruptDepth(int frame, DepthImage* image) {
  std::uint64_t state =
      0x9E3779B97F4A7C15ull * static_cast<std::uint64_t>(frame + 1);
  const auto next = [&state] {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return state;
  };
  const float garbage[] = {std::numeric_limits<float>::infinity(),
                           -std::numeric_limits<float>::infinity(), -1.0f,
                           0.0f};
  for (float& d : image->depth_m) {
    const std::uint64_t r = next() % 200;
    if (r < 2) {
      d = garbage[next() % 4];
    } else if (r < 100) {
      d = std::numeric_limits<float>::quiet_NaN();
    }
  }
}

// A regular grid of points on a plane's footprint (C): the stand-in
// cluster of a plane for tracking (centroid and extent of the footprint).
Eigen::Matrix3Xd FootprintGrid(const SupportingPlane& plane) {
  constexpr int kSide = 9;
  Eigen::Matrix3Xd points(3, kSide * kSide);
  int c = 0;
  for (int i = 0; i < kSide; ++i) {
    for (int j = 0; j < kSide; ++j) {
      const double u = (2.0 * i / (kSide - 1) - 1.0) * plane.half_extents.x();
      const double v = (2.0 * j / (kSide - 1) - 1.0) * plane.half_extents.y();
      points.col(c++) =
          plane.origin_C + plane.R_CP * Eigen::Vector3d(u, v, 0.0);
    }
  }
  return points;
}

Obstacle<3> PlaneObstacleW(const PerceivedPlane& plane,
                           const Eigen::Isometry3d& X_WC,
                           const std::string& name) {
  Obstacle<3> obstacle = ConvertObstacle<3>(plane.envelope.ToObstacle(name));
  const Vec<3> center_W = X_WC * plane.envelope.center_C;
  const Mat<3> R_WO = X_WC.linear() * plane.envelope.R_CO;
  obstacle.SetPose(center_W, R_WO);
  return obstacle;
}

// What the perception thread shares with the control thread.
struct Shared {
  std::mutex mutex;
  std::condition_variable cv;
  std::atomic<long> steps_done{0};
  std::atomic<int> frames_done{0};
  std::atomic<long> perception_wants{std::numeric_limits<long>::max()};
  std::atomic<int> control_wants{std::numeric_limits<int>::max()};
  std::atomic<bool> abort{false};
  // The latest control step's state, for the observer.
  std::atomic<double> clearance{std::numeric_limits<double>::infinity()};
  std::atomic<double> control_time{0.0};
};

void Notify(Shared* shared) {
  { std::lock_guard<std::mutex> lock(shared->mutex); }
  shared->cv.notify_all();
}

}  // namespace

namespace {

// Where the frames come from: a simulated camera (renderer, scene, ground
// truth) or a folder of recorded clouds (no truth, an optional robot).
struct LoopSource {
  std::string name;
  const RobotSpec* robot = nullptr;         // null: no control thread
  const StreamScene* scene = nullptr;       // simulated: true poses
  const GroundTruth* truth = nullptr;       // null: no clearance
  StreamSceneRenderer* renderer = nullptr;  // simulated
  const std::vector<RecordedFrame>* recorded = nullptr;    // replay
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();  // simulated
  const DepthCamera* camera = nullptr;                     // simulated
  std::vector<double> frame_times;                         // t_k of every frame
  double duration = 0.0;  // the run, s (before --frames)
  double camera_rate = 30.0;
  double latency = 0.0;
};

StreamResult RunLoop(const LoopSource& source, const StreamOptions& options,
                     const StreamObserver& observer);

}  // namespace

StreamResult RunStream(const StreamScene& scene, const StreamOptions& options,
                       const StreamObserver& observer) {
  if (!scene.robot) {
    throw std::invalid_argument(scene.source_path +
                                ": robot: the closed loop needs a robot "
                                "(this scene is for `dsavoid render` only)");
  }
  std::string why;
  if (!options.IsValid(&why)) {
    throw std::invalid_argument("StreamOptions: " + why);
  }
  DepthRenderOptions render_options;
  render_options.threads = options.render_threads;
  StreamSceneRenderer renderer(scene, render_options);
  const GroundTruth truth(scene);
  LoopSource source;
  source.name = scene.source_path;
  source.robot = &*scene.robot;
  source.scene = &scene;
  source.truth = &truth;
  source.renderer = &renderer;
  source.camera = &renderer.camera();
  source.X_WC = renderer.camera().X_WC;
  for (int k = 0; k < renderer.FrameCount(); ++k) {
    source.frame_times.push_back(renderer.FrameTime(k));
  }
  source.duration = scene.duration;
  source.camera_rate = scene.camera.rate;
  source.latency = scene.camera.latency;
  return RunLoop(source, options, observer);
}

StreamResult RunReplay(const ReplayInput& input, const StreamOptions& options,
                       const StreamObserver& observer) {
  DSAVOID_THROW_UNLESS(!input.frames.empty(), input.source);
  DSAVOID_THROW_UNLESS(std::isfinite(input.rate_hz) && input.rate_hz > 0.0,
                       input.rate_hz);
  DSAVOID_THROW_UNLESS(std::isfinite(input.latency) && input.latency >= 0.0,
                       input.latency);
  std::string why;
  if (!options.IsValid(&why)) {
    throw std::invalid_argument("StreamOptions: " + why);
  }
  LoopSource source;
  source.name = input.source;
  source.robot = input.robot ? &*input.robot : nullptr;
  source.recorded = &input.frames;
  double previous = -std::numeric_limits<double>::infinity();
  for (const RecordedFrame& frame : input.frames) {
    DSAVOID_THROW_UNLESS(std::isfinite(frame.time_s) && frame.time_s >= 0.0 &&
                             frame.time_s > previous,
                         frame.path, frame.time_s);
    previous = frame.time_s;
    source.frame_times.push_back(frame.time_s);
  }
  // Every frame is seen: the run ends one period after the last is visible.
  source.duration =
      source.frame_times.back() + input.latency + 1.0 / input.rate_hz;
  source.camera_rate = input.rate_hz;
  source.latency = input.latency;
  return RunLoop(source, options, observer);
}

namespace {

StreamResult RunLoop(const LoopSource& source, const StreamOptions& options,
                     const StreamObserver& observer) {
  // Each frame frees and reallocates the same large buffers (image, cloud,
  // grids): keep their pages in the heap (frame_memory.h).
  KeepFrameMemory();
  StreamResult result;
  result.scene = source.name;
  result.replay = source.recorded != nullptr;
  result.ground_truth = source.truth != nullptr;
  result.has_robot = source.robot != nullptr;
  if (source.scene != nullptr) {
    for (const StreamObject& object : source.scene->objects) {
      result.object_names.push_back(object.name);
    }
  }
  const Eigen::Isometry3d X_WC = source.X_WC;

  // Schedule: the run's length, control steps, frames and their faults.
  const double camera_rate = source.camera_rate;
  // Without a robot the schedule's clock only orders the frames: 1 us.
  const double control_rate =
      source.robot != nullptr ? source.robot->rate : 1e6;
  int num_frames = static_cast<int>(source.frame_times.size());
  double duration = source.duration;
  if (options.frames > 0 && options.frames < num_frames) {
    num_frames = options.frames;
    duration = std::min(duration, source.recorded != nullptr
                                      ? source.frame_times[num_frames - 1] +
                                            source.latency + 1.0 / camera_rate
                                      : options.frames / camera_rate);
  } else if (options.frames > 0 && source.recorded == nullptr) {
    duration = std::min(duration, options.frames / camera_rate);
  }
  result.duration = duration;
  const long num_steps =
      source.robot == nullptr
          ? 0
          : std::max<long>(1, static_cast<long>(
                                  std::floor(duration * control_rate + 1e-9)));
  const long schedule_steps = std::max<long>(
      1, static_cast<long>(std::floor(duration * control_rate + 1e-9)));
  std::vector<FrameSlot> slots;
  {
    double previous_visible = -std::numeric_limits<double>::infinity();
    for (int k = 0; k < num_frames; ++k) {
      FrameSlot slot;
      slot.frame = k;
      slot.time = source.frame_times[k];
      slot.visible = slot.time + source.latency;
      for (const InjectedFault& f : options.faults) {
        if (f.frame != k) continue;
        switch (f.fault) {
          case FrameFault::kDrop:
            slot.drop = true;
            break;
          case FrameFault::kBlank:
            slot.blank = true;
            break;
          case FrameFault::kNan:
            slot.nan = true;
            break;
          case FrameFault::kDelay:
            slot.visible += f.delay;
            slot.late = true;
            break;
        }
      }
      slot.visible = std::max(slot.visible, previous_visible);
      previous_visible = slot.visible;
      slot.visible_step =
          static_cast<long>(std::ceil(slot.visible * control_rate - 1e-9));
      // A frame visible only after the run's end is not rendered.
      if (slot.visible_step >= schedule_steps) break;
      slots.push_back(slot);
    }
  }

  // Perception side: segmentation with the fits left to the refit cache,
  // the frame's planes recognised as
  // known objects, other clusters offered to options.recognize, then fitted
  // with the single-view completion down to the frame's plane (in W).
  PerceptionConfig segment_only = options.perception;
  segment_only.fit.envelopes = false;
  EnvelopeOptions fit_options = options.perception.fit.envelope;
  std::optional<Eigen::Vector4d> support_plane_W;
  std::vector<std::pair<const Cluster*, RecognisedObject>> frame_planes;
  std::map<const Cluster*, std::string> plane_names;
  FitFunction fit = [&](const Cluster& cluster) -> std::optional<Obstacle<3>> {
    EnvelopeOptions o = fit_options;
    if (o.partial_view.enabled) {
      o.partial_view.viewpoint_C = cluster.sensor_W;
      if (support_plane_W) {
        o.partial_view.support_plane_C = *support_plane_W;
      } else {
        o.partial_view.extend_to_support_plane = false;
      }
    }
    return FitEnvelope(EnvelopeFitPoints(cluster.points_W), o).MakeObstacle();
  };
  RecognizeFunction recognize =
      [&](const Cluster& cluster) -> std::optional<RecognisedObject> {
    for (const auto& [address, object] : frame_planes) {
      if (address == &cluster) return object;
    }
    if (options.recognize) return options.recognize(cluster);
    return std::nullopt;
  };
  ObjectPipeline pipeline(options.objects, fit, recognize);
  std::optional<StreamController> controller;
  if (source.robot != nullptr) {
    controller.emplace(*source.robot, options.control, &pipeline.world());
  }

  Shared shared;
  const Clock::time_point start = Clock::now();
  const auto wall_s = [&start] {
    return std::chrono::duration<double>(Clock::now() - start).count();
  };
  const auto sleep_until_s = [&start](double t) {
    std::this_thread::sleep_until(start +
                                  std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double>(t)));
  };

  // ---- Control thread.
  std::vector<double> step_us;
  std::vector<double> truth_us;
  // Sized before the run: the control thread appends without allocating
  // (every step, the final state, the kept trajectory).
  step_us.reserve(num_steps);
  truth_us.reserve(num_steps + 1);
  result.trajectory.reserve(num_steps / options.trajectory_stride + 2);
  std::exception_ptr control_error;
  double target_settled = 0.0;
  if (source.robot != nullptr && !source.robot->target_waypoints.empty()) {
    target_settled = source.robot->target_waypoints.back().t;
  }
  result.min_clearance_m = std::numeric_limits<double>::quiet_NaN();
  result.time_to_target = std::numeric_limits<double>::quiet_NaN();
  result.final_distance = std::numeric_limits<double>::quiet_NaN();
  const auto control_loop = [&] {
    try {
      const double cpu0 = ThreadCpuSeconds();
      size_t next_slot = 0;
      double min_clearance = std::numeric_limits<double>::infinity();
      bool was_inside = false;
      const auto check_truth = [&](const Vec<3>& x, double t,
                                   TrajectorySample* sample) {
        if (source.truth == nullptr) {
          // Replay: no true geometry, no clearance.
          sample->clearance = std::numeric_limits<double>::quiet_NaN();
          sample->nearest_object = -1;
          shared.control_time.store(t);
          return;
        }
        const Timer timer;
        const ObjectDistance nearest = source.truth->Nearest(x, t);
        truth_us.push_back(1e3 * timer.ElapsedMs());
        sample->clearance = nearest.distance;
        sample->nearest_object = nearest.object;
        min_clearance = std::min(min_clearance, nearest.distance);
        shared.clearance.store(nearest.distance);
        shared.control_time.store(t);
        if (nearest.distance < 0.0) ++result.penetrations;
      };
      for (long i = 0; i < num_steps; ++i) {
        if (shared.abort.load()) break;
        // The driver holds control time until the frames due are published.
        if (options.realtime) {
          sleep_until_s(static_cast<double>(i) / control_rate);
        } else {
          while (next_slot < slots.size() &&
                 slots[next_slot].visible_step <= i) {
            const int needed = static_cast<int>(next_slot) + 1;
            if (shared.frames_done.load() < needed) {
              shared.control_wants.store(needed);
              std::unique_lock<std::mutex> lock(shared.mutex);
              while (shared.frames_done.load() < needed &&
                     !shared.abort.load()) {
                shared.cv.wait_for(lock, std::chrono::milliseconds(50));
              }
            }
            ++next_slot;
          }
        }
        const Timer timer;
        const StreamControlStep& step = controller->Step();
        step_us.push_back(1e3 * timer.ElapsedMs());
        shared.steps_done.store(i + 1);
        if (shared.perception_wants.load() <= i + 1) Notify(&shared);

        TrajectorySample sample;
        sample.t = step.t;
        sample.x = step.x;
        sample.xdot = step.xdot;
        sample.target = step.target;
        sample.gamma_min = step.gamma_min;
        sample.world_age = step.world_age;
        sample.waiting = step.waiting;
        sample.escaping = step.escaping;
        check_truth(step.x, step.t, &sample);
        if (step.waiting) ++result.faults.waiting_steps;
        if (step.target_inside) ++result.target_unreachable_steps;
        result.target_unreachable = step.target_inside;
        if (step.inside) ++result.faults.inside_steps;
        if (step.inside && !was_inside && step.new_world) {
          ++result.faults.inside_margin;
        }
        was_inside = step.inside;
        result.quasi_static_violations += step.quasi_static_violations;
        result.quasi_static_raw_violations += step.quasi_static_raw_violations;
        const double distance = (step.x - step.target).norm();
        if (step.t >= target_settled - 1e-12 &&
            distance < options.control.tolerance && !result.reached) {
          result.reached = true;
          result.time_to_target = step.t;
        }
        if (i % options.trajectory_stride == 0) {
          result.trajectory.push_back(sample);
        }
      }
      // The final state.
      TrajectorySample last;
      last.t = controller->t();
      last.x = controller->x();
      last.target = RobotTarget(*source.robot, last.t);
      last.gamma_min = pipeline.world().Query(last.x).gamma_min;
      check_truth(last.x, last.t, &last);
      result.trajectory.push_back(last);
      result.final_distance = (last.x - last.target).norm();
      if (!result.reached && last.t >= target_settled &&
          result.final_distance < options.control.tolerance) {
        result.reached = true;
        result.time_to_target = last.t;
      }
      if (source.truth != nullptr) result.min_clearance_m = min_clearance;
      result.control_steps = controller->steps();
      result.escapes = controller->escapes();
      result.faults.unguarded_steps = controller->unguarded_steps();
      result.control_cpu_s = ThreadCpuSeconds() - cpu0;
    } catch (...) {
      control_error = std::current_exception();
    }
    shared.abort.store(true);
    shared.steps_done.store(std::numeric_limits<long>::max());
    Notify(&shared);
  };
  // Without a robot, no control thread: frames are published as soon as
  // they are processed.
  if (source.robot == nullptr) {
    shared.steps_done.store(std::numeric_limits<long>::max());
  }
  std::thread control_thread;
  if (source.robot != nullptr) control_thread = std::thread(control_loop);

  // ---- Perception thread (this one).
  const double cpu0 = ThreadCpuSeconds();
  std::vector<double> render_ms;
  std::vector<double> perception_ms;
  std::vector<double> cloud_ms;
  std::vector<double> segment_ms;
  std::vector<double> process_ms;
  std::vector<double> fit_ms;
  std::map<int, StreamTrack> tracks;
  std::vector<double> load_ms;
  DepthImage image;
  PointCloud cloud;
  std::exception_ptr source_error;
  std::vector<Obstacle<3>> published;
  std::vector<int> published_ids;
  for (size_t s = 0; s < slots.size(); ++s) {
    FrameSlot& slot = slots[s];
    if (shared.abort.load() && !options.realtime) break;
    const auto finish = [&] {
      shared.frames_done.store(static_cast<int>(s) + 1);
      if (shared.control_wants.load() <= static_cast<int>(s) + 1) {
        Notify(&shared);
      }
    };
    if (options.realtime) {
      sleep_until_s(slot.time);
      // Behind by a whole frame (or past the end): this one is skipped.
      if (wall_s() > duration ||
          (s + 1 < slots.size() && wall_s() > slots[s + 1].time)) {
        ++result.faults.dropped_frames;
        finish();
        continue;
      }
    }
    if (slot.drop) {
      ++result.faults.dropped_frames;
      finish();
      continue;
    }
    // Truth at the exposure.
    if (source.scene != nullptr) {
      TruePoses poses;
      poses.frame = slot.frame;
      poses.time = slot.time;
      for (const StreamObject& object : source.scene->objects) {
        poses.present.push_back(IsPresent(object, slot.time));
        poses.X_WO.push_back(ObjectPose(object, slot.time));
      }
      result.true_poses.push_back(std::move(poses));
    }

    bool empty = false;
    Vec<3> sensor_C = Vec<3>::Zero();
    std::optional<Timer> perception_timer;
    if (source.renderer != nullptr) {
      {
        const Timer timer;
        const double cpu = ThreadCpuSeconds();
        source.renderer->RenderFrame(slot.frame, &image);
        render_ms.push_back(timer.ElapsedMs());
        result.render_cpu_s += ThreadCpuSeconds() - cpu;
      }
      perception_timer.emplace();
      if (slot.blank) {
        std::fill(image.depth_m.begin(), image.depth_m.end(),
                  std::numeric_limits<float>::quiet_NaN());
      }
      if (slot.nan) CorruptDepth(slot.frame, &image);
      const std::int64_t invalid = SanitiseDepth(&image);
      if (invalid > 0) {
        ++result.faults.corrupt_frames;
        result.faults.invalid_pixels += invalid;
      }
      empty = image.ValidCount() == 0;
    } else {
      // Replay: the recorded cloud (in C, sensor at its VIEWPOINT; W = C).
      // A file that cannot be read ends the run (after the control thread
      // stopped) with the reader's error naming it.
      const RecordedFrame& recorded = (*source.recorded)[slot.frame];
      try {
        const Timer timer;
        const double cpu = ThreadCpuSeconds();
        cloud = ReadPcd(recorded.path);
        load_ms.push_back(timer.ElapsedMs());
        result.load_cpu_s += ThreadCpuSeconds() - cpu;
      } catch (...) {
        source_error = std::current_exception();
        shared.abort.store(true);
        break;
      }
      perception_timer.emplace();
      sensor_C = cloud.viewpoint_origin;
      empty = slot.blank || cloud.points.cols() == 0;
    }
    std::vector<Cluster> clusters;
    bool failed = false;
    if (!empty) {
      try {
        if (source.renderer != nullptr) {
          const Timer cloud_timer;
          cloud = DepthImageToCloud(image, source.camera->intrinsics);
          cloud_ms.push_back(cloud_timer.ElapsedMs());
        }
        const Timer segment_timer;
        const double cpu = ThreadCpuSeconds();
        const PerceptionResult perceived = RunPerception(cloud, segment_only);
        segment_ms.push_back(segment_timer.ElapsedMs());
        result.segment_cpu_s += ThreadCpuSeconds() - cpu;
        if (perceived.status != PerceptionStatus::kOk) {
          failed = true;
        } else {
          clusters = ObjectPipeline::ClustersOf(perceived, X_WC, sensor_C);
          // Known envelopes: planes (clusters of their footprint) and the
          // small clusters (their enclosing ellipsoid), recognised as
          // themselves instead of fitted.
          std::vector<std::pair<int, RecognisedObject>> known;
          const auto add_known = [&](Cluster cluster, Obstacle<3> envelope_W,
                                     const std::string& name,
                                     bool margin_included) {
            RecognisedObject object{name,         std::move(envelope_W),
                                    std::nullopt, std::nullopt,
                                    1.0,          margin_included};
            known.emplace_back(static_cast<int>(clusters.size()),
                               std::move(object));
            clusters.push_back(std::move(cluster));
          };
          for (const SmallCluster& small : perceived.small_clusters) {
            if (small.noise || !small.obstacle || small.points_C.cols() == 0) {
              continue;
            }
            Cluster cluster;
            cluster.points_W = X_WC * small.points_C;
            cluster.sensor_W = X_WC * sensor_C;
            Obstacle<3> envelope = ConvertObstacle<3>(*small.obstacle);
            envelope.SetPose(X_WC * envelope.center(),
                             X_WC.linear() * envelope.rotation());
            add_known(std::move(cluster), std::move(envelope), "small", false);
          }
          const auto add_plane = [&](const PerceivedPlane& plane,
                                     const std::string& name) {
            Cluster cluster;
            cluster.points_W = X_WC * FootprintGrid(plane.plane);
            cluster.sensor_W = X_WC * sensor_C;
            // Margin included: the slab already reaches plane.envelope's
            // margin beyond the inliers, and the footprint grid is no
            // measurement whose residual should inflate it (eta = 1).
            add_known(std::move(cluster), PlaneObstacleW(plane, X_WC, name),
                      name, true);
          };
          support_plane_W.reset();
          if (perceived.plane) {
            add_plane(*perceived.plane, "table");
            const SupportingPlane& p = perceived.plane->plane;
            const Vec<3> n_W = X_WC.linear() * p.normal_C;
            Eigen::Vector4d plane_W;
            plane_W << n_W, p.offset - n_W.dot(X_WC.translation());
            support_plane_W = plane_W;
          }
          for (size_t k = 0; k < perceived.other_planes.size(); ++k) {
            add_plane(perceived.other_planes[k],
                      "plane" + std::to_string(k + 1));
          }
          frame_planes.clear();
          plane_names.clear();
          for (auto& [index, object] : known) {
            plane_names[&clusters[index]] = object.name;
            frame_planes.emplace_back(&clusters[index], std::move(object));
          }
        }
      } catch (const std::exception&) {
        failed = true;
      }
    } else {
      ++result.faults.empty_frames;
    }
    double compute_ms = perception_timer->ElapsedMs();

    // Deterministic: publish only once control has done every step before
    // v_k.
    // With realtime: once the processing is done, after the latency (and
    // any injected delay).
    if (!options.realtime) {
      shared.perception_wants.store(slot.visible_step);
      std::unique_lock<std::mutex> lock(shared.mutex);
      while (shared.steps_done.load() < slot.visible_step) {
        shared.cv.wait_for(lock, std::chrono::milliseconds(50));
      }
    } else {
      const double delay = slot.visible - slot.time;  // latency + injected
      const double ready = wall_s();
      sleep_until_s(ready + delay);
      if (ready + delay > slot.visible + 1.0 / camera_rate) slot.late = true;
    }
    const Timer process_timer;
    if (!empty && !failed) {
      try {
        const double cpu = ThreadCpuSeconds();
        const ObjectFrame frame = pipeline.Process(clusters, slot.time);
        result.process_cpu_s += ThreadCpuSeconds() - cpu;
        process_ms.push_back(frame.total_ms);
        fit_ms.push_back(frame.fit_ms);
        result.fits += frame.num_fitted + frame.num_default;
        published = frame.world.published;
        published_ids.clear();
        for (const WorldObstacle& o : frame.world.obstacles) {
          published_ids.push_back(o.id);
        }
        for (size_t j = 0; j < frame.clusters.size(); ++j) {
          const ClusterOutcome& out = frame.clusters[j];
          StreamTrack& track = tracks[out.track_id];
          track.id = out.track_id;
          const auto plane = plane_names.find(&clusters[j]);
          if (plane != plane_names.end()) {
            track.plane = plane->second != "small";
            track.label = plane->second;
          } else if (!out.recognised_name.empty()) {
            track.recognised = true;
            track.label = out.recognised_name;
          } else if (track.label.empty()) {
            track.label = "object";
          }
          track.refits = out.refits;
          ++track.frames;
          track.last_time = slot.time;
          track.position_W = clusters[j].points_W.rowwise().mean();
          switch (out.reason) {
            case RefitReason::kNewTrack:
              ++track.fits_new;
              break;
            case RefitReason::kNotCovered:
              ++track.fits_not_covered;
              break;
            case RefitReason::kExtentChanged:
              ++track.fits_extent_changed;
              break;
            case RefitReason::kNone:
              break;
          }
        }
        for (const WorldObstacle& o : frame.world.obstacles) {
          auto it = tracks.find(o.id);
          if (it == tracks.end()) continue;
          it->second.max_eta = std::max(it->second.max_eta,
                                        o.inflation.safety_factor.maxCoeff());
        }
      } catch (const std::exception&) {
        failed = true;
      }
    }
    if (failed) ++result.faults.perception_failures;
    frame_planes.clear();
    compute_ms += process_timer.ElapsedMs();
    if (slot.late) ++result.faults.late_frames;
    perception_ms.push_back(compute_ms);
    ++result.frames;
    if (options.keep_snapshots) {
      ObstacleSnapshot snapshot;
      snapshot.frame = slot.frame;
      snapshot.time = slot.time;
      snapshot.visible = slot.visible;
      snapshot.obstacles = published;
      snapshot.track_ids = published_ids;
      result.snapshots.push_back(std::move(snapshot));
    }
    finish();
    if (observer) {
      StreamFrameView view;
      view.frame = slot.frame;
      view.time = slot.time;
      view.depth = source.renderer != nullptr ? &image : nullptr;
      view.cloud = &cloud;
      view.X_WC = X_WC;
      view.obstacles = &published;
      view.clearance = shared.clearance.load();
      view.control_time = shared.control_time.load();
      view.frames = static_cast<int>(slots.size());
      observer(view);
    }
  }
  // Frames never reached (an abort) still release the control thread.
  shared.frames_done.store(std::numeric_limits<int>::max());
  Notify(&shared);
  result.perception_cpu_s = ThreadCpuSeconds() - cpu0;
  if (control_thread.joinable()) control_thread.join();
  if (source_error) std::rethrow_exception(source_error);
  if (control_error) std::rethrow_exception(control_error);
  result.wall_s = wall_s();

  for (auto& [id, track] : tracks) {
    if (source.truth != nullptr) {
      const ObjectDistance nearest =
          source.truth->Nearest(track.position_W, track.last_time);
      if (nearest.object >= 0) {
        track.nearest_object = source.scene->objects[nearest.object].name;
      }
    }
    result.tracks.push_back(track);
  }
  result.render_ms = Stats(render_ms);
  result.load_ms = Stats(load_ms);
  result.perception_ms = Stats(perception_ms);
  result.control_step_us = Stats(step_us);
  result.ground_truth_us = Stats(truth_us);
  result.cloud_ms = Stats(cloud_ms);
  result.segment_ms = Stats(segment_ms);
  result.process_ms = Stats(process_ms);
  result.fit_ms = Stats(fit_ms);
  double render_total = 0.0;
  for (double v : render_ms) render_total += v;
  for (double v : load_ms) render_total += v;
  double perception_total = 0.0;
  for (double v : perception_ms) perception_total += v;
  if (render_total + perception_total > 0.0) {
    result.perception_hz = 1e3 * static_cast<double>(perception_ms.size()) /
                           (render_total + perception_total);
  }
  double control_total = 0.0;
  for (double v : step_us) control_total += v;
  for (double v : truth_us) control_total += v;
  if (control_total > 0.0) {
    result.control_hz =
        1e6 * static_cast<double>(step_us.size()) / control_total;
  }
  return result;
}

}  // namespace

}  // namespace dsavoid
