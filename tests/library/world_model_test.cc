// The world model: what it publishes, the control-side queries and the
// quasi-static check, and that the control side allocates nothing.

#include "dsavoid/library/world_model.h"

#include <random>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/allocation_counter.h"
#include "library/synthetic_scene.h"

namespace dsavoid {
namespace {

using testing_scene::MovingSphere;
using testing_scene::Observe;

constexpr double kDt = 1.0 / 30.0;
constexpr double kNoise = 0.002;

// Runs `frames` frames of the given spheres through the model; returns the
// last update.
WorldUpdate RunFrames(WorldModel* model,
                      const std::vector<MovingSphere>& spheres, int frames,
                      std::mt19937* rng, int first_frame = 0) {
  WorldUpdate update;
  for (int k = first_frame; k < first_frame + frames; ++k) {
    std::vector<ObservedObject> observations;
    for (const MovingSphere& s : spheres) {
      observations.push_back(Observe(s, k * kDt, kNoise, rng));
    }
    update = model->Update(observations, k * kDt);
  }
  return update;
}

TEST(WorldModelTest, PublishesConfirmedTracksInflatedWithCullingOn) {
  WorldModel model;
  EXPECT_EQ(model.options().modulation.relevance_threshold, 1e-2);
  std::mt19937 rng(1);
  const std::vector<MovingSphere> spheres = {
      {Vec<3>(1.0, 0.0, 0.5), Vec<3>::Zero(), 0.1},
      {Vec<3>(1.0, 0.6, 0.5), Vec<3>::Zero(), 0.1}};
  // Before the first Update the controller sees an empty world.
  ControlStep step =
      model.ModulatedVelocity(Vec<3>::Zero(), Vec<3>(1, 0, 0), 0.0);
  EXPECT_EQ(step.num_obstacles, 0);
  EXPECT_EQ(step.modulated.velocity, Vec<3>(1, 0, 0));
  WorldUpdate update = RunFrames(&model, spheres, 2, &rng);
  EXPECT_TRUE(update.obstacles.empty());  // not yet confirmed
  update = RunFrames(&model, spheres, 1, &rng, 2);
  ASSERT_EQ(update.obstacles.size(), 2u);
  for (const WorldObstacle& o : update.obstacles) {
    EXPECT_TRUE((o.inflation.safety_factor.array() > 1.0).all());
    EXPECT_FALSE(o.inflation.manual_safety_factor);
  }
  step = model.ModulatedVelocity(Vec<3>::Zero(), Vec<3>(1, 0, 0), 3 * kDt);
  EXPECT_TRUE(step.new_world);
  EXPECT_EQ(step.num_obstacles, 2);
  EXPECT_DOUBLE_EQ(step.world_time, 2 * kDt);
  EXPECT_NEAR(step.world_age, kDt, 1e-12);
  EXPECT_EQ(model.obstacle_id(0), update.obstacles[0].id);
  EXPECT_EQ(model.obstacle_id(1), update.obstacles[1].id);
  EXPECT_FALSE(
      model.ModulatedVelocity(Vec<3>::Zero(), Vec<3>(1, 0, 0), 0.1).new_world);
}

TEST(WorldModelTest, InflationGrowsWithSpeedAndRange) {
  WorldModel model;
  std::mt19937 rng(2);
  const std::vector<MovingSphere> spheres = {
      {Vec<3>(1.0, 0.0, 0.0), Vec<3>::Zero(), 0.1},         // near, still
      {Vec<3>(1.0, 1.0, 0.0), Vec<3>(0.0, 0.0, 0.8), 0.1},  // near, fast
      {Vec<3>(3.5, 0.0, 0.0), Vec<3>::Zero(), 0.1}};        // far, still
  const WorldUpdate update = RunFrames(&model, spheres, 30, &rng);
  ASSERT_EQ(update.obstacles.size(), 3u);
  const Inflation& still = update.obstacles[0].inflation;
  const Inflation& fast = update.obstacles[1].inflation;
  const Inflation& far = update.obstacles[2].inflation;
  EXPECT_GT(fast.safety_factor[2], still.safety_factor[2] + 0.3);
  EXPECT_GT(fast.reactivity, 2.0);
  EXPECT_NEAR(still.reactivity, 1.0, 0.1);
  EXPECT_GT(far.sensor_sigma[0], 5.0 * still.sensor_sigma[0]);
  EXPECT_GT(far.safety_factor[0], still.safety_factor[0]);
}

// The ball comes at the robot at 1 m/s while the robot creeps towards it
// at 0.05 m/s: not quasi-static. A still ball beside it is fine.
TEST(WorldModelTest, FlagsAFastApproachAsNotQuasiStatic) {
  WorldModel model;
  std::mt19937 rng(3);
  const std::vector<MovingSphere> spheres = {
      {Vec<3>(1.5, 0.0, 0.0), Vec<3>(-1.0, 0.0, 0.0), 0.1},
      {Vec<3>(0.0, 1.0, 0.0), Vec<3>::Zero(), 0.1}};
  const WorldUpdate update = RunFrames(&model, spheres, 15, &rng);
  ASSERT_EQ(update.obstacles.size(), 2u);
  const Vec<3> x = Vec<3>::Zero();
  const ControlStep step =
      model.ModulatedVelocity(x, Vec<3>(0.05, 0.0, 0.0), 15 * kDt);
  EXPECT_EQ(step.worst_id, update.obstacles[0].id);
  EXPECT_GT(step.max_quasi_static_ratio, 5.0);
  EXPECT_EQ(step.quasi_static_violations, 1);  // 1 m/s > 2 sigma
  EXPECT_EQ(step.quasi_static_raw_violations, 1);
  ASSERT_EQ(model.quasi_static_ratios().size(), 2u);
  EXPECT_GT(model.quasi_static_ratios()[0], 5.0);
  EXPECT_LT(model.quasi_static_ratios()[1], 0.1);
  EXPECT_EQ(model.quasi_static_summary().steps, 1);
  EXPECT_EQ(model.quasi_static_summary().violations, 1);

  // The same scene, slow: no violation.
  WorldModel slow_model;
  const std::vector<MovingSphere> slow = {
      {Vec<3>(1.5, 0.0, 0.0), Vec<3>(-0.01, 0.0, 0.0), 0.1}};
  RunFrames(&slow_model, slow, 15, &rng);
  const ControlStep calm =
      slow_model.ModulatedVelocity(x, Vec<3>(0.5, 0.0, 0.0), 15 * kDt);
  EXPECT_EQ(calm.num_obstacles, 1);
  EXPECT_EQ(calm.quasi_static_violations, 0);
  EXPECT_LT(calm.max_quasi_static_ratio, 0.1);
}

// A still ball seen with 2 mm of centroid noise: its track's velocity is
// noise (a few cm/s), which against a robot at rest (1 cm/s floor) gives a
// ratio above 0.1 on many steps (raw), but it never exceeds 2 sigma of the
// track's own velocity uncertainty: no violation.
TEST(WorldModelTest, VelocityNoiseOfAStillTrackIsNotAViolation) {
  WorldModel model;
  std::mt19937 rng(4);
  const std::vector<MovingSphere> still = {
      {Vec<3>(0.4, 0.0, 0.0), Vec<3>::Zero(), 0.1}};
  RunFrames(&model, still, 5, &rng);
  int raw = 0;
  for (int k = 5; k < 95; ++k) {
    RunFrames(&model, still, 1, &rng, k);
    const ControlStep step =
        model.ModulatedVelocity(Vec<3>::Zero(), Vec<3>::Zero(), k * kDt);
    ASSERT_EQ(step.num_obstacles, 1);
    EXPECT_EQ(step.quasi_static_violations, 0) << "frame " << k;
    raw += step.quasi_static_raw_violations;
  }
  EXPECT_GT(raw, 10);
  EXPECT_EQ(model.quasi_static_summary().violations, 0);
  EXPECT_EQ(model.quasi_static_summary().raw_violations, raw);

  // The significance has its price: an approach slower than 2 sigma of the
  // tracked velocity (0.34 m/s for the default tracker) is raw only.
  WorldModel slow_model;
  const std::vector<MovingSphere> slow = {
      {Vec<3>(1.0, 0.0, 0.0), Vec<3>(-0.15, 0.0, 0.0), 0.1}};
  RunFrames(&slow_model, slow, 15, &rng);
  const ControlStep step =
      slow_model.ModulatedVelocity(Vec<3>::Zero(), Vec<3>::Zero(), 15 * kDt);
  EXPECT_EQ(step.quasi_static_raw_violations, 1);
  EXPECT_EQ(step.quasi_static_violations, 0);
}

TEST(WorldModelTest, ObstacleVelocityEntersTheModulationOnlyIfAsked) {
  std::mt19937 rng(4);
  const std::vector<MovingSphere> spheres = {
      {Vec<3>(1.0, 0.0, 0.0), Vec<3>(0.0, 0.3, 0.0), 0.2}};
  const Vec<3> near(0.7, 0.3, 0.0);  // beside the ball at t = 1 s
  WorldModelOptions options;
  WorldModel still(options);
  RunFrames(&still, spheres, 31, &rng);
  EXPECT_NEAR(still.ModulatedVelocity(near, Vec<3>::Zero(), 1.0)
                  .modulated.velocity.norm(),
              0.0, 1e-12);
  options.use_obstacle_velocity = true;
  WorldModel moving(options);
  RunFrames(&moving, spheres, 31, &rng);
  const ControlStep step = moving.ModulatedVelocity(near, Vec<3>::Zero(), 1.0);
  EXPECT_GT(step.modulated.velocity.norm(), 0.05);
}

TEST(WorldModelTest, GammaAndClearanceQueries) {
  WorldModelOptions options;
  options.inflation.safety_factor = Vec<3>::Constant(1.5);  // R = 0.15 m
  WorldModel model(options);
  std::mt19937 rng(5);
  WorldQuery query = model.Query(Vec<3>::Zero());
  EXPECT_EQ(query.closest_id, -1);
  const MovingSphere ball{Vec<3>(1.0, 0.0, 0.0), Vec<3>::Zero(), 0.1};
  const WorldUpdate update = RunFrames(&model, {ball}, 3, &rng);
  const Vec<3> center = model.tracker().tracks()[0].envelope.center();
  query = model.Query(center + Vec<3>(0.0, 0.0, 0.16));
  EXPECT_EQ(query.closest_id, update.obstacles[0].id);
  EXPECT_NEAR(query.gamma_min, (0.16 * 0.16) / (0.15 * 0.15), 1e-9);
  EXPECT_NEAR(query.clearance, 0.01, 5e-4);
  EXPECT_LT(model.Query(center).clearance, 0.0);
}

TEST(WorldModelTest, FarObstaclesAreLeftOutAndCostNothing) {
  // Two balls near the robot, and the same two with 300 far ones (20-40 m):
  // the far ones are left out altogether (footnote 7), so the velocity is
  // the same bit for bit and the quasi-static check covers the near ones
  // only.
  std::mt19937 rng(8);
  std::vector<MovingSphere> near = {
      {Vec<3>(0.6, 0.0, 0.0), Vec<3>::Zero(), 0.1},
      {Vec<3>(0.0, 0.7, 0.1), Vec<3>::Zero(), 0.1}};
  std::vector<MovingSphere> all = near;
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int k = 0; k < 300; ++k) {
    Vec<3> direction(unit(rng), unit(rng), unit(rng));
    all.push_back({(20.0 + 10.0 * (unit(rng) + 1.0)) * direction.normalized(),
                   Vec<3>::Zero(), 0.1});
  }
  WorldModelOptions options;
  options.tracker.max_speed = 100.0;
  WorldModel small(options);
  WorldModel large(options);
  WorldUpdate update;
  for (int k = 0; k < 3; ++k) {  // noise-free observations
    std::vector<ObservedObject> a;
    std::vector<ObservedObject> b;
    for (const MovingSphere& s : near)
      a.push_back(Observe(s, k * kDt, 0.0, &rng));
    for (const MovingSphere& s : all)
      b.push_back(Observe(s, k * kDt, 0.0, &rng));
    small.Update(a, k * kDt);
    update = large.Update(b, k * kDt);
  }
  ASSERT_EQ(update.obstacles.size(), all.size());
  for (int i = 0; i < 50; ++i) {
    const Vec<3> x(0.01 * i, 0.005 * i, 0.0);
    const Vec<3> f(1.0, -0.2, 0.1);
    const ControlStep a = small.ModulatedVelocity(x, f, 0.1);
    const ControlStep b = large.ModulatedVelocity(x, f, 0.1);
    EXPECT_EQ(a.modulated.velocity, b.modulated.velocity) << i;
    EXPECT_EQ(a.max_quasi_static_ratio, b.max_quasi_static_ratio);
    EXPECT_EQ(b.num_obstacles, static_cast<int>(all.size()));
    EXPECT_EQ(b.quasi_static_violations, 0);
  }
  int nonzero = 0;
  for (double ratio : large.quasi_static_ratios()) nonzero += ratio != 0.0;
  EXPECT_LE(nonzero, 2);
}

TEST(WorldModelTest, ControlSideAllocatesNothing) {
  WorldModel model;
  std::mt19937 rng(6);
  std::vector<MovingSphere> spheres;
  for (int k = 0; k < 20; ++k) {
    spheres.push_back({Vec<3>(1.0 + 0.3 * (k % 5), 0.4 * (k / 5), 0.0),
                       Vec<3>(0.0, 0.0, 0.1 * (k % 3)), 0.08});
  }
  RunFrames(&model, spheres, 5, &rng);
  double sink = 0.0;
  g_allocations = 0;
  g_counting = true;
  for (int i = 0; i < 200; ++i) {
    const Vec<3> x(0.1 * (i % 7), -0.2, 0.05 * (i % 3));
    const ControlStep step =
        model.ModulatedVelocity(x, Vec<3>(1.0, 0.1, 0.0), 5 * kDt + i * 1e-3);
    const WorldQuery query = model.Query(x);
    sink += step.modulated.velocity.x() + query.clearance +
            model.quasi_static_ratios()[0];
  }
  g_counting = false;
  EXPECT_EQ(g_allocations, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(WorldModelTest, RejectsBadOptions) {
  WorldModelOptions options;
  options.quasi_static.max_ratio = -1.0;
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("max_ratio"), std::string::npos);
  EXPECT_THAT([&] { WorldModel model(options); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("max_ratio")));
}

}  // namespace
}  // namespace dsavoid
