#include "dsavoid/library/object_pipeline.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <utility>

#include "dsavoid/core/check.h"
#include "dsavoid/core/timer.h"
#include "dsavoid/library/observation.h"

namespace dsavoid {

const char* ToString(EnvelopeSource source) {
  switch (source) {
    case EnvelopeSource::kRecognised:
      return "recognised";
    case EnvelopeSource::kCached:
      return "cached";
    case EnvelopeSource::kFitted:
      return "fitted";
    case EnvelopeSource::kDefault:
      return "default";
  }
  return "?";
}

const char* ToString(RefitReason reason) {
  switch (reason) {
    case RefitReason::kNone:
      return "none";
    case RefitReason::kNewTrack:
      return "new track";
    case RefitReason::kNotCovered:
      return "not covered";
    case RefitReason::kExtentChanged:
      return "extent changed";
  }
  return "?";
}

bool ObjectPipelineOptions::IsValid(std::string* why) const {
  if (!world.IsValid(why)) return false;
  const struct {
    double value;
    const char* name;
  } non_negative[] = {{coverage_tolerance, "coverage_tolerance"},
                      {extent_tolerance, "extent_tolerance"},
                      {extent_tolerance_ratio, "extent_tolerance_ratio"}};
  for (const auto& v : non_negative) {
    if (!(std::isfinite(v.value) && v.value >= 0.0)) {
      if (why != nullptr) {
        std::ostringstream out;
        out << v.name << " must be finite and >= 0 (is " << v.value << ")";
        *why = out.str();
      }
      return false;
    }
  }
  if (coverage_points < 1) {
    if (why != nullptr) *why = "coverage_points must be >= 1";
    return false;
  }
  return true;
}

FitFunction EnvelopeFitFunction(EnvelopeOptions options) {
  std::string why;
  DSAVOID_THROW_UNLESS(options.IsValid(&why), why);
  return [options](const Cluster& cluster) -> std::optional<Obstacle<3>> {
    EnvelopeOptions o = options;
    if (o.partial_view.enabled) o.partial_view.viewpoint_C = cluster.sensor_W;
    return FitEnvelope(cluster.points_W, o).MakeObstacle();
  };
}

namespace {

const ObjectPipelineOptions& Checked(const ObjectPipelineOptions& options) {
  std::string why;
  DSAVOID_THROW_UNLESS(options.IsValid(&why), why);
  return options;
}

}  // namespace

ObjectPipeline::ObjectPipeline(ObjectPipelineOptions options, FitFunction fit,
                               RecognizeFunction recognize)
    : options_(Checked(options)),
      fit_(fit ? std::move(fit) : EnvelopeFitFunction()),
      recognize_(std::move(recognize)),
      world_(std::make_unique<WorldModel>(options_.world)) {}

std::vector<Cluster> ObjectPipeline::ClustersOf(const PerceptionResult& result,
                                                const Eigen::Isometry3d& T_WC,
                                                const Vec<3>& sensor_C) {
  DSAVOID_THROW_UNLESS(T_WC.matrix().allFinite() && sensor_C.allFinite(),
                       T_WC.matrix(), sensor_C.transpose());
  std::vector<Cluster> clusters;
  clusters.reserve(result.objects.size());
  for (const PerceivedObject& object : result.objects) {
    Cluster cluster;
    cluster.points_W = T_WC * object.points_C;
    cluster.sensor_W = T_WC * sensor_C;
    clusters.push_back(std::move(cluster));
  }
  return clusters;
}

int ObjectPipeline::refits(int id) const {
  const auto it = cache_.find(id);
  return it == cache_.end() ? 0 : it->second.refits;
}

Obstacle<3> ObjectPipeline::Placed(const CacheEntry& entry,
                                   const Vec<3>& centroid_W) {
  Obstacle<3> envelope = *entry.envelope;
  envelope.SetPose(centroid_W + entry.envelope->center(),
                   entry.envelope->rotation());
  return envelope;
}

void ObjectPipeline::Store(const Obstacle<3>& envelope_W,
                           const ObservedObject& observation,
                           CacheEntry* entry) {
  Obstacle<3> relative = envelope_W;
  relative.SetPose(envelope_W.center() - observation.centroid_W,
                   envelope_W.rotation());
  entry->envelope_half_sizes = EnvelopeHalfSizes(relative.shape());
  entry->envelope = std::move(relative);
  entry->half_extent_W = observation.half_extent_W;
}

RefitReason ObjectPipeline::Test(const CacheEntry& entry,
                                 const Cluster& cluster,
                                 const ObservedObject& observation,
                                 double* coverage_margin) const {
  *coverage_margin = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double tolerance =
        std::max(options_.extent_tolerance,
                 options_.extent_tolerance_ratio * entry.half_extent_W[a]);
    if (std::abs(observation.half_extent_W[a] - entry.half_extent_W[a]) >
        tolerance) {
      return RefitReason::kExtentChanged;
    }
  }
  const Obstacle<3> envelope = Placed(entry, observation.centroid_W);
  const Eigen::Matrix3Xd& points = cluster.points_W;
  const Eigen::Index n = points.cols();
  double margin = 0.0;
  const auto test = [&](Eigen::Index j) {
    // Gamma alone for the (many) points inside; the distance for the others.
    if (envelope.Gamma(points.col(j)) <= 1.0) return;
    Vec<3> n_W;
    const double gamma = envelope.GammaAndNormal(points.col(j), &n_W);
    const double slope = n_W.norm();
    margin = std::max(margin, slope > 0.0 ? (gamma - 1.0) / slope : 0.0);
  };
  const Eigen::Index budget = options_.coverage_points;
  if (n <= budget) {
    for (Eigen::Index j = 0; j < n; ++j) test(j);
  } else {
    const double stride = static_cast<double>(n) / budget;
    for (Eigen::Index i = 0; i < budget; ++i) {
      test(static_cast<Eigen::Index>(i * stride));
    }
    for (int a = 0; a < 3; ++a) {
      Eigen::Index lo = 0;
      Eigen::Index hi = 0;
      points.row(a).minCoeff(&lo);
      points.row(a).maxCoeff(&hi);
      test(lo);
      test(hi);
    }
  }
  *coverage_margin = margin;
  return margin > options_.coverage_tolerance ? RefitReason::kNotCovered
                                              : RefitReason::kNone;
}

