#include "dsavoid/io/stream_scene.h"

#include <cmath>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/temp_dir.h"
#include "dsavoid/geometry/mesh_topology.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;

constexpr double kTol = 1e-12;

const char kMeshOff[] =
    "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"
    "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";

// The issue's example, verbatim but for the mesh path.
const char kExample[] = R"(
camera: {width: 640, height: 480, fx: 525, fy: 525, cx: 319.5, cy: 239.5,
         rate: 30, position: [0, -1.2, 0.9], look_at: [0, 0, 0.1],
         up: [0, 0, 1], range: [0.3, 4.0], latency: 0.03,
         noise: {model: kinect, dropout: 0.01}}
objects:
  - {name: table, primitive: box, size: [1.6, 1.2, 0.04],
     position: [0, 0, -0.02]}
  - {name: ball, primitive: sphere, radius: 0.05, position: [0.6, 0, 0.2],
     motion: {velocity: [-0.5, 0, 0]}, appear: 0.0}
  - {name: drill, mesh: some/file.off, scale: 1.0,
     position: [0.1, 0.2, 0], orientation: [1, 0, 0, 0],
     motion: {waypoints: [{t: 0, position: [0.1, 0.2, 0]},
                          {t: 3, position: [0.0, 0.0, 0]}]}}
robot: {start: [-0.4, 0, 0.2], target: [0.45, 0, 0.2],
        ds: {type: linear, gain: [1, 1, 1]}, rate: 500, max_speed: 0.5}
duration: 10
seed: 1
)";

// Message of the YamlError of parsing `yaml` as s.yaml ("" if none).
std::string ErrorOf(const std::string& yaml) {
  try {
    ParseStreamScene(yaml, "s.yaml");
  } catch (const YamlError& e) {
    return e.what();
  }
  return "";
}

// A scene whose only object is `object` (a flow mapping body).
std::string WithObject(const std::string& object) {
  return "objects:\n  - {" + object + "}\n";
}

std::string WithCamera(const std::string& camera) {
  return "camera: {" + camera + "}\nobjects: []\n";
}

std::string WithRobot(const std::string& robot) {
  return "objects: []\nrobot: {" + robot + "}\n";
}

TEST(StreamSceneTest, ParsesTheIssueExample) {
  testing::TempDir dir;
  std::filesystem::create_directories(dir.File("some"));
  dir.Write("some/file.off", kMeshOff);
  const std::string path = dir.Write("scene.yaml", kExample);
  const StreamScene scene = LoadStreamScene(path);
  EXPECT_EQ(scene.camera.width, 640);
  EXPECT_EQ(scene.camera.height, 480);
  EXPECT_DOUBLE_EQ(scene.camera.fx, 525.0);
  EXPECT_DOUBLE_EQ(scene.camera.cy, 239.5);
  EXPECT_DOUBLE_EQ(scene.camera.rate, 30.0);
  EXPECT_DOUBLE_EQ(scene.camera.range_max, 4.0);
  EXPECT_DOUBLE_EQ(scene.camera.latency, 0.03);
  EXPECT_EQ(scene.camera.noise.model, CameraNoiseModel::kKinect);
  EXPECT_DOUBLE_EQ(scene.camera.noise.dropout, 0.01);
  EXPECT_DOUBLE_EQ(scene.camera.noise.quantisation, 0.125);
  ASSERT_EQ(scene.objects.size(), 3u);
  EXPECT_EQ(scene.objects[0].name, "table");
  EXPECT_EQ(scene.objects[0].kind, ObjectShapeKind::kBox);
  EXPECT_NEAR(SignedVolume(scene.objects[0].mesh), 1.6 * 1.2 * 0.04, 1e-12);
  EXPECT_EQ(scene.objects[1].motion.type, ObjectMotion::Type::kVelocity);
  EXPECT_EQ(scene.objects[2].kind, ObjectShapeKind::kMesh);
  EXPECT_EQ(scene.objects[2].mesh_path, dir.File("some/file.off"));
  EXPECT_EQ(scene.objects[2].mesh.triangles.cols(), 4);
  EXPECT_EQ(scene.objects[2].motion.waypoints.size(), 2u);
  ASSERT_TRUE(scene.robot.has_value());
  EXPECT_TRUE(scene.robot->start.isApprox(Eigen::Vector3d(-0.4, 0, 0.2)));
  EXPECT_TRUE(scene.robot->ds.target.isApprox(Eigen::Vector3d(0.45, 0, 0.2)));
  EXPECT_DOUBLE_EQ(scene.robot->rate, 500.0);
  EXPECT_DOUBLE_EQ(scene.robot->max_speed, 0.5);
  EXPECT_DOUBLE_EQ(scene.duration, 10.0);
  EXPECT_EQ(scene.seed, 1u);
}

