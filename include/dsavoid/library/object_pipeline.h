#pragma once
/// @file
/// The frame-level composition of the loop's perception side (paper Fig.
/// 11): per frame, segmented clusters are associated to tracks first; then
/// each cluster gets its envelope from a recognised library object, from
/// its track's cached envelope, or from a fit, and the world model is
/// updated. A tracked unknown object is fitted once and refitted only when
/// its points leave the cached envelope or its extent changes.

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dsavoid/core/obstacle.h"
#include "dsavoid/core/types.h"
#include "dsavoid/library/world_model.h"
#include "dsavoid/perception/envelope_fit.h"
#include "dsavoid/perception/pipeline.h"

namespace dsavoid {

/// One segmented cluster of a frame, in W.
struct Cluster {
  Eigen::Matrix3Xd points_W;         ///< 3 x n, n >= 1 (m)
  Vec<3> sensor_W = Vec<3>::Zero();  ///< sensor origin (m)
};

/// A cluster recognised as a known (library) object.
struct RecognisedObject {
  std::string name;  ///< the library entry's name
  /// The entry's envelope placed at the estimated pose in W (shape in the
  /// object frame O, pose T_WO).
  Obstacle<3> envelope_W;
  /// The entry's preferences, if any (safety factor each >= 1, rho > 0).
  std::optional<Vec<3>> safety_factor;
  std::optional<double> reactivity;
  double fitness = 0.0;  ///< the recognizer's alignment score, reported
  /// The envelope already holds its safety margin (e.g. a plane's slab):
  /// the inflation adds none (InflationInput::margin_included).
  bool margin_included = false;
};

/// The pluggable recognition step: the cluster's points and sensor origin
/// in W, and the object if recognised (std::nullopt: unknown, it is
/// fitted). A recognizer working in the camera frame is wrapped with T_WC.
using RecognizeFunction =
    std::function<std::optional<RecognisedObject>(const Cluster& cluster)>;

/// The fit step: an envelope (in W) enclosing the cluster, or std::nullopt
/// (the track then uses the default envelope of ObservedObject).
using FitFunction =
    std::function<std::optional<Obstacle<3>>(const Cluster& cluster)>;

/// FitEnvelope (perception/envelope_fit.h) on the cluster's points, with
/// the partial-view viewpoint set to the cluster's sensor origin when
/// `options.partial_view.enabled`.
FitFunction EnvelopeFitFunction(EnvelopeOptions options = {});

/// Where a cluster's envelope came from this frame.
enum class EnvelopeSource {
  kRecognised,  ///< a library object (never refitted)
  kCached,      ///< the track's cached envelope, moved with the cluster
  kFitted,      ///< fitted this frame (a cache miss)
  kDefault,     ///< no envelope: ObservedObject's default ellipsoid
};
const char* ToString(EnvelopeSource source);

/// Why a cluster was (re)fitted.
enum class RefitReason {
  kNone,           ///< not fitted this frame
  kNewTrack,       ///< no cached envelope (a new or so far unfitted track)
  kNotCovered,     ///< a tested point lies beyond coverage_tolerance
  kExtentChanged,  ///< a half-size changed beyond the extent tolerance
};
const char* ToString(RefitReason reason);

/// Options of the ObjectPipeline, with their defaults.
struct ObjectPipelineOptions {
  WorldModelOptions world;
  /// Cache test 1 (coverage): a cached envelope is reused only if every
  /// tested point of the new cluster is at most this far outside it
  /// (first-order distance, MeasureCoverage; m, >= 0). The default is
  /// about twice the Kinect's depth noise at 1.5 m.
  double coverage_tolerance = 0.01;
  /// Points tested: all if the cluster has at most this many, else this
  /// many at a regular stride, plus the cluster's six extreme points
  /// (smallest and largest x, y, z in W), the likeliest to leave. >= 1.
  int coverage_points = 256;
  /// Cache test 2 (extent): reused only if every half-size of the
  /// cluster's bounding box in W is within max(extent_tolerance,
  /// extent_tolerance_ratio * half-size at the fit) of its value at the
  /// fit (m, >= 0; ratio >= 0).
  double extent_tolerance = 0.01;
  double extent_tolerance_ratio = 0.15;

