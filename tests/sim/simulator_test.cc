#include "dsavoid/sim/simulator.h"

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "dsavoid/core/rotation.h"
#include "dsavoid/core/sphere.h"
#include "dsavoid/core/superellipsoid.h"
#include "dsavoid/core/superquadric.h"
#include "dsavoid/sim/expression_dynamics.h"
#include "dsavoid/sim/limit_cycle_dynamics.h"
#include "dsavoid/sim/linear_dynamics.h"
#include "dsavoid/sim/scene_simulation.h"
#include "sim_test_utils.h"

namespace dsavoid {
namespace {

using ::dsavoid::testing::ErrorOf;
using ::dsavoid::testing::V;

using ::dsavoid::testing::Fig4Obstacle;

// Fig. 4a: xdot2 = -x2 (gain2 = 1); Fig. 4b: xdot2 = -3 x2 (gain2 = 3).
Simulator<2> Fig4Simulator(double gain2, SimulationOptions options) {
  std::vector<Obstacle<2>> obstacles;
  obstacles.push_back(Fig4Obstacle());
  return Simulator<2>(LinearDynamics::FromGain(V({1, gain2}), V({3, 0})),
                      Modulator<2>(std::move(obstacles)), options);
}

struct Fig4Case {
  double gain2;
  Integrator integrator;
  double dt;
};

class Fig4Test : public ::testing::TestWithParam<Fig4Case> {};

TEST_P(Fig4Test, StallsWithoutAlgorithm1AndReachesTargetWithIt) {
  const Fig4Case c = GetParam();
  SimulationOptions options;
  options.dt = c.dt;
  options.integrator = c.integrator;
  options.duration = 30.0;
  options.escape.enabled = false;
  Simulator<2> off = Fig4Simulator(c.gain2, options);
  std::vector<TrajectorySample> samples;
  const TrajectorySummary stuck = off.Run(Vec<2>(-6, 0), &samples);
  EXPECT_TRUE(stuck.stalled);
  EXPECT_FALSE(stuck.reached);
  EXPECT_EQ(stuck.status, TrajectoryStatus::kStalled);
  EXPECT_EQ(stuck.stall_reason, StallReason::kBoundary);
  // Stopped at the spurious equilibrium (-3, 0) on the boundary.
  EXPECT_LT((stuck.final_state - V({-3, 0})).norm(), 0.02);
  EXPECT_GE(stuck.gamma_min, 1.0);
  EXPECT_EQ(stuck.escapes, 0);
  EXPECT_NEAR(stuck.time, 30.0, 1e-9);
  EXPECT_EQ(static_cast<long>(samples.size()), stuck.steps + 1);

  options.escape.enabled = true;
  Simulator<2> on = Fig4Simulator(c.gain2, options);
  const TrajectorySummary escaped = on.Run(Vec<2>(-6, 0), &samples);
  EXPECT_TRUE(escaped.reached);
  EXPECT_FALSE(escaped.stalled);
  EXPECT_EQ(escaped.stall_reason, StallReason::kNone);
  EXPECT_LT((escaped.final_state - V({3, 0})).norm(), options.tolerance);
  EXPECT_GE(escaped.escapes, 1);
  EXPECT_GE(escaped.gamma_min, 1.0);
  for (const TrajectorySample& s : samples) {
    ASSERT_GE(s.gamma_min, 1.0) << "t = " << s.t;
  }
  std::cout << "gain2 " << c.gain2 << " dt " << c.dt << ": stalled at ("
            << stuck.final_state.transpose() << "), escaped with "
            << escaped.escapes << " escape(s), " << escaped.clips
            << " clip(s), reached at t = " << escaped.time << " s\n";
}

INSTANTIATE_TEST_SUITE_P(
    Fig4, Fig4Test,
    ::testing::Values(Fig4Case{1.0, Integrator::kRk4, 0.01},
                      Fig4Case{3.0, Integrator::kRk4, 0.01},
                      Fig4Case{1.0, Integrator::kEuler, 0.05},
                      Fig4Case{3.0, Integrator::kEuler, 0.05},
                      Fig4Case{1.0, Integrator::kRk4, 0.05},
                      Fig4Case{3.0, Integrator::kRk4, 0.05}));

TEST(SimulatorTest, Fig4bContoursTheLocalMinimumPastTheSaddle) {
  SimulationOptions options;
  Simulator<2> sim = Fig4Simulator(3.0, options);
  sim.Reset(Vec<2>(-6, 0));
  // Run into the local minimum, then follow the escape.
  int escape_steps = 0;
  double max_abs_x2 = 0.0;
  bool exited = false;
  for (int i = 0; i < 5000 && !exited; ++i) {
    const StepInfo<2> info = sim.Step();
    if (info.escaping) {
      ++escape_steps;
      max_abs_x2 = std::max(max_abs_x2, std::abs(info.x[1]));
      // Contouring stays on the boundary layer, outside.
      EXPECT_GE(info.gamma_min, 1.0);
      EXPECT_LE(info.gamma_min, 1.0 + options.escape.stall_gamma);
      EXPECT_NEAR(info.velocity.norm(), options.escape.alpha, 1e-12);
    } else if (escape_steps > 0) {
      exited = true;
    }
  }
  ASSERT_TRUE(exited);
  EXPECT_EQ(sim.escapes(), 1);
  // The escape ran along the boundary beyond the saddle (x2 = +-1.2120).
  EXPECT_GT(max_abs_x2, 1.0);
  EXPECT_GT(escape_steps, 100);
}

TEST(SimulatorTest, Fig4aSaddleNeedsOneShortEscape) {
  SimulationOptions options;
  Simulator<2> sim = Fig4Simulator(1.0, options);
  sim.Reset(Vec<2>(-6, 0));
  int escape_steps = 0;
  while (!sim.Reached() && sim.time() < 30.0) {
    escape_steps += sim.Step().escaping;
  }
  EXPECT_TRUE(sim.Reached());
  EXPECT_EQ(sim.escapes(), 1);
  EXPECT_LT(escape_steps, 100);  // ~0.5 s at alpha = 0.5
}

// A random convex obstacle: superellipsoid with powers in {1, 1.5, 2}, random
// pose and safety factor; `radius` bounds its inflated extent.
template <int D>
Obstacle<D> RandomObstacle(int d, std::mt19937* rng, double* radius) {
  std::uniform_real_distribution<double> axis(0.4, 1.2);
  std::uniform_int_distribution<int> power(2, 4);
  std::uniform_real_distribution<double> eta(1.0, 1.3);
  std::normal_distribution<double> normal;
  std::vector<double> a(d), p(d), an(d), pn(d);
  for (int i = 0; i < d; ++i) {
    a[i] = axis(*rng);
    an[i] = axis(*rng);
    p[i] = 0.5 * power(*rng);
    pn[i] = 0.5 * power(*rng);
  }
  Obstacle<D> obstacle(std::make_unique<Superellipsoid>(a, p, an, pn));
  Eigen::MatrixXd A(d, d);
  for (int i = 0; i < d; ++i)
    for (int j = 0; j < d; ++j) A(i, j) = normal(*rng);
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(A);
  Eigen::MatrixXd Q = qr.householderQ();
  if (Q.determinant() < 0) Q.col(0) *= -1.0;
  Vec<D> eta_vec(d);
  for (int i = 0; i < d; ++i) eta_vec[i] = eta(*rng);
  obstacle.set_safety_factor(eta_vec);
  const Mat<D> R = Q;
  obstacle.SetPose(Vec<D>::Zero(d), R);
  double extent = 0.0;
  for (int i = 0; i < d; ++i) {
    const double side = std::max(a[i], an[i]) * eta_vec[i];
    extent += side * side;
  }
  *radius = std::sqrt(extent);
  return obstacle;
}

// Random scenes: a target, starts around it, and up to 5 disjoint random
// obstacles (gap >= 0.3 between bounding spheres) placed on the straight
// paths from the starts to the target, none containing a start or the
// target. A globally stable linear DS must then bring every start to the
// target, and no state may ever lie inside an obstacle.
template <int D>
void RandomScenes(int d, Integrator integrator, int scenes, int starts,
                  unsigned seed, double dt = 0.05, bool must_reach = true) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> box(-6.0, 6.0);
  std::uniform_real_distribution<double> fraction(0.25, 0.75);
  std::normal_distribution<double> jitter(0.0, 0.3);
  std::uniform_int_distribution<int> count(1, 5);
  std::uniform_int_distribution<int> pick(0, starts - 1);
  long trajectories = 0, reached = 0, clips = 0, escapes = 0, steps = 0,
       substeps = 0;
  double gamma_min = INFINITY;
  for (int scene = 0; scene < scenes; ++scene) {
    Vec<D> target(d);
    for (int i = 0; i < d; ++i) target[i] = box(rng);
    std::vector<Vec<D>> start_points(starts, Vec<D>(d));
    for (Vec<D>& start : start_points) {
      for (int i = 0; i < d; ++i) start[i] = 1.5 * box(rng);
    }
    std::vector<Obstacle<D>> obstacles;
    std::vector<double> radii;
    const int K = count(rng);
    for (int attempt = 0; attempt < 500 && (int)obstacles.size() < K;
         ++attempt) {
      double radius = 0.0;
      Obstacle<D> obstacle = RandomObstacle<D>(d, &rng, &radius);
      const Vec<D>& from = start_points[pick(rng)];
      Vec<D> center = from + fraction(rng) * (target - from);
      for (int i = 0; i < d; ++i) center[i] += jitter(rng);
      bool ok = (center - target).norm() > radius + 0.3;
      for (size_t j = 0; j < obstacles.size() && ok; ++j) {
        ok = (center - obstacles[j].center()).norm() > radius + radii[j] + 0.3;
      }
      for (size_t j = 0; j < start_points.size() && ok; ++j) {
        ok = (center - start_points[j]).norm() > radius + 0.05;
      }
      if (!ok) continue;
      obstacle.SetPose(center, obstacle.rotation());
      obstacles.push_back(std::move(obstacle));
      radii.push_back(radius);
    }
    SimulationOptions options;
    options.dt = dt;
    options.duration = 40.0;
    options.integrator = integrator;
    Simulator<D> sim(LinearDynamics::FromGain(Eigen::VectorXd::Ones(d),
                                              Eigen::VectorXd(target)),
                     Modulator<D>(obstacles), options);
    std::vector<TrajectorySample> samples;
    for (const Vec<D>& start : start_points) {
      const TrajectorySummary result = sim.Run(start, &samples);
      ++trajectories;
      reached += result.reached;
      clips += result.clips;
      substeps += result.substeps;
      escapes += result.escapes;
      steps += result.steps;
      gamma_min = std::min(gamma_min, result.gamma_min);
      for (const TrajectorySample& sample : samples) {
        ASSERT_GE(sample.gamma_min, 1.0)
            << "scene " << scene << " start " << start.transpose()
            << " t = " << sample.t;
      }
      EXPECT_TRUE(result.reached || !must_reach)
          << "scene " << scene << " (K = " << obstacles.size() << ") start "
          << start.transpose() << " ended at " << result.final_state.transpose()
          << " status " << TrajectoryStatusName(result.status) << " escapes "
          << result.escapes;
    }
  }
  std::cout << "d = " << d << ", "
            << (integrator == Integrator::kEuler ? "euler" : "rk4")
            << ", dt = " << dt << ": " << reached << "/" << trajectories
            << " reached, min Gamma " << gamma_min << ", " << steps
            << " steps, " << clips << " clips, " << escapes << " escapes, "
            << substeps << " substeps\n";
}

TEST(SimulatorTest, RandomScenesStayOutsideAndReachTheTarget2D) {
  RandomScenes<2>(2, Integrator::kEuler, 40, 10, 2024);
  RandomScenes<2>(2, Integrator::kRk4, 40, 10, 2025);
}

TEST(SimulatorTest, RandomScenesStayOutsideAndReachTheTarget3D) {
  RandomScenes<3>(3, Integrator::kEuler, 25, 8, 31);
  RandomScenes<3>(3, Integrator::kRk4, 25, 8, 32);
}

TEST(SimulatorTest, RandomScenesStayOutsideAndReachTheTarget7D) {
  RandomScenes<Eigen::Dynamic>(7, Integrator::kRk4, 8, 5, 77);
}

TEST(SimulatorTest, RandomScenesStayOutsideAtHugeSteps) {
  // dt = 0.3 s: Euler overshoots the boundary layer on most approaches.
  RandomScenes<2>(2, Integrator::kEuler, 20, 10, 99, 0.3, false);
  RandomScenes<3>(3, Integrator::kRk4, 10, 10, 98, 0.3, false);
}

// The random-scene soak of issue 8 (which found the RK4 freezes): 2-D
// scenes of up to 8 convex superellipsoids with powers 1..4 (up to flat
// faces and sharp corners), asymmetric halves, random pose, safety factor,
// reactivity and tail effect, on the way from random starts to the target
// of a linear DS with unequal gains; both integrators at dt 0.01..0.05.
// Disjoint obstacles (inflated bounding circles 0.2 apart): Algorithm 1
// must leave every local minimum on their convex boundaries (paper Sec. 4),
// so every trajectory reaches. In one scene of four the obstacles are
// placed regardless of each other and may touch; there a trajectory may
// also end stalled (a crease, Fig. 8d), but none may end still running.
TEST(SimulatorTest, RandomConvexScenesReachOrStallWhereObstaclesTouch) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> box(-5.0, 5.0);
  std::uniform_real_distribution<double> axis(0.2, 1.0);
  std::uniform_int_distribution<int> power(1, 4);
  std::uniform_real_distribution<double> eta(1.0, 1.3);
  std::uniform_real_distribution<double> rho(0.6, 2.5);
  std::uniform_real_distribution<double> gain(1.0, 2.0);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  std::uniform_real_distribution<double> fraction(0.2, 0.8);
  std::uniform_int_distribution<int> count(2, 8);
  std::bernoulli_distribution coin(0.5);
  const double dts[] = {0.01, 0.02, 0.05};
  const int kScenes = 40;
  const int kStarts = 4;
  int counts[4] = {0, 0, 0, 0};  // by TrajectoryStatus
  long escapes = 0, substeps = 0;
  for (int scene = 0; scene < kScenes; ++scene) {
    const bool may_touch = scene % 4 == 3;
    const Vec<2> target(box(rng), box(rng));
    std::vector<Vec<2>> starts;
    for (int i = 0; i < kStarts; ++i) {
      starts.push_back(Vec<2>(1.4 * box(rng), 1.4 * box(rng)));
    }
    std::vector<Obstacle<2>> obstacles;
    std::vector<double> radii;
    const int K = count(rng);
    for (int attempt = 0; attempt < 400 && (int)obstacles.size() < K;
         ++attempt) {
      std::vector<double> a(2), p(2), an(2), pn(2);
      for (int i = 0; i < 2; ++i) {
        a[i] = axis(rng);
        p[i] = power(rng);
        an[i] = coin(rng) ? axis(rng) : a[i];
        pn[i] = coin(rng) ? power(rng) : p[i];
      }
      Obstacle<2> obstacle(std::make_unique<Superellipsoid>(a, p, an, pn));
      const Vec<2> e(eta(rng), eta(rng));
      obstacle.set_safety_factor(e);
      obstacle.set_reactivity(rho(rng));
      obstacle.set_tail_effect(coin(rng));
      const Vec<2>& from = starts[scene % kStarts];
      const Vec<2> center = from + fraction(rng) * (target - from) +
                            Vec<2>(0.5 * box(rng), 0.5 * box(rng)) * 0.3;
      obstacle.SetPose(center, Rotation2D(angle(rng)));
      const double radius = std::hypot(std::max(a[0], an[0]) * e[0],
                                       std::max(a[1], an[1]) * e[1]);
      bool ok = (center - target).norm() > radius + 0.2;
      for (size_t j = 0; j < obstacles.size() && ok && !may_touch; ++j) {
        ok = (center - obstacles[j].center()).norm() > radius + radii[j] + 0.2;
      }
      for (const Vec<2>& start : starts) {
        ok = ok && obstacle.Gamma(start) > 1.05;
      }
      if (!ok) continue;
      obstacles.push_back(std::move(obstacle));
      radii.push_back(radius);
    }
    for (Integrator integrator : {Integrator::kEuler, Integrator::kRk4}) {
      SimulationOptions options;
      options.dt = dts[scene % 3];
      options.duration = 60.0;
      options.integrator = integrator;
      Simulator<2> sim(
          LinearDynamics::FromGain(V({gain(rng), gain(rng)}), target),
          Modulator<2>(obstacles), options);
      for (const Vec<2>& start : starts) {
        const TrajectorySummary r = sim.Run(start);
        ++counts[static_cast<int>(r.status)];
        escapes += r.escapes;
        substeps += r.substeps;
        EXPECT_GE(r.gamma_min, 1.0);
        const bool ok =
            r.reached || (may_touch && r.status == TrajectoryStatus::kStalled);
        EXPECT_TRUE(ok) << "scene " << scene
                        << (may_touch ? " (may touch)" : "") << ", "
                        << (integrator == Integrator::kRk4 ? "rk4" : "euler")
                        << ", dt " << options.dt << ", start "
                        << start.transpose() << ": "
                        << TrajectoryStatusName(r.status) << " at "
                        << r.final_state.transpose() << ", " << r.escapes
                        << " escapes";
      }
    }
  }
  std::cout << "random convex scenes: "
            << counts[static_cast<int>(TrajectoryStatus::kReached)]
            << " reached, "
            << counts[static_cast<int>(TrajectoryStatus::kStalled)]
            << " stalled, "
            << counts[static_cast<int>(TrajectoryStatus::kRunning)]
            << " running, "
            << counts[static_cast<int>(TrajectoryStatus::kNonFinite)]
            << " non-finite; " << escapes << " escapes, " << substeps
            << " substeps\n";
  EXPECT_EQ(counts[static_cast<int>(TrajectoryStatus::kRunning)], 0);
}