TEST(StreamSceneTest, CameraDefaultsAndLookAtFrame) {
  const StreamScene scene = ParseStreamScene("objects: []\n", "s.yaml");
  const CameraSpec& c = scene.camera;
  EXPECT_EQ(c.width, 640);
  EXPECT_DOUBLE_EQ(c.fx, 525.0);
  EXPECT_DOUBLE_EQ(c.cx, 319.5);
  EXPECT_DOUBLE_EQ(c.rate, 30.0);
  EXPECT_FALSE(scene.robot.has_value());
  // z towards the target, x right (+x world from -y looking at +y), y down.
  const Eigen::Matrix3d R = c.X_WC.linear();
  EXPECT_TRUE((R.transpose() * R).isIdentity(1e-12));
  EXPECT_NEAR(R.determinant(), 1.0, kTol);
  const Eigen::Vector3d z = (c.look_at - c.position).normalized();
  EXPECT_TRUE(R.col(2).isApprox(z, 1e-12));
  EXPECT_GT(R.col(0).x(), 0.99);
  EXPECT_LT(R.col(1).z(), 0.0);
  EXPECT_TRUE(c.X_WC.translation().isApprox(c.position));
  // cx, cy default to the centre of a given size.
  const StreamScene small =
      ParseStreamScene(WithCamera("width: 320, height: 240"), "s.yaml");
  EXPECT_DOUBLE_EQ(small.camera.cx, 159.5);
  EXPECT_DOUBLE_EQ(small.camera.cy, 119.5);
}

TEST(StreamSceneTest, NoiseKeys) {
  const StreamScene scene = ParseStreamScene(
      WithCamera("noise: {model: stereo, dropout: 0.1, quantisation: 0, "
                 "baseline: 0.1, flying_pixels: 0.5, edge_threshold: 0.02, "
                 "lateral: 0.5, stereo_k: 0.002}"),
      "s.yaml");
  const CameraNoiseSpec& n = scene.camera.noise;
  EXPECT_EQ(n.model, CameraNoiseModel::kStereo);
  EXPECT_DOUBLE_EQ(n.dropout, 0.1);
  EXPECT_DOUBLE_EQ(n.quantisation, 0.0);
  EXPECT_DOUBLE_EQ(n.baseline, 0.1);
  EXPECT_DOUBLE_EQ(n.flying_pixels, 0.5);
  EXPECT_DOUBLE_EQ(n.edge_threshold, 0.02);
  EXPECT_DOUBLE_EQ(n.lateral, 0.5);
  EXPECT_DOUBLE_EQ(n.stereo_k, 0.002);
  EXPECT_EQ(ParseStreamScene(WithCamera("noise: {model: none}"), "s.yaml")
                .camera.noise.model,
            CameraNoiseModel::kNone);
}