  /// True if usable; otherwise `why` says what is wrong.
  bool IsValid(std::string* why) const;
};

/// What happened to one cluster of a frame.
struct ClusterOutcome {
  int track_id = -1;  ///< the track it was assigned to
  EnvelopeSource source = EnvelopeSource::kDefault;
  RefitReason reason = RefitReason::kNone;
  std::string recognised_name;  ///< empty unless recognised this or before
  double fitness = 0.0;         ///< of the recognition, if any
  /// Fits of this track so far (this frame's included).
  int refits = 0;
  /// Coverage of the cluster by the envelope it was given (m):
  /// largest first-order distance outside, on the tested points for a
  /// cached envelope, on all points for a fitted one.
  double coverage_margin = 0.0;
};

/// One frame through the ObjectPipeline.
struct ObjectFrame {
  double time = 0.0;                     ///< s
  std::vector<ClusterOutcome> clusters;  ///< in input order
  int num_recognised = 0;
  int num_cached = 0;
  int num_fitted = 0;
  int num_default = 0;
  WorldUpdate world;  ///< the world model's update
  /// Wall time of each step (ms): association, recognition, cache tests,
  /// fits, world-model update, and the whole frame.
  double associate_ms = 0.0;
  double recognise_ms = 0.0;
  double cache_ms = 0.0;
  double fit_ms = 0.0;
  double update_ms = 0.0;
  double total_ms = 0.0;
};

/// The per-frame composition (see the file comment). Perception thread
/// only; the WorldModel's control side (world()) may be used from the
/// control thread meanwhile.
///
/// Per frame: (1) each cluster's centroid, extent and sensor origin;
/// (2) Tracker::Associate; (3) per cluster: a track with a library
/// envelope keeps it (moved with the cluster: the envelope's reference
/// point keeps its offset from the cluster centroid), re-recognised only
/// if the cache tests fail, and never fitted; a track with a fitted
/// envelope reuses it if both cache tests pass, otherwise it is refitted;
/// a new track is offered to the recognizer first (if any), then fitted;
/// (4) WorldModel::Update with the chosen envelopes. Nothing prints.
class ObjectPipeline {
 public:
  /// `fit` defaults to EnvelopeFitFunction(); `recognize` may be empty
  /// (nothing is recognised).
  /// @throws std::invalid_argument if the options are not valid.
  explicit ObjectPipeline(ObjectPipelineOptions options = {},
                          FitFunction fit = {},
                          RecognizeFunction recognize = {});

  /// Processes the clusters of one frame taken at `time_s`.
  /// @throws std::invalid_argument if a cluster has no point or a
  ///   non-finite value, or time_s is not after the previous frame; nothing
  ///   changes then.
  ObjectFrame Process(const std::vector<Cluster>& clusters, double time_s);

  /// The objects of a perception result (in C) with the camera pose T_WC
  /// and the sensor origin in C, as clusters in W.
  /// @throws std::invalid_argument on a non-finite pose.
  static std::vector<Cluster> ClustersOf(
      const PerceptionResult& result, const Eigen::Isometry3d& T_WC,
      const Vec<3>& sensor_C = Vec<3>::Zero());

  /// The world model (its control side for the control thread).
  WorldModel& world() { return *world_; }
  const WorldModel& world() const { return *world_; }
  /// Fits of track `id` so far (0 if unknown).
  int refits(int id) const;

 private:
  // The cache of one track: its envelope relative to the cluster centroid
  // at the time it was chosen (pose offset_W from the centroid, rotation
  // R_WO), the extent at the fit.
  struct CacheEntry {
    std::optional<Obstacle<3>> envelope;  // pose: centre = offset from centroid
    Vec<3> half_extent_W = Vec<3>::Zero();
    std::string recognised_name;  // non-empty: a library object
    std::optional<Vec<3>> safety_factor;
    std::optional<double> reactivity;
    double fitness = 0.0;
    bool margin_included = false;
    double fit_residual = 0.0;  // RMS distance of the points at the fit
    Vec<3> envelope_half_sizes = Vec<3>::Zero();  // EnvelopeHalfSizes
    int refits = 0;
  };
  // The entry's envelope placed at `centroid_W`.
  static Obstacle<3> Placed(const CacheEntry& entry, const Vec<3>& centroid_W);
  // Cache tests; returns kNone if the entry can be reused.
  RefitReason Test(const CacheEntry& entry, const Cluster& cluster,
                   const ObservedObject& observation,
                   double* coverage_margin) const;
  // Fills the entry from a new envelope (W) chosen for `observation`.
  static void Store(const Obstacle<3>& envelope_W,
                    const ObservedObject& observation, CacheEntry* entry);

  ObjectPipelineOptions options_;
  FitFunction fit_;
  RecognizeFunction recognize_;
  std::unique_ptr<WorldModel> world_;
  std::map<int, CacheEntry> cache_;  // by track id
};

}  // namespace dsavoid
