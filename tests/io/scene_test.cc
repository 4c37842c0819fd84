#include "dsavoid/io/scene.h"

#include <cmath>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/temp_dir.h"
#include "dsavoid/core/rotation.h"
#include "dsavoid/core/sphere.h"
#include "dsavoid/core/superellipsoid.h"
#include "dsavoid/io/shape_yaml.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

constexpr double kTol = 1e-12;

// The example of issue 2, plus a second obstacle.
const char kExample[] = R"(
dimension: 2
ds: {type: linear, target: [3, 0], gain: [1, 1]}
obstacles:
  - name: blob
    center: [0, 0]
    orientation: 0.0
    shape: {type: superellipsoid, axes: [1, 2], powers: [1, 1],
            axes_negative: [3, 2], powers_negative: [2, 1]}
    safety_factor: 1.0
    reactivity: 1.0
    tail_effect: true
    velocity: [0, 0]
  - center: [5, 5]
    shape: {type: sphere, radius: 1}
)";

// The message of the YamlError that parsing `yaml` throws ("" if none).
std::string ErrorOf(const std::string& yaml) {
  try {
    ParseScene(yaml, "scene.yaml");
  } catch (const YamlError& e) {
    return e.what();
  }
  return "";
}

// A scene with one obstacle whose mapping body is `obstacle` (flow style).
std::string WithObstacle(const std::string& obstacle, int d = 2) {
  const std::string target = d == 2 ? "[0, 0]" : "[0, 0, 0]";
  return "dimension: " + std::to_string(d) +
         "\nds: {type: linear, target: " + target +
         ", gain: 1}\nobstacles:\n  - " + obstacle + "\n";
}

TEST(SceneTest, ParsesTheIssueExample) {
  const Scene scene = ParseScene(kExample, "scene.yaml");
  EXPECT_EQ(scene.source_path, "scene.yaml");
  EXPECT_EQ(scene.dimension, 2);
  EXPECT_EQ(scene.ds.type, DsType::kLinear);
  EXPECT_TRUE(scene.ds.target_given);
  EXPECT_TRUE(scene.ds.target.isApprox(Eigen::Vector2d(3, 0)));
  EXPECT_TRUE(scene.ds.matrix.isApprox(Eigen::Matrix2d::Identity()));
  ASSERT_EQ(scene.obstacles.size(), 2u);
  const Obstacle<Eigen::Dynamic>& blob = scene.obstacles[0];
  EXPECT_EQ(blob.name(), "blob");
  EXPECT_EQ(blob.shape().type_name(), "superellipsoid");
  const auto& s = dynamic_cast<const Superellipsoid&>(blob.shape());
  EXPECT_EQ(s.axes_negative(), (std::vector<double>{3, 2}));
  EXPECT_EQ(s.powers_negative(), (std::vector<double>{2, 1}));
  EXPECT_TRUE(blob.tail_effect());
  EXPECT_EQ(blob.reactivity(), 1.0);
  // The default name uses the index in the list.
  EXPECT_EQ(scene.obstacles[1].name(), "obstacle1");
  EXPECT_EQ(scene.obstacles[1].shape().type_name(), "sphere");
  EXPECT_TRUE(scene.obstacles[1].center().isApprox(Eigen::Vector2d(5, 5)));
  // Defaults.
  EXPECT_EQ(scene.modulation.relevance_threshold, 0.0);
  EXPECT_EQ(scene.modulation.interior_policy, InteriorPolicy::kEscapeNormal);
  EXPECT_FALSE(scene.simulation.has_value());
}

TEST(SceneTest, ObstacleFieldsAndDefaults) {
  const Scene scene = ParseScene(
      WithObstacle("{center: [1, 2], orientation: 0.5, shape: {type: sphere, "
                   "radius: 2}, safety_factor: [1.5, 2], reactivity: 3, "
                   "tail_effect: false, velocity: [0.5, -1]}"),
      "s.yaml");
  const Obstacle<Eigen::Dynamic>& o = scene.obstacles.at(0);
  EXPECT_TRUE(o.rotation().isApprox(Rotation2D(0.5), kTol));
  EXPECT_TRUE(o.safety_factor().isApprox(Eigen::Vector2d(1.5, 2)));
  EXPECT_EQ(o.reactivity(), 3.0);
  EXPECT_FALSE(o.tail_effect());
  EXPECT_TRUE(o.velocity().isApprox(Eigen::Vector2d(0.5, -1)));

  const Scene plain = ParseScene(
      WithObstacle("{center: [1, 2], shape: {type: sphere, radius: 2}}"),
      "s.yaml");
  const Obstacle<Eigen::Dynamic>& p = plain.obstacles.at(0);
  EXPECT_TRUE(p.rotation().isIdentity());
  EXPECT_TRUE(p.safety_factor().isOnes());
  EXPECT_EQ(p.reactivity(), 1.0);
  EXPECT_TRUE(p.tail_effect());
  EXPECT_TRUE(p.velocity().isZero());
  EXPECT_EQ(p.name(), "obstacle0");
}

