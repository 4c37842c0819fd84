// The closed loop's control step (stream/stream_controller.h): nominal DS,
// WorldModel::ModulatedVelocity, speed limit, stall test and boundary-safe
// step, with K obstacles (spheres, 5 of them near the path); beside it the
// world model's modulated velocity alone (the baseline: what the step adds)
// and the ground-truth query of the loop (GroundTruth::Nearest on the
// default scene's 11 true meshes).
//
//   build/bin/stream_control_bench --benchmark_repetitions=3 \
//       --benchmark_report_aggregates_only=true
//
// docs/stream.md ("Measured") keeps the table.

#include <memory>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "dsavoid/core/sphere.h"
#include "dsavoid/io/stream_scene.h"
#include "dsavoid/library/world_model.h"
#include "dsavoid/sensor/ground_truth.h"
#include "dsavoid/stream/stream_controller.h"

namespace dsavoid {
namespace {

std::vector<ObservedObject> Balls(int K) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<ObservedObject> balls;
  for (int k = 0; k < K; ++k) {
    const bool near = k < 5;
    ObservedObject o;
    o.centroid_W = near ? Vec<3>(-0.4 + 0.2 * k, 0.2 * unit(rng), 0.25)
                        : Vec<3>(3.0 * unit(rng), 3.0 * unit(rng) + 4.0, 1.0);
    o.half_extent_W = Vec<3>::Constant(0.05);
    Obstacle<3> envelope(std::make_unique<Sphere>(3, 0.05));
    envelope.SetPose(o.centroid_W, Mat<3>::Identity());
    o.envelope = std::move(envelope);
    o.sensor_W = Vec<3>(0.0, -1.2, 0.9);
    balls.push_back(std::move(o));
  }
  return balls;
}

RobotSpec Robot() {
  return *ParseStreamScene(
              "objects: []\nrobot: {start: [-0.6, 0, 0.2], target: [0.6, 0, "
              "0.2], ds: {type: linear, gain: [1, 1, 1]}}\n",
              "bench.yaml")
              .robot;
}

// Publishes every 1/30 s of control time; runs the step until the target
// is near, then starts over.
void BM_ControlStep(benchmark::State& state) {
  const std::vector<ObservedObject> balls = Balls(state.range(0));
  WorldModelOptions options;
  options.publish_tentative = true;
  std::unique_ptr<WorldModel> world;
  std::unique_ptr<StreamController> controller;
  double frame = 0.0;
  const auto restart = [&] {
    world = std::make_unique<WorldModel>(options);
    controller = std::make_unique<StreamController>(
        Robot(), StreamControlOptions(), world.get());
    frame = 0.0;
  };
  restart();
  for (auto _ : state) {
    if (controller->t() >= frame) {
      state.PauseTiming();
      if (controller->t() > 4.0) restart();
      world->Update(balls, frame);
      frame += 1.0 / 30.0;
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(controller->Step());
  }
}
BENCHMARK(BM_ControlStep)
    ->Arg(1)
    ->Arg(10)
    ->Arg(50)
    ->Unit(benchmark::kMicrosecond);

// Baseline: WorldModel::ModulatedVelocity alone at the same states.
void BM_ModulatedVelocityOnly(benchmark::State& state) {
  const std::vector<ObservedObject> balls = Balls(state.range(0));
  WorldModelOptions options;
  options.publish_tentative = true;
  WorldModel world(options);
  world.Update(balls, 0.0);
  Vec<3> x(-0.6, 0.0, 0.2);
  const Vec<3> target(0.6, 0.0, 0.2);
  double t = 0.0;
  for (auto _ : state) {
    const ControlStep step = world.ModulatedVelocity(x, target - x, t);
    benchmark::DoNotOptimize(step);
    x += 0.002 * step.modulated.velocity;
    t += 0.002;
    if ((x - target).norm() < 0.01 || t > 0.4) {
      x = Vec<3>(-0.6, 0.0, 0.2);
      t = 0.0;
    }
  }
}
BENCHMARK(BM_ModulatedVelocityOnly)
    ->Arg(1)
    ->Arg(10)
    ->Arg(50)
    ->Unit(benchmark::kMicrosecond);

void BM_GroundTruthDefaultScene(benchmark::State& state) {
  const StreamScene scene = LoadStreamScene(std::string(DSAVOID_SOURCE_DIR) +
                                            "/configs/streams/default.yaml");
  const GroundTruth truth(scene);
  const RobotSpec& robot = *scene.robot;
  double s = 0.0;
  for (auto _ : state) {
    const Vec<3> x = (1.0 - s) * robot.start + s * robot.target;
    benchmark::DoNotOptimize(truth.Nearest(x, 4.0 * s));
    s += 1e-3;
    if (s > 1.0) s = 0.0;
  }
}
BENCHMARK(BM_GroundTruthDefaultScene)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace dsavoid

BENCHMARK_MAIN();
