#include "dsavoid/library/world_model.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "dsavoid/core/check.h"

namespace dsavoid {

bool WorldModelOptions::IsValid(std::string* why) const {
  return tracker.IsValid(why) && inflation.IsValid(why) &&
         quasi_static.IsValid(why) && modulation.IsValid(why);
}

namespace {
const WorldModelOptions& Checked(const WorldModelOptions& options) {
  std::string why;
  DSAVOID_THROW_UNLESS(options.IsValid(&why), why);
  return options;
}
}  // namespace

WorldModel::WorldModel(WorldModelOptions options)
    : options_(Checked(options)),
      tracker_(options_.tracker),
      buffer_(Snapshot{}) {}

WorldUpdate WorldModel::Update(const std::vector<ObservedObject>& observations,
                               double time_s) {
  WorldUpdate result;
  result.tracker = tracker_.Update(observations, time_s);
  std::vector<Obstacle<3>> obstacles;
  Snapshot snapshot;
  snapshot.time = time_s;
  for (const Track& track : tracker_.tracks()) {
    if (!track.confirmed() && !options_.publish_tentative) continue;
    InflationInput in;
    in.half_sizes = track.envelope_half_sizes;
    in.center_W = track.envelope.center();
    in.R_WO = track.envelope.rotation();
    in.sensor_W = track.sensor_W;
    in.position_covariance_W = track.filter.position_covariance();
    in.velocity_W = track.velocity_W();
    in.fit_residual = track.fit_residual;
    in.coverage_margin = track.coverage_margin;
    in.safety_factor = track.safety_factor;
    in.reactivity = track.reactivity;
    in.margin_included = track.margin_included;
    WorldObstacle published;
    published.id = track.id;
    published.status = track.status;
    published.position_W = track.position_W();
    published.velocity_W = track.velocity_W();
    published.inflation = ComputeInflation(in, options_.inflation);

    Obstacle<3> obstacle = track.envelope;
    obstacle.set_name("track " + std::to_string(track.id));
    obstacle.set_safety_factor(published.inflation.safety_factor);
    obstacle.set_reactivity(published.inflation.reactivity);
    obstacle.set_tail_effect(options_.tail_effect);
    obstacle.set_velocity(options_.use_obstacle_velocity ? track.velocity_W()
                                                         : Vec<3>::Zero());
    result.published.push_back(obstacle);
    obstacles.push_back(std::move(obstacle));
    snapshot.ids.push_back(track.id);
    snapshot.velocities_W.push_back(track.velocity_W());
    snapshot.velocity_covariances_W.push_back(
        track.filter.velocity_covariance());
    result.obstacles.push_back(published);
  }
  snapshot.ratios.assign(obstacles.size(), 0.0);
  snapshot.checked.assign(obstacles.size(), 0);
  snapshot.modulator = Modulator<3>(std::move(obstacles), options_.modulation);
  buffer_.Publish(std::move(snapshot));
  return result;
}

ControlStep WorldModel::ModulatedVelocity(const Vec<3>& x_W, const Vec<3>& f_W,
                                          double t_s) {
  ControlStep step;
  Snapshot& snapshot = buffer_.Acquire(&step.new_world);
  const Modulator<3>& modulator = snapshot.modulator;
  step.modulated = modulator.Modulate(x_W, f_W);
  step.world_time = snapshot.time;
  step.world_age = t_s - snapshot.time;
  step.num_obstacles = modulator.num_obstacles();
  const QuasiStaticOptions& quasi_static = options_.quasi_static;
  // Ignoring (footnote 7): only the relevant obstacles are checked; the
  // entries the previous step wrote are reset to 0 first, so the cost does
  // not grow with the far obstacles.
  const bool ignoring = modulator.options().ignore_irrelevant;
  if (ignoring) {
    for (int j = 0; j < snapshot.num_checked; ++j) {
      snapshot.ratios[snapshot.checked[j]] = 0.0;
    }
    snapshot.num_checked = 0;
  }
  const int n = ignoring ? modulator.num_relevant() : step.num_obstacles;
  for (int j = 0; j < n; ++j) {
    const int k = ignoring ? modulator.relevant(j) : j;
    if (ignoring) snapshot.checked[snapshot.num_checked++] = k;
    const QuasiStaticCheck check = CheckQuasiStatic(
        x_W, step.modulated.velocity, modulator.obstacle(k).center(),
        snapshot.velocities_W[k], snapshot.velocity_covariances_W[k],
        quasi_static);
    snapshot.ratios[k] = check.ratio;
    if (check.ratio > step.max_quasi_static_ratio) {
      step.max_quasi_static_ratio = check.ratio;
      step.worst_id = snapshot.ids[k];
    }
    if (check.violation) ++step.quasi_static_violations;
    if (check.exceeded) ++step.quasi_static_raw_violations;
  }
  ++summary_.steps;
  if (step.quasi_static_violations > 0) ++summary_.violating_steps;
  summary_.violations += step.quasi_static_violations;
  summary_.raw_violations += step.quasi_static_raw_violations;
  summary_.max_ratio =
      std::max(summary_.max_ratio, step.max_quasi_static_ratio);
  return step;
}

WorldQuery WorldModel::Query(const Vec<3>& x_W) {
  WorldQuery query;
  const Snapshot& snapshot = buffer_.Acquire();
  int closest = -1;
  query.gamma_min = snapshot.modulator.MinGamma(x_W, &closest);
  if (closest < 0) return query;
  query.closest_id = snapshot.ids[closest];
  Vec<3> n_W;
  const double gamma =
      snapshot.modulator.obstacle(closest).GammaAndNormal(x_W, &n_W);
  const double slope = n_W.norm();
  query.clearance = slope > 0.0 ? (gamma - 1.0) / slope
                                : -std::numeric_limits<double>::infinity();
  return query;
}

}  // namespace dsavoid