Simulator<2> SphereSimulator(double radius, SimulationOptions options,
                             std::unique_ptr<Dynamics> ds) {
  std::vector<Obstacle<2>> obstacles;
  obstacles.emplace_back(std::make_unique<Sphere>(2, radius));
  return Simulator<2>(std::move(ds), Modulator<2>(std::move(obstacles)),
                      options);
}

TEST(SimulatorTest, EulerIsEquation3) {
  SimulationOptions options;
  options.integrator = Integrator::kEuler;
  options.dt = 0.1;
  Simulator<2> sim = SphereSimulator(
      1.0, options, LinearDynamics::FromGain(V({1, 1}), V({5, 0})));
  sim.Reset(Vec<2>(-3, 0.5));
  const Modulated<2> m =
      sim.modulator().Modulate(Vec<2>(-3, 0.5), Vec<2>(8, -0.5));
  const StepInfo<2> info = sim.Step();
  EXPECT_LE((sim.state() - (Vec<2>(-3, 0.5) + 0.1 * m.velocity)).norm(), 1e-15);
  EXPECT_LE((info.velocity - m.velocity).norm(), 1e-15);
  EXPECT_NEAR(sim.time(), 0.1, 1e-15);
  EXPECT_FALSE(info.clipped);
}

TEST(SimulatorTest, Rk4IsFourthOrderWithoutObstacles) {
  // xdot = -x: one RK4 step multiplies by 1 - h + h^2/2 - h^3/6 + h^4/24.
  SimulationOptions options;
  options.dt = 0.2;
  Simulator<2> sim(LinearDynamics::FromGain(V({1, 1}), V({0, 0})),
                   Modulator<2>({}), options);
  sim.Reset(Vec<2>(1, -2));
  const StepInfo<2> info = sim.Step();
  const double h = 0.2;
  const double g = 1 - h + h * h / 2 - h * h * h / 6 + h * h * h * h / 24;
  EXPECT_LE((sim.state() - g * Vec<2>(1, -2)).norm(), 1e-15);
  EXPECT_TRUE(std::isinf(info.gamma_min));
}

