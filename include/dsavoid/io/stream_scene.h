#pragma once
/// @file
/// The stream scene file (YAML): a simulated depth camera, the true objects
/// it sees (meshes or built-in primitives, with their motion), the robot
/// point and its nominal DS, for `dsavoid render` and the closed loop
/// (docs/stream.md describes every key, its unit and default).
///
/// ```yaml
/// camera: {width: 640, height: 480, fx: 525, fy: 525, cx: 319.5,
///          cy: 239.5, rate: 30, position: [0, -1.2, 0.9],
///          look_at: [0, 0, 0.1], up: [0, 0, 1], range: [0.3, 4.0],
///          latency: 0.03, noise: {model: kinect, dropout: 0.01}}
/// objects:
///   - {name: table, primitive: box, size: [1.6, 1.2, 0.04],
///      position: [0, 0, -0.02]}
///   - {name: ball, primitive: sphere, radius: 0.05,
///      position: [0.6, 0, 0.2], motion: {velocity: [-0.5, 0, 0]},
///      appear: 0.0}
///   - {name: drill, mesh: some/file.off, scale: 1.0,
///      position: [0.1, 0.2, 0], orientation: [1, 0, 0, 0],
///      motion: {waypoints: [{t: 0, position: [0.1, 0.2, 0]},
///                           {t: 3, position: [0.0, 0.0, 0]}]}}
/// robot: {start: [-0.4, 0, 0.2], target: [0.45, 0, 0.2],
///         ds: {type: linear, gain: [1, 1, 1]}, rate: 500, max_speed: 0.5}
/// duration: 10
/// seed: 1
/// ```
///
/// Metres, seconds, the world frame W; quaternions [w, x, y, z]. Every key
/// is checked (an unknown key is an error); every error is a YamlError
/// `<file>: <field path>: <problem>`. The structs hold the parsed and
/// checked data; the sensor stage builds the camera and renderer from them
/// (as the sim stage builds a DS from a DsSpec).

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dsavoid/geometry/mesh.h"
#include "dsavoid/io/scene.h"
#include "dsavoid/io/yaml_error.h"

namespace dsavoid {

/// How the camera's depth is disturbed (docs/stream.md, "Noise").
enum class CameraNoiseModel {
  kKinect,  ///< Kinect v1 axial and lateral noise (sensor_noise.h).
  kStereo,  ///< Stereo: sigma_z = stereo_k z^2.
  kNone,    ///< Exact depth (range clipping only).
};

/// The scene-file name of a CameraNoiseModel: "kinect", "stereo", "none".
const char* CameraNoiseModelName(CameraNoiseModel model);

/// `camera.noise`. With model `none` the other keys are ignored.
struct CameraNoiseSpec {
  CameraNoiseModel model = CameraNoiseModel::kKinect;
  /// Probability that a pixel with a return has none (NaN), in [0, 1].
  double dropout = 0.0;
  /// Disparity quantisation step, pixels (>= 0; 0: off). Default 1/8 px.
  double quantisation = 0.125;
  /// Baseline of the disparity, m (> 0); Kinect v1: 7.5 cm.
  double baseline = 0.075;
  /// Probability that a pixel at a depth edge is a flying pixel (a depth
  /// between the two sides of the edge), in [0, 1].
  double flying_pixels = 0.0;
  /// Depth jump to a 4-neighbour that makes a pixel an edge pixel, m (> 0).
  double edge_threshold = 0.05;
  /// Lateral noise, pixels (>= 0): sigma_L = lateral z / f in metres.
  double lateral = 0.8;
  /// Stereo model's k, 1/m (>= 0): sigma_z = k z^2.
  double stereo_k = 1.5e-3;
};

/// `camera`: a pinhole depth camera. Its optical frame C has z along the
/// viewing direction, x to the right and y down in the image (OpenCV).
struct CameraSpec {
  int width = 640;     ///< pixels, >= 1
  int height = 480;    ///< pixels, >= 1
  double fx = 525.0;   ///< focal length in pixels, > 0
  double fy = 525.0;   ///< focal length in pixels, > 0
  double cx = 319.5;   ///< principal point, pixels
  double cy = 239.5;   ///< principal point, pixels
  double rate = 30.0;  ///< frames per second, > 0
  Eigen::Vector3d position = Eigen::Vector3d(0.0, -1.2, 0.9);  ///< W, m
  Eigen::Vector3d look_at = Eigen::Vector3d(0.0, 0.0, 0.1);    ///< W, m
  Eigen::Vector3d up = Eigen::Vector3d(0.0, 0.0, 1.0);         ///< W, image up
  /// Depths returned, [range_min, range_max] along the optical axis, m
  /// (0 <= min < max).
  double range_min = 0.3;
  double range_max = 4.0;
  /// Time from exposure to the frame's delivery, s (>= 0).
  double latency = 0.0;
  CameraNoiseSpec noise;

