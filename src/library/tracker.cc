#include "dsavoid/library/tracker.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <utility>

#include "dsavoid/core/check.h"
#include "dsavoid/core/superellipsoid.h"
#include "dsavoid/library/assignment.h"

namespace dsavoid {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool Fail(std::string* why, const std::string& message) {
  if (why != nullptr) *why = message;
  return false;
}

bool Positive(double value) { return std::isfinite(value) && value > 0.0; }

void CheckObservation(const ObservedObject& o, int j) {
  DSAVOID_THROW_UNLESS(o.centroid_W.allFinite() && o.sensor_W.allFinite(), j,
                       o.centroid_W.transpose(), o.sensor_W.transpose());
  DSAVOID_THROW_UNLESS(
      o.half_extent_W.allFinite() && (o.half_extent_W.array() >= 0.0).all(), j,
      o.half_extent_W.transpose());
  DSAVOID_THROW_UNLESS(std::isfinite(o.fit_residual) && o.fit_residual >= 0.0 &&
                           std::isfinite(o.coverage_margin) &&
                           o.coverage_margin >= 0.0,
                       j, o.fit_residual, o.coverage_margin);
  if (o.safety_factor) {
    DSAVOID_THROW_UNLESS(
        o.safety_factor->allFinite() && (o.safety_factor->array() >= 1.0).all(),
        j, o.safety_factor->transpose());
  }
  if (o.reactivity) {
    DSAVOID_THROW_UNLESS(Positive(*o.reactivity), j, *o.reactivity);
  }
  if (o.envelope_half_sizes) {
    DSAVOID_THROW_UNLESS(o.envelope_half_sizes->allFinite() &&
                             (o.envelope_half_sizes->array() > 0.0).all(),
                         j, o.envelope_half_sizes->transpose());
  }
}

Obstacle<3> EnvelopeOf(const ObservedObject& o) {
  if (o.envelope) return *o.envelope;
  std::vector<double> axes(3), powers(3, 1.0);
  for (int i = 0; i < 3; ++i) {
    // A flat or empty cluster still gets a (thin) volume.
    axes[i] = std::sqrt(3.0) * std::max(o.half_extent_W[i], 1e-3);
  }
  Obstacle<3> envelope(std::make_unique<Superellipsoid>(axes, powers));
  envelope.SetPose(o.centroid_W, Mat<3>::Identity());
  return envelope;
}

}  // namespace

bool TrackerOptions::IsValid(std::string* why) const {
  if (!sensor.IsValid(why)) return false;
  const struct {
    double value;
    const char* name;
  } positive[] = {{centroid_sigma, "centroid_sigma"},
                  {initial_velocity_sigma, "initial_velocity_sigma"},
                  {gate_mahalanobis_squared, "gate_mahalanobis_squared"},
                  {max_speed, "max_speed"},
                  {extent_floor, "extent_floor"},
                  {extent_sigma, "extent_sigma"}};
  for (const auto& p : positive) {
    if (!Positive(p.value)) {
      std::ostringstream out;
      out << p.name << " must be finite and > 0 (is " << p.value << ")";
      return Fail(why, out.str());
    }
  }
  if (!(std::isfinite(acceleration_density) && acceleration_density >= 0.0)) {
    return Fail(why, "acceleration_density must be finite and >= 0");
  }
  if (!(std::isfinite(gate_distance) && gate_distance >= 0.0)) {
    return Fail(why, "gate_distance must be finite and >= 0");
  }
  if (!(std::isfinite(max_extent_ratio) && max_extent_ratio >= 1.0)) {
    return Fail(why, "max_extent_ratio must be finite and >= 1");
  }
  if (frames_to_confirm < 1) return Fail(why, "frames_to_confirm must be >= 1");
  if (max_missed_frames < 0) return Fail(why, "max_missed_frames must be >= 0");
  return true;
}