TEST(SceneTest, OrientationIn3DAndND) {
  const Scene q = ParseScene(
      WithObstacle("{center: [0, 0, 0], orientation: [0.7071067811865476, 0, "
                   "0, 0.7071067811865476], shape: {type: sphere, radius: 1}}",
                   3),
      "s.yaml");
  Eigen::Matrix3d expected;
  expected << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  EXPECT_TRUE(q.obstacles[0].rotation().isApprox(expected, kTol));

  const Scene m = ParseScene(
      WithObstacle("{center: [0, 0, 0], orientation: [[0, -1, 0], [1, 0, 0], "
                   "[0, 0, 1]], shape: {type: sphere, radius: 1}}",
                   3),
      "s.yaml");
  EXPECT_TRUE(m.obstacles[0].rotation().isApprox(expected, kTol));

  const std::string seven = R"(
dimension: 7
ds: {type: linear, gain: 1}
obstacles:
  - center: [0, -1.1, 0, 0, 0, 0, 0]
    orientation: [[0, -1, 0, 0, 0, 0, 0], [1, 0, 0, 0, 0, 0, 0],
                  [0, 0, 1, 0, 0, 0, 0], [0, 0, 0, 1, 0, 0, 0],
                  [0, 0, 0, 0, 1, 0, 0], [0, 0, 0, 0, 0, 1, 0],
                  [0, 0, 0, 0, 0, 0, 1]]
    shape: {type: superellipsoid, axes: [10, 0.1, 10, 10, 10, 10, 10],
            powers: [2, 2, 2, 2, 2, 2, 2]}
    safety_factor: 1.2
)";
  const Scene s7 = ParseScene(seven, "s.yaml");
  EXPECT_EQ(s7.dimension, 7);
  EXPECT_EQ(s7.obstacles[0].dimension(), 7);
  EXPECT_EQ(s7.obstacles[0].rotation()(1, 0), 1.0);
  EXPECT_FALSE(s7.ds.target_given);
  EXPECT_TRUE(s7.ds.target.isZero());
}

TEST(SceneTest, DsTypes) {
  const Scene matrix = ParseScene(
      "dimension: 2\nds: {type: linear, matrix: [[1, 2], [3, 4]]}\n", "s.yaml");
  Eigen::Matrix2d A;
  A << 1, 2, 3, 4;
  EXPECT_TRUE(matrix.ds.matrix.isApprox(A));
  EXPECT_TRUE(matrix.obstacles.empty());

  const Scene gain = ParseScene(
      "dimension: 2\nds: {type: linear, target: [3, 0], gain: [1, 3]}\n",
      "s.yaml");
  EXPECT_TRUE(gain.ds.matrix.isApprox(
      Eigen::Vector2d(1, 3).asDiagonal().toDenseMatrix()));

  const Scene expression = ParseScene(
      "dimension: 3\nds: {type: expression, expressions: "
      "['log((x1+3)^2/(t+1)+2)', 'sin(5*t) - 0.1', '0.05*t*cos(x2)']}\n",
      "s.yaml");
  EXPECT_EQ(expression.ds.type, DsType::kExpression);
  ASSERT_EQ(expression.ds.expressions.size(), 3u);
  EXPECT_EQ(expression.ds.expressions[1], "sin(5*t) - 0.1");

  const Scene cycle = ParseScene(
      "dimension: 2\nds: {type: limit_cycle, target: [1, 1], radius: 2, "
      "speed: -0.5}\n",
      "s.yaml");
  EXPECT_EQ(cycle.ds.type, DsType::kLimitCycle);
  EXPECT_EQ(cycle.ds.radius, 2.0);
  EXPECT_EQ(cycle.ds.speed, -0.5);
  const Scene unit_cycle =
      ParseScene("dimension: 2\nds: {type: limit_cycle}\n", "s.yaml");
  EXPECT_EQ(unit_cycle.ds.radius, 1.0);
  EXPECT_EQ(unit_cycle.ds.speed, 1.0);

  const Scene gmr = ParseScene(R"(
dimension: 2
ds:
  type: gmr
  target: [1, 2]
  priors: [0.4, 0.6]
  means: [[0, 0, -1, 0], [1, 1, 0, -1]]
  covariances:
    - [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
    - [[2, 0.5, 0, 0], [0.5, 2, 0, 0], [0, 0, 2, 0], [0, 0, 0, 2]]
)",
                               "s.yaml");
  EXPECT_EQ(gmr.ds.type, DsType::kGmr);
  EXPECT_EQ(gmr.ds.priors.size(), 2);
  EXPECT_EQ(gmr.ds.means.rows(), 2);
  EXPECT_EQ(gmr.ds.means.cols(), 4);
  ASSERT_EQ(gmr.ds.covariances.size(), 2u);
  EXPECT_EQ(gmr.ds.covariances[1](0, 1), 0.5);
  EXPECT_STREQ(DsTypeName(DsType::kLimitCycle), "limit_cycle");
}

