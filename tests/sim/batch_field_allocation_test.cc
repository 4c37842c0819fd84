// A batch allocates per thread, never per point: this executable replaces
// the global operator new and compares the allocations of a small and a
// large batch on one thread.

#include <random>

#include <gtest/gtest.h>

#include "common/allocation_counter.h"
#include "core/test_utils.h"
#include "dsavoid/sim/batch_field.h"
#include "dsavoid/sim/linear_dynamics.h"

namespace dsavoid {
namespace {

template <int D>
long AllocationsOfBatch(int d, Eigen::Index n) {
  std::mt19937 rng(5);
  std::vector<Obstacle<D>> obstacles;
  for (int k = 0; k < 10; ++k) {
    obstacles.push_back(testing::RandomObstacle<D>(d, &rng));
  }
  const Modulator<D> modulator(obstacles);
  const LinearDynamics linear(Eigen::MatrixXd::Identity(d, d),
                              Eigen::VectorXd::Zero(d));
  const Eigen::MatrixXd points = Eigen::MatrixXd::Random(d, n) * 5.0;
  Eigen::MatrixXd modulated(d, n), nominal(d, n);
  Eigen::VectorXd gamma(n);
  FieldBatchOptions options;
  options.max_threads = 1;
  g_allocations = 0;
  g_counting = true;
  EvaluateFieldBatch<D>(modulator, linear, 0.0, points,
                        {modulated.data(), nominal.data(), gamma.data()},
                        options);
  g_counting = false;
  return g_allocations;
}

TEST(BatchFieldAllocationTest, NoAllocationPerPoint) {
  const long small3 = AllocationsOfBatch<3>(3, 1000);
  // TBB's own bookkeeping varies by a few between runs; 100x the points
  // would add 99,000 allocations at one per point.
  EXPECT_LE(AllocationsOfBatch<3>(3, 100000), small3 + 10);
  const long small7 = AllocationsOfBatch<Eigen::Dynamic>(7, 1000);
  EXPECT_LE(AllocationsOfBatch<Eigen::Dynamic>(7, 100000), small7 + 10);
  // One copy of the modulator and one clone of the DS: a handful.
  EXPECT_LT(small3, 100);
}

}  // namespace
}  // namespace dsavoid
