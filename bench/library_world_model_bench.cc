// The world model's two sides: one control step (modulated velocity and
// the quasi-static check) with 10 and 500 obstacles, most of them far away,
// culling (footnote 7) on and off; and one perception frame of 50 clusters
// (tracker alone, and tracker + inflation + publish).
//
//   build/bin/library_world_model_bench --benchmark_repetitions=5 \
//       --benchmark_report_aggregates_only=true
//
// docs/performance.md ("World model") keeps the table.

#include <memory>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "dsavoid/core/sphere.h"
#include "dsavoid/library/object_pipeline.h"
#include "dsavoid/library/world_model.h"

namespace dsavoid {
namespace {

// K balls: `num_near` within 0.5-1 m of the robot's path, the rest 3-20 m
// away.
std::vector<ObservedObject> Scene(int K, double t, unsigned seed,
                                  int num_near = 5) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> radius(0.05, 0.15);
  std::vector<ObservedObject> observations;
  for (int k = 0; k < K; ++k) {
    const bool near = k < num_near;
    Vec<3> direction(unit(rng), unit(rng), unit(rng));
    direction.normalize();
    const double distance =
        near ? 0.5 + 0.1 * k : 3.0 + 17.0 * (unit(rng) + 1.0) / 2.0;
    const Vec<3> velocity(0.1 * unit(rng), 0.1 * unit(rng), 0.0);
    ObservedObject o;
    o.centroid_W = distance * direction + t * velocity;
    const double r = radius(rng);
    o.half_extent_W = Vec<3>::Constant(r);
    Obstacle<3> envelope(std::make_unique<Sphere>(3, r));
    envelope.SetPose(o.centroid_W, Mat<3>::Identity());
    o.envelope = std::move(envelope);
    o.fit_residual = 0.002;
    o.sensor_W = Vec<3>(0.0, 0.0, 1.5);
    observations.push_back(std::move(o));
  }
  return observations;
}

// culling: 0 = off, 1 = sigma 1e-3, 2 = sigma 1e-2, both without the
// pre-filter, 3 = sigma 1e-2 with the pre-filter (exact weights), 4 = sigma
// 1e-2 ignoring the irrelevant obstacles (footnote 7 literally: the
// default).
WorldModelOptions Options(int culling) {
  WorldModelOptions options;
  options.tracker.frames_to_confirm = 1;
  options.tracker.max_speed = 100.0;  // the far balls are placed at random
  const double sigma[] = {0.0, 1e-3, 1e-2, 1e-2, 1e-2};
  options.modulation.relevance_threshold = sigma[culling];
  options.modulation.prefilter = culling >= 3;
  options.modulation.ignore_irrelevant = culling == 4;
  return options;
}

void BM_ControlStep(benchmark::State& state) {
  const int K = static_cast<int>(state.range(0));
  WorldModel model(Options(static_cast<int>(state.range(1))));
  model.Update(Scene(K, 0.0, 1, static_cast<int>(state.range(2))), 0.0);
  std::vector<Vec<3>> points;
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> unit(-0.2, 0.2);
  while (points.size() < 64) {
    const Vec<3> x(unit(rng), unit(rng), unit(rng));
    if (model.Query(x).gamma_min > 1.0) points.push_back(x);
  }
  const Vec<3> attractor(2.0, 0.0, 0.0);
  size_t i = 0;
  double t = 0.0;
  for (auto _ : state) {
    const Vec<3>& x = points[i++ & 63];
    const ControlStep step = model.ModulatedVelocity(x, attractor - x, t);
    benchmark::DoNotOptimize(step);
    t += 1e-3;
  }
  state.counters["obstacles"] = K;
}
// near: 5 balls near the robot (relevant), or 0 (every ball far).
BENCHMARK(BM_ControlStep)
    ->ArgNames({"K", "culling", "near"})
    ->ArgsProduct({{10, 500}, {0, 1, 2, 3, 4}, {5, 0}});

// The Modulator alone (no quasi-static check, no buffer) on the same
// balls, eta 1.3 and rho 1: what culling and the pre-filter change.
void BM_Modulate(benchmark::State& state) {
  const int K = static_cast<int>(state.range(0));
  const WorldModelOptions options = Options(static_cast<int>(state.range(1)));
  std::vector<Obstacle<3>> obstacles;
  for (const ObservedObject& o :
       Scene(K, 0.0, 1, static_cast<int>(state.range(2)))) {
    Obstacle<3> obstacle = *o.envelope;
    obstacle.set_safety_factor(1.3);
    obstacles.push_back(std::move(obstacle));
  }
  const Modulator<3> modulator(std::move(obstacles), options.modulation);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> unit(-0.2, 0.2);
  std::vector<Vec<3>> points;
  while (points.size() < 64) {
    const Vec<3> x(unit(rng), unit(rng), unit(rng));
    if (modulator.MinGamma(x) > 1.0) points.push_back(x);
  }
  const Vec<3> attractor(2.0, 0.0, 0.0);
  size_t i = 0;
  for (auto _ : state) {
    const Vec<3>& x = points[i++ & 63];
    benchmark::DoNotOptimize(modulator.Modulate(x, attractor - x));
  }
}
BENCHMARK(BM_Modulate)
    ->ArgNames({"K", "culling", "near"})
    ->ArgsProduct({{10, 500}, {0, 2, 3, 4}, {5, 0}});

// One 30 Hz frame of K moving clusters through the tracker.
void BM_TrackerUpdate(benchmark::State& state) {
  const int K = static_cast<int>(state.range(0));
  Tracker tracker(Options(4).tracker);
  std::vector<std::vector<ObservedObject>> frames;
  for (int f = 0; f < 32; ++f) frames.push_back(Scene(K, f / 30.0, 3));
  int frame = 0;
  for (auto _ : state) {
    const TrackerUpdate update =
        tracker.Update(frames[frame % 32], frame / 30.0);
    benchmark::DoNotOptimize(update);
    ++frame;
    if (frame % 32 == 0) {  // the scene jumps back: restart the tracker
      state.PauseTiming();
      tracker = Tracker(Options(4).tracker);
      frame = 0;
      state.ResumeTiming();
    }
  }
}
BENCHMARK(BM_TrackerUpdate)->ArgName("clusters")->Arg(50);

// The same frame through the whole perception side of the world model.
void BM_WorldModelUpdate(benchmark::State& state) {
  const int K = static_cast<int>(state.range(0));
  std::vector<std::vector<ObservedObject>> frames;
  for (int f = 0; f < 32; ++f) frames.push_back(Scene(K, f / 30.0, 3));
  auto model = std::make_unique<WorldModel>(Options(4));
  int frame = 0;
  for (auto _ : state) {
    const WorldUpdate update = model->Update(frames[frame % 32], frame / 30.0);
    benchmark::DoNotOptimize(update);
    ++frame;
    if (frame % 32 == 0) {
      state.PauseTiming();
      model = std::make_unique<WorldModel>(Options(4));
      frame = 0;
      state.ResumeTiming();
    }
  }
}
BENCHMARK(BM_WorldModelUpdate)->ArgName("clusters")->Arg(50);

// One 30 Hz frame of `K` clusters (ellipsoids of 300 surface points, 1 mm
// noise, on a 0.4 m grid, moving at 0.1 m/s) through the ObjectPipeline.
std::vector<std::vector<Cluster>> ClusterFrames(int K, int frames) {
  std::mt19937 rng(4);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> size(0.03, 0.08);
  std::vector<Vec<3>> centers, axes;
  for (int k = 0; k < K; ++k) {
    centers.emplace_back(0.4 * (k % 10), 0.4 * (k / 10), 0.8);
    axes.emplace_back(size(rng), size(rng), size(rng));
  }
  std::vector<std::vector<Cluster>> out(frames);
  for (int f = 0; f < frames; ++f) {
    for (int k = 0; k < K; ++k) {
      Cluster cluster;
      cluster.points_W.resize(3, 300);
      const Vec<3> c = centers[k] + Vec<3>(0.1, 0.0, 0.0) * (f / 30.0);
      for (int j = 0; j < 300; ++j) {
        const Vec<3> u =
            Vec<3>(normal(rng), normal(rng), normal(rng)).normalized();
        cluster.points_W.col(j) =
            c + axes[k].cwiseProduct(u) +
            0.001 * Vec<3>(normal(rng), normal(rng), normal(rng));
      }
      cluster.sensor_W = Vec<3>(2.0, -1.0, 1.5);
      out[f].push_back(std::move(cluster));
    }
  }
  return out;
}

// cache: 1 = the refit cache as configured (hits after the first frame),
// 0 = every frame refits every cluster (tolerances 0: misses, FitEnvelope).
void BM_ObjectPipelineFrame(benchmark::State& state) {
  const int K = static_cast<int>(state.range(0));
  const bool cache = state.range(1) != 0;
  const std::vector<std::vector<Cluster>> frames = ClusterFrames(K, 16);
  ObjectPipelineOptions options;
  options.world = Options(4);
  if (!cache) {
    options.coverage_tolerance = 0.0;
    options.extent_tolerance = 0.0;
    options.extent_tolerance_ratio = 0.0;
  }
  auto pipeline = std::make_unique<ObjectPipeline>(options);
  pipeline->Process(frames[0], 0.0);
  int frame = 1;
  int fitted = 0;
  int steps = 0;
  double associate_ms = 0.0, cache_ms = 0.0, fit_ms = 0.0, update_ms = 0.0;
  for (auto _ : state) {
    const ObjectFrame result = pipeline->Process(frames[frame], frame / 30.0);
    fitted += result.num_fitted;
    associate_ms += result.associate_ms;
    cache_ms += result.cache_ms;
    fit_ms += result.fit_ms;
    update_ms += result.update_ms;
    ++steps;
    benchmark::DoNotOptimize(result);
    if (++frame == 16) {
      state.PauseTiming();
      pipeline = std::make_unique<ObjectPipeline>(options);
      pipeline->Process(frames[0], 0.0);
      frame = 1;
      state.ResumeTiming();
    }
  }
  state.counters["fits_per_frame"] = static_cast<double>(fitted) / steps;
  // Wall time of the steps (ms per frame).
  state.counters["associate_ms"] = associate_ms / steps;
  state.counters["cache_ms"] = cache_ms / steps;
  state.counters["fit_ms"] = fit_ms / steps;
  state.counters["update_ms"] = update_ms / steps;
}
BENCHMARK(BM_ObjectPipelineFrame)
    ->ArgNames({"clusters", "cache"})
    ->Args({50, 1})
    ->Args({50, 0})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace dsavoid

BENCHMARK_MAIN();