TEST(SimulatorTest, LargeEulerStepsAreClippedAtTheBoundary) {
  SimulationOptions options;
  options.integrator = Integrator::kEuler;
  options.dt = 0.4;
  options.escape.enabled = false;
  Simulator<2> sim = SphereSimulator(
      1.0, options, LinearDynamics::FromGain(V({1, 1}), V({5, 0})));
  std::vector<TrajectorySample> samples;
  const TrajectorySummary result = sim.Run(Vec<2>(-3, 0), &samples);
  EXPECT_GE(result.clips, 1);
  EXPECT_GE(result.gamma_min, 1.0);
  EXPECT_LT(result.gamma_min, 1.0 + 1e-9);  // clipped onto the boundary
  EXPECT_TRUE(result.stalled);              // the saddle (-1, 0)
}

TEST(SimulatorTest, NoObstaclesReachesTheTarget) {
  Simulator<3> sim(LinearDynamics::FromGain(V({1, 2, 3}), V({1, 1, 1})),
                   Modulator<3>({}), {});
  const TrajectorySummary result = sim.Run(Vec<3>(4, -2, 0));
  EXPECT_TRUE(result.reached);
  EXPECT_TRUE(std::isinf(result.gamma_min));
  EXPECT_EQ(result.clips, 0);
  EXPECT_LT((result.final_state - V({1, 1, 1})).norm(), 0.01);
}