TEST(SceneTest, ModulationAndSimulation) {
  const Scene scene = ParseScene(R"(
dimension: 2
ds: {type: linear, target: [3, 0], gain: 1}
modulation: {relevance_threshold: 0.01, interior_policy: clamp}
simulation:
  dt: 0.05
  duration: 10
  integrator: euler
  starts: [[-6, 0], [-6, 1.5]]
  tolerance: 0.02
  max_halvings: 3
  escape: {enabled: false, alpha: 0.25, stall_speed_ratio: 0.02,
           stall_gamma: 0.2, resume_speed_ratio: 0.3, stall_window: 1,
           chatter_ratio: 0.05}
)",
                                 "s.yaml");
  EXPECT_EQ(scene.modulation.relevance_threshold, 0.01);
  EXPECT_EQ(scene.modulation.interior_policy, InteriorPolicy::kClamp);
  ASSERT_TRUE(scene.simulation.has_value());
  const SimulationSpec& sim = *scene.simulation;
  EXPECT_EQ(sim.options.dt, 0.05);
  EXPECT_EQ(sim.options.duration, 10.0);
  EXPECT_EQ(sim.options.integrator, Integrator::kEuler);
  ASSERT_EQ(sim.starts.size(), 2u);
  EXPECT_TRUE(sim.starts[1].isApprox(Eigen::Vector2d(-6, 1.5)));
  EXPECT_EQ(sim.options.tolerance, 0.02);
  EXPECT_EQ(sim.options.max_halvings, 3);
  EXPECT_FALSE(sim.options.escape.enabled);
  EXPECT_EQ(sim.options.escape.alpha, 0.25);
  EXPECT_EQ(sim.options.escape.stall_speed_ratio, 0.02);
  EXPECT_EQ(sim.options.escape.stall_gamma, 0.2);
  EXPECT_EQ(sim.options.escape.resume_speed_ratio, 0.3);
  EXPECT_EQ(sim.options.escape.stall_window, 1.0);
  EXPECT_EQ(sim.options.escape.chatter_ratio, 0.05);

  const Scene defaults = ParseScene(
      "dimension: 2\nds: {type: linear, gain: 1}\nsimulation: {}\n", "s.yaml");
  ASSERT_TRUE(defaults.simulation.has_value());
  EXPECT_EQ(defaults.simulation->options.dt, 0.01);
  EXPECT_EQ(defaults.simulation->options.duration, 20.0);
  EXPECT_EQ(defaults.simulation->options.integrator, Integrator::kRk4);
  EXPECT_TRUE(defaults.simulation->starts.empty());
  EXPECT_EQ(defaults.simulation->options.tolerance, 0.01);
  EXPECT_EQ(defaults.simulation->options.max_halvings, 6);
  EXPECT_TRUE(defaults.simulation->options.escape.enabled);
  EXPECT_EQ(defaults.simulation->options.escape.alpha, 0.5);
}

// --- bad input: every message is "<file>: <field path>: <problem>" --------

TEST(SceneFileErrorTest, MessageFormatOfTheBrief) {
  const std::string yaml = R"(
dimension: 2
ds: {type: linear, target: [3, 0], gain: [1, 1]}
obstacles:
  - {center: [0, 0], shape: {type: sphere, radius: 1}}
  - {center: [5, 0], shape: {type: sphere, radius: 1}, safety_factor: 0.5}
)";
  EXPECT_EQ(ErrorOf(yaml),
            "scene.yaml: obstacles[1].safety_factor: must be >= 1, got 0.5");
  try {
    ParseScene(yaml, "scene.yaml");
  } catch (const YamlError& e) {
    EXPECT_EQ(e.file(), "scene.yaml");
    EXPECT_EQ(e.field(), "obstacles[1].safety_factor");
    EXPECT_EQ(e.problem(), "must be >= 1, got 0.5");
  }
}

TEST(SceneFileErrorTest, UnknownKeysAtEveryLevel) {
  EXPECT_EQ(ErrorOf("dimension: 2\nds: {type: linear, gain: 1}\ncolour: 1\n"),
            "scene.yaml: colour: unknown key (expected one of: version, "
            "description, dimension, ds, obstacles_file, obstacles, "
            "modulation, simulation)");
  EXPECT_THAT(ErrorOf("dimension: 2\nds: {type: linear, gain: 1, gian: 2}\n"),
              StartsWith("scene.yaml: ds.gian: unknown key"));
  EXPECT_THAT(
      ErrorOf(WithObstacle("{center: [0, 0], shape: {type: sphere, radius: "
                           "1}, safty_factor: 2}")),
      StartsWith("scene.yaml: obstacles[0].safty_factor: unknown key"));
  EXPECT_THAT(ErrorOf(WithObstacle(
                  "{center: [0, 0], shape: {type: sphere, radius: 1, r: 2}}")),
              StartsWith("scene.yaml: obstacles[0].shape.r: unknown key "
                         "(expected one of: type, radius)"));
  EXPECT_THAT(ErrorOf("dimension: 2\nds: {type: linear, gain: 1}\nmodulation: "
                      "{sigma: 1}\n"),
              StartsWith("scene.yaml: modulation.sigma: unknown key"));
  EXPECT_THAT(ErrorOf("dimension: 2\nds: {type: linear, gain: 1}\n"
                      "simulation: {escape: {on: true}}\n"),
              StartsWith("scene.yaml: simulation.escape.on: unknown key"));
  // A key of another DS type is unknown for this one.
  EXPECT_THAT(ErrorOf("dimension: 2\nds: {type: linear, gain: 1, radius: 1}\n"),
              StartsWith("scene.yaml: ds.radius: unknown key"));
}

TEST(SceneFileErrorTest, RepeatedKey) {
  EXPECT_EQ(ErrorOf("dimension: 2\ndimension: 3\nds: {type: linear, gain: 1}"),
            "scene.yaml: dimension: key given twice");
}

