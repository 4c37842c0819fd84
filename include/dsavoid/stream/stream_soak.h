#pragma once
/// @file
/// The closed loop at scale (issue 13): RunStream (the loop of `dsavoid
/// stream`) on random stream scenes, every control step checked against the
/// true geometry. What `dsavoid soak --stream` runs; docs/reliability.md has
/// the figures.
///
/// Scene k is a pure function of (seed, k): a table and 1-6 objects (box,
/// cylinder, sphere, mug, lamp) at random poses, each static, moving at a
/// constant velocity, along waypoints, or appearing (and maybe
/// disappearing) during the run; a small Kinect-like camera (80 x 60 pixels
/// at 30 Hz, the 640 x 480 field of view) at a random pose with Kinect
/// noise, random dropout and flying pixels; a random robot start and
/// target 0.14-0.35 m above the table; and up to two injected frame faults
/// (drop, blank, garbage, delay). Shards (scene k in shard k mod N) add up to
/// the single run. StreamSoakSceneYaml gives scene k as a stream scene file, so
/// that `dsavoid stream` can replay it with every output.
///
/// What makes a scene fair (checked when it is drawn, objects that break it
/// are drawn again): the objects' bounding spheres stay 5 cm away from the
/// robot's start and target and from each other at all times; an object
/// that appears during the run does so at least 15 cm from the segment
/// start-target (the loop needs three frames, 0.1 s, to confirm a track);
/// objects move at most 0.15 m/s (the robot's speed limit is 0.5 m/s).

#include <cstdint>
#include <string>
#include <vector>

#include "dsavoid/io/stream_scene.h"
#include "dsavoid/stream/stream_loop.h"

namespace dsavoid {

/// Which scenes to run.
struct StreamSoakOptions {
  /// Scenes [0, scenes).
  std::int64_t scenes = 1000;
  std::uint64_t seed = 1;
  /// Simulated time per scene, s, in (0, 60].
  double duration = 2.0;
  int shard_index = 0;
  int shard_count = 1;
  /// Scenes run at once at most (each RunStream uses two threads); 0 =
  /// one per core. Counts do not depend on it.
  int max_threads = 1;

  /// Empty if valid, else `StreamSoakOptions: <field>: <problem>`.
  std::string Validate() const;
};

/// One scene that broke a property.
struct StreamSoakFailure {
  std::int64_t scene = 0;
  /// penetration | non_finite | exception.
  std::string kind;
  /// What the scene was, and what went wrong.
  std::string detail;
};

/// Counts of a stream soak (sums, except min_* and max_*; `Add` merges).
struct StreamSoakCounts {
  std::int64_t scenes = 0;
  /// Objects by kind (the table not counted) and motion.
  std::int64_t objects = 0;
  std::int64_t boxes = 0;
  std::int64_t cylinders = 0;
  std::int64_t spheres = 0;
  std::int64_t mugs = 0;
  std::int64_t lamps = 0;
  std::int64_t static_objects = 0;
  std::int64_t velocity_objects = 0;
  std::int64_t waypoint_objects = 0;
  std::int64_t appearing_objects = 0;
  std::int64_t disappearing_objects = 0;
  /// Objects drawn again for breaking a fairness rule, and left out after
  /// 50 draws.
  std::int64_t redrawn_objects = 0;
  std::int64_t dropped_objects = 0;
  /// Frames delivered, control steps run.
  std::int64_t frames = 0;
  std::int64_t control_steps = 0;
  /// Control steps with a true clearance < 0 (must be 0), the scenes they
  /// are in, and the smallest true clearance of any step, m.
  std::int64_t penetrations = 0;
  std::int64_t penetrating_scenes = 0;
  double min_clearance_m = 1e300;
  /// How the runs ended: reached the target; the target inside an inflated
  /// envelope at the end (unreachable, the robot waiting outside); neither
  /// (still on the way, held in a local minimum or waiting at the end).
  std::int64_t reached = 0;
  std::int64_t target_unreachable = 0;
  std::int64_t not_reached = 0;
  /// Scenes whose robot waited at some step (no or stale world).
  std::int64_t scenes_waited = 0;
  /// Faults injected (frames dropped, blank, garbage, delayed).
  std::int64_t injected_drop = 0;
  std::int64_t injected_blank = 0;
  std::int64_t injected_nan = 0;
  std::int64_t injected_delay = 0;
  /// The loop's fault counters (StreamFaults), summed.
  std::int64_t dropped_frames = 0;
  std::int64_t late_frames = 0;
  std::int64_t empty_frames = 0;
  std::int64_t corrupt_frames = 0;
  std::int64_t invalid_pixels = 0;
  std::int64_t perception_failures = 0;
  std::int64_t inside_margin = 0;
  std::int64_t inside_steps = 0;
  std::int64_t waiting_steps = 0;
  std::int64_t unguarded_steps = 0;
  std::int64_t target_unreachable_steps = 0;
  std::int64_t quasi_static_violations = 0;
  std::int64_t quasi_static_raw_violations = 0;
  std::int64_t escapes = 0;
  std::int64_t fits = 0;
  /// Scenes with a non-finite state, clearance or distance, and with an
  /// exception (must be 0).
  std::int64_t non_finite = 0;
  std::int64_t exceptions = 0;
  /// CPU seconds of the loops' perception and control threads.
  double cpu_seconds = 0.0;
  /// The largest of one scene.
  double max_scene_cpu_seconds = 0.0;
  std::vector<StreamSoakFailure> failures;
  std::int64_t failure_count = 0;

  static constexpr int kMaxFailures = 50;

  void Add(const StreamSoakCounts& other);
  bool ok() const { return failure_count == 0; }
};

/// Scene k as the text of a stream scene file (ParseStreamScene reads it),
/// with its injected faults in a comment, and the faults themselves.
/// @throws std::invalid_argument if options.Validate() is not empty or
///   k < 0.
std::string StreamSoakSceneYaml(std::int64_t k,
                                const StreamSoakOptions& options,
                                std::vector<InjectedFault>* faults = nullptr);

/// Runs every scene of this shard.
/// @throws std::invalid_argument if options.Validate() is not empty.
StreamSoakCounts RunStreamSoak(const StreamSoakOptions& options);

/// Runs scene `k` alone, whatever the shard.
/// @throws std::invalid_argument as RunStreamSoak, or if k < 0.
StreamSoakCounts RunStreamSoakScene(std::int64_t k,
                                    const StreamSoakOptions& options);

}  // namespace dsavoid