TEST(StreamSceneTest, EveryPrimitiveIsAClosedMesh) {
  const StreamScene scene = ParseStreamScene(R"(
objects:
  - {primitive: box, size: [0.1, 0.2, 0.3]}
  - {primitive: cylinder, radius: 0.05, height: 0.2}
  - {primitive: sphere, radius: 0.1, scale: [1, 1, 2]}
  - {primitive: mug, radius: 0.05, height: 0.12, wall: 0.004,
     handle_radius: 0.03, handle_thickness: 0.006}
  - {primitive: mug, handle: false}
  - {primitive: lamp, base_radius: 0.1, base_height: 0.02, arm_radius: 0.01,
     arm_length: 0.3, arm_tilt: 0.2, shade_top_radius: 0.03,
     shade_bottom_radius: 0.07, shade_height: 0.08}
)",
                                             "s.yaml");
  ASSERT_EQ(scene.objects.size(), 6u);
  for (const StreamObject& object : scene.objects) {
    for (const Mesh& part : SplitComponents(object.mesh)) {
      EXPECT_TRUE(IsClosed(part)) << object.name;
    }
  }
  EXPECT_EQ(scene.objects[0].name, "object0");
  EXPECT_EQ(scene.objects[5].name, "object5");
  EXPECT_NEAR(scene.objects[2].mesh.vertices.row(2).maxCoeff(), 0.2, 1e-12);
  EXPECT_EQ(SplitComponents(scene.objects[3].mesh).size(), 2u);
  EXPECT_EQ(SplitComponents(scene.objects[4].mesh).size(), 1u);
  EXPECT_EQ(SplitComponents(scene.objects[5].mesh).size(), 3u);
}

