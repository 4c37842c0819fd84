#include "dsavoid/stream/stream_controller.h"

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/allocation_counter.h"
#include "dsavoid/core/sphere.h"
#include "dsavoid/io/obstacle_yaml.h"
#include "dsavoid/io/stream_scene.h"

namespace dsavoid {
namespace {

// The robot of a one-line stream scene.
RobotSpec Robot(const std::string& start, const std::string& target,
                const std::string& extra = "") {
  const StreamScene scene = ParseStreamScene(
      "objects: []\nrobot: {start: " + start +
          (target.empty() ? "" : ", target: " + target) +
          ", ds: {type: linear, gain: [1, 1, 1]}, rate: 500, max_speed: 0.5" +
          extra + "}\n",
      "robot.yaml");
  return *scene.robot;
}

// One observed sphere (no inflation: eta = 1, rho = 1 given).
ObservedObject Ball(const Vec<3>& center, double radius) {
  ObservedObject o;
  o.centroid_W = center;
  o.half_extent_W = Vec<3>::Constant(radius);
  Obstacle<3> envelope(std::make_unique<Sphere>(3, radius));
  envelope.SetPose(center, Mat<3>::Identity());
  o.envelope = std::move(envelope);
  o.sensor_W = Vec<3>(0.0, 0.0, 2.0);
  o.safety_factor = Vec<3>::Ones();
  o.reactivity = 1.0;
  return o;
}

WorldModelOptions Options() {
  WorldModelOptions options;
  options.publish_tentative = true;
  return options;
}

// Runs `steps` control steps, publishing `ball` every 1/30 s of control
// time; returns the smallest gamma_min met.
double RunSteps(StreamController* controller, WorldModel* world,
                const std::vector<ObservedObject>& objects, int steps) {
  double gamma_min = INFINITY;
  double next_frame = 0.0;
  for (int i = 0; i < steps; ++i) {
    if (controller->t() >= next_frame - 1e-12) {
      world->Update(objects, next_frame);
      next_frame += 1.0 / 30.0;
    }
    const StreamControlStep& step = controller->Step();
    if (step.num_obstacles > 0) gamma_min = std::min(gamma_min, step.gamma_min);
  }
  return gamma_min;
}

TEST(StreamControllerTest, WaitsForTheFirstWorld) {
  WorldModel world(Options());
  StreamController controller(Robot("[0, 0, 0]", "[1, 0, 0]"), {}, &world);
  for (int i = 0; i < 10; ++i) {
    const StreamControlStep& step = controller.Step();
    EXPECT_TRUE(step.waiting);
    EXPECT_EQ(step.xdot, Vec<3>::Zero());
  }
  EXPECT_EQ(controller.x(), Vec<3>::Zero());
  EXPECT_NEAR(controller.t(), 10 * 0.002, 1e-12);
}

TEST(StreamControllerTest, HoldsOnAStaleWorld) {
  WorldModel world(Options());
  StreamControlOptions options;
  options.max_world_age = 0.1;
  StreamController controller(Robot("[0, 0, 0]", "[1, 0, 0]"), options, &world);
  world.Update({}, 0.0);
  const StreamControlStep first = controller.Step();
  EXPECT_FALSE(first.waiting);
  EXPECT_GT(first.xdot.x(), 0.0);
  for (int i = 0; i < 60; ++i) controller.Step();  // t = 0.122 s > 0.1 s
  const Vec<3> x = controller.x();
  const StreamControlStep stale = controller.Step();
  EXPECT_TRUE(stale.waiting);
  EXPECT_EQ(controller.x(), x);
}

TEST(StreamControllerTest, ReachesAroundABall) {
  WorldModel world(Options());
  StreamController controller(Robot("[-0.5, 0.02, 0]", "[0.5, 0, 0]"), {},
                              &world);
  const double gamma_min =
      RunSteps(&controller, &world, {Ball(Vec<3>::Zero(), 0.15)}, 4000);
  EXPECT_GE(gamma_min, 1.0);
  EXPECT_LT((controller.x() - Vec<3>(0.5, 0.0, 0.0)).norm(), 0.01);
}

TEST(StreamControllerTest, SpeedLimit) {
  WorldModel world(Options());
  StreamController controller(Robot("[-2, 0, 0]", "[2, 0, 0]"), {}, &world);
  world.Update({}, 0.0);
  const StreamControlStep& step = controller.Step();
  EXPECT_NEAR(step.xdot.norm(), 0.5, 1e-12);  // |f| = 4 m/s, limited
}

TEST(StreamControllerTest, EscapesASaddlePoint) {
  // Start, centre and target on one line: the modulated flow stops on the
  // ball's boundary (a saddle point); Algorithm 1 leads round it.
  WorldModel world(Options());
  StreamController controller(Robot("[-0.5, 0, 0]", "[0.5, 0, 0]"), {}, &world);
  const double gamma_min =
      RunSteps(&controller, &world, {Ball(Vec<3>::Zero(), 0.15)}, 4000);
  EXPECT_GE(gamma_min, 1.0);
  EXPECT_GE(controller.escapes(), 1);
  EXPECT_LT((controller.x() - Vec<3>(0.5, 0.0, 0.0)).norm(), 0.01);
}

TEST(StreamControllerTest, WaitsOutsideWhenTheTargetIsUnreachable) {
  // The target lies inside the ball: the robot stays outside.
  WorldModel world(Options());
  StreamController controller(Robot("[-0.5, 0.01, 0]", "[0.05, 0, 0]"), {},
                              &world);
  const double gamma_min =
      RunSteps(&controller, &world, {Ball(Vec<3>::Zero(), 0.15)}, 3000);
  EXPECT_GE(gamma_min, 1.0);
  EXPECT_GT(controller.x().norm(), 0.15 - 1e-9);
  // Reported as unreachable, not as a stall to escape from: the robot
  // waits on the boundary (the paper's second desk trial).
  EXPECT_EQ(controller.escapes(), 0);
  EXPECT_GT(controller.unreachable_steps(), 2900);
  EXPECT_TRUE(controller.Step().target_inside);
}

// An observed envelope with its inflation given (eta, rho = 1).
ObservedObject Envelope(const std::string& yaml, const Vec<3>& eta) {
  const Obstacle<3> envelope =
      ConvertObstacle<3>(ParseObstacle(yaml, "envelope.yaml", 3));
  ObservedObject o;
  o.centroid_W = envelope.center();
  o.half_extent_W = Vec<3>::Constant(0.1);
  o.envelope = envelope;
  o.sensor_W = Vec<3>(1.1, -0.65, 0.9);
  o.safety_factor = eta;
  o.reactivity = 1.0;
  return o;
}

TEST(StreamControllerTest, ReachesOverTheBoxOnTheTable) {
  // configs/streams/fig14_table_box.yaml with the envelopes the loop's
  // perception gives it (frame 59 of `dsavoid stream`): the table's slab
  // and the box's inflated superquadric, which meet in a crease. The
  // target lies behind the box, 6 cm above the table, on the box's axis:
  // the flow stops on the box's face (a local minimum), the first escape
  // runs down into the crease, is blocked by the table, turns round and
  // contours the box over its top.
  const ObservedObject box = Envelope(
      "{center: [-0.05610, -0.65237, 0.12109], orientation: [0.50009, "
      "0.49957, -0.50039, -0.49995], shape: {type: superquadric, axes: "
      "[0.19762, 0.12928, 0.13263], eps: [0.14842, 0.12373]}}",
      Vec<3>(1.374, 1.572, 1.558));
  const ObservedObject table = Envelope(
      "{center: [-0.01226, -0.59476, -0.00794], orientation: [0.66761, "
      "0.00012, 0.00013, 0.74451], shape: {type: superellipsoid, axes: "
      "[0.79318, 0.69248, 0.02], powers: [3, 3, 2]}}",
      Vec<3>::Ones());
  WorldModel world(Options());
  StreamController controller(Robot("[0, -0.3, 0.25]", "[0, -1.0, 0.06]"), {},
                              &world);
  double gamma_min = INFINITY;
  double next_frame = 0.0;
  int steps_to_target = -1;
  for (int i = 0; i < 4000 && steps_to_target < 0; ++i) {
    if (controller.t() >= next_frame - 1e-12) {
      world.Update({box, table}, next_frame);
      next_frame += 1.0 / 30.0;
    }
    const StreamControlStep& step = controller.Step();
    if (step.num_obstacles > 0) gamma_min = std::min(gamma_min, step.gamma_min);
    if ((controller.x() - Vec<3>(0, -1.0, 0.06)).norm() < 0.01) {
      steps_to_target = i + 1;
    }
  }
  EXPECT_GE(gamma_min, 1.0);
  ASSERT_GT(steps_to_target, 0) << "stopped at " << controller.x().transpose();
  EXPECT_LT(steps_to_target * controller.dt(), 8.0);  // the scene's duration
  EXPECT_GE(controller.escapes(), 1);
  EXPECT_EQ(controller.unreachable_steps(), 0);
}

TEST(StreamControllerTest, MovingTarget) {
  WorldModel world(Options());
  StreamController controller(
      Robot("[0, 0, 0]", "",
            ", target_waypoints: [{t: 0, position: [0, 0, 0]}, "
            "{t: 1, position: [0.2, 0, 0]}]"),
      {}, &world);
  RunSteps(&controller, &world, {}, 2500);
  EXPECT_LT((controller.x() - Vec<3>(0.2, 0.0, 0.0)).norm(), 0.01);
}

TEST(StreamControllerTest, StepAllocatesNothing) {
  WorldModel world(Options());
  StreamController controller(
      Robot("[-0.5, 0, 0]", "",
            ", target_waypoints: [{t: 0, position: [0.5, 0, 0]}, "
            "{t: 4, position: [0.5, 0, 0]}, {t: 6, position: [0.5, 0.2, 0]}]"),
      {}, &world);
  const std::vector<ObservedObject> objects = {Ball(Vec<3>::Zero(), 0.15),
                                               Ball(Vec<3>(0, 0.5, 0), 0.1)};
  long allocations = 0;
  double next_frame = 0.0;
  for (int i = 0; i < 3000; ++i) {
    if (controller.t() >= next_frame - 1e-12) {
      world.Update(objects, next_frame);  // perception side: may allocate
      next_frame += 1.0 / 30.0;
    }
    g_allocations = 0;
    g_counting = true;
    controller.Step();
    g_counting = false;
    allocations += g_allocations;
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_GE(controller.escapes(), 1);  // the escape path ran too
}

TEST(StreamControllerTest, HoldsStillWhereTheDsIsNotFinite) {
  WorldModel world(Options());
  const StreamScene scene = ParseStreamScene(
      "objects: []\nrobot: {start: [0, 0, 0], target: [1, 0, 0], ds: {type: "
      "expression, expressions: [\"sqrt(-1)\", \"0\", \"0\"]}}\n",
      "robot.yaml");
  StreamController controller(*scene.robot, {}, &world);
  world.Update({}, 0.0);
  const StreamControlStep& step = controller.Step();
  EXPECT_FALSE(step.finite);
  EXPECT_TRUE(step.waiting);
  EXPECT_EQ(controller.x(), Vec<3>::Zero());
}

TEST(StreamControllerTest, RejectsBadOptions) {
  WorldModel world(Options());
  StreamControlOptions options;
  options.tolerance = NAN;
  EXPECT_THAT(
      [&] {
        StreamController c(Robot("[0, 0, 0]", "[1, 0, 0]"), options, &world);
      },
      ::testing::ThrowsMessage<std::invalid_argument>(
          ::testing::HasSubstr("tolerance")));
  options = StreamControlOptions();
  options.max_world_age = 0.0;
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_THAT(why, ::testing::HasSubstr("max_world_age"));
  options = StreamControlOptions();
  options.max_obstacles = 0;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_THAT(why, ::testing::HasSubstr("max_obstacles"));
}

}  // namespace
}  // namespace dsavoid
