// Per-object envelope cost on real clusters (issue 10: <= 5 ms median): the
// exact FitEnvelope calls the organized pipeline makes (its points, the
// EnvelopeFitPoints reduction, its viewpoint and support plane) on the three
// Kinect frames of ../shared/data/pcd/kinect_sequence, PCL's table scene and
// frame 60 of the default stream scene (configs/streams/default.yaml, the
// project's renderer with its sensor noise). Each object is timed in CPU
// time of the benchmark thread; the counters are the median and p90 over
// all objects and iterations.
//
//   build/bin/stream_envelope_bench --benchmark_min_time=1
//
// Sources without their data are skipped (set DSAVOID_DATA).

#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <numeric>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "../src/perception/envelope_fit_inputs.h"
#include "dsavoid/io/pcd_reader.h"
#include "dsavoid/io/stream_scene.h"
#include "dsavoid/perception/envelope_fit.h"
#include "dsavoid/sensor/depth_camera.h"
#include "dsavoid/sensor/depth_renderer.h"
#include "shared_data_path.h"

namespace dsavoid {
namespace {

using internal::EnvelopeFitInput;

double ThreadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * t.tv_nsec;
}

std::vector<EnvelopeFitInput> InputsOf(const PointCloud& cloud) {
  PerceptionConfig config;
  config.organized.threads = 1;
  config.fit.envelopes = false;  // the inputs only
  std::vector<EnvelopeFitInput> inputs;
  internal::RunOrganizedPerception(cloud, config, &inputs);
  return inputs;
}

// 0-2: the Kinect frames, 3: the table scene, 4: the stream frame.
const std::vector<EnvelopeFitInput>* Inputs(int which) {
  static const std::map<int, std::vector<EnvelopeFitInput>> all = [] {
    std::map<int, std::vector<EnvelopeFitInput>> out;
    const std::filesystem::path data =
        std::filesystem::path(TableScenePath()).parent_path();
    const std::filesystem::path sequence = data / "kinect_sequence";
    if (std::filesystem::is_directory(sequence)) {
      std::vector<std::string> files;
      for (const auto& entry : std::filesystem::directory_iterator(sequence)) {
        if (entry.path().extension() == ".pcd") files.push_back(entry.path());
      }
      std::sort(files.begin(), files.end());
      for (int k = 0; k < static_cast<int>(files.size()) && k < 3; ++k) {
        out[k] = InputsOf(ReadPcd(files[k]));
      }
    }
    if (std::filesystem::exists(TableScenePath())) {
      out[3] = InputsOf(ReadPcd(TableScenePath()));
    }
    const StreamScene scene = LoadStreamScene(
        std::string(DSAVOID_SOURCE_DIR) + "/configs/streams/default.yaml");
    DepthRenderOptions options;
    options.threads = 1;
    StreamSceneRenderer renderer(scene, options);
    DepthImage image;
    renderer.RenderFrame(60, &image);
    out[4] = InputsOf(DepthImageToCloud(image, renderer.camera().intrinsics));
    return out;
  }();
  const auto it = all.find(which);
  return it == all.end() ? nullptr : &it->second;
}

const char* kNames[] = {"kinect frame 1", "kinect frame 2", "kinect frame 3",
                        "table scene", "default stream frame 60"};

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const std::size_t k = static_cast<std::size_t>(q * (v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

// range(0): a source, or -1 for every source. range(1): 1 for the fit as
// configured, 0 for the fit before 2026-12-24 (a residual block per point,
// DENSE_QR: SuperquadricFitOptions::single_residual_block and
// normal_equations false), on every source only.
void BM_EnvelopePerObject(benchmark::State& state) {
  const bool before = state.range(1) == 0;
  std::vector<const EnvelopeFitInput*> objects;
  const int which = static_cast<int>(state.range(0));
  for (int k = 0; k < 5; ++k) {
    if (which >= 0 && k != which) continue;
    if (const std::vector<EnvelopeFitInput>* inputs = Inputs(k)) {
      for (const EnvelopeFitInput& input : *inputs) objects.push_back(&input);
    }
  }
  if (objects.empty()) {
    state.SkipWithError("no clusters (data not found: set DSAVOID_DATA)");
    return;
  }
  std::vector<double> cpu_ms;
  std::vector<double> volume_ratios;
  int superquadrics = 0;
  long points = 0;
  for (auto _ : state) {
    for (const EnvelopeFitInput* input : objects) {
      const double t0 = ThreadCpuMs();
      EnvelopeOptions options = input->options;
      if (before) {
        options.superquadric.single_residual_block = false;
        options.superquadric.normal_equations = false;
      }
      const EnvelopeResult result = FitEnvelope(input->points_C, options);
      cpu_ms.push_back(ThreadCpuMs() - t0);
      benchmark::DoNotOptimize(result.volume);
      superquadrics += result.type == EnvelopeType::kSuperquadric;
      points += input->points_C.cols();
      if (volume_ratios.size() < objects.size()) {
        volume_ratios.push_back(result.volume_ratio);
      }
    }
  }
  const double fits = static_cast<double>(cpu_ms.size());
  state.counters["objects"] = static_cast<double>(objects.size());
  state.counters["median_cpu_ms"] = Quantile(cpu_ms, 0.5);
  state.counters["p90_cpu_ms"] = Quantile(cpu_ms, 0.9);
  state.counters["max_cpu_ms"] = *std::max_element(cpu_ms.begin(), cpu_ms.end());
  state.counters["superquadric_share"] = superquadrics / fits;
  state.counters["mean_points"] = points / fits;
  // Envelope volume / hull volume, mean and largest over the objects (the
  // fit quality: deterministic, so one iteration's).
  state.counters["mean_volume_ratio"] =
      std::accumulate(volume_ratios.begin(), volume_ratios.end(), 0.0) /
      static_cast<double>(volume_ratios.size());
  state.counters["max_volume_ratio"] =
      *std::max_element(volume_ratios.begin(), volume_ratios.end());
  if (std::getenv("DSAVOID_BENCH_PRINT_RATIOS") != nullptr) {
    for (size_t k = 0; k < volume_ratios.size(); ++k) {
      double sum_ms = 0.0;
      for (size_t i = k; i < cpu_ms.size(); i += objects.size()) {
        sum_ms += cpu_ms[i];
      }
      std::fprintf(
          stderr, "%s object %zu volume_ratio %.9f cpu_ms %.2f\n",
          before ? "before" : "after", k, volume_ratios[k],
          sum_ms / static_cast<double>(cpu_ms.size() / objects.size()));
    }
  }
  std::string label = which >= 0 ? kNames[which] : "all real clusters";
  if (before) label += ", fit before 2026-12-24";
  state.SetLabel(label);
}
BENCHMARK(BM_EnvelopePerObject)
    ->Args({-1, 0})
    ->Args({-1, 1})
    ->Args({0, 1})
    ->Args({1, 1})
    ->Args({2, 1})
    ->Args({3, 1})
    ->Args({4, 1})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace dsavoid

BENCHMARK_MAIN();