Vec<3> EnvelopeHalfSizes(const Shape& shape) {
  DSAVOID_THROW_UNLESS(shape.dimension() == 3, shape.dimension());
  Eigen::VectorXd weights(3);
  Vec<3> half;
  if (shape.QuadraticWeights(weights)) {
    for (int i = 0; i < 3; ++i) half[i] = 1.0 / std::sqrt(weights[i]);
    return half;
  }
  for (int i = 0; i < 3; ++i) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(3);
    e[i] = 1.0;
    const double plus = shape.SurfacePoint(e).norm();
    e[i] = -1.0;
    const double minus = shape.SurfacePoint(e).norm();
    half[i] = std::min(plus, minus);
  }
  return half;
}

Tracker::Tracker(TrackerOptions options) : options_(std::move(options)) {
  std::string why;
  DSAVOID_THROW_UNLESS(options_.IsValid(&why), why);
}

const Track* Tracker::FindTrack(int id) const {
  for (const Track& track : tracks_) {
    if (track.id == id) return &track;
  }
  return nullptr;
}

Mat<3> Tracker::MeasurementCovariance(const ObservedObject& o) const {
  return PointCovariance(options_.sensor, o.centroid_W, o.sensor_W) +
         Mat<3>::Identity() *
             (options_.centroid_sigma * options_.centroid_sigma);
}

double Tracker::Cost(const ConstantVelocityFilter& predicted,
                     const Vec<3>& track_extent_W, const ObservedObject& o,
                     double dt) const {
  const Vec<3> step = o.centroid_W - predicted.position();
  if (step.norm() > options_.max_speed * dt + options_.gate_distance) {
    return kInf;
  }
  const double d2 =
      predicted.MahalanobisSquared(o.centroid_W, MeasurementCovariance(o));
  if (!(d2 <= options_.gate_mahalanobis_squared)) return kInf;
  double extent = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double mine = std::max(track_extent_W[a], options_.extent_floor);
    const double theirs = std::max(o.half_extent_W[a], options_.extent_floor);
    if (std::max(mine, theirs) >
        options_.max_extent_ratio * std::min(mine, theirs)) {
      return kInf;
    }
    const double change =
        (o.half_extent_W[a] - track_extent_W[a]) / options_.extent_sigma;
    extent += change * change;
  }
  return d2 + extent;
}

void Tracker::Absorb(const ObservedObject& o, double time_s,
                     Track* track) const {
  Obstacle<3> envelope = EnvelopeOf(o);
  // The reference point keeps its offset from the measured centroid.
  const Vec<3> offset = envelope.center() - o.centroid_W;
  track->envelope_half_sizes = o.envelope && o.envelope_half_sizes
                                   ? *o.envelope_half_sizes
                                   : EnvelopeHalfSizes(envelope.shape());
  track->envelope = std::move(envelope);
  track->envelope.SetPose(track->filter.position() + offset,
                          track->envelope.rotation());
  track->half_extent_W = o.half_extent_W;
  track->fit_residual = o.fit_residual;
  track->coverage_margin = o.coverage_margin;
  track->sensor_W = o.sensor_W;
  track->safety_factor = o.safety_factor;
  track->reactivity = o.reactivity;
  track->margin_included = o.margin_included;
  track->last_seen_time = time_s;
}

double Tracker::CheckFrame(const std::vector<ObservedObject>& observations,
                           double time_s) const {
  DSAVOID_THROW_UNLESS(std::isfinite(time_s), time_s);
  DSAVOID_THROW_UNLESS(frames_ == 0 || time_s > last_time_, time_s, last_time_);
  for (size_t j = 0; j < observations.size(); ++j) {
    CheckObservation(observations[j], static_cast<int>(j));
  }
  return frames_ == 0 ? 0.0 : time_s - last_time_;
}