TEST(SceneFileErrorTest, MissingKeys) {
  EXPECT_EQ(ErrorOf("ds: {type: linear, gain: 1}\n"),
            "scene.yaml: dimension: required key is missing");
  EXPECT_EQ(ErrorOf("dimension: 2\n"),
            "scene.yaml: ds: required key is missing");
  EXPECT_EQ(ErrorOf(WithObstacle("{shape: {type: sphere, radius: 1}}")),
            "scene.yaml: obstacles[0].center: required key is missing");
  EXPECT_EQ(ErrorOf(WithObstacle("{center: [0, 0]}")),
            "scene.yaml: obstacles[0].shape: required key is missing");
  EXPECT_EQ(ErrorOf(WithObstacle("{center: [0, 0], shape: {radius: 1}}")),
            "scene.yaml: obstacles[0].shape.type: required key is missing");
  EXPECT_EQ(ErrorOf(WithObstacle("{center: [0, 0], shape: {type: sphere}}")),
            "scene.yaml: obstacles[0].shape.radius: required key is missing");
}

TEST(SceneFileTest, LinearDsDefaultsToGainOne) {
  // The paper's xdot = -(x - x*): A = I without gain or matrix.
  const Scene scene = ParseScene(
      "dimension: 3\nds: {type: linear, target: [0, 0, 0]}\n", "scene.yaml");
  EXPECT_EQ(scene.ds.type, DsType::kLinear);
  EXPECT_TRUE(scene.ds.matrix == Eigen::MatrixXd::Identity(3, 3))
      << scene.ds.matrix;
  EXPECT_TRUE(scene.ds.target == Eigen::VectorXd::Zero(3));
  const Scene gain_one =
      ParseScene("dimension: 3\nds: {type: linear, gain: 1}\n", "scene.yaml");
  EXPECT_TRUE(gain_one.ds.matrix == scene.ds.matrix);
}

TEST(SceneFileErrorTest, WrongLengths) {
  EXPECT_EQ(ErrorOf(WithObstacle(
                "{center: [0, 0, 0], shape: {type: sphere, radius: 1}}")),
            "scene.yaml: obstacles[0].center: must have 2 numbers, got 3");
  EXPECT_EQ(ErrorOf("dimension: 2\nds: {type: linear, target: [1], gain: 1}"),
            "scene.yaml: ds.target: must have 2 numbers, got 1");
  EXPECT_EQ(ErrorOf("dimension: 2\nds: {type: linear, gain: [1, 2, 3]}"),
            "scene.yaml: ds.gain: must have 2 numbers, got 3");
  EXPECT_EQ(ErrorOf("dimension: 2\nds: {type: linear, matrix: [[1, 2]]}"),
            "scene.yaml: ds.matrix: must have 2 rows, got 1");
  EXPECT_EQ(ErrorOf("dimension: 2\nds: {type: linear, matrix: [[1, 2], [3]]}"),
            "scene.yaml: ds.matrix[1]: must have 2 numbers, got 1");
  EXPECT_EQ(ErrorOf(WithObstacle("{center: [0, 0], shape: {type: sphere, "
                                 "radius: 1}, safety_factor: [1, 1, 1]}")),
            "scene.yaml: obstacles[0].safety_factor: must have 2 numbers, got "
            "3");
  EXPECT_EQ(ErrorOf(WithObstacle("{center: [0, 0], shape: {type: sphere, "
                                 "radius: 1}, velocity: [1]}")),
            "scene.yaml: obstacles[0].velocity: must have 2 numbers, got 1");
  EXPECT_EQ(ErrorOf("dimension: 2\nds: {type: expression, expressions: "
                    "['-x1']}"),
            "scene.yaml: ds.expressions: must have 2 formulas (one per "
            "component), got 1");
  EXPECT_EQ(ErrorOf("dimension: 2\nds: {type: linear, gain: 1}\n"
                    "simulation: {starts: [[0, 0], [1, 2, 3]]}"),
            "scene.yaml: simulation.starts[1]: must have 2 numbers, got 3");
}

TEST(SceneFileErrorTest, DimensionMismatchAndRange) {
  // The shape's dimension is the scene's.
  EXPECT_EQ(ErrorOf(WithObstacle("{center: [0, 0], shape: {type: "
                                 "superellipsoid, axes: [1, 2, 3]}}")),
            "scene.yaml: obstacles[0].shape.axes: must have 2 numbers, got 3");
  EXPECT_EQ(ErrorOf("dimension: 1\nds: {type: linear, gain: 1}"),
            "scene.yaml: dimension: must be between 2 and 16, got 1");
  EXPECT_EQ(ErrorOf("dimension: 17\nds: {type: linear, gain: 1}"),
            "scene.yaml: dimension: must be between 2 and 16, got 17");
  EXPECT_EQ(ErrorOf("dimension: 2.5\nds: {type: linear, gain: 1}"),
            "scene.yaml: dimension: must be an integer, got '2.5'");
}

