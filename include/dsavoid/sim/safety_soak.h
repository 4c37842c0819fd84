#pragma once
/// @file
/// Randomized safety at scale (issue 13): trajectories of the modulated DS
/// (Eq. 27 with Algorithm 1) through random scenes of disjoint convex
/// obstacles in 2-D, 3-D and 7-D, each checked against the true geometry.
/// What `dsavoid soak` and scripts/soak.sh run; docs/reliability.md has
/// the figures.
///
/// Every scene is a pure function of (seed, scene index): a run of scenes
/// [0, n) gives the same counts whatever the thread count and however it is
/// split into shards (scene k belongs to shard k mod N), so shards add up
/// to the single run.

#include <cstdint>
#include <string>
#include <vector>

namespace dsavoid {

/// Which scenes to run and how.
struct SoakOptions {
  /// Scenes [0, scenes); each has `starts_per_scene` trajectories.
  std::int64_t scenes = 1000;
  /// Trajectories per scene, 1..1000.
  int starts_per_scene = 10;
  /// Seed of every scene (with its index).
  std::uint64_t seed = 1;
  /// This run does the scenes k with k mod shard_count == shard_index.
  int shard_index = 0;
  int shard_count = 1;
  /// Threads at most (TBB); 0 = every core. Counts do not depend on it.
  int max_threads = 0;
  /// Simulated time per trajectory, s (finite, > 0).
  double duration = 60.0;

  /// Empty if valid, else `SoakOptions: <field>: <problem>`.
  std::string Validate() const;
};

/// One trajectory that broke a property, enough to re-run it alone
/// (`dsavoid soak --scene K`).
struct SoakFailure {
  std::int64_t scene = 0;
  int start = 0;
  int dimension = 0;
  /// penetration | chord_cut | margin | not_reached | running |
  /// non_finite.
  std::string kind;
  /// TrajectoryStatusName of the run, its stall reason, final distance to
  /// the target and the smallest true Gamma seen.
  std::string status;
  std::string stall_reason;
  double final_distance = 0.0;
  double min_true_gamma = 0.0;
};

/// Counts of a soak (sums over scenes; `Add` merges two runs).
struct SoakCounts {
  std::int64_t scenes = 0;
  /// Scenes where no obstacle could be placed (none run).
  std::int64_t empty_scenes = 0;
  std::int64_t trajectories = 0;
  /// Trajectories per dimension: index 0 = 2-D, 1 = 3-D, 2 = 7-D.
  std::int64_t by_dimension[3] = {0, 0, 0};
  std::int64_t euler = 0;
  std::int64_t rk4 = 0;
  std::int64_t reached = 0;
  std::int64_t stalled = 0;
  std::int64_t running = 0;
  std::int64_t non_finite = 0;
  /// Trajectories in scenes whose inflated obstacles (eta included) are
  /// pairwise apart (their bounding balls disjoint): no concave union
  /// exists, so each must reach (Algorithm 1 leaves every saddle point).
  std::int64_t separated = 0;
  std::int64_t separated_reached = 0;
  /// Trajectories in which a state lies inside a true obstacle (shape
  /// Gamma < 1, eta = 1): must be 0.
  std::int64_t penetrations = 0;
  /// Trajectories in which a state lies inside an obstacle's safety margin
  /// (Gamma with eta < 1): must be 0.
  std::int64_t margin_violations = 0;
  /// Steps whose midpoint lies inside a true obstacle although both ends
  /// are outside. For an RK4 step split into substeps (Rk4Stepper) the
  /// path is the substeps', which go round a corner that the straight
  /// segment between the two control states cuts: reported, not a failure.
  std::int64_t chord_cuts = 0;
  std::int64_t trajectories_with_chord_cuts = 0;
  /// Of those, steps that were not split: there the segment is the step
  /// taken, and BoundarySafeStep checked its midpoint against the inflated
  /// envelope, which contains the true shape. Must be 0 (failure kind
  /// chord_cut).
  std::int64_t straight_chord_cuts = 0;
  std::int64_t obstacles = 0;
  std::int64_t polytopes = 0;
  std::int64_t superquadrics = 0;
  std::int64_t superellipsoids = 0;
  std::int64_t asymmetric = 0;
  std::int64_t steps = 0;
  std::int64_t substeps = 0;
  std::int64_t escapes = 0;
  /// Smallest true Gamma over every checked point (1 = touching).
  double min_true_gamma = 1e300;
  /// CPU seconds spent simulating (summed over threads).
  double cpu_seconds = 0.0;
  /// The first failures by scene index (at most kMaxFailures kept).
  std::vector<SoakFailure> failures;
  /// All failures, kept or not.
  std::int64_t failure_count = 0;

  static constexpr int kMaxFailures = 50;

  /// Adds `other` (failures merged in scene order, at most kMaxFailures).
  void Add(const SoakCounts& other);
  /// No trajectory broke a property.
  bool ok() const { return failure_count == 0; }
};

/// Runs every scene of this shard.
/// @throws std::invalid_argument if options.Validate() is not empty.
SoakCounts RunSoak(const SoakOptions& options);

/// Runs one scene (its `starts_per_scene` trajectories), whatever the shard.
/// @throws std::invalid_argument as RunSoak, or if scene < 0.
SoakCounts RunSoakScene(std::int64_t scene, const SoakOptions& options);

}  // namespace dsavoid