TEST(SimulatorTest, TargetMovedAtRunTime) {
  Simulator<2> sim =
      SphereSimulator(1.0, {}, LinearDynamics::FromGain(V({1, 1}), V({5, 0})));
  sim.Reset(Vec<2>(-4, 0.3));
  for (int i = 0; i < 300; ++i) sim.Step();
  sim.mutable_dynamics().SetTarget(V({-5, 3}));
  for (int i = 0; i < 2000 && !sim.Reached(); ++i) {
    EXPECT_GE(sim.Step().gamma_min, 1.0);
  }
  EXPECT_TRUE(sim.Reached());
  EXPECT_LT((sim.state() - Vec<2>(-5, 3)).norm(), 0.01);
}

TEST(SimulatorTest, LimitCycleKeepsRunning) {
  SimulationOptions options;
  options.duration = 10.0;
  Simulator<2> sim = SphereSimulator(
      0.3, options, std::make_unique<LimitCycleDynamics>(2.0, 1.0, V({0, 0})));
  std::vector<TrajectorySample> samples;
  const TrajectorySummary result = sim.Run(Vec<2>(3, 0), &samples);
  EXPECT_EQ(result.status, TrajectoryStatus::kRunning);
  EXPECT_FALSE(result.reached);
  EXPECT_FALSE(result.stalled);
  EXPECT_NEAR(result.final_state.norm(), 2.0, 1e-3);
  EXPECT_GE(result.gamma_min, 1.0);
}

