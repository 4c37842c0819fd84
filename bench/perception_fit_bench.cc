// Fit time of one object (issue 4 target: median <= 5 ms for 2,000 points).
//
//   build*/bin/perception_fit_bench --benchmark_repetitions=10 \
//       --benchmark_report_aggregates_only=true
//
// Links dsavoid_perception (bench/perception_*_bench.cc, see CMakeLists.txt).

#include <random>

#include <benchmark/benchmark.h>

#include "../tests/perception/synthetic_shapes.h"
#include "dsavoid/perception/envelope_fit.h"
#include "dsavoid/perception/superquadric_fit.h"

namespace dsavoid {
namespace {

testing::Cluster MakeObject(testing::TrueShape::Kind kind, bool outliers,
                            bool partial = false) {
  std::mt19937 rng(7);
  testing::ClusterSpec spec;
  spec.shape.kind = kind;
  spec.shape.half = kind == testing::TrueShape::kCylinder
                        ? Eigen::Vector3d(0.033, 0.033, 0.06)
                        : Eigen::Vector3d(0.04, 0.07, 0.10);
  spec.num_points = 2000;
  spec.noise_sigma = 0.001;
  spec.outlier_fraction = outliers ? 0.2 : 0.0;
  spec.partial = partial;
  return testing::MakeCluster(spec, Eigen::Vector3d(0.1, -0.1, 0.9),
                              testing::RandomRotation3(&rng), &rng);
}

void BM_FitSuperquadric(benchmark::State& state) {
  const auto kind = static_cast<testing::TrueShape::Kind>(state.range(0));
  const testing::Cluster cluster = MakeObject(kind, state.range(1) != 0);
  SuperquadricFitOptions options;
  double iterations = 0;
  for (auto _ : state) {
    const SuperquadricFitResult r = FitSuperquadric(cluster.points_C, options);
    benchmark::DoNotOptimize(r.enclosing_scale);
    iterations += r.iterations;
  }
  state.counters["solver_iterations"] =
      benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
}
// Args: shape kind (0 box, 1 cylinder, 2 ellipsoid), 20 % outliers (0/1).
BENCHMARK(BM_FitSuperquadric)
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({2, 0})
    ->Args({0, 1})
    ->Unit(benchmark::kMillisecond);

// The whole envelope of one object: fit, CGAL hull, volume ratio (and the
// fallback polytope when taken). Args: shape kind, partial view (0/1).
void BM_FitEnvelope(benchmark::State& state) {
  const auto kind = static_cast<testing::TrueShape::Kind>(state.range(0));
  const bool partial = state.range(1) != 0;
  const testing::Cluster cluster = MakeObject(kind, false, partial);
  EnvelopeOptions options;
  options.partial_view.enabled = partial;
  for (auto _ : state) {
    const EnvelopeResult r = FitEnvelope(cluster.points_C, options);
    benchmark::DoNotOptimize(r.volume);
  }
}
BENCHMARK(BM_FitEnvelope)
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({2, 0})
    ->Args({0, 1})
    ->Args({2, 1})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace dsavoid

BENCHMARK_MAIN();