TEST(SceneFileErrorTest, ValuesOutOfRange) {
  const std::string sphere = "{center: [0, 0], shape: {type: sphere, radius: ";
  EXPECT_EQ(ErrorOf(WithObstacle(sphere + "0}}")),
            "scene.yaml: obstacles[0].shape.radius: must be > 0, got 0");
  EXPECT_EQ(ErrorOf(WithObstacle(sphere + "1}, reactivity: 0}")),
            "scene.yaml: obstacles[0].reactivity: must be > 0, got 0");
  EXPECT_EQ(ErrorOf(WithObstacle(sphere + "1}, reactivity: -2}")),
            "scene.yaml: obstacles[0].reactivity: must be > 0, got -2");
  EXPECT_EQ(ErrorOf(WithObstacle(sphere + "1}, safety_factor: [1, 0.9]}")),
            "scene.yaml: obstacles[0].safety_factor[1]: must be >= 1, got 0.9");
  EXPECT_EQ(ErrorOf(WithObstacle("{center: [0, 0], shape: {type: "
                                 "superellipsoid, axes: [1, -1]}}")),
            "scene.yaml: obstacles[0].shape.axes[1]: must be > 0, got -1");
  EXPECT_EQ(ErrorOf(WithObstacle("{center: [0, 0], shape: {type: "
                                 "superellipsoid, axes: [1, 1], powers: [1, "
                                 "0.5]}}")),
            "scene.yaml: obstacles[0].shape.powers[1]: must be > 0.5, got 0.5");
  EXPECT_EQ(ErrorOf(WithObstacle(sphere + "1}, name: ''}")),
            "scene.yaml: obstacles[0].name: must not be empty");
  EXPECT_EQ(ErrorOf(WithObstacle(sphere + "1}, tail_effect: maybe}")),
            "scene.yaml: obstacles[0].tail_effect: must be true or false, got "
            "'maybe'");
  EXPECT_EQ(ErrorOf("dimension: 2\nds: {type: linear, gain: 1}\nmodulation: "
                    "{relevance_threshold: -0.1}"),
            "scene.yaml: modulation.relevance_threshold: must be >= 0, got "
            "-0.1");
  EXPECT_EQ(ErrorOf("dimension: 2\nds: {type: linear, gain: 1}\nmodulation: "
                    "{interior_policy: bounce}"),
            "scene.yaml: modulation.interior_policy: unknown policy 'bounce' "
            "(expected escape_normal or clamp)");
  EXPECT_EQ(ErrorOf("dimension: 2\nds: {type: spline}"),
            "scene.yaml: ds.type: unknown ds type 'spline' (expected one of: "
            "linear, expression, limit_cycle, gmr)");
  EXPECT_EQ(
      ErrorOf(WithObstacle("{center: [0, 0], shape: {type: cube}}")),
      "scene.yaml: obstacles[0].shape.type: unknown shape type 'cube' "
      "(expected one of: " +
          [] {
            std::string names;
            for (const std::string& n : ShapeTypeNames()) {
              names += (names.empty() ? "" : ", ") + n;
            }
            return names;
          }() +
          ")");
  EXPECT_EQ(ErrorOf("version: 2\ndimension: 2\nds: {type: linear, gain: 1}"),
            "scene.yaml: version: only version 1 is supported, got 2");
}

// Every limit of SimulationOptions::IsValid, once, with the field path the
// reader adds.
TEST(SceneFileErrorTest, SimulationValues) {
  const std::string head = "dimension: 2\nds: {type: linear, gain: 1}\n";
  const auto error = [&head](const std::string& simulation) {
    return ErrorOf(head + "simulation: " + simulation);
  };
  EXPECT_EQ(error("{dt: 0}"),
            "scene.yaml: simulation.dt: must be finite and > 0, got 0");
  EXPECT_EQ(error("{duration: -1}"),
            "scene.yaml: simulation.duration: must be finite and > 0, got -1");
  EXPECT_EQ(error("{dt: 2, duration: 1}"),
            "scene.yaml: simulation.dt: must be <= duration (1), got 2");
  EXPECT_EQ(error("{dt: 0.0000152587890625, duration: 4096}"),
            "scene.yaml: simulation.dt: duration / dt must be at most 1e8 "
            "steps, got 268435456");
  EXPECT_EQ(error("{integrator: rk45}"),
            "scene.yaml: simulation.integrator: unknown integrator 'rk45' "
            "(expected euler or rk4)");
  EXPECT_EQ(error("{tolerance: 0}"),
            "scene.yaml: simulation.tolerance: must be finite and > 0, got 0");
  EXPECT_EQ(error("{max_halvings: 21}"),
            "scene.yaml: simulation.max_halvings: must be within 0..20, got "
            "21");
  EXPECT_EQ(error("{max_halvings: -1}"),
            "scene.yaml: simulation.max_halvings: must be within 0..20, got "
            "-1");
  EXPECT_EQ(error("{escape: {alpha: 0}}"),
            "scene.yaml: simulation.escape.alpha: must be finite and > 0, got "
            "0");
  EXPECT_EQ(error("{escape: {stall_speed_ratio: 1}}"),
            "scene.yaml: simulation.escape.stall_speed_ratio: must be in "
            "(0, 1), got 1");
  EXPECT_EQ(error("{escape: {stall_gamma: -1}}"),
            "scene.yaml: simulation.escape.stall_gamma: must be finite and > "
            "0, got -1");
  EXPECT_EQ(error("{escape: {stall_gamma: .nan}}"),
            "scene.yaml: simulation.escape.stall_gamma: must be a finite "
            "number, got '.nan'");
  EXPECT_EQ(error("{escape: {resume_speed_ratio: 1.5}}"),
            "scene.yaml: simulation.escape.resume_speed_ratio: must be in "
            "[stall_speed_ratio (0.01), 1], got 1.5");
  EXPECT_EQ(error("{escape: {stall_speed_ratio: 0.5, resume_speed_ratio: "
                  "0.2}}"),
            "scene.yaml: simulation.escape.resume_speed_ratio: must be in "
            "[stall_speed_ratio (0.5), 1], got 0.2");
  EXPECT_EQ(error("{escape: {stall_window: 0}}"),
            "scene.yaml: simulation.escape.stall_window: must be finite and > "
            "0, got 0");
  EXPECT_EQ(error("{escape: {chatter_ratio: -0.1}}"),
            "scene.yaml: simulation.escape.chatter_ratio: must be in (0, 1), "
            "got -0.1");
  // The window the Simulator used to clamp silently: 2 to 10^4 steps.
  EXPECT_EQ(error("{dt: 0.01, escape: {stall_window: 200}}"),
            "scene.yaml: simulation.escape.stall_window: must span 2 to 10^4 "
            "steps of dt (0.01 s), got 200 s (20000 steps)");
  EXPECT_EQ(error("{dt: 0.01, escape: {stall_window: 0.01}}"),
            "scene.yaml: simulation.escape.stall_window: must span 2 to 10^4 "
            "steps of dt (0.01 s), got 0.01 s (1 steps)");
  EXPECT_EQ(error("{escape: {enabled: 1}}"),
            "scene.yaml: simulation.escape.enabled: must be true or false, "
            "got '1'");
}