  /// X_WC: the optical frame in W (from position, look_at and up).
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
};

/// How an object's shape was given.
enum class ObjectShapeKind { kBox, kCylinder, kSphere, kMug, kLamp, kMesh };

/// The scene-file name of a kind: "box", "cylinder", "sphere", "mug",
/// "lamp", or "mesh" (the `mesh:` key).
const char* ObjectShapeKindName(ObjectShapeKind kind);

/// One time-stamped pose of a waypoint motion.
struct Waypoint {
  double t = 0.0;  ///< s, strictly increasing along the list
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< W, m
  /// Unit; absent: the object's `orientation`.
  std::optional<Eigen::Quaterniond> orientation;
};

/// `objects[i].motion`.
struct ObjectMotion {
  enum class Type {
    kStatic,     ///< `static` (or no `motion` key).
    kVelocity,   ///< `{velocity: [vx, vy, vz], angular_velocity: [..]}`.
    kWaypoints,  ///< `{waypoints: [{t, position[, orientation]}, ...]}`.
  };
  Type type = Type::kStatic;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();          ///< W, m/s
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  ///< W, rad/s
  std::vector<Waypoint> waypoints;  ///< kWaypoints: at least one
};

/// One true object of the scene.
struct StreamObject {
  std::string name;  ///< Unique; default "object<i>".
  ObjectShapeKind kind = ObjectShapeKind::kBox;
  /// kMesh: the mesh file as resolved (relative to the scene's folder).
  std::string mesh_path;
  /// Scale along the object's axes (a scalar is the same on all three).
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  /// The surface in the object frame O (scaled), metres: the primitive's
  /// mesh (primitive_mesh.h) or the file's.
  Mesh mesh;
  /// Pose at time `appear` (velocity motion) or always (static); with
  /// waypoints the waypoints decide. W, metres; unit quaternion R_WO.
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  ObjectMotion motion;
  /// Present for appear <= t < disappear, s.
  double appear = 0.0;
  double disappear = std::numeric_limits<double>::infinity();
};

/// One time-stamped target of `robot.target_waypoints`.
struct TargetWaypoint {
  double t = 0.0;                                      ///< s
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< W, m
};

/// `robot`: the controlled point.
struct RobotSpec {
  Eigen::Vector3d start = Eigen::Vector3d::Zero();  ///< W, m
  /// The static target (or the first waypoint's), W, m.
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  /// Moving target: piecewise linear in t, held before the first and after
  /// the last; empty for a static target.
  std::vector<TargetWaypoint> target_waypoints;
  /// The nominal DS (3-D; its target is `target`).
  DsSpec ds;
  double rate = 500.0;     ///< control rate, Hz, > 0
  double max_speed = 0.5;  ///< speed limit, m/s, > 0
};

/// A parsed stream scene.
struct StreamScene {
  std::string source_path;
  std::string description;
  CameraSpec camera;
  std::vector<StreamObject> objects;
  std::optional<RobotSpec> robot;
  double duration = 10.0;  ///< s, > 0
  std::uint64_t seed = 1;  ///< of every random draw (noise)
};

/// Reads and validates a stream scene; mesh paths are relative to its
/// folder.
/// @throws YamlError on any problem, naming the file and field (a mesh
///   file's own error is given after the field `objects[i].mesh`).
StreamScene LoadStreamScene(const std::string& path);

/// Parses stream scene YAML text; `source_name` stands for the file in
/// messages and its folder resolves mesh paths.
/// @throws YamlError as LoadStreamScene.
StreamScene ParseStreamScene(const std::string& yaml_text,
                             const std::string& source_name);

/// Reads the robot part for a replay (`dsavoid stream --replay DIR --robot
/// FILE`): a stream scene whose `objects` may be left out, with a `robot`
/// (required). Every key is checked as in LoadStreamScene (a whole stream
/// scene is accepted too; its objects are read and not used by a replay);
/// `camera.rate` and `camera.latency` give the replay's frame rate (for
/// names without timestamps) and latency.
/// @throws YamlError as LoadStreamScene, and `<file>: robot: missing`.
StreamScene LoadStreamRobotFile(const std::string& path);

/// Parses the text of such a file; `source_name` stands for the file.
/// @throws YamlError as LoadStreamRobotFile.
StreamScene ParseStreamRobotFile(const std::string& yaml_text,
                                 const std::string& source_name);

/// True if the object exists at time t: appear <= t < disappear.
bool IsPresent(const StreamObject& object, double t);

/// X_WO: the object's pose at time t (s). Velocity motion: position +
/// velocity (t - appear), orientation exp([w] (t - appear)) R0. Waypoints:
/// linear in position, slerp in orientation between neighbours, held
/// before the first and after the last.
Eigen::Isometry3d ObjectPose(const StreamObject& object, double t);

/// The object's linear velocity at time t (W, m/s; zero where it is held).
Eigen::Vector3d ObjectVelocity(const StreamObject& object, double t);

/// The robot's target at time t (W, m).
Eigen::Vector3d RobotTarget(const RobotSpec& robot, double t);

}  // namespace dsavoid
