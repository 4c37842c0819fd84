// The shortest exact text of a double, as `dsavoid field` writes its CSV:
// libstdc++'s std::to_chars against WriteShortestDouble (Dragonbox's digits,
// the same bytes), in the same run. The values are those of the field's
// table: coordinates uniform in [-6, 6] with 17 digits, velocities, Gamma
// (a quarter of them scaled by 1e-2, as small velocities near the target).
//
//   build/bin/io_shortest_double_bench --benchmark_repetitions=5 \
//       --benchmark_report_aggregates_only=true
//
// docs/performance.md ("`dsavoid field` end to end") keeps the figures.

#include <charconv>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "dsavoid/io/shortest_double.h"

namespace dsavoid {
namespace {

constexpr int kNumbers = 1 << 16;

const std::vector<double>& Values() {
  static const std::vector<double> values = [] {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> uniform(-6.0, 6.0);
    std::vector<double> v(kNumbers);
    for (double& x : v) x = uniform(rng) * (rng() % 4 == 0 ? 0.01 : 1.0);
    return v;
  }();
  return values;
}

template <typename Write>
void Format(benchmark::State& state, const Write& write) {
  const std::vector<double>& values = Values();
  std::vector<char> buffer(kNumbers * 25 + kShortestDoubleRoom);
  for (auto _ : state) {
    char* out = buffer.data();
    for (const double x : values) {
      out = write(out, x);
      *out++ = ',';
    }
    benchmark::DoNotOptimize(out);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kNumbers);
}

void BM_StdToChars(benchmark::State& state) {
  Format(state, [](char* out, double x) {
    return std::to_chars(out, out + kShortestDoubleRoom, x).ptr;
  });
}
BENCHMARK(BM_StdToChars);

void BM_WriteShortestDouble(benchmark::State& state) {
  Format(state,
         [](char* out, double x) { return WriteShortestDouble(out, x); });
}
BENCHMARK(BM_WriteShortestDouble);

}  // namespace
}  // namespace dsavoid

BENCHMARK_MAIN();
