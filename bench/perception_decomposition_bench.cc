// Convex decomposition (perception/convex_decomposition.h) on concave
// objects: what it buys (the union of the part envelopes over the convex
// hull of the points, beside the single envelope over the hull) and what it
// costs (time per cluster against the single FitEnvelope in the same run,
// and the modulation's evaluation time per extra part obstacle).
//
//   DSAVOID_DATA=../shared/data \
//       build/bin/perception_decomposition_bench
//       --benchmark_counters_tabular=true
//
// Shapes: an L block, a U, a table (unions of boxes), the mug and lamp of
// geometry/primitive_mesh.h, and a few ../shared/data/psb meshes (skipped
// when absent), each sampled with 3000 area-uniform points (fixed seeds).
// docs/perception.md ("Convex decomposition") keeps the table.

#include <filesystem>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "../tests/perception/concave_shapes.h"
#include "dsavoid/core/modulator.h"
#include "dsavoid/geometry/surface_sampling.h"
#include "dsavoid/io/mesh_reader.h"
#include "dsavoid/perception/convex_decomposition.h"
#include "dsavoid/perception/envelope_fit.h"
#include "shared_data_path.h"

namespace dsavoid {
namespace {

constexpr int kPoints = 3000;

std::filesystem::path PsbDir() {
  return std::filesystem::path(TableScenePath()).parent_path().parent_path() /
         "psb";
}

// A PSB mesh, scaled to a 0.3 m bounding-box diagonal (the benchmark's units
// are arbitrary), sampled.
Eigen::Matrix3Xd PsbPoints(const std::string& id) {
  const Mesh mesh = ReadMesh((PsbDir() / (id + ".off")).string());
  Eigen::Matrix3Xd points = SampleMeshSurface(mesh, kPoints, 5).points;
  const Eigen::Vector3d lo = points.rowwise().minCoeff();
  const Eigen::Vector3d hi = points.rowwise().maxCoeff();
  const double scale = 0.3 / (hi - lo).norm();
  return (points.colwise() - lo) * scale;
}

Eigen::Matrix3Xd ShapePoints(const std::string& name) {
  if (name == "L")
    return testing::SampleBoxUnion(testing::LShape(), kPoints, 1);
  if (name == "U")
    return testing::SampleBoxUnion(testing::UShape(), kPoints, 2);
  if (name == "table") {
    return testing::SampleBoxUnion(testing::TableShape(), kPoints, 3);
  }
  if (name == "mug") return testing::SampleMug(kPoints, 4);
  if (name == "lamp") return testing::SampleLamp(kPoints, 5);
  return PsbPoints(name);
}

const std::vector<std::string>& Shapes() {
  static const std::vector<std::string> shapes = [] {
    std::vector<std::string> s = {"L", "U", "table", "mug", "lamp"};
    // Mug, desk lamp, chair, table, shelf, bicycle of the benchmark.
    for (const char* id : {"m508", "m606", "m826", "m889", "m862", "m1476"}) {
      if (std::filesystem::exists(PsbDir() / (std::string(id) + ".off"))) {
        s.push_back(id);
      }
    }
    return s;
  }();
  return shapes;
}

// The single envelope (the baseline).
void BM_Whole(benchmark::State& state, const std::string& name) {
  const Eigen::Matrix3Xd points = ShapePoints(name);
  const DecomposedEnvelope ref =
      FitDecomposedEnvelope(points, DecompositionOptions{});
  const double hull = ComputeConvexHull(points).volume;
  for (auto _ : state) {
    const EnvelopeResult e = FitEnvelope(points);
    benchmark::DoNotOptimize(e.volume);
  }
  const double ratio = ref.whole.volume / hull;
  state.counters["parts"] = 1;
  state.counters["union_hull"] = ratio;
  state.counters["coverage"] = ref.coverage;
}

// FitDecomposedEnvelope with max_parts N (its time includes the single
// envelope, always fitted as the baseline).
void BM_Decomposed(benchmark::State& state, const std::string& name) {
  const Eigen::Matrix3Xd points = ShapePoints(name);
  DecompositionOptions options;
  options.max_parts = static_cast<int>(state.range(0));
  DecomposedEnvelope d;
  for (auto _ : state) {
    d = FitDecomposedEnvelope(points, options);
    // A copy: DoNotOptimize on the member itself clobbered it (GCC 12).
    const double volume = d.union_volume;
    benchmark::DoNotOptimize(volume);
  }
  const double hull = d.decomposition.metrics.hull_volume;
  const double ratio = d.union_volume / hull;
  state.counters["parts"] = static_cast<double>(d.parts.size());
  state.counters["union_hull"] = ratio;
  state.counters["whole_hull"] = d.whole.volume / hull;
  state.counters["parthull_hull"] = d.decomposition.metrics.part_hull_ratio;
  state.counters["coverage"] = d.coverage;
  state.counters["decomp_ms"] = d.decomposition.metrics.time_ms;
}

// One Modulate call with the first k part obstacles of the table
// decomposed into up to 8 parts (k = 0: its single envelope), at free
// points around it.
void BM_ModulateParts(benchmark::State& state) {
  static const DecomposedEnvelope d = [] {
    DecompositionOptions options;
    options.max_parts = 8;
    return FitDecomposedEnvelope(ShapePoints("table"), options);
  }();
  const int k = static_cast<int>(state.range(0));
  if (k > static_cast<int>(d.parts.size())) {
    state.SkipWithError("fewer parts");
    return;
  }
  std::vector<Obstacle<3>> obstacles;
  if (k == 0) {
    obstacles.push_back(d.whole.MakeObstacle());
  } else {
    for (int j = 0; j < k; ++j) obstacles.push_back(d.parts[j].MakeObstacle());
  }
  const Modulator<3> modulator(std::move(obstacles));
  std::vector<Eigen::Vector3d> points;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.3, 0.9);
  while (points.size() < 64) {
    const Eigen::Vector3d x(u(rng), u(rng), u(rng));
    if (modulator.MinGamma(x) > 1.0) points.push_back(x);
  }
  const Eigen::Vector3d f(-0.5, -0.5, -0.5);
  std::size_t i = 0;
  for (auto _ : state) {
    const Modulated<3> out = modulator.Modulate(points[i++ & 63], f);
    benchmark::DoNotOptimize(out.velocity.data());
  }
  state.counters["obstacles"] = k == 0 ? 1 : k;
}

void Register() {
  for (const std::string& name : Shapes()) {
    benchmark::RegisterBenchmark(("Whole/" + name).c_str(), BM_Whole, name)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(3);
    benchmark::RegisterBenchmark(("Decomposed/" + name).c_str(), BM_Decomposed,
                                 name)
        ->Arg(2)
        ->Arg(4)
        ->Arg(8)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(3);
  }
  benchmark::RegisterBenchmark("ModulateParts", BM_ModulateParts)
      ->DenseRange(0, 5);
}

}  // namespace
}  // namespace dsavoid

int main(int argc, char** argv) {
  dsavoid::Register();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