// Obstacles moving between steps (the Modulator's Table 1 with v_o): a
// unit sphere crosses the straight path to the target at 0.5 m/s just as
// the state comes by (x1 = 0 at t ~ 2.3 s), its pose and
// velocity set before every step. The state is never found inside it and
// still reaches the target.
TEST(SimulatorTest, ObstacleMovingBetweenStepsIsAvoided) {
  for (Integrator integrator : {Integrator::kEuler, Integrator::kRk4}) {
    SimulationOptions options;
    options.dt = 0.02;
    options.integrator = integrator;
    Simulator<2> sim = SphereSimulator(
        1.0, options, LinearDynamics::FromGain(V({0.3, 0.3}), V({6, 0})));
    const Vec<2> velocity(0.0, 0.5);
    const Vec<2> center0(0.0, -1.5);
    sim.mutable_modulator().mutable_obstacle(0).set_velocity(velocity);
    sim.Reset(Vec<2>(-6.0, 0.0));
    double gamma_min = INFINITY;
    double closest = INFINITY;
    for (int i = 0; i < 3000 && !sim.Reached(); ++i) {
      const Vec<2> center = center0 + velocity * sim.time();
      sim.mutable_modulator().mutable_obstacle(0).SetPose(center,
                                                          Mat<2>::Identity());
      const StepInfo<2> info = sim.Step();
      ASSERT_TRUE(info.finite);
      gamma_min = std::min(gamma_min, info.gamma_min);
      closest = std::min(closest, (info.x - center).norm());
    }
    EXPECT_TRUE(sim.Reached()) << sim.state().transpose();
    EXPECT_GE(gamma_min, 1.0 - 1e-3);
    EXPECT_LT(closest, 1.5);  // it did pass close by: the test tests
  }
}

// The observer sees every control step as it happens, then the final state;
// the recorded samples are exactly those states.
TEST(SimulatorTest, ObserverSeesEveryStepOfTheOneRun) {
  struct Counter : StepObserver<2> {
    long steps = 0, escaping = 0, finished = 0;
    double last_t = -1.0;
    void OnStep(const StepInfo<2>& info) override {
      ++steps;
      escaping += info.escaping;
      EXPECT_GT(info.t, last_t);
      last_t = info.t;
    }
    void OnFinish(const StepInfo<2>& last) override {
      ++finished;
      EXPECT_GT(last.t, last_t);
    }
  };
  SimulationOptions options;
  options.dt = 0.05;
  Simulator<2> sim = Fig4Simulator(3.0, options);
  Counter counter;
  const TrajectorySummary result = sim.Run(Vec<2>(-6, 0), &counter);
  EXPECT_TRUE(result.reached);
  EXPECT_EQ(counter.steps, result.steps);
  EXPECT_EQ(counter.finished, 1);
  EXPECT_GT(counter.escaping, 0);
  std::vector<TrajectorySample> samples;
  const TrajectorySummary again = sim.Run(Vec<2>(-6, 0), &samples);
  ASSERT_EQ(static_cast<long>(samples.size()), again.steps + 1);
  long escaping = 0;
  for (const TrajectorySample& sample : samples) escaping += sample.escaping;
  EXPECT_EQ(escaping, counter.escaping);
  EXPECT_EQ(samples.back().x, again.final_state);
}