TEST(SceneFileErrorTest, DsDefinitions) {
  EXPECT_EQ(ErrorOf("dimension: 2\nds: {type: linear, gain: 1, matrix: [[1, "
                    "0], [0, 1]]}"),
            "scene.yaml: ds: linear ds takes one of gain (diagonal of A) or "
            "matrix (rows of A), not both");
  EXPECT_EQ(ErrorOf("dimension: 2\nds: {type: expression, expressions: "
                    "['-x1', ' ']}"),
            "scene.yaml: ds.expressions[1]: must not be empty");
  EXPECT_EQ(ErrorOf("dimension: 2\nds: {type: limit_cycle, radius: 0}"),
            "scene.yaml: ds.radius: must be > 0, got 0");
  EXPECT_EQ(ErrorOf("dimension: 2\nds: {type: limit_cycle, speed: 0}"),
            "scene.yaml: ds.speed: must not be 0");
  const std::string gmr_head = "dimension: 2\nds:\n  type: gmr\n";
  const std::string identity =
      "[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]";
  EXPECT_EQ(ErrorOf(gmr_head +
                    "  priors: [1, 0]\n  means: [[0, 0, 0, 0], "
                    "[0, 0, 0, 0]]\n  covariances: [" +
                    identity + ", " + identity + "]\n"),
            "scene.yaml: ds.priors[1]: must be > 0, got 0");
  EXPECT_EQ(ErrorOf(gmr_head +
                    "  priors: [1]\n  means: [[0, 0, 0]]\n"
                    "  covariances: [" +
                    identity + "]\n"),
            "scene.yaml: ds.means[0]: must have 4 numbers, got 3");
  EXPECT_EQ(ErrorOf(gmr_head +
                    "  priors: [0.5, 0.5]\n  means: [[0, 0, 0, "
                    "0], [0, 0, 0, 0]]\n  covariances: [" +
                    identity + "]\n"),
            "scene.yaml: ds.covariances: must have 2 matrices (one per "
            "prior), got 1");
  EXPECT_EQ(ErrorOf(gmr_head + "  priors: [1]\n  means: [[0, 0, 0, 0]]\n"
                               "  covariances: [[[1, 2, 0, 0], [2, 1, 0, 0], "
                               "[0, 0, 1, 0], [0, 0, 0, 1]]]\n"),
            "scene.yaml: ds.covariances[0]: must be positive definite");
  EXPECT_EQ(ErrorOf(gmr_head + "  priors: [1]\n  means: [[0, 0, 0, 0]]\n"
                               "  covariances: [[[1, 0.5, 0, 0], [0, 1, 0, 0], "
                               "[0, 0, 1, 0], [0, 0, 0, 1]]]\n"),
            "scene.yaml: ds.covariances[0]: must be symmetric, max |S - S^T| "
            "= 0.5");
  EXPECT_EQ(ErrorOf(gmr_head + "  priors: []\n  means: []\n"
                               "  covariances: []\n"),
            "scene.yaml: ds.priors: must have at least one component");
}

TEST(SceneFileErrorTest, NonFiniteAndNonNumbers) {
  const std::string sphere = "{center: [0, 0], shape: {type: sphere, radius: ";
  EXPECT_EQ(ErrorOf(WithObstacle(sphere + ".nan}}")),
            "scene.yaml: obstacles[0].shape.radius: must be a finite number, "
            "got '.nan'");
  EXPECT_EQ(ErrorOf(WithObstacle(sphere + ".inf}}")),
            "scene.yaml: obstacles[0].shape.radius: must be a finite number, "
            "got '.inf'");
  EXPECT_EQ(ErrorOf(WithObstacle(sphere + "1e999}}")),
            "scene.yaml: obstacles[0].shape.radius: must be a finite number, "
            "got '1e999'");
  EXPECT_EQ(ErrorOf(WithObstacle(
                "{center: [0, -.inf], shape: {type: sphere, radius: 1}}")),
            "scene.yaml: obstacles[0].center[1]: must be a finite number, got "
            "'-.inf'");
  EXPECT_EQ(ErrorOf(WithObstacle(sphere + "one}}")),
            "scene.yaml: obstacles[0].shape.radius: must be a number, got "
            "'one'");
  EXPECT_EQ(ErrorOf(WithObstacle(sphere + "'1'}}")),
            "scene.yaml: obstacles[0].shape.radius: must be a number, got "
            "'1'");
  EXPECT_EQ(ErrorOf(WithObstacle(sphere + "[1]}}")),
            "scene.yaml: obstacles[0].shape.radius: must be a number, got a "
            "list");
  EXPECT_EQ(ErrorOf(WithObstacle(sphere + "}}")),
            "scene.yaml: obstacles[0].shape.radius: must be a number, got "
            "nothing");
  EXPECT_EQ(ErrorOf(WithObstacle(sphere + "1}, orientation: .nan}")),
            "scene.yaml: obstacles[0].orientation: must be a finite number, "
            "got '.nan'");
  EXPECT_EQ(ErrorOf("dimension: 2\nds: {type: linear, gain: .NaN}"),
            "scene.yaml: ds.gain: must be a finite number, got '.NaN'");
}

