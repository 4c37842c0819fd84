// The envelope shapes of the perception stage (Superquadric, Polytope) keep
// the hot path allocation-free: this executable replaces the global
// operator new and fails any evaluation or modulation that calls it.

#include <random>

#include <gtest/gtest.h>

#include "common/allocation_counter.h"
#include "dsavoid/core/modulator.h"
#include "dsavoid/core/polytope.h"
#include "dsavoid/core/superquadric.h"
#include "test_utils.h"

namespace dsavoid {
namespace {

// An octahedron-like polytope (a cube with its corners cut) in dimension d.
Polytope CutCube(int d) {
  const int m = 2 * d + (1 << d);
  Eigen::MatrixXd normals = Eigen::MatrixXd::Zero(d, m);
  Eigen::VectorXd offsets(m);
  for (int i = 0; i < d; ++i) {
    normals(i, 2 * i) = 1.0;
    normals(i, 2 * i + 1) = -1.0;
    offsets[2 * i] = offsets[2 * i + 1] = 1.0;
  }
  for (int v = 0; v < (1 << d); ++v) {
    for (int i = 0; i < d; ++i) normals(i, 2 * d + v) = (v >> i & 1) ? 1 : -1;
    offsets[2 * d + v] = 0.8 * d;
  }
  return Polytope(normals, offsets);
}

template <int D>
void CheckNoAllocation(std::vector<Obstacle<D>> obstacles, int d) {
  const Modulator<D> modulator(std::move(obstacles));
  Vec<D> x = Vec<D>::Constant(d, 0.7);
  const Vec<D> f = Vec<D>::Constant(d, -1.0);
  Eigen::VectorXd grad(d);
  double sink = 0.0;
  g_allocations = 0;
  g_counting = true;
  for (int i = 0; i < 200; ++i) {
    x[0] = -4.0 + 0.04 * i;  // far, near, on and inside the envelopes
    const Modulated<D> result = modulator.Modulate(x, f);
    sink += result.velocity[0];
    for (int k = 0; k < modulator.num_obstacles(); ++k) {
      sink += modulator.obstacle(k).shape().GammaAndGradient(x, grad);
    }
  }
  g_counting = false;
  EXPECT_EQ(g_allocations, 0) << "d = " << d;
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(EnvelopeShapesAllocationTest, EvaluationAndModulationAllocateNothing) {
  std::vector<Obstacle<3>> obstacles;
  obstacles.emplace_back(
      std::make_unique<Superquadric>(Eigen::Vector3d(1.0, 0.5, 0.8), 0.3, 1.2));
  obstacles.emplace_back(std::make_unique<Polytope>(CutCube(3)));
  obstacles.back().SetPose(Vec<3>(0.5, 1.5, 0.0), Mat<3>::Identity());
  CheckNoAllocation<3>(std::move(obstacles), 3);

  std::vector<Obstacle<Eigen::Dynamic>> high;
  high.emplace_back(std::make_unique<Polytope>(CutCube(7)));
  CheckNoAllocation<Eigen::Dynamic>(std::move(high), 7);
}

}  // namespace
}  // namespace dsavoid