TEST(SimulatorTest, NonFiniteDsStopsTheTrajectory) {
  Simulator<2> sim = SphereSimulator(
      1.0, {},
      std::make_unique<ExpressionDynamics>(
          std::vector<std::string>{"-1", "sqrt(1 - t)"}, V({-100, 0})));
  std::vector<TrajectorySample> samples;
  const TrajectorySummary result = sim.Run(Vec<2>(5, 5), &samples);
  EXPECT_EQ(result.status, TrajectoryStatus::kNonFinite);
  EXPECT_FALSE(result.reached);
  EXPECT_NEAR(result.time, 1.0, 0.011);  // the RK4 stages at t > 1 fail
  EXPECT_TRUE(result.final_state.allFinite());
  for (const TrajectorySample& sample : samples) {
    EXPECT_TRUE(sample.x.allFinite() && sample.v.allFinite());
  }
}

TEST(SimulatorTest, StartInsideLeavesAndStaysOut) {
  SimulationOptions options;
  options.escape.enabled = false;
  Simulator<2> sim = SphereSimulator(
      1.0, options, LinearDynamics::FromGain(V({1, 1}), V({0, 5})));
  std::vector<TrajectorySample> samples;
  const TrajectorySummary result = sim.Run(Vec<2>(0.2, 0.5), &samples);
  EXPECT_LT(result.gamma_min, 1.0);
  bool out = false;
  for (const TrajectorySample& sample : samples) {
    if (sample.gamma_min >= 1.0) out = true;
    if (out) ASSERT_GE(sample.gamma_min, 1.0) << sample.t;
  }
  EXPECT_TRUE(out);
  EXPECT_TRUE(result.reached);
}

// Fig. 8d: overlapping discs make a concave union; the uniform flow runs
// into the crease, where the modulated field is discontinuous and a
// discrete trajectory chatters in place at full speed.
Simulator<2> CreaseSimulator(SimulationOptions options) {
  std::vector<Obstacle<2>> obstacles;
  obstacles.emplace_back(std::make_unique<Sphere>(2, 1.4));
  obstacles.emplace_back(std::make_unique<Sphere>(2, 1.4));
  obstacles.back().SetPose(Vec<2>(-1.8, 1.6), Mat<2>::Identity());
  obstacles.emplace_back(std::make_unique<Sphere>(2, 1.4));
  obstacles.back().SetPose(Vec<2>(-1.8, -1.6), Mat<2>::Identity());
  return Simulator<2>(std::make_unique<ExpressionDynamics>(
                          std::vector<std::string>{"1", "0"}, V({0, 0})),
                      Modulator<2>(std::move(obstacles)), options);
}

TEST(SimulatorTest, ChatterInACreaseIsAStall) {
  SimulationOptions options;
  options.duration = 16.0;
  options.escape.enabled = false;
  Simulator<2> off = CreaseSimulator(options);
  std::vector<TrajectorySample> samples;
  const TrajectorySummary stuck = off.Run(Vec<2>(-7, 0.7), &samples);
  EXPECT_TRUE(stuck.stalled);
  EXPECT_GE(stuck.gamma_min, 1.0);
  // In the crease of the first two discs, yet moving at full speed.
  EXPECT_LT(std::abs(stuck.final_state.norm() - 1.4), 0.01);
  EXPECT_GT(samples.back().v.norm(), 0.3);

  options.escape.enabled = true;
  Simulator<2> on = CreaseSimulator(options);
  const TrajectorySummary tried = on.Run(Vec<2>(-7, 0.7), &samples);
  EXPECT_TRUE(tried.stalled);  // beyond Algorithm 1 (paper Sec. 9)
  EXPECT_GE(tried.escapes, 1);
  // Bounded retries: each escape is followed by a fresh 0.5 s window.
  EXPECT_LE(tried.escapes, 32);
  for (const TrajectorySample& s : samples) ASSERT_GE(s.gamma_min, 1.0);
}

// A steep superquadric: the cylinder that `dsavoid fit` made of the
// tabletop cloud of `dsavoid sample --seed 6` (scripts/run.sh), rounded.
// With e1 ~ 0.1, Gamma ~ r^20: Gamma falls from ~1.45 to 1 within ~1 mm, less
// than one step of the reaching motion (0.14 m/s x 0.01 s). Unsplit, the
// RK4 stages there cancel (the fourth lands inside, where the interior
// policy pushes back) and the state froze at Gamma ~ 1.45, far above the
// boundary layer where Algorithm 1 starts, at a full modulated speed.
Simulator<3> SteepSuperquadricSimulator(SimulationOptions options) {
  std::vector<Obstacle<3>> obstacles;
  obstacles.emplace_back(std::make_unique<Superquadric>(
      Eigen::Vector3d(0.0419, 0.0996, 0.0655), 0.102, 0.394));
  const Eigen::Vector4d q =
      Eigen::Vector4d(0.0, -0.0603, -0.9982, 0.0).normalized();
  obstacles.back().SetPose(Vec<3>(0.0568, 0.1347, 0.058),
                           RotationFromQuaternion(q[0], q[1], q[2], q[3]));
  return Simulator<3>(
      LinearDynamics::FromGain(V({1, 1, 1}), V({0.45, 0.05, 0.08})),
      Modulator<3>(std::move(obstacles)), options);
}