TEST(SceneFileErrorTest, Orientations) {
  const std::string shape = ", shape: {type: sphere, radius: 1}}";
  EXPECT_EQ(ErrorOf(WithObstacle(
                "{center: [0, 0], orientation: [[1, 0], [0, 2]]" + shape)),
            "scene.yaml: obstacles[0].orientation: is not a rotation matrix "
            "(orthonormal, det +1) (orthogonality_error <= kRotationTolerance "
            "failed (orthogonality_error = 3))");
  EXPECT_THAT(
      ErrorOf(WithObstacle("{center: [0, 0], orientation: [[1, 0], [0, -1]]" +
                           shape)),
      StartsWith("scene.yaml: obstacles[0].orientation: is not a rotation "
                 "matrix (orthonormal, det +1) (determinant > 0 failed"));
  EXPECT_EQ(ErrorOf(WithObstacle("{center: [0, 0, 0], orientation: [1, 1, 0, "
                                 "0]" +
                                     shape,
                                 3)),
            "scene.yaml: obstacles[0].orientation: quaternion [w, x, y, z] "
            "must have norm 1, got norm 1.4142135623730951 (std::abs(norm - "
            "1.0) <= 1e-3 failed (norm = 1.4142135623730951))");
  EXPECT_EQ(ErrorOf(WithObstacle(
                "{center: [0, 0, 0], orientation: [1, 0, 0]" + shape, 3)),
            "scene.yaml: obstacles[0].orientation: must have 4 numbers, got "
            "3");
  EXPECT_THAT(
      ErrorOf(WithObstacle("{center: [0, 0, 0], orientation: 0.5" + shape, 3)),
      StartsWith("scene.yaml: obstacles[0].orientation: an angle is only "
                 "valid in 2-D"));
  EXPECT_EQ(
      ErrorOf(WithObstacle("{center: [0, 0], orientation: [1, 0]" + shape)),
      "scene.yaml: obstacles[0].orientation: must be an angle in "
      "radians or a 2x2 matrix");
  EXPECT_EQ(
      ErrorOf(WithObstacle("{center: [0, 0], orientation: {a: 1}" + shape)),
      "scene.yaml: obstacles[0].orientation: must be an angle in "
      "radians or a 2x2 matrix");
}

TEST(SceneFileErrorTest, DocumentShape) {
  EXPECT_EQ(ErrorOf(""),
            "scene.yaml: (document): must be a mapping, got "
            "nothing");
  EXPECT_EQ(ErrorOf("- 1\n- 2\n"),
            "scene.yaml: (document): must be a mapping, got a list");
  EXPECT_THAT(ErrorOf("dimension: [2\n"), StartsWith("scene.yaml: line "));
  EXPECT_THAT(ErrorOf("dimension: [2\n"), HasSubstr("YAML syntax error"));
  EXPECT_EQ(ErrorOf("dimension: 2\nds: {type: linear, gain: 1}\n"
                    "obstacles: {center: [0, 0]}\n"),
            "scene.yaml: obstacles: must be a list, got a mapping");
  EXPECT_EQ(ErrorOf("dimension: 2\nds: [linear]\n"),
            "scene.yaml: ds: must be a mapping, e.g. {type: linear, target: "
            "[0, 0], gain: 1}");
}

// --- files ----------------------------------------------------------------

TEST(SceneFileTest, MissingFile) {
  testing::TempDir dir;
  const std::string path = dir.File("none.yaml");
  try {
    LoadScene(path);
    FAIL() << "no error";
  } catch (const YamlError& e) {
    EXPECT_EQ(std::string(e.what()),
              path + ": (file): cannot read: No such file or directory");
  }
  try {
    LoadScene(dir.path());
    FAIL() << "no error";
  } catch (const YamlError& e) {
    EXPECT_EQ(std::string(e.what()),
              dir.path() + ": (file): cannot read: is a directory");
  }
}

TEST(SceneFileTest, ObstaclesFileIsConcatenatedBeforeInline) {
  testing::TempDir dir;
  dir.Write("obstacles.yaml", R"(
obstacles:
  - {name: a, center: [1, 0], shape: {type: sphere, radius: 0.5}}
  - {center: [2, 0], shape: {type: sphere, radius: 0.5}}
)");
  const std::string scene_path = dir.Write("scene.yaml", R"(
dimension: 2
ds: {type: linear, target: [3, 0], gain: 1}
obstacles_file: obstacles.yaml
obstacles:
  - {center: [-3, 0], shape: {type: sphere, radius: 1}}
)");
  const Scene scene = LoadScene(scene_path);
  EXPECT_EQ(scene.source_path, scene_path);
  ASSERT_EQ(scene.obstacles.size(), 3u);
  EXPECT_EQ(scene.obstacles[0].name(), "a");
  EXPECT_EQ(scene.obstacles[1].name(), "obstacle1");
  EXPECT_EQ(scene.obstacles[2].name(), "obstacle2");
  EXPECT_EQ(scene.obstacles[2].center()[0], -3.0);

  // A list of files, one of them absolute.
  dir.Write("more.yaml",
            "dimension: 2\nobstacles:\n  - {center: [9, 9], shape: {type: "
            "sphere, radius: 1}}\n");
  const std::string list_path =
      dir.Write("list.yaml",
                "dimension: 2\nds: {type: linear, gain: 1}\n"
                "obstacles_file: [obstacles.yaml, " +
                    dir.File("more.yaml") + "]\n");
  EXPECT_EQ(LoadScene(list_path).obstacles.size(), 3u);
}

