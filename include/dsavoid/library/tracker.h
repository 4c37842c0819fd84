#pragma once
/// @file
/// Multi-object tracking of perceived obstacles across frames: global
/// assignment on centroid and extent, stable integer ids, a
/// constant-velocity Kalman filter per object, births after N consistent
/// frames and tracks kept through missed frames with their last envelope.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "dsavoid/core/obstacle.h"
#include "dsavoid/core/types.h"
#include "dsavoid/library/kalman_filter.h"
#include "dsavoid/sensor/sensor_noise.h"

namespace dsavoid {

/// One object seen in one frame (a segmented cluster and its envelope), in
/// the world frame W. Plain data, filled by perception.
struct ObservedObject {
  /// Centroid of the cluster's points (m, W): what the filter measures.
  Vec<3> centroid_W = Vec<3>::Zero();
  /// Half-sizes of the cluster's axis-aligned bounding box in W (m, >= 0):
  /// compared across frames by the association.
  Vec<3> half_extent_W = Vec<3>::Zero();
  /// The envelope (shape and pose in W; its eta, rho and velocity are set
  /// by the world model). Absent: an axis-aligned ellipsoid of semi-axes
  /// sqrt(3) half_extent_W about the centroid (it encloses the box).
  std::optional<Obstacle<3>> envelope;
  /// EnvelopeHalfSizes of the envelope's shape, if the caller knows them
  /// (the refit cache does: a reused envelope keeps its shape); computed
  /// otherwise (a bisection per axis for most shapes). Ignored without an
  /// envelope.
  std::optional<Vec<3>> envelope_half_sizes;
  /// RMS distance of the cluster's points to the envelope surface (m).
  double fit_residual = 0.0;
  /// Largest distance of a point outside the envelope (m, 0 if covered).
  double coverage_margin = 0.0;
  /// Origin of the sensor that saw the object (m, W): range and direction
  /// of the noise model.
  Vec<3> sensor_W = Vec<3>::Zero();
  /// Manual preferences (e.g. of a library entry): override the automatic
  /// safety factor (each >= 1) and reactivity (> 0).
  std::optional<Vec<3>> safety_factor;
  std::optional<double> reactivity;
  /// The envelope already holds its safety margin (a plane's slab):
  /// InflationInput::margin_included.
  bool margin_included = false;
};

/// Options of the Tracker, with their defaults (a tabletop at 30 Hz).
struct TrackerOptions {
  /// Measurement noise of a centroid: the sensor model at its range
  /// (PointCovariance) plus `centroid_sigma` (m) in quadrature on each axis
  /// for what a partial view does to a centroid.
  SensorNoiseOptions sensor;
  double centroid_sigma = 0.01;
  /// Spectral density q of the white-noise acceleration (m^2/s^3).
  double acceleration_density = 0.5;
  /// Velocity standard deviation of a new track (m/s).
  double initial_velocity_sigma = 1.0;
  /// Gate 1 (statistical): squared Mahalanobis distance of a centroid to a
  /// track's prediction at most this; 16.27 is the 99.9 % quantile of
  /// chi-square with 3 degrees of freedom.
  double gate_mahalanobis_squared = 16.27;
  /// Gate 2 (metric): the centroid at most max_speed dt + gate_distance (m)
  /// from the prediction, which bounds the statistical gate of young tracks
  /// (large velocity covariance).
  double max_speed = 3.0;       ///< m/s
  double gate_distance = 0.05;  ///< m
  /// Gate 3 (extent): every half-size within a factor max_extent_ratio of
  /// the track's (below extent_floor (m) both count as extent_floor).
  double max_extent_ratio = 2.0;
  double extent_floor = 0.02;
  /// Association cost of an allowed pair: d_M^2 + |e_obs - e_track|^2 /
  /// extent_sigma^2 (extent_sigma in m).
  double extent_sigma = 0.05;
  /// A track is confirmed after this many consecutive associated frames.
  int frames_to_confirm = 3;
  /// A confirmed track survives this many consecutive missed frames
  /// (coasting, with its last envelope); then it is deleted. A tentative
  /// track dies at its first miss.
  int max_missed_frames = 5;

  /// True if the options are usable; otherwise `why` says what is wrong.
  bool IsValid(std::string* why) const;
};

enum class TrackStatus {
  kTentative,  ///< Seen in fewer than frames_to_confirm consecutive frames.
  kConfirmed,  ///< Confirmed and seen in the last frame.
  kCoasting,   ///< Confirmed, missed in the last frame(s): predicted.
};

/// One tracked object after an Update.
struct Track {
  Track(ConstantVelocityFilter filter_in, Obstacle<3> envelope_in)
      : filter(std::move(filter_in)), envelope(std::move(envelope_in)) {}