TEST(StreamSceneTest, VelocityMotionStartsAtAppear) {
  const StreamScene scene = ParseStreamScene(
      WithObject("primitive: sphere, radius: 0.025, position: [1, 0, 0], "
                 "motion: {velocity: [-2, 0, 0], angular_velocity: [0, 0, "
                 "3.141592653589793]}, appear: 1, disappear: 2"),
      "s.yaml");
  const StreamObject& ball = scene.objects[0];
  EXPECT_FALSE(IsPresent(ball, 0.99));
  EXPECT_TRUE(IsPresent(ball, 1.0));
  EXPECT_TRUE(IsPresent(ball, 1.99));
  EXPECT_FALSE(IsPresent(ball, 2.0));
  const Eigen::Isometry3d X = ObjectPose(ball, 1.5);
  EXPECT_TRUE(X.translation().isApprox(Eigen::Vector3d(0, 0, 0), 1e-12) ||
              X.translation().norm() < 1e-12);
  // Half a turn per second: a quarter turn after 0.5 s.
  EXPECT_TRUE((X.linear() * Eigen::Vector3d::UnitX())
                  .isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  EXPECT_TRUE(ObjectVelocity(ball, 1.5).isApprox(Eigen::Vector3d(-2, 0, 0)));
}

TEST(StreamSceneTest, WaypointsInterpolateAndHold) {
  const StreamScene scene = ParseStreamScene(
      WithObject("primitive: box, size: [1, 1, 1], "
                 "orientation: [1, 0, 0, 0], motion: {waypoints: ["
                 "{t: 1, position: [0, 0, 0]}, "
                 "{t: 3, position: [2, 0, 0], "
                 "orientation: [0.7071067811865476, 0, 0, "
                 "0.7071067811865476]}]}"),
      "s.yaml");
  const StreamObject& box = scene.objects[0];
  EXPECT_TRUE(box.position.isZero());  // from the first waypoint
  EXPECT_TRUE(ObjectPose(box, 0.0).translation().isZero());
  EXPECT_TRUE(
      ObjectPose(box, 2.0).translation().isApprox(Eigen::Vector3d(1, 0, 0)));
  // Halfway: 45 degrees about z.
  const Eigen::Vector3d x =
      ObjectPose(box, 2.0).linear() * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(x.x(), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(x.y(), std::sqrt(0.5), 1e-12);
  EXPECT_TRUE(
      ObjectPose(box, 9.0).translation().isApprox(Eigen::Vector3d(2, 0, 0)));
  EXPECT_TRUE(ObjectVelocity(box, 2.0).isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_TRUE(ObjectVelocity(box, 0.5).isZero());
  EXPECT_TRUE(ObjectVelocity(box, 3.5).isZero());
}

TEST(StreamSceneTest, StaticMotionAndDefaults) {
  const StreamScene scene = ParseStreamScene(
      WithObject("primitive: sphere, radius: 0.1, position: [1, 2, 3], "
                 "motion: static"),
      "s.yaml");
  const StreamObject& o = scene.objects[0];
  EXPECT_EQ(o.motion.type, ObjectMotion::Type::kStatic);
  EXPECT_TRUE(IsPresent(o, 1e9));
  EXPECT_TRUE(
      ObjectPose(o, 5.0).translation().isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_DOUBLE_EQ(scene.duration, 10.0);
  EXPECT_EQ(scene.seed, 1u);
}

TEST(StreamSceneTest, RobotTargetWaypointsAndDsTarget) {
  const StreamScene moving = ParseStreamScene(
      WithRobot("start: [0, 0, 0], target_waypoints: [{t: 0, position: "
                "[1, 0, 0]}, {t: 2, position: [1, 2, 0]}], "
                "ds: {type: linear}"),
      "s.yaml");
  const RobotSpec& r = *moving.robot;
  EXPECT_TRUE(RobotTarget(r, -1.0).isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_TRUE(RobotTarget(r, 1.0).isApprox(Eigen::Vector3d(1, 1, 0)));
  EXPECT_TRUE(RobotTarget(r, 5.0).isApprox(Eigen::Vector3d(1, 2, 0)));
  EXPECT_TRUE(r.ds.target.isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_DOUBLE_EQ(r.rate, 500.0);
  const StreamScene from_ds = ParseStreamScene(
      WithRobot("start: [0, 0, 0], ds: {type: linear, target: [1, 1, 1]}"),
      "s.yaml");
  EXPECT_TRUE(from_ds.robot->target.isApprox(Eigen::Vector3d(1, 1, 1)));
  EXPECT_TRUE(
      RobotTarget(*from_ds.robot, 3.0).isApprox(Eigen::Vector3d(1, 1, 1)));
}

TEST(StreamSceneTest, BadTopLevel) {
  EXPECT_THAT(ErrorOf("camera: {}\n"),
              HasSubstr("s.yaml: objects: required key is missing"));
  EXPECT_THAT(
      ErrorOf("objects: []\nextra: 1\n"),
      HasSubstr("s.yaml: extra: unknown key (expected one of: version"));
  EXPECT_THAT(ErrorOf("objects: {}\n"), HasSubstr("objects: must be a list"));
  EXPECT_THAT(ErrorOf("objects: []\nduration: 0\n"),
              HasSubstr("duration: must be > 0, got 0"));
  EXPECT_THAT(ErrorOf("objects: []\nduration: .nan\n"),
              HasSubstr("duration: must be a finite number"));
  EXPECT_THAT(ErrorOf("objects: []\nseed: -1\n"),
              HasSubstr("seed: must be between 0 and"));
  EXPECT_THAT(ErrorOf("objects: []\nseed: 1.5\n"),
              HasSubstr("seed: must be an integer"));
  EXPECT_THAT(ErrorOf("objects: []\nversion: 2\n"),
              HasSubstr("version: only version 1 is supported"));
  EXPECT_THAT(ErrorOf("objects: [\n"), HasSubstr("s.yaml: line"));
  try {
    LoadStreamScene("/nonexistent/scene.yaml");
    ADD_FAILURE() << "no throw";
  } catch (const YamlError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/scene.yaml"));
  }
}

TEST(StreamSceneTest, BadCamera) {
  EXPECT_THAT(ErrorOf(WithCamera("width: 0")),
              HasSubstr("camera.width: must be between 1 and 16384, got 0"));
  EXPECT_THAT(ErrorOf(WithCamera("height: 2.5")),
              HasSubstr("camera.height: must be an integer"));
  EXPECT_THAT(ErrorOf(WithCamera("fx: -1")),
              HasSubstr("camera.fx: must be > 0, got -1"));
  EXPECT_THAT(ErrorOf(WithCamera("fy: .inf")),
              HasSubstr("camera.fy: must be a finite number"));
  EXPECT_THAT(ErrorOf(WithCamera("cx: x")),
              HasSubstr("camera.cx: must be a number"));
  EXPECT_THAT(ErrorOf(WithCamera("rate: 0")),
              HasSubstr("camera.rate: must be > 0"));
  EXPECT_THAT(ErrorOf(WithCamera("position: [0, 0]")),
              HasSubstr("camera.position: must have 3 numbers, got 2"));
  EXPECT_THAT(ErrorOf(WithCamera("position: [0, 0, 1], look_at: [0, 0, 1]")),
              HasSubstr("camera.look_at: look_at must differ from position"));
  EXPECT_THAT(ErrorOf(WithCamera("position: [0, 0, 1], look_at: [0, 0, 0]")),
              HasSubstr("camera: up must be non-zero and not parallel"));
  EXPECT_THAT(ErrorOf(WithCamera("up: [0, 0, 0]")),
              HasSubstr("camera.up: up must be non-zero"));
  EXPECT_THAT(ErrorOf(WithCamera("range: [2, 1]")),
              HasSubstr("camera.range: must be [min, max] with 0 <= min < "
                        "max, got [2, 1]"));
  EXPECT_THAT(ErrorOf(WithCamera("range: [-1, 1]")),
              HasSubstr("camera.range: must be [min, max]"));
  EXPECT_THAT(ErrorOf(WithCamera("range: 3")),
              HasSubstr("camera.range: must be a list of"));
  EXPECT_THAT(ErrorOf(WithCamera("latency: -0.1")),
              HasSubstr("camera.latency: must be >= 0"));
  EXPECT_THAT(ErrorOf(WithCamera("focal: 1")),
              HasSubstr("camera.focal: unknown key"));
  EXPECT_THAT(ErrorOf(WithCamera("width: 1, width: 2")),
              HasSubstr("camera.width: key given twice"));
}

TEST(StreamSceneTest, BadNoise) {
  EXPECT_THAT(ErrorOf(WithCamera("noise: {model: tof}")),
              HasSubstr("camera.noise.model: unknown noise model 'tof' "
                        "(expected one of: kinect, stereo, none)"));
  EXPECT_THAT(ErrorOf(WithCamera("noise: {dropout: 1.5}")),
              HasSubstr("camera.noise.dropout: must be between 0 and 1, got "
                        "1.5"));
  EXPECT_THAT(ErrorOf(WithCamera("noise: {dropout: -0.1}")),
              HasSubstr("camera.noise.dropout: must be between 0 and 1"));
  EXPECT_THAT(ErrorOf(WithCamera("noise: {quantisation: -1}")),
              HasSubstr("camera.noise.quantisation: must be >= 0"));
  EXPECT_THAT(ErrorOf(WithCamera("noise: {baseline: 0}")),
              HasSubstr("camera.noise.baseline: must be > 0"));
  EXPECT_THAT(ErrorOf(WithCamera("noise: {flying_pixels: 2}")),
              HasSubstr("camera.noise.flying_pixels: must be between 0 and 1"));
  EXPECT_THAT(ErrorOf(WithCamera("noise: {edge_threshold: 0}")),
              HasSubstr("camera.noise.edge_threshold: must be > 0"));
  EXPECT_THAT(ErrorOf(WithCamera("noise: {lateral: -1}")),
              HasSubstr("camera.noise.lateral: must be >= 0"));
  EXPECT_THAT(ErrorOf(WithCamera("noise: {stereo_k: .nan}")),
              HasSubstr("camera.noise.stereo_k: must be a finite number"));
  EXPECT_THAT(ErrorOf(WithCamera("noise: {sigma: 1}")),
              HasSubstr("camera.noise.sigma: unknown key"));
  EXPECT_THAT(ErrorOf(WithCamera("noise: kinect")),
              HasSubstr("camera.noise: must be a mapping"));
}

TEST(StreamSceneTest, BadObjects) {
  EXPECT_THAT(ErrorOf("objects: [3]\n"),
              HasSubstr("objects[0]: must be a mapping"));
  EXPECT_THAT(ErrorOf(WithObject("name: a")),
              HasSubstr("objects[0]: needs exactly one of primitive"));
  EXPECT_THAT(ErrorOf(WithObject("primitive: box, mesh: a.off")),
              HasSubstr("objects[0]: needs exactly one of primitive"));
  EXPECT_THAT(ErrorOf(WithObject("primitive: cone")),
              HasSubstr("objects[0].primitive: unknown primitive 'cone'"));
  EXPECT_THAT(ErrorOf(WithObject("primitive: box")),
              HasSubstr("objects[0].size: required key is missing"));
  EXPECT_THAT(ErrorOf(WithObject("primitive: box, size: [1, 0, 1]")),
              HasSubstr("objects[0].size[1]: must be > 0, got 0"));
  EXPECT_THAT(ErrorOf(WithObject("primitive: box, size: [1, 1, 1], "
                                 "radius: 1")),
              HasSubstr("objects[0].radius: unknown key for primitive box "
                        "(its size keys: size)"));
  EXPECT_THAT(ErrorOf(WithObject("primitive: sphere, radius: 1, colour: 1")),
              HasSubstr("objects[0].colour: unknown key"));
  EXPECT_THAT(ErrorOf(WithObject("primitive: sphere, radius: -1")),
              HasSubstr("objects[0].radius: must be > 0, got -1"));
  EXPECT_THAT(ErrorOf(WithObject("primitive: cylinder, radius: 1")),
              HasSubstr("objects[0].height: required key is missing"));
  EXPECT_THAT(ErrorOf(WithObject("primitive: mug, wall: 0.05")),
              HasSubstr("objects[0].wall: must be < radius"));
  EXPECT_THAT(ErrorOf(WithObject("primitive: mug, radius: 0.004")),
              HasSubstr("objects[0]: mug: wall must be < radius"));
  EXPECT_THAT(ErrorOf(WithObject("primitive: mug, handle: 1")),
              HasSubstr("objects[0].handle: must be true or false"));
  EXPECT_THAT(ErrorOf(WithObject("primitive: lamp, arm_tilt: 2")),
              HasSubstr("objects[0].arm_tilt: must be in [0, pi/2)"));
  EXPECT_THAT(ErrorOf(WithObject("primitive: lamp, arm_radius: 0")),
              HasSubstr("objects[0].arm_radius: must be > 0"));
  EXPECT_THAT(ErrorOf(WithObject("primitive: sphere, radius: 1, name: ''")),
              HasSubstr("objects[0].name: must not be empty"));
  EXPECT_THAT(ErrorOf("objects:\n  - {name: a, primitive: sphere, radius: 1}"
                      "\n  - {name: a, primitive: sphere, radius: 1}\n"),
              HasSubstr("objects[1].name: duplicate object name 'a'"));
  EXPECT_THAT(ErrorOf(WithObject("primitive: sphere, radius: 1, scale: 0")),
              HasSubstr("objects[0].scale: must be > 0"));
  EXPECT_THAT(ErrorOf(WithObject("primitive: sphere, radius: 1, "
                                 "scale: [1, 2]")),
              HasSubstr("objects[0].scale: must have 3 numbers, got 2"));
  EXPECT_THAT(ErrorOf(WithObject("primitive: sphere, radius: 1, "
                                 "position: [0, .nan, 0]")),
              HasSubstr("objects[0].position[1]: must be a finite number"));
  EXPECT_THAT(ErrorOf(WithObject("primitive: sphere, radius: 1, "
                                 "orientation: [2, 0, 0, 0]")),
              HasSubstr("objects[0].orientation: quaternion [w, x, y, z] "
                        "must have norm 1, got norm 2"));
  EXPECT_THAT(ErrorOf(WithObject("primitive: sphere, radius: 1, "
                                 "orientation: [1, 0, 0]")),
              HasSubstr("objects[0].orientation: must have 4 numbers"));
  EXPECT_THAT(ErrorOf(WithObject("primitive: sphere, radius: 1, "
                                 "appear: 2, disappear: 1")),
              HasSubstr("objects[0].disappear: must be > appear (2), got 1"));
  EXPECT_THAT(ErrorOf(WithObject("primitive: sphere, radius: 1, appear: x")),
              HasSubstr("objects[0].appear: must be a number"));
}

TEST(StreamSceneTest, BadMotion) {
  const auto with = [](const std::string& motion) {
    return WithObject("primitive: sphere, radius: 1, motion: " + motion);
  };
  EXPECT_THAT(ErrorOf(with("moving")),
              HasSubstr("objects[0].motion: must be static, {velocity: [..]} "
                        "or {waypoints: [..]}, got 'moving'"));
  EXPECT_THAT(ErrorOf(with("{}")),
              HasSubstr("objects[0].motion: must be static"));
  EXPECT_THAT(ErrorOf(with("{velocity: [1, 0]}")),
              HasSubstr("objects[0].motion.velocity: must have 3 numbers"));
  EXPECT_THAT(ErrorOf(with("{angular_velocity: [0, 0, .inf]}")),
              HasSubstr("motion.angular_velocity[2]: must be a finite"));
  EXPECT_THAT(ErrorOf(with("{velocity: [1, 0, 0], waypoints: []}")),
              HasSubstr("objects[0].motion: takes velocity (and "
                        "angular_velocity) or waypoints, not both"));
  EXPECT_THAT(ErrorOf(with("{waypoints: []}")),
              HasSubstr("objects[0].motion.waypoints: must have at least one"));
  EXPECT_THAT(ErrorOf(with("{waypoints: [{t: 1, position: [0, 0, 0]}, "
                           "{t: 1, position: [1, 0, 0]}]}")),
              HasSubstr("objects[0].motion.waypoints[1].t: must be > the "
                        "previous waypoint's t (1), got 1"));
  EXPECT_THAT(ErrorOf(with("{waypoints: [{position: [0, 0, 0]}]}")),
              HasSubstr("motion.waypoints[0].t: required key is missing"));
  EXPECT_THAT(ErrorOf(with("{waypoints: [{t: 0}]}")),
              HasSubstr("motion.waypoints[0].position: required key"));
  EXPECT_THAT(ErrorOf(with("{waypoints: [{t: 0, position: [0, 0, 0], "
                           "orientation: [0, 0, 0, 0]}]}")),
              HasSubstr("motion.waypoints[0].orientation: quaternion"));
  EXPECT_THAT(ErrorOf(with("{waypoints: [{t: 0, position: [0, 0, 0], "
                           "speed: 1}]}")),
              HasSubstr("motion.waypoints[0].speed: unknown key"));
  EXPECT_THAT(ErrorOf(with("{spin: 1}")),
              HasSubstr("objects[0].motion.spin: unknown key"));
}

TEST(StreamSceneTest, BadMeshFiles) {
  testing::TempDir dir;
  dir.Write("bad.off", "OFF\n1 1 0\n0 0 0\n3 0 1 2\n");
  dir.Write("empty.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n");
  dir.Write("ok.off", kMeshOff);
  const auto load = [&](const std::string& object) {
    const std::string path = dir.Write("scene.yaml", WithObject(object));
    try {
      LoadStreamScene(path);
    } catch (const YamlError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_THAT(load("mesh: missing.off"),
              HasSubstr("scene.yaml: objects[0].mesh: "));
  EXPECT_THAT(load("mesh: missing.off"), HasSubstr("missing.off"));
  EXPECT_THAT(load("mesh: bad.off"), HasSubstr("objects[0].mesh: "));
  EXPECT_THAT(load("mesh: bad.off"), HasSubstr("bad.off"));
  EXPECT_THAT(load("mesh: empty.off"),
              HasSubstr("objects[0].mesh: '" + dir.File("empty.off") +
                        "' has no triangles"));
  EXPECT_THAT(load("mesh: ''"), HasSubstr("objects[0].mesh: must not be "
                                          "empty"));
  EXPECT_THAT(load("mesh: ok.off, radius: 1"),
              HasSubstr("objects[0].radius: unknown key"));
  EXPECT_EQ(load("mesh: ok.off, scale: 2"), "");
  const StreamScene scene = LoadStreamScene(
      dir.Write("scene.yaml", WithObject("mesh: ok.off, scale: 2")));
  EXPECT_NEAR(scene.objects[0].mesh.vertices.maxCoeff(), 2.0, kTol);
}

TEST(StreamSceneTest, BadRobot) {
  EXPECT_THAT(ErrorOf(WithRobot("target: [1, 0, 0], ds: {type: linear}")),
              HasSubstr("robot.start: required key is missing"));
  EXPECT_THAT(ErrorOf(WithRobot("start: [0, 0, 0], target: [1, 0, 0]")),
              HasSubstr("robot.ds: required key is missing"));
  EXPECT_THAT(ErrorOf(WithRobot("start: [0, 0, 0], ds: {type: linear}")),
              HasSubstr("robot.target: required key is missing"));
  EXPECT_THAT(ErrorOf(WithRobot("start: [0, 0, 0], target: [1, 0, 0], "
                                "target_waypoints: [], ds: {type: linear}")),
              HasSubstr("robot: takes target or target_waypoints, not both"));
  EXPECT_THAT(ErrorOf(WithRobot("start: [0, 0, 0], target_waypoints: [], "
                                "ds: {type: linear}")),
              HasSubstr("robot.target_waypoints: must have at least one"));
  EXPECT_THAT(ErrorOf(WithRobot("start: [0, 0, 0], target_waypoints: "
                                "[{t: 2, position: [0, 0, 0]}, {t: 1, "
                                "position: [1, 0, 0]}], ds: {type: linear}")),
              HasSubstr("robot.target_waypoints[1].t: must be > the previous"));
  EXPECT_THAT(ErrorOf(WithRobot("start: [0, 0, 0], target: [1, 0, 0], "
                                "ds: {type: linear, target: [2, 0, 0]}")),
              HasSubstr("robot.ds.target: differs from the robot's target"));
  EXPECT_THAT(ErrorOf(WithRobot("start: [0, 0, 0], target: [1, 0, 0], "
                                "ds: {type: linear, gain: [1, 1]}")),
              HasSubstr("robot.ds.gain: must have 3 numbers, got 2"));
  EXPECT_THAT(ErrorOf(WithRobot("start: [0, 0, 0], target: [1, 0, 0], "
                                "ds: {type: linear}, rate: 0")),
              HasSubstr("robot.rate: must be > 0, got 0"));
  EXPECT_THAT(ErrorOf(WithRobot("start: [0, 0, 0], target: [1, 0, 0], "
                                "ds: {type: linear}, max_speed: -1")),
              HasSubstr("robot.max_speed: must be > 0"));
  EXPECT_THAT(ErrorOf(WithRobot("start: [0, 0, 0], target: [1, 0, 0], "
                                "ds: {type: linear}, mass: 1")),
              HasSubstr("robot.mass: unknown key"));
  EXPECT_THAT(ErrorOf(WithRobot("start: [0, .nan, 0], target: [1, 0, 0], "
                                "ds: {type: linear}")),
              HasSubstr("robot.start[1]: must be a finite number"));
}

TEST(StreamSceneTest, RobotFileForAReplay) {
  // Only the robot (objects left out), with the camera's rate and latency.
  const StreamScene robot = ParseStreamRobotFile(
      "camera: {rate: 15, latency: 0.05}\n"
      "robot: {start: [0, 0, 0.5], target: [0.1, 0, 0.5],\n"
      "        ds: {type: linear, gain: [1, 1, 1]}}\n",
      "r.yaml");
  ASSERT_TRUE(robot.robot.has_value());
  EXPECT_TRUE(robot.objects.empty());
  EXPECT_DOUBLE_EQ(robot.camera.rate, 15.0);
  EXPECT_DOUBLE_EQ(robot.camera.latency, 0.05);
  EXPECT_DOUBLE_EQ(robot.robot->target.x(), 0.1);
  // A whole scene is accepted as well.
  const StreamScene scene = ParseStreamRobotFile(
      "objects:\n  - {name: ball, primitive: sphere, radius: 0.1}\n"
      "robot: {start: [0, 0, 0.5], target: [0.1, 0, 0.5],\n"
      "        ds: {type: linear, gain: [1, 1, 1]}}\n",
      "s.yaml");
  EXPECT_EQ(scene.objects.size(), 1u);
  ASSERT_TRUE(scene.robot.has_value());
  const auto error = [](const std::string& yaml) -> std::string {
    try {
      ParseStreamRobotFile(yaml, "r.yaml");
    } catch (const YamlError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_THAT(error("duration: 2\n"), HasSubstr("r.yaml: robot"));
  EXPECT_THAT(error("robot: {start: [0, 0, .nan], target: [1, 0, 0], ds: "
                    "{type: linear, gain: [1, 1, 1]}}\n"),
              HasSubstr("r.yaml: robot.start"));
  EXPECT_THAT(error("robots: {}\n"), HasSubstr("robots"));
}

}  // namespace
}  // namespace dsavoid