TEST(SceneFileTest, ObstaclesFileErrors) {
  testing::TempDir dir;
  const std::string scene_path =
      dir.Write("scene.yaml",
                "dimension: 2\nds: {type: linear, gain: 1}\n"
                "obstacles_file: missing.yaml\n");
  try {
    LoadScene(scene_path);
    FAIL() << "no error";
  } catch (const YamlError& e) {
    EXPECT_EQ(std::string(e.what()),
              scene_path + ": obstacles_file: '" + dir.File("missing.yaml") +
                  "': cannot read: No such file or directory");
  }
  // Errors inside the obstacles file name that file and its field path.
  dir.Write("bad.yaml",
            "obstacles:\n  - {center: [0, 0], shape: {type: sphere, radius: "
            "1}, reactivity: 0}\n");
  const std::string bad_scene =
      dir.Write("bad_scene.yaml",
                "dimension: 2\nds: {type: linear, gain: 1}\n"
                "obstacles_file: bad.yaml\n");
  try {
    LoadScene(bad_scene);
    FAIL() << "no error";
  } catch (const YamlError& e) {
    EXPECT_EQ(
        std::string(e.what()),
        dir.File("bad.yaml") + ": obstacles[0].reactivity: must be > 0, got 0");
  }
  // The file's dimension must match the scene's.
  dir.Write("three.yaml", "dimension: 3\nobstacles: []\n");
  const std::string three_scene =
      dir.Write("three_scene.yaml",
                "dimension: 2\nds: {type: linear, gain: 1}\n"
                "obstacles_file: three.yaml\n");
  try {
    LoadScene(three_scene);
    FAIL() << "no error";
  } catch (const YamlError& e) {
    EXPECT_EQ(std::string(e.what()),
              dir.File("three.yaml") +
                  ": dimension: must match the scene dimension 2, got 3");
  }
  // Without a dimension key, obstacle sizes are checked against the scene.
  dir.Write("wide.yaml",
            "obstacles:\n  - {center: [0, 0, 0], shape: {type: sphere, "
            "radius: 1}}\n");
  const std::string wide_scene =
      dir.Write("wide_scene.yaml",
                "dimension: 2\nds: {type: linear, gain: 1}\n"
                "obstacles_file: wide.yaml\n");
  try {
    LoadScene(wide_scene);
    FAIL() << "no error";
  } catch (const YamlError& e) {
    EXPECT_EQ(std::string(e.what()),
              dir.File("wide.yaml") +
                  ": obstacles[0].center: must have 2 numbers, got 3");
  }
  EXPECT_THAT(ErrorOf("dimension: 2\nds: {type: linear, gain: 1}\n"
                      "obstacles_file: ''\n"),
              "scene.yaml: obstacles_file: must not be empty");
}

void ExpectSameObstacle(const Obstacle<Eigen::Dynamic>& a,
                        const Obstacle<Eigen::Dynamic>& b) {
  EXPECT_EQ(a.name(), b.name());
  EXPECT_EQ(a.dimension(), b.dimension());
  EXPECT_EQ(a.shape().type_name(), b.shape().type_name());
  EXPECT_TRUE(a.center() == b.center());
  EXPECT_TRUE(a.rotation().isApprox(b.rotation(), kTol))
      << a.rotation() << "\nvs\n"
      << b.rotation();
  EXPECT_TRUE(a.safety_factor() == b.safety_factor());
  EXPECT_EQ(a.reactivity(), b.reactivity());
  EXPECT_EQ(a.tail_effect(), b.tail_effect());
  EXPECT_TRUE(a.velocity() == b.velocity());
  // Same function: compare Gamma at a few points.
  for (int i = 0; i < 5; ++i) {
    Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(a.dimension(), -1.3, 0.7);
    x *= 0.5 * (i + 1);
    const Vec<Eigen::Dynamic> xv = x;
    EXPECT_NEAR(a.Gamma(xv), b.Gamma(xv), 1e-12 * (1 + a.Gamma(xv)));
  }
}

TEST(ConvertObstacleTest, DynamicToFixedAndBack) {
  const Scene scene = ParseScene(kExample, "scene.yaml");
  const std::vector<Obstacle<2>> fixed = ConvertObstacles<2>(scene.obstacles);
  ASSERT_EQ(fixed.size(), 2u);
  EXPECT_EQ(fixed[0].name(), "blob");
  const Eigen::Vector2d x(-2.5, 1.0);
  EXPECT_EQ(fixed[0].Gamma(x),
            scene.obstacles[0].Gamma(Vec<Eigen::Dynamic>(x)));
  const Obstacle<Eigen::Dynamic> back =
      ConvertObstacle<Eigen::Dynamic>(fixed[1]);
  ExpectSameObstacle(back, scene.obstacles[1]);
  try {
    ConvertObstacle<3>(scene.obstacles[0]);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("IsSupportedDimension"));
  }
}

}  // namespace
}  // namespace dsavoid