  int id = -1;  ///< Stable over the track's life; never reused.
  TrackStatus status = TrackStatus::kTentative;
  /// Filtered centroid and velocity (m, m/s, W) and their covariances.
  ConstantVelocityFilter filter;
  /// The last envelope, placed so that its reference point keeps the
  /// offset it had from the measured centroid, moved with the filtered
  /// position (also while coasting).
  Obstacle<3> envelope;
  /// Half-sizes of the envelope along its own axes (m): the smaller of the
  /// surface distances along +e_i and -e_i from its reference point.
  Vec<3> envelope_half_sizes = Vec<3>::Zero();
  Vec<3> half_extent_W = Vec<3>::Zero();  ///< of the last observation
  double fit_residual = 0.0;              ///< of the last observation
  double coverage_margin = 0.0;           ///< of the last observation
  Vec<3> sensor_W = Vec<3>::Zero();       ///< of the last observation
  std::optional<Vec<3>> safety_factor;    ///< of the last observation
  std::optional<double> reactivity;       ///< of the last observation
  bool margin_included = false;           ///< of the last observation
  int consecutive_hits = 0;
  int missed_frames = 0;        ///< consecutive
  int age_frames = 0;           ///< frames since birth, this one included
  double last_seen_time = 0.0;  ///< s
  /// Index of this frame's observation associated with the track, -1 if
  /// none.
  int observation = -1;

  Vec<3> position_W() const { return filter.position(); }
  Vec<3> velocity_W() const { return filter.velocity(); }
  bool confirmed() const { return status != TrackStatus::kTentative; }
};

/// What one Update did.
struct TrackerUpdate {
  double time = 0.0;  ///< s
  double dt = 0.0;    ///< s since the previous frame (0 for the first)
  /// observation_track[j]: id of the track observation j was assigned to
  /// (an existing track, or a tentative track born from it).
  std::vector<int> observation_track;
  int num_associated = 0;     ///< observations assigned to existing tracks
  int num_started = 0;        ///< new tentative tracks
  int num_confirmed_now = 0;  ///< tracks confirmed in this frame (births)
  int num_deleted = 0;
  int num_confirmed = 0;  ///< confirmed tracks (kConfirmed + kCoasting)
  int num_coasting = 0;
};

/// Tracks obstacles across frames (see the file comment).
///
/// Per frame at time t: every track is predicted to t; the cost of pairing
/// track i with observation j is d_M^2 (Kalman innovation) plus the extent
/// term, +infinity outside any of the three gates (TrackerOptions);
/// SolveAssignment pairs them globally (the most pairs, then the least
/// cost); paired tracks are corrected, others miss a frame, and every
/// unpaired observation starts a tentative track.
class Tracker {
 public:
  /// @throws std::invalid_argument if the options are not valid.
  explicit Tracker(TrackerOptions options = {});

  /// Processes one frame of observations taken at `time_s`.
  /// @throws std::invalid_argument if time_s is not finite or not after the
  ///   previous frame, or an observation has non-finite values, negative
  ///   extents or residuals, or a bad manual preference.
  TrackerUpdate Update(const std::vector<ObservedObject>& observations,
                       double time_s);

  /// The association Update(observations, time_s) would make, without
  /// changing the tracker: entry j is the id of the existing track
  /// observation j would be paired with, or -1 if it would start a new
  /// track. Only the centroids, extents and sensor origins matter, so a
  /// caller can associate first and choose the envelopes after (the refit
  /// cache, ObjectPipeline); Update then pairs the same way.
  /// @throws std::invalid_argument as Update.
  std::vector<int> Associate(const std::vector<ObservedObject>& observations,
                             double time_s) const;

  /// Every live track (tentative ones included), oldest first.
  const std::vector<Track>& tracks() const { return tracks_; }
  /// The track of `id`, or nullptr.
  const Track* FindTrack(int id) const;
  const TrackerOptions& options() const { return options_; }

 private:
  Mat<3> MeasurementCovariance(const ObservedObject& observation) const;
  // Cost of pairing a track (its filter predicted to this frame, its last
  // extent) with an observation; +infinity outside the gates.
  double Cost(const ConstantVelocityFilter& predicted,
              const Vec<3>& track_extent_W, const ObservedObject& observation,
              double dt) const;
  // Checks the frame; returns its dt.
  double CheckFrame(const std::vector<ObservedObject>& observations,
                    double time_s) const;
  void Absorb(const ObservedObject& observation, double time_s,
              Track* track) const;

  TrackerOptions options_;
  std::vector<Track> tracks_;
  int next_id_ = 1;
  int frames_ = 0;
  double last_time_ = 0.0;
};

/// Half-sizes of a shape along its own axes: for axis i the smaller of the
/// surface distances along +e_i and -e_i (exact for spheres and ellipsoids,
/// bisection otherwise). Not a hot path.
Vec<3> EnvelopeHalfSizes(const Shape& shape);

}  // namespace dsavoid
