// Depth rendering of the default stream scene (configs/streams/default.yaml,
// the cluttered desk of Fig. 18) at 640x480: ray modes (single rays vs
// packets vs streams) on 1 and 2 threads, the per-frame instance update
// (poses of the moving objects + top-level rebuild), the sensor model, and a
// whole frame. docs/performance.md ("Depth rendering") has the figures.
//
//   build/bin/sensor_render_bench --benchmark_min_time=0.5

#include <string>

#include <benchmark/benchmark.h>
#include <tbb/task_arena.h>

#include "dsavoid/io/stream_scene.h"
#include "dsavoid/sensor/depth_camera.h"
#include "dsavoid/sensor/depth_renderer.h"

namespace dsavoid {
namespace {

const StreamScene& DefaultScene() {
  static const StreamScene scene = LoadStreamScene(
      std::string(DSAVOID_SOURCE_DIR) + "/configs/streams/default.yaml");
  return scene;
}

// Exact depth, objects posed once: the ray casting alone.
void BM_RenderExact(benchmark::State& state) {
  DepthRenderOptions options;
  options.mode = static_cast<RayMode>(state.range(0));
  options.threads = static_cast<int>(state.range(1));
  StreamSceneRenderer renderer(DefaultScene(), options);
  renderer.SetTime(2.0);
  DepthImage image;
  for (auto _ : state) {
    renderer.RenderExact(&image);
    benchmark::DoNotOptimize(image.depth_m.data());
  }
  state.SetLabel(std::string(RayModeName(options.mode)) + ", " +
                 std::to_string(renderer.renderer().triangle_count()) +
                 " triangles, " + std::to_string(image.ValidCount()) + " hits");
}
BENCHMARK(BM_RenderExact)
    ->ArgNames({"mode", "threads"})
    ->ArgsProduct({{static_cast<int>(RayMode::kSingle),
                    static_cast<int>(RayMode::kPacket4),
                    static_cast<int>(RayMode::kPacket8),
                    static_cast<int>(RayMode::kPacket16),
                    static_cast<int>(RayMode::kStream)},
                   {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The per-frame instance update: every object's pose and presence at a new
// time, then the top-level rebuild (rtcCommitScene).
void BM_InstanceUpdate(benchmark::State& state) {
  DepthRenderOptions options;
  options.threads = 1;
  StreamSceneRenderer renderer(DefaultScene(), options);
  int frame = 0;
  for (auto _ : state) {
    renderer.SetTime(renderer.FrameTime(frame++ % 240));
  }
  state.SetLabel(std::to_string(DefaultScene().objects.size()) + " objects");
}
BENCHMARK(BM_InstanceUpdate)->Unit(benchmark::kMicrosecond)->UseRealTime();

// The sensor model on an exact frame (Kinect, dropout, flying pixels), in
// an arena of 1 or 2 threads.
void BM_DepthNoise(benchmark::State& state) {
  StreamSceneRenderer renderer(DefaultScene());
  renderer.SetTime(2.0);
  DepthImage exact;
  renderer.RenderExact(&exact);
  DepthImage image = exact;
  std::uint64_t seed = 1;
  tbb::task_arena arena(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    state.PauseTiming();
    image.depth_m = exact.depth_m;
    state.ResumeTiming();
    arena.execute([&] { ApplyDepthNoise(renderer.camera(), seed++, &image); });
    benchmark::DoNotOptimize(image.depth_m.data());
  }
}
BENCHMARK(BM_DepthNoise)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// A whole frame as `dsavoid render` makes it: update, render, noise.
void BM_Frame(benchmark::State& state) {
  DepthRenderOptions options;
  options.threads = static_cast<int>(state.range(0));
  StreamSceneRenderer renderer(DefaultScene(), options);
  DepthImage image;
  int frame = 0;
  for (auto _ : state) {
    renderer.RenderFrame(frame++ % 240, &image);
    benchmark::DoNotOptimize(image.depth_m.data());
  }
}
BENCHMARK(BM_Frame)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace dsavoid

BENCHMARK_MAIN();