SimulationOptions TabletopOptions() {
  SimulationOptions options;
  options.dt = 0.01;
  options.duration = 20.0;
  options.tolerance = 0.005;
  options.escape.alpha = 0.1;
  return options;
}

const std::vector<Vec<3>>& TabletopStarts() {
  static const std::vector<Vec<3>> starts = {
      Vec<3>(-0.5, 0.0, 0.08), Vec<3>(-0.5, 0.1, 0.12),
      Vec<3>(-0.5, -0.08, 0.06), Vec<3>(-0.45, 0.2, 0.1)};
  return starts;
}

// Unsplit (the integration before step subdivision), the RK4 stages that
// land inside froze the state at full speed far above the boundary layer
// (Gamma ~ 1.45; formerly flagged as an unresolved stall). Stages inside an
// obstacle that stop the step now give way to the boundary-safe Euler step,
// so every start reaches, without splitting.
TEST(SimulatorTest, SteepSuperquadricReachesUnsplit) {
  SimulationOptions options = TabletopOptions();
  options.max_halvings = 0;
  Simulator<3> sim = SteepSuperquadricSimulator(options);
  for (const Vec<3>& start : TabletopStarts()) {
    std::vector<TrajectorySample> samples;
    const TrajectorySummary result = sim.Run(start, &samples);
    EXPECT_TRUE(result.reached)
        << "unsplit from " << start.transpose() << ": "
        << TrajectoryStatusName(result.status) << " at "
        << result.final_state.transpose() << ", Gamma "
        << samples.back().gamma_min << ", speed " << samples.back().v.norm();
    EXPECT_EQ(result.substeps, 0);
    for (const TrajectorySample& s : samples) ASSERT_GE(s.gamma_min, 1.0);
  }
}

// Away from every obstacle, a DS that is discontinuous across x1 = 1 (a
// sliding surface) cannot be followed by RK4 at any substep: the stages
// cancel, the state stops while |f| = 10, and that ends as an unresolved
// stall, not as a running trajectory.
TEST(SimulatorTest, StiffFieldAwayFromObstaclesIsAnUnresolvedStall) {
  for (int halvings : {0, 3}) {
    SimulationOptions options;
    options.dt = 0.05;
    options.duration = 5.0;
    options.max_halvings = halvings;
    Simulator<2> sim = SphereSimulator(
        0.5, options,
        std::make_unique<ExpressionDynamics>(
            std::vector<std::string>{"-10 * tanh(1e6 * (x1 - 1))", "0"},
            V({1, 5})));
    const TrajectorySummary result = sim.Run(Vec<2>(0.0, 3.0));
    EXPECT_TRUE(result.stalled) << TrajectoryStatusName(result.status);
    EXPECT_EQ(result.stall_reason, StallReason::kUnresolved);
    EXPECT_NEAR(result.final_state[0], 1.0, 0.5);
  }
}

TEST(SimulatorTest, SteepSuperquadricIsIntegratedBySubsteps) {
  const SimulationOptions options = TabletopOptions();
  Simulator<3> sim = SteepSuperquadricSimulator(options);
  long substeps = 0;
  for (const Vec<3>& start : TabletopStarts()) {
    std::vector<TrajectorySample> samples;
    const TrajectorySummary result = sim.Run(start, &samples);
    EXPECT_TRUE(result.reached) << "from " << start.transpose() << ": "
                                << TrajectoryStatusName(result.status) << " at "
                                << result.final_state.transpose();
    EXPECT_EQ(result.stall_reason, StallReason::kNone);
    for (const TrajectorySample& s : samples) ASSERT_GE(s.gamma_min, 1.0);
    substeps += result.substeps;
    std::cout << "split from " << start.transpose() << ": "
              << TrajectoryStatusName(result.status)
              << " at t = " << result.time << " s, " << result.substeps
              << " substeps, " << result.clips << " clips, " << result.escapes
              << " escapes, min Gamma " << result.gamma_min << "\n";
  }
  EXPECT_GT(substeps, 0);
}