std::vector<int> Tracker::Associate(
    const std::vector<ObservedObject>& observations, double time_s) const {
  const double dt = CheckFrame(observations, time_s);
  const int n = static_cast<int>(tracks_.size());
  const int m = static_cast<int>(observations.size());
  Eigen::MatrixXd cost(n, m);
  for (int i = 0; i < n; ++i) {
    ConstantVelocityFilter predicted = tracks_[i].filter;
    predicted.Predict(dt);
    for (int j = 0; j < m; ++j) {
      cost(i, j) =
          Cost(predicted, tracks_[i].half_extent_W, observations[j], dt);
    }
  }
  const Assignment assignment = SolveAssignment(cost);
  std::vector<int> ids(m, -1);
  for (int j = 0; j < m; ++j) {
    const int i = assignment.col_to_row[j];
    if (i >= 0) ids[j] = tracks_[i].id;
  }
  return ids;
}

TrackerUpdate Tracker::Update(const std::vector<ObservedObject>& observations,
                              double time_s) {
  TrackerUpdate update;
  update.time = time_s;
  update.dt = CheckFrame(observations, time_s);
  const double dt = update.dt;

  // Predict every track (the envelope follows the predicted centroid).
  for (Track& track : tracks_) {
    const Vec<3> offset = track.envelope.center() - track.filter.position();
    track.filter.Predict(dt);
    track.envelope.SetPose(track.filter.position() + offset,
                           track.envelope.rotation());
    track.observation = -1;
  }

  const int n = static_cast<int>(tracks_.size());
  const int m = static_cast<int>(observations.size());
  Eigen::MatrixXd cost(n, m);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < m; ++j)
      cost(i, j) = Cost(tracks_[i].filter, tracks_[i].half_extent_W,
                        observations[j], dt);
  }
  const Assignment assignment = SolveAssignment(cost);
  update.observation_track.assign(m, -1);

  std::vector<Track> kept;
  kept.reserve(tracks_.size() + observations.size());
  for (int i = 0; i < n; ++i) {
    Track& track = tracks_[i];
    ++track.age_frames;
    const int j = assignment.row_to_col[i];
    if (j >= 0) {
      const ObservedObject& o = observations[j];
      track.filter.Update(o.centroid_W, MeasurementCovariance(o));
      Absorb(o, time_s, &track);
      track.observation = j;
      ++track.consecutive_hits;
      track.missed_frames = 0;
      if (track.status == TrackStatus::kTentative &&
          track.consecutive_hits >= options_.frames_to_confirm) {
        ++update.num_confirmed_now;
      }
      if (track.consecutive_hits >= options_.frames_to_confirm ||
          track.status != TrackStatus::kTentative) {
        track.status = TrackStatus::kConfirmed;
      }
      update.observation_track[j] = track.id;
      ++update.num_associated;
    } else {
      track.consecutive_hits = 0;
      ++track.missed_frames;
      if (track.status == TrackStatus::kTentative ||
          track.missed_frames > options_.max_missed_frames) {
        ++update.num_deleted;
        continue;
      }
      track.status = TrackStatus::kCoasting;
    }
    kept.push_back(std::move(track));
  }
  for (int j = 0; j < m; ++j) {
    if (assignment.col_to_row[j] >= 0) continue;
    const ObservedObject& o = observations[j];
    Track track(ConstantVelocityFilter(o.centroid_W, MeasurementCovariance(o),
                                       options_.initial_velocity_sigma,
                                       options_.acceleration_density),
                EnvelopeOf(o));
    track.id = next_id_++;
    Absorb(o, time_s, &track);
    track.observation = j;
    track.consecutive_hits = 1;
    track.age_frames = 1;
    if (options_.frames_to_confirm <= 1) {
      track.status = TrackStatus::kConfirmed;
      ++update.num_confirmed_now;
    }
    update.observation_track[j] = track.id;
    ++update.num_started;
    kept.push_back(std::move(track));
  }
  tracks_ = std::move(kept);
  for (const Track& track : tracks_) {
    if (track.confirmed()) ++update.num_confirmed;
    if (track.status == TrackStatus::kCoasting) ++update.num_coasting;
  }
  ++frames_;
  last_time_ = time_s;
  return update;
}

}  // namespace dsavoid
