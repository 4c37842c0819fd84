// The hot path allocates nothing: this executable replaces the global
// operator new and fails any modulation that calls it.

#include <random>

#include <gtest/gtest.h>

#include "common/allocation_counter.h"
#include "dsavoid/core/modulator.h"
#include "test_utils.h"

namespace dsavoid {
namespace {

template <int D>
void CheckNoAllocation(int d, int K, ModulationOptions options) {
  std::mt19937 rng(99);
  std::vector<Obstacle<D>> obstacles;
  for (int k = 0; k < K; ++k)
    obstacles.push_back(testing::RandomObstacle<D>(d, &rng));
  obstacles[0].set_tail_effect(false);
  const Modulator<D> modulator(obstacles, options);
  Vec<D> x = Vec<D>::Constant(d, 4.0);
  const Vec<D> f = Vec<D>::Constant(d, -1.0);
  double sink = 0.0;
  g_allocations = 0;
  g_counting = true;
  for (int i = 0; i < 100; ++i) {
    x[0] = -6.0 + 0.12 * i;  // passes through free, inside and far points
    const Modulated<D> result = modulator.Modulate(x, f);
    sink += result.velocity[0] + modulator.MinGamma(x);
  }
  g_counting = false;
  EXPECT_EQ(g_allocations, 0) << "d = " << d << " K = " << K;
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(ModulatorAllocationTest, ModulateAllocatesNothing) {
  CheckNoAllocation<2>(2, 3, {});
  CheckNoAllocation<3>(3, 10, {});
  CheckNoAllocation<Eigen::Dynamic>(7, 2, {});
  ModulationOptions culling;
  culling.relevance_threshold = 1e-3;
  CheckNoAllocation<3>(3, 10, culling);
  culling.relevance_threshold = 0.3;  // the pre-filter culls far points
  CheckNoAllocation<3>(3, 10, culling);
  CheckNoAllocation<Eigen::Dynamic>(7, 3, culling);
  culling.ignore_irrelevant = true;  // the candidate list and its rebuilds
  CheckNoAllocation<3>(3, 10, culling);
  CheckNoAllocation<Eigen::Dynamic>(7, 3, culling);
  ModulationOptions clamp;
  clamp.interior_policy = InteriorPolicy::kClamp;
  CheckNoAllocation<Eigen::Dynamic>(7, 3, clamp);
}

TEST(ModulatorAllocationTest, CounterWorks) {
  g_allocations = 0;
  g_counting = true;
  auto* p = new std::vector<int>(10);
  g_counting = false;
  delete p;
  EXPECT_GE(g_allocations, 1);
}

}  // namespace
}  // namespace dsavoid
