// One control step allocates nothing: this executable replaces the global
// operator new and counts the calls made while Simulator::Step runs, for
// every DS type, both integrators, clipped steps and Algorithm 1 steps.

#include <random>

#include <gtest/gtest.h>

#include "common/allocation_counter.h"
#include "dsavoid/core/rotation.h"
#include "dsavoid/core/sphere.h"
#include "dsavoid/core/superellipsoid.h"
#include "dsavoid/core/superquadric.h"
#include "dsavoid/sim/expression_dynamics.h"
#include "dsavoid/sim/gmr_dynamics.h"
#include "dsavoid/sim/limit_cycle_dynamics.h"
#include "dsavoid/sim/linear_dynamics.h"
#include "dsavoid/sim/simulator.h"
#include "sim_test_utils.h"

namespace dsavoid {
namespace {

using ::dsavoid::testing::V;

struct Counts {
  long allocations = 0;
  long clips = 0;
  long escape_steps = 0;
  long substeps = 0;
};

template <int D>
Counts CountSteps(Simulator<D>* sim, const Vec<D>& start, int steps) {
  sim->Reset(start);
  Counts counts;
  double sink = 0.0;
  g_allocations = 0;
  g_counting = true;
  for (int i = 0; i < steps; ++i) {
    const StepInfo<D> info = sim->Step();
    sink += info.velocity[0];
    counts.clips += info.clipped;
    counts.escape_steps += info.escaping;
    counts.substeps += info.substeps;
    if (i == steps / 2) {
      sim->mutable_dynamics().SetTarget(sim->dynamics().target());
    }
  }
  g_counting = false;
  counts.allocations = g_allocations;
  EXPECT_TRUE(std::isfinite(sink));
  return counts;
}

using ::dsavoid::testing::Fig4Obstacles;

TEST(SimulatorAllocationTest, LinearWithEscapeAndClips2D) {
  for (Integrator integrator : {Integrator::kEuler, Integrator::kRk4}) {
    SimulationOptions options;
    options.integrator = integrator;
    options.dt = 0.05;
    Simulator<2> sim(LinearDynamics::FromGain(V({1, 3}), V({3, 0})),
                     Modulator<2>(Fig4Obstacles()), options);
    const Counts counts = CountSteps<2>(&sim, Vec<2>(-6, 0), 300);
    EXPECT_EQ(counts.allocations, 0);
    EXPECT_GT(counts.escape_steps, 0);  // Algorithm 1 ran
  }
  SimulationOptions coarse;
  coarse.integrator = Integrator::kEuler;
  coarse.dt = 0.4;
  coarse.escape.enabled = false;
  Simulator<2> sim(LinearDynamics::FromGain(V({1, 1}), V({5, 0})),
                   Modulator<2>(Fig4Obstacles()), coarse);
  const Counts counts = CountSteps<2>(&sim, Vec<2>(-6, 0.1), 50);
  EXPECT_EQ(counts.allocations, 0);
  EXPECT_GT(counts.clips, 0);  // the bisection ran
}

TEST(SimulatorAllocationTest, ChatterAndBlockedEscapes2D) {
  std::vector<Obstacle<2>> obstacles;
  for (double y : {0.0, 1.6, -1.6}) {
    obstacles.emplace_back(std::make_unique<Sphere>(2, 1.4));
    obstacles.back().SetPose(Vec<2>(y == 0.0 ? 0.0 : -1.8, y),
                             Mat<2>::Identity());
  }
  Simulator<2> sim(std::make_unique<ExpressionDynamics>(
                       std::vector<std::string>{"1", "0"}, V({0, 0})),
                   Modulator<2>(std::move(obstacles)));
  const Counts counts = CountSteps<2>(&sim, Vec<2>(-7, 0.7), 1600);
  EXPECT_EQ(counts.allocations, 0);
  EXPECT_GT(counts.escape_steps, 0);
  EXPECT_GT(sim.escapes(), 1);
}

TEST(SimulatorAllocationTest, FullMatrixAndExpression2D) {
  Eigen::MatrixXd A(2, 2);
  A << 1, 0.5, -0.5, 1;
  Simulator<2> linear(std::make_unique<LinearDynamics>(A, V({3, 0})),
                      Modulator<2>(Fig4Obstacles()));
  EXPECT_EQ(CountSteps<2>(&linear, Vec<2>(-6, 1), 200).allocations, 0);
  Simulator<2> expression(
      std::make_unique<ExpressionDynamics>(
          std::vector<std::string>{"log((x1 + 3)^2 / (t + 1) + 2)",
                                   "sin(5 * t) - 0.1 + target2 - x2"},
          V({0, 0})),
      Modulator<2>(Fig4Obstacles()));
  EXPECT_EQ(CountSteps<2>(&expression, Vec<2>(-6, 0.5), 200).allocations, 0);
}

TEST(SimulatorAllocationTest, LimitCycle3D) {
  std::vector<Obstacle<3>> obstacles;
  obstacles.emplace_back(std::make_unique<Sphere>(3, 0.4));
  obstacles.back().SetPose(Vec<3>(2, 0, 0), Mat<3>::Identity());
  Simulator<3> sim(std::make_unique<LimitCycleDynamics>(2.0, 1.0, V({0, 0, 0})),
                   Modulator<3>(std::move(obstacles)));
  EXPECT_EQ(CountSteps<3>(&sim, Vec<3>(0, -2, 0.5), 500).allocations, 0);
}

TEST(SimulatorAllocationTest, GmrDynamic7D) {
  const int d = 7;
  std::mt19937 rng(1);
  std::normal_distribution<double> normal;
  const int K = 3;
  Eigen::VectorXd priors = Eigen::VectorXd::Ones(K);
  Eigen::MatrixXd means(K, 2 * d);
  std::vector<Eigen::MatrixXd> covariances;
  for (int k = 0; k < K; ++k) {
    for (int j = 0; j < 2 * d; ++j) means(k, j) = normal(rng);
    Eigen::MatrixXd B(2 * d, 2 * d);
    for (int i = 0; i < 2 * d; ++i)
      for (int j = 0; j < 2 * d; ++j) B(i, j) = 0.3 * normal(rng);
    covariances.push_back(B * B.transpose() +
                          Eigen::MatrixXd::Identity(2 * d, 2 * d));
  }
  std::vector<Obstacle<Eigen::Dynamic>> obstacles;
  obstacles.emplace_back(std::make_unique<Sphere>(d, 0.5));
  obstacles.emplace_back(std::make_unique<Sphere>(d, 0.5));
  Vec<Eigen::Dynamic> center = Vec<Eigen::Dynamic>::Constant(d, 1.0);
  obstacles.back().SetPose(center, Mat<Eigen::Dynamic>::Identity(d, d));
  for (Integrator integrator : {Integrator::kEuler, Integrator::kRk4}) {
    SimulationOptions options;
    options.integrator = integrator;
    Simulator<Eigen::Dynamic> sim(
        std::make_unique<GmrDynamics>(priors, means, covariances,
                                      Eigen::VectorXd::Zero(d)),
        Modulator<Eigen::Dynamic>(obstacles), options);
    const Vec<Eigen::Dynamic> start = Vec<Eigen::Dynamic>::Constant(d, 2.0);
    EXPECT_EQ(CountSteps<Eigen::Dynamic>(&sim, start, 200).allocations, 0);
  }
}

// RK4 step subdivision: a steep superquadric (e1 ~ 0.1) where the stages of
// a whole step cancel (see SimulatorTest.SteepSuperquadric*), in 3-D and
// with dynamic size.
template <int D>
void CountSplitSteps() {
  std::vector<Obstacle<D>> obstacles;
  obstacles.emplace_back(std::make_unique<Superquadric>(
      Eigen::Vector3d(0.0419, 0.0996, 0.0655), 0.102, 0.394));
  const Eigen::Vector4d q =
      Eigen::Vector4d(0.0, -0.0603, -0.9982, 0.0).normalized();
  const Mat<D> R = RotationFromQuaternion(q[0], q[1], q[2], q[3]);
  obstacles.back().SetPose(Vec<D>(V({0.0568, 0.1347, 0.058})), R);
  SimulationOptions options;
  options.escape.alpha = 0.1;
  options.tolerance = 0.005;
  Simulator<D> sim(
      LinearDynamics::FromGain(V({1, 1, 1}), V({0.45, 0.05, 0.08})),
      Modulator<D>(std::move(obstacles)), options);
  const Counts counts = CountSteps<D>(&sim, Vec<D>(V({-0.45, 0.2, 0.1})), 800);
  EXPECT_EQ(counts.allocations, 0);
  EXPECT_GT(counts.substeps, 0);  // steps were split
  EXPECT_GT(counts.escape_steps, 0);
}

TEST(SimulatorAllocationTest, SplitSteps3DAndDynamic) {
  CountSplitSteps<3>();
  CountSplitSteps<Eigen::Dynamic>();
}

TEST(SimulatorAllocationTest, CounterWorks) {
  g_allocations = 0;
  g_counting = true;
  auto* p = new std::vector<int>(10);
  g_counting = false;
  delete p;
  EXPECT_GE(g_allocations, 1);
}

}  // namespace
}  // namespace dsavoid
