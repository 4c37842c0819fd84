#pragma once
/// @file
/// The fit at scale (issue 13): FitSingleObject on random superquadric and
/// polytope clouds (area-uniform and edge-dense sampling, full and partial
/// views, noise, outliers), each envelope checked against the object's own
/// points. What `dsavoid soak --fit` runs; docs/reliability.md has the
/// figures. Cloud k is a pure function of (seed, k), so shards (cloud k in
/// shard k mod N) add up to the single run.

#include <cstdint>
#include <string>
#include <vector>

namespace dsavoid {

/// Which clouds to fit.
struct FitSoakOptions {
  /// Clouds [0, clouds).
  std::int64_t clouds = 10000;
  std::uint64_t seed = 1;
  /// Surface points per cloud before the view and the outliers, 50..100000.
  int points = 1500;
  int shard_index = 0;
  int shard_count = 1;
  /// Threads at most (TBB); 0 = every core. Counts do not depend on it.
  int max_threads = 0;

  /// Empty if valid, else `FitSoakOptions: <field>: <problem>`.
  std::string Validate() const;
};

/// One cloud whose envelope broke a property.
struct FitSoakFailure {
  std::int64_t cloud = 0;
  /// not_covered | non_finite | no_envelope | exception.
  std::string kind;
  /// What the cloud was, and what went wrong (the exception's message, the
  /// number of object points outside and the largest Gamma).
  std::string detail;
};

/// Counts of a fit soak (sums; `Add` merges).
struct FitSoakCounts {
  std::int64_t clouds = 0;
  std::int64_t superquadric_objects = 0;
  std::int64_t polytope_objects = 0;
  std::int64_t edge_dense = 0;
  std::int64_t partial_views = 0;
  std::int64_t noisy = 0;
  std::int64_t with_outliers = 0;
  /// Envelopes by type.
  std::int64_t superquadric_envelopes = 0;
  std::int64_t polytope_envelopes = 0;
  /// Object points fitted (noise included, injected outliers not).
  std::int64_t object_points = 0;
  /// Object points with envelope Gamma > 1 (must be 0), and the clouds
  /// they are in.
  std::int64_t uncovered_points = 0;
  std::int64_t uncovered_clouds = 0;
  /// uncovered_clouds by object type.
  std::int64_t uncovered_superquadric_clouds = 0;
  std::int64_t uncovered_polytope_clouds = 0;
  /// Object points the outlier rule left out (covered or not).
  std::int64_t object_points_removed = 0;
  std::int64_t outliers_injected = 0;
  std::int64_t outliers_removed = 0;
  std::int64_t non_finite = 0;
  std::int64_t no_envelope = 0;
  std::int64_t exceptions = 0;
  /// Largest envelope Gamma at an object point (<= 1 when covered).
  double max_object_gamma = 0.0;
  /// Envelope volume / true volume, over the full-view superquadric
  /// objects without outliers: the largest, and the sum of logs (for the
  /// geometric mean) with its count.
  double max_volume_ratio_true = 0.0;
  double sum_log_volume_ratio_true = 0.0;
  std::int64_t volume_ratio_count = 0;
  double fit_ms = 0.0;  ///< Summed FitSingleObject wall times.
  std::vector<FitSoakFailure> failures;
  std::int64_t failure_count = 0;

  static constexpr int kMaxFailures = 50;

  void Add(const FitSoakCounts& other);
  bool ok() const { return failure_count == 0; }
};

/// Fits every cloud of this shard.
/// @throws std::invalid_argument if options.Validate() is not empty.
FitSoakCounts RunFitSoak(const FitSoakOptions& options);

/// Fits cloud `k` alone, whatever the shard.
/// @throws std::invalid_argument as RunFitSoak, or if k < 0.
FitSoakCounts RunFitSoakCloud(std::int64_t k, const FitSoakOptions& options);

}  // namespace dsavoid