// The fitted envelopes of the seed-6 tabletop chain (fixture
// data/tabletop_seed6.yaml; scripts/run.sh with `--seed 6`). From
// (-0.5, 0.1, 0.12) the flow slides into a local minimum on the cylinder's
// face (n parallel to f, so the tangent part of xi* - x is ~0 and the first
// escape goes down), into the crease with the table, where the escape hands
// back to a flow that climbs to the same minimum: before the turn-round
// rule every later escape repeated this (7 escapes in 20 s, never reached).
// The next escape there now turns round and contours over the top.
TEST(SimulatorTest, Seed6TabletopReachesEveryTarget) {
  std::string dir = __FILE__;
  dir = dir.substr(0, dir.find_last_of('/') + 1);
  const Scene scene = LoadScene(dir + "data/tabletop_seed6.yaml");
  const SceneSimulation run = SimulateScene(scene);
  ASSERT_EQ(run.summaries.size(), 4u);
  long substeps = 0;
  int escapes = 0;
  for (size_t i = 0; i < run.summaries.size(); ++i) {
    const TrajectorySummary& result = run.summaries[i];
    EXPECT_TRUE(result.reached)
        << "start " << i << ": " << TrajectoryStatusName(result.status)
        << " at " << result.final_state.transpose();
    for (const TrajectorySample& s : run.trajectories[i]) {
      ASSERT_GE(s.gamma_min, 1.0);
    }
    substeps += result.substeps;
    escapes += result.escapes;
  }
  EXPECT_GT(run.summaries[1].escapes, 1);  // the second one turned round
  EXPECT_LE(escapes, 6);
  EXPECT_GT(substeps, 0);
  std::cout << "seed-6 tabletop: " << escapes << " escapes, " << substeps
            << " substeps\n";
}

// The same with Euler: its first escape also runs down into the crease with
// the table, where every DS step is clipped to nothing (a blocked state,
// formerly not even a stall) and the escape along the table turns round;
// that turned escape must not be turned back into the cylinder.
TEST(SimulatorTest, Seed6TabletopReachesEveryTargetWithEuler) {
  std::string dir = __FILE__;
  dir = dir.substr(0, dir.find_last_of('/') + 1);
  const Scene scene = LoadScene(dir + "data/tabletop_seed6.yaml");
  SimulationSpec spec = *scene.simulation;
  spec.options.integrator = Integrator::kEuler;
  const SceneSimulation run = SimulateScene(scene, spec);
  ASSERT_EQ(run.summaries.size(), 4u);
  for (size_t i = 0; i < run.summaries.size(); ++i) {
    const TrajectorySummary& result = run.summaries[i];
    EXPECT_TRUE(result.reached)
        << "start " << i << ": " << TrajectoryStatusName(result.status)
        << " at " << result.final_state.transpose() << ", " << result.escapes
        << " escapes";
    EXPECT_LE(result.escapes, 6);
    EXPECT_EQ(result.substeps, 0);  // RK4 only
    for (const TrajectorySample& s : run.trajectories[i]) {
      ASSERT_GE(s.gamma_min, 1.0);
    }
  }
}

// The limits themselves are tested once, in tests/io/scene_test.cc.
TEST(SimulatorTest, BadArgumentsThrowClearly) {
  SimulationOptions options;
  options.dt = 0.0;
  EXPECT_EQ(ErrorOf<std::invalid_argument>([&] {
              SphereSimulator(1.0, options,
                              LinearDynamics::FromGain(V({1, 1}), V({0, 0})));
            }),
            "SimulationOptions: dt: must be finite and > 0, got 0");
  EXPECT_THAT(ErrorOf<std::invalid_argument>(
                  [] { Simulator<2>(nullptr, Modulator<2>({})); }),
              ::testing::HasSubstr("dynamics_ != nullptr failed"));
  EXPECT_THAT(ErrorOf<std::invalid_argument>([] {
                Simulator<2>(
                    LinearDynamics::FromGain(V({1, 1, 1}), V({0, 0, 0})),
                    Modulator<2>({}));
              }),
              ::testing::HasSubstr("IsSupportedDimension<D>(dimension_)"));
  std::vector<Obstacle<Eigen::Dynamic>> obstacles;
  obstacles.emplace_back(std::make_unique<Sphere>(3, 1.0));
  EXPECT_THAT(
      ErrorOf<std::invalid_argument>([&] {
        Simulator<Eigen::Dynamic>(
            LinearDynamics::FromGain(V({1, 1}), V({0, 0})),
            Modulator<Eigen::Dynamic>(obstacles));
      }),
      ::testing::HasSubstr("modulator_dimension == 0 || modulator_dimension "
                           "== dimension_ failed (modulator_dimension, "
                           "dimension_ = 3, 2)"));
  Simulator<2> sim =
      SphereSimulator(1.0, {}, LinearDynamics::FromGain(V({1, 1}), V({0, 0})));
  EXPECT_THAT(
      ErrorOf<std::invalid_argument>([&] { sim.Reset(Vec<2>(NAN, 0)); }),
      ::testing::HasSubstr("start.allFinite() failed"));
}

TEST(SimulatorTest, StatusNames) {
  EXPECT_STREQ(StallReasonName(StallReason::kNone), "none");
  EXPECT_STREQ(StallReasonName(StallReason::kBoundary), "boundary");
  EXPECT_STREQ(StallReasonName(StallReason::kUnresolved), "unresolved");
  EXPECT_STREQ(TrajectoryStatusName(TrajectoryStatus::kReached), "reached");
  EXPECT_STREQ(TrajectoryStatusName(TrajectoryStatus::kStalled), "stalled");
  EXPECT_STREQ(TrajectoryStatusName(TrajectoryStatus::kRunning), "running");
  EXPECT_STREQ(TrajectoryStatusName(TrajectoryStatus::kNonFinite),
               "non_finite");
}

}  // namespace
}  // namespace dsavoid
