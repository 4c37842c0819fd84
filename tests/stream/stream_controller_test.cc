#include "dsavoid/stream/stream_controller.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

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

// configs/streams/fig14_table_box.yaml with the envelopes the loop's
// perception gives it (frame 59 of `dsavoid stream`): the box's inflated
// superquadric and the table's slab (its centre at height z, m), which
// meet in a crease.
ObservedObject Fig14Box() {
  return Envelope(
      "{center: [-0.05610, -0.65237, 0.12109], orientation: [0.50009, "
      "0.49957, -0.50039, -0.49995], shape: {type: superquadric, axes: "
      "[0.19762, 0.12928, 0.13263], eps: [0.14842, 0.12373]}}",
      Vec<3>(1.374, 1.572, 1.558));
}

ObservedObject Fig14Table(double z) {
  return Envelope("{center: [-0.01226, -0.59476, " + std::to_string(z) +
                      "], orientation: [0.66761, 0.00012, 0.00013, 0.74451], "
                      "shape: {type: superellipsoid, axes: [0.79318, 0.69248, "
                      "0.02], powers: [3, 3, 2]}}",
                  Vec<3>::Ones());
}

TEST(StreamControllerTest, ReachesOverTheBoxOnTheTable) {
  // The envelopes of fig14 (Fig14Box, Fig14Table). The target lies
  // behind the box, 6 cm above the table, on the box's axis:
  // the flow stops on the box's face (a local minimum), the first escape
  // runs down into the crease, is blocked by the table, turns round and
  // contours the box over its top.
  const ObservedObject box = Fig14Box();
  const ObservedObject table = Fig14Table(-0.00794);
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

// Signed distance (m) from x to a box of half-sizes h centred at c, turned
// by `yaw` about z (the true geometry of a test).
double BoxDistance(const Vec<3>& x, const Vec<3>& c, const Vec<3>& h,
                   double yaw) {
  const Eigen::AngleAxisd R(yaw, Vec<3>::UnitZ());
  const Vec<3> q = (R.inverse() * (x - c)).cwiseAbs() - h;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

// The box of configs/streams/fig16_moving_box_target.yaml after it stopped
// (t >= 2 s), as the loop's perception gives it (frames 220-231 of
// `dsavoid stream`): a boxy superquadric (eps 0.10, Gamma about the 20th
// power of the radial scale), turned 15.7 degrees about z, and its
// frame-to-frame jitter (centre 0.1-0.3 mm, eta 0.1 %), cycled.
std::vector<ObservedObject> Fig16Box() {
  const double frames[12][6] = {
      {-0.15922, -0.66072, 0.11795, 1.1281, 1.0842, 1.1279},
      {-0.15928, -0.66060, 0.11792, 1.1277, 1.0849, 1.1274},
      {-0.15922, -0.66057, 0.11777, 1.1283, 1.0847, 1.1285},
      {-0.15912, -0.66075, 0.11772, 1.1284, 1.0851, 1.1284},
      {-0.15907, -0.66075, 0.11775, 1.1285, 1.0847, 1.1277},
      {-0.15909, -0.66097, 0.11792, 1.1279, 1.0857, 1.1285},
      {-0.15904, -0.66093, 0.11761, 1.1281, 1.0848, 1.1293},
      {-0.15904, -0.66091, 0.11762, 1.1280, 1.0844, 1.1282},
      {-0.15913, -0.66103, 0.11784, 1.1286, 1.0848, 1.1286},
      {-0.15910, -0.66098, 0.11783, 1.1278, 1.0843, 1.1280},
      {-0.15908, -0.66076, 0.11781, 1.1303, 1.0867, 1.1295},
      {-0.15904, -0.66108, 0.11778, 1.1278, 1.0854, 1.1275}};
  std::vector<ObservedObject> boxes;
  for (const auto& f : frames) {
    boxes.push_back(Envelope(
        "{center: [" + std::to_string(f[0]) + ", " + std::to_string(f[1]) +
            ", " + std::to_string(f[2]) +
            "], orientation: [0.000345, 0.136976, -0.990574, -0.0000462], "
            "shape: {type: superquadric, axes: [0.134667, 0.196168, "
            "0.131790], eps: [0.101279, 0.107304]}}",
        Vec<3>(f[3], f[4], f[5])));
  }
  return boxes;
}

TEST(StreamControllerTest, LeavesTheFaceOfAJitteringBoxyEnvelope) {
  // configs/streams/fig16_moving_box_target.yaml from where the robot
  // stalled on main: on the box's turned front face, at the foot of the
  // target (-0.35, -0.6, 0.1), which lies behind the box on the face's
  // normal: a local minimum (paper Eq. 20) whose basin is the whole face.
  // Before, each escape ended after 0.1-0.15 s: a frame's jitter lifted
  // Gamma above 1 + stall_gamma, 0.7 mm off this face, and the flow led
  // back. The metric boundary layer keeps the escape going, the short way
  // round (away from the box's centre, 10 cm to its +y edge), and the
  // robot reaches the target around the box.
  const std::vector<ObservedObject> boxes = Fig16Box();
  const ObservedObject table = Envelope(
      "{center: [-0.03183, -0.59729, -0.00389], orientation: [0.696357, "
      "0.000251, 0.000234, 0.717695], shape: {type: superellipsoid, axes: "
      "[0.79688, 0.66059, 0.02], powers: [3, 3, 2]}}",
      Vec<3>::Ones());
  const Vec<3> target(-0.35, -0.6, 0.1);
  WorldModel world(Options());
  StreamController controller(
      Robot("[-0.0424, -0.5148, 0.0998]", "[-0.35, -0.6, 0.1]"), {}, &world);
  const Vec<3> box_center(-0.1, -0.65, 0.12);  // the true box
  const Vec<3> box_half(0.06, 0.18, 0.12);
  const double yaw = 2.0 * std::asin(0.13052619222005157);
  double clearance = INFINITY;
  int frame = 0;
  int steps_to_target = -1;
  for (int i = 0; i < 2500 && steps_to_target < 0; ++i) {
    if (controller.t() >= frame / 30.0 - 1e-12) {
      world.Update({boxes[frame % boxes.size()], table}, frame / 30.0);
      ++frame;
    }
    controller.Step();
    clearance = std::min(
        clearance, BoxDistance(controller.x(), box_center, box_half, yaw));
    clearance = std::min(clearance, controller.x().z());  // the table top
    if ((controller.x() - target).norm() < 0.01) steps_to_target = i + 1;
  }
  EXPECT_GT(clearance, 0.01);
  ASSERT_GT(steps_to_target, 0) << "stopped at " << controller.x().transpose();
  EXPECT_LT(steps_to_target * controller.dt(), 4.0);
  EXPECT_EQ(controller.escapes(), 1);
  EXPECT_EQ(controller.unreachable_steps(), 0);
}

TEST(StreamControllerTest, AnEnvelopeMovingOverTheRobotBlocksTheEscape) {
  // The crease of ReachesOverTheBoxOnTheTable: the first escape runs down
  // the box's face toward the table. When the robot is 5 mm above the
  // table's slab, a new frame lifts the slab 1 cm, over the robot. The
  // escape must not go on along e, deeper into it (the boundary-safe step
  // does not constrain an envelope that contains the state): the table
  // blocks it, the robot leaves the slab along its normal, turns round
  // and contours the box over its top.
  const ObservedObject box = Fig14Box();
  const ObservedObject table = Fig14Table(-0.00794);
  const ObservedObject lifted = Fig14Table(0.00206);
  const double table_top = -0.00794 + 0.02;
  WorldModel world(Options());
  StreamController controller(Robot("[0, -0.3, 0.25]", "[0, -1.0, 0.06]"), {},
                              &world);
  double next_frame = 0.0;
  bool lift = false;
  double z_at_lift = 0.0;
  double lowest_after_lift = INFINITY;
  int steps_to_target = -1;
  for (int i = 0; i < 4000 && steps_to_target < 0; ++i) {
    if (controller.t() >= next_frame - 1e-12) {
      world.Update({box, lift ? lifted : table}, next_frame);
      next_frame += 1.0 / 30.0;
    }
    const StreamControlStep& step = controller.Step();
    if (!lift && step.escaping && controller.x().z() < table_top + 0.005) {
      lift = true;
      z_at_lift = controller.x().z();
      next_frame = controller.t();  // the next step sees the lifted slab
    }
    if (lift)
      lowest_after_lift = std::min(lowest_after_lift, controller.x().z());
    if ((controller.x() - Vec<3>(0, -1.0, 0.06)).norm() < 0.01) {
      steps_to_target = i + 1;
    }
  }
  ASSERT_TRUE(lift) << "the escape never came near the table";
  // At most one more step (1 mm) down before it leaves the lifted slab.
  EXPECT_GT(lowest_after_lift, z_at_lift - 0.0011);
  ASSERT_GT(steps_to_target, 0) << "stopped at " << controller.x().transpose();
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
  for (const double layer : {-0.01, double{NAN}, double{INFINITY}}) {
    options = StreamControlOptions();
    options.boundary_layer = layer;
    EXPECT_FALSE(options.IsValid(&why)) << layer;
    EXPECT_THAT(why, ::testing::HasSubstr("boundary_layer"));
  }
  options = StreamControlOptions();
  options.boundary_layer = 0.0;  // the Gamma layer alone
  EXPECT_TRUE(options.IsValid(&why));
}

}  // namespace
}  // namespace dsavoid