ObjectFrame ObjectPipeline::Process(const std::vector<Cluster>& clusters,
                                    double time_s) {
  const Timer total;
  ObjectFrame frame;
  frame.time = time_s;
  const int m = static_cast<int>(clusters.size());

  // (1) What the association needs: centroid, extent, sensor.
  std::vector<ObservedObject> observations;
  observations.reserve(m);
  for (const Cluster& cluster : clusters) {
    observations.push_back(
        ObserveCluster(cluster.points_W, std::nullopt, cluster.sensor_W));
  }
  // (2) Associate before deciding what to fit.
  Timer step;
  const std::vector<int> ids =
      world_->tracker().Associate(observations, time_s);
  frame.associate_ms = step.ElapsedMs();

  // Runs the recognizer (if any); if it recognises the cluster, the entry
  // and the envelope become the library object's.
  const auto recognise = [&](const Cluster& cluster, const ObservedObject& o,
                             CacheEntry* entry,
                             std::optional<Obstacle<3>>* envelope) {
    if (!recognize_) return false;
    const Timer clock;
    std::optional<RecognisedObject> recognised = recognize_(cluster);
    frame.recognise_ms += clock.ElapsedMs();
    if (!recognised) return false;
    Store(recognised->envelope_W, o, entry);
    entry->recognised_name = recognised->name;
    entry->safety_factor = recognised->safety_factor;
    entry->reactivity = recognised->reactivity;
    entry->fitness = recognised->fitness;
    entry->margin_included = recognised->margin_included;
    *envelope = std::move(recognised->envelope_W);
    return true;
  };

  // (3) Envelopes; the cache changes only after the update succeeded.
  std::vector<CacheEntry> pending(m);
  frame.clusters.resize(m);
  for (int j = 0; j < m; ++j) {
    const Cluster& cluster = clusters[j];
    ObservedObject& o = observations[j];
    ClusterOutcome& out = frame.clusters[j];
    CacheEntry& entry = pending[j];
    const auto cached = ids[j] >= 0 ? cache_.find(ids[j]) : cache_.end();
    if (cached != cache_.end()) entry = cached->second;

    std::optional<Obstacle<3>> envelope;
    bool measured = false;  // coverage of `envelope` already in `out`
    bool want_fit = false;
    if (entry.envelope) {
      step = Timer();
      double margin = 0.0;
      const RefitReason reason = Test(entry, cluster, o, &margin);
      frame.cache_ms += step.ElapsedMs();
      if (reason == RefitReason::kNone) {
        envelope = Placed(entry, o.centroid_W);
        out.source = entry.recognised_name.empty()
                         ? EnvelopeSource::kCached
                         : EnvelopeSource::kRecognised;
        out.coverage_margin = margin;
        o.fit_residual = entry.fit_residual;
        measured = true;
      } else if (!entry.recognised_name.empty()) {
        // A library object is re-posed, never fitted.
        out.reason = reason;
        if (!recognise(cluster, o, &entry, &envelope)) {
          envelope = Placed(entry, o.centroid_W);
        }
        out.source = EnvelopeSource::kRecognised;
      } else {
        out.reason = reason;
        want_fit = true;
      }
    } else {
      if (recognise(cluster, o, &entry, &envelope)) {
        out.source = EnvelopeSource::kRecognised;
      } else {
        out.reason = RefitReason::kNewTrack;
        want_fit = true;
      }
    }
    if (want_fit) {
      step = Timer();
      envelope = fit_(cluster);
      frame.fit_ms += step.ElapsedMs();
      ++entry.refits;
      if (envelope) {
        Store(*envelope, o, &entry);
        out.source = EnvelopeSource::kFitted;
      } else {
        entry.envelope.reset();
        out.source = EnvelopeSource::kDefault;
      }
    }
    if (envelope && !measured) {
      const EnvelopeCoverage coverage =
          MeasureCoverage(*envelope, cluster.points_W);
      out.coverage_margin = coverage.max_outside;
      o.fit_residual = coverage.rms_outside;
      entry.fit_residual = coverage.rms_outside;
    }
    if (envelope && entry.envelope) {
      o.envelope_half_sizes = entry.envelope_half_sizes;
    }
    o.envelope = std::move(envelope);
    o.coverage_margin = out.coverage_margin;
    o.safety_factor = entry.safety_factor;
    o.reactivity = entry.reactivity;
    o.margin_included = entry.margin_included;
    out.recognised_name = entry.recognised_name;
    out.fitness = entry.fitness;
    out.refits = entry.refits;
    switch (out.source) {
      case EnvelopeSource::kRecognised:
        ++frame.num_recognised;
        break;
      case EnvelopeSource::kCached:
        ++frame.num_cached;
        break;
      case EnvelopeSource::kFitted:
        ++frame.num_fitted;
        break;
      case EnvelopeSource::kDefault:
        ++frame.num_default;
        break;
    }
  }

  // (4) The world model; the tracker pairs exactly as Associate said.
  step = Timer();
  frame.world = world_->Update(observations, time_s);
  frame.update_ms = step.ElapsedMs();
  const std::vector<int>& assigned = frame.world.tracker.observation_track;
  for (int j = 0; j < m; ++j) {
    DSAVOID_DEMAND(ids[j] < 0 || assigned[j] == ids[j]);
    frame.clusters[j].track_id = assigned[j];
    cache_[assigned[j]] = std::move(pending[j]);
  }
  // Forget the caches of deleted tracks.
  std::set<int> live;
  for (const Track& track : world_->tracker().tracks()) live.insert(track.id);
  for (auto it = cache_.begin(); it != cache_.end();) {
    it = live.count(it->first) ? std::next(it) : cache_.erase(it);
  }
  frame.total_ms = total.ElapsedMs();
  return frame;
}

}  // namespace dsavoid
