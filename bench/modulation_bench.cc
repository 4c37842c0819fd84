// One modulated-velocity evaluation (Table 1) for K rotated ellipsoids, in
// closed form (Modulator::Modulate) beside the paper's literal E D E^-1 with
// an LU inverse (Modulator::ModulateLiteral), in the same run.
//
//   build/bin/modulation_bench --benchmark_repetitions=5 \
//       --benchmark_report_aggregates_only=true
//
// docs/performance.md keeps the table; scripts/bench.sh regenerates it.

#include <random>
#include <vector>

#include <benchmark/benchmark.h>
#include <Eigen/Dense>

#include "dsavoid/core/modulator.h"
#include "dsavoid/core/superellipsoid.h"

namespace dsavoid {
namespace {

// K rotated ellipsoids (axes 0.1-0.5) scattered in a cube whose side grows
// with K^(1/d), so the obstacle density stays that of a cluttered table.
template <int D>
std::vector<Obstacle<D>> Scene(int d, int K, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> axis(0.1, 0.5);
  std::normal_distribution<double> normal;
  const double side = 2.0 * std::pow(static_cast<double>(K), 1.0 / d);
  std::uniform_real_distribution<double> coordinate(-side, side);
  std::vector<Obstacle<D>> obstacles;
  for (int k = 0; k < K; ++k) {
    std::vector<double> axes(d), powers(d, 1.0);
    for (double& a : axes) a = axis(rng);
    Obstacle<D> o(std::make_unique<Superellipsoid>(axes, powers));
    Eigen::MatrixXd A(d, d);
    for (int i = 0; i < d * d; ++i) A.data()[i] = normal(rng);
    Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(A).householderQ();
    if (Q.determinant() < 0) Q.col(0) *= -1;
    Vec<D> c(d);
    for (int i = 0; i < d; ++i) c[i] = coordinate(rng);
    o.SetPose(c, Mat<D>(Q));
    o.set_safety_factor(1.2);
    obstacles.push_back(std::move(o));
  }
  return obstacles;
}

// Query points in the free space of the scene, cycled through.
template <int D>
std::vector<Vec<D>> FreePoints(const Modulator<D>& m, int d, int K) {
  std::mt19937 rng(7);
  const double side = 2.0 * std::pow(static_cast<double>(K), 1.0 / d);
  std::uniform_real_distribution<double> coordinate(-side, side);
  std::vector<Vec<D>> points;
  while (points.size() < 64) {
    Vec<D> x(d);
    for (int i = 0; i < d; ++i) x[i] = coordinate(rng);
    if (m.MinGamma(x) > 1.0) points.push_back(x);
  }
  return points;
}

enum class Method { kClosedForm, kLiteral };

template <int D>
void Run(benchmark::State& state, int d, Method method, double sigma) {
  const int K = static_cast<int>(state.range(0));
  ModulationOptions options;
  options.relevance_threshold = sigma;
  const Modulator<D> modulator(Scene<D>(d, K, 42), options);
  const std::vector<Vec<D>> points = FreePoints(modulator, d, K);
  const Vec<D> f = Vec<D>::Constant(d, -0.5);
  size_t i = 0;
  for (auto _ : state) {
    const Vec<D>& x = points[i++ & 63];
    const Modulated<D> out = method == Method::kClosedForm
                                 ? modulator.Modulate(x, f)
                                 : modulator.ModulateLiteral(x, f);
    benchmark::DoNotOptimize(out.velocity.data());
  }
  state.counters["K"] = K;
}

void BM_ClosedForm3D(benchmark::State& s) {
  Run<3>(s, 3, Method::kClosedForm, 0.0);
}
void BM_Literal3D(benchmark::State& s) { Run<3>(s, 3, Method::kLiteral, 0.0); }
void BM_ClosedFormCulled3D(benchmark::State& s) {
  Run<3>(s, 3, Method::kClosedForm, 1e-3);
}
void BM_ClosedForm7D(benchmark::State& s) {
  Run<Eigen::Dynamic>(s, 7, Method::kClosedForm, 0.0);
}
void BM_Literal7D(benchmark::State& s) {
  Run<Eigen::Dynamic>(s, 7, Method::kLiteral, 0.0);
}

BENCHMARK(BM_ClosedForm3D)->Arg(1)->Arg(10)->Arg(100)->Arg(1000);
BENCHMARK(BM_Literal3D)->Arg(1)->Arg(10)->Arg(100)->Arg(1000);
BENCHMARK(BM_ClosedFormCulled3D)->Arg(1)->Arg(10)->Arg(100)->Arg(1000);
BENCHMARK(BM_ClosedForm7D)->Arg(2);
BENCHMARK(BM_Literal7D)->Arg(2);
// Cost growth with K (the omega weights are O(K^2)): docs/figures.
BENCHMARK(BM_ClosedForm3D)
    ->Name("Scaling/ClosedForm3D")
    ->RangeMultiplier(2)
    ->Range(1, 512);
BENCHMARK(BM_ClosedFormCulled3D)
    ->Name("Scaling/ClosedFormCulled3D")
    ->RangeMultiplier(2)
    ->Range(1, 512);

}  // namespace
}  // namespace dsavoid

BENCHMARK_MAIN();
