#include "dsavoid/io/stream_scene.h"

#include <climits>
#include <cmath>
#include <exception>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>

#include "dsavoid/core/rotation.h"
#include "dsavoid/geometry/primitive_mesh.h"
#include "dsavoid/io/ds_yaml.h"
#include "dsavoid/io/mesh_reader.h"
#include "dsavoid/io/yaml_field.h"

namespace dsavoid {
namespace {

// How far from parallel the viewing direction and `up` must be (sine of the
// angle between them).
constexpr double kMinUpSine = 1e-6;

Eigen::Vector3d Vector3(const YamlField& field) { return field.Vector(3); }

// A unit quaternion [w, x, y, z] (within 1e-3 of unit, then normalised).
Eigen::Quaterniond ReadQuaternion(const YamlField& field) {
  const Eigen::VectorXd q = field.Vector(4);
  try {
    RotationFromQuaternion(q[0], q[1], q[2], q[3]);
  } catch (const std::invalid_argument&) {
    field.Fail("quaternion [w, x, y, z] must have norm 1, got norm " +
               FormatNumber(q.norm()));
  }
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
}

// Sets *value from `key` of `parent` if present, as a number >= `min`
// (or > `min` when `strict`).
void OptionalNumber(const YamlField& parent, const char* key, double min,
                    bool strict, double* value) {
  const YamlField f = parent.Child(key);
  if (!f.IsDefined()) return;
  *value = strict ? f.NumberAbove(min) : f.NumberAtLeast(min);
}

void OptionalFraction(const YamlField& parent, const char* key, double* value) {
  const YamlField f = parent.Child(key);
  if (!f.IsDefined()) return;
  const double x = f.Number();
  if (x < 0.0 || x > 1.0) {
    f.Fail("must be between 0 and 1, got " + FormatNumber(x));
  }
  *value = x;
}

CameraNoiseSpec ReadNoise(const YamlField& field) {
  field.ExpectMap({"model", "dropout", "quantisation", "baseline",
                   "flying_pixels", "edge_threshold", "lateral", "stereo_k"});
  CameraNoiseSpec noise;
  const YamlField model = field.Child("model");
  if (model.IsDefined()) {
    const std::string name = model.String();
    bool known = false;
    for (CameraNoiseModel m :
         {CameraNoiseModel::kKinect, CameraNoiseModel::kStereo,
          CameraNoiseModel::kNone}) {
      if (name == CameraNoiseModelName(m)) {
        noise.model = m;
        known = true;
      }
    }
    if (!known) {
      model.Fail("unknown noise model '" + name +
                 "' (expected one of: kinect, stereo, none)");
    }
  }
  OptionalFraction(field, "dropout", &noise.dropout);
  OptionalNumber(field, "quantisation", 0.0, false, &noise.quantisation);
  OptionalNumber(field, "baseline", 0.0, true, &noise.baseline);
  OptionalFraction(field, "flying_pixels", &noise.flying_pixels);
  OptionalNumber(field, "edge_threshold", 0.0, true, &noise.edge_threshold);
  OptionalNumber(field, "lateral", 0.0, false, &noise.lateral);
  OptionalNumber(field, "stereo_k", 0.0, false, &noise.stereo_k);
  return noise;
}

CameraSpec ReadCamera(const YamlField& field) {
  field.ExpectMap({"width", "height", "fx", "fy", "cx", "cy", "rate",
                   "position", "look_at", "up", "range", "latency", "noise"});
  CameraSpec camera;
  const YamlField width = field.Child("width");
  if (width.IsDefined()) camera.width = width.IntegerIn(1, 16384);
  const YamlField height = field.Child("height");
  if (height.IsDefined()) camera.height = height.IntegerIn(1, 16384);
  // Without cx, cy: the image centre of the given size.
  camera.cx = 0.5 * (camera.width - 1);
  camera.cy = 0.5 * (camera.height - 1);
  OptionalNumber(field, "fx", 0.0, true, &camera.fx);
  OptionalNumber(field, "fy", 0.0, true, &camera.fy);
  const YamlField cx = field.Child("cx");
  if (cx.IsDefined()) camera.cx = cx.Number();
  const YamlField cy = field.Child("cy");
  if (cy.IsDefined()) camera.cy = cy.Number();
  OptionalNumber(field, "rate", 0.0, true, &camera.rate);
  const YamlField position = field.Child("position");
  if (position.IsDefined()) camera.position = Vector3(position);
  const YamlField look_at = field.Child("look_at");
  if (look_at.IsDefined()) camera.look_at = Vector3(look_at);
  const YamlField up = field.Child("up");
  if (up.IsDefined()) camera.up = Vector3(up);
  const YamlField range = field.Child("range");
  if (range.IsDefined()) {
    const Eigen::VectorXd r = range.Vector(2);
    if (!(r[0] >= 0.0 && r[0] < r[1])) {
      range.Fail("must be [min, max] with 0 <= min < max, got [" +
                 FormatNumber(r[0]) + ", " + FormatNumber(r[1]) + "]");
    }
    camera.range_min = r[0];
    camera.range_max = r[1];
  }
  OptionalNumber(field, "latency", 0.0, false, &camera.latency);
  const YamlField noise = field.Child("noise");
  if (noise.IsDefined()) camera.noise = ReadNoise(noise);

  // The optical frame: z towards look_at, x = z cross up (image right),
  // y = z cross x (image down).
  const Eigen::Vector3d forward = camera.look_at - camera.position;
  if (forward.norm() == 0.0) {
    (look_at.IsDefined() ? look_at : field)
        .Fail("look_at must differ from position");
  }
  const Eigen::Vector3d z = forward.normalized();
  const Eigen::Vector3d x_raw = z.cross(camera.up);
  if (camera.up.norm() == 0.0 || x_raw.norm() < kMinUpSine * camera.up.norm()) {
    (up.IsDefined() ? up : field)
        .Fail("up must be non-zero and not parallel to look_at - position");
  }
  const Eigen::Vector3d x = x_raw.normalized();
  const Eigen::Vector3d y = z.cross(x);
  camera.X_WC.linear().col(0) = x;
  camera.X_WC.linear().col(1) = y;
  camera.X_WC.linear().col(2) = z;
  camera.X_WC.translation() = camera.position;
  return camera;
}

ObjectMotion ReadMotion(const YamlField& field, bool* position_from_waypoints) {
  ObjectMotion motion;
  if (field.IsScalar()) {
    const std::string name = field.String();
    if (name != "static") {
      field.Fail(
          "must be static, {velocity: [..]} or {waypoints: [..]}, "
          "got '" +
          name + "'");
    }
    return motion;
  }
  field.ExpectMap({"velocity", "angular_velocity", "waypoints"});
  const YamlField velocity = field.Child("velocity");
  const YamlField angular = field.Child("angular_velocity");
  const YamlField waypoints = field.Child("waypoints");
  if (waypoints.IsDefined() && (velocity.IsDefined() || angular.IsDefined())) {
    field.Fail("takes velocity (and angular_velocity) or waypoints, not both");
  }
  if (waypoints.IsDefined()) {
    motion.type = ObjectMotion::Type::kWaypoints;
    const int n = waypoints.SequenceSize();
    if (n == 0) waypoints.Fail("must have at least one waypoint");
    for (int i = 0; i < n; ++i) {
      const YamlField w = waypoints.Element(i);
      w.ExpectMap({"t", "position", "orientation"});
      Waypoint waypoint;
      const YamlField t = w.Required("t");
      waypoint.t = t.Number();
      if (i > 0 && !(waypoint.t > motion.waypoints.back().t)) {
        t.Fail("must be > the previous waypoint's t (" +
               FormatNumber(motion.waypoints.back().t) + "), got " +
               FormatNumber(waypoint.t));
      }
      waypoint.position = Vector3(w.Required("position"));
      const YamlField orientation = w.Child("orientation");
      if (orientation.IsDefined()) {
        waypoint.orientation = ReadQuaternion(orientation);
      }
      motion.waypoints.push_back(std::move(waypoint));
    }
    *position_from_waypoints = true;
    return motion;
  }
  if (!velocity.IsDefined() && !angular.IsDefined()) {
    field.Fail("must be static, {velocity: [..]} or {waypoints: [..]}");
  }
  motion.type = ObjectMotion::Type::kVelocity;
  if (velocity.IsDefined()) motion.velocity = Vector3(velocity);
  if (angular.IsDefined()) motion.angular_velocity = Vector3(angular);
  return motion;
}

// A size check's message `<key> must ...` on the field `key` if the file
// gives it (else on the object: a default conflicts with a given size).
[[noreturn]] void FailSize(const YamlField& object, const char* kind,
                           const std::string& why) {
  const std::string key = why.substr(0, why.find(' '));
  const YamlField field = object.Child(key);
  if (field.IsDefined()) field.Fail(why.substr(key.size() + 1));
  object.Fail(std::string(kind) + ": " + why);
}

// The primitive's mesh from its size keys.
Mesh ReadPrimitive(const YamlField& object, ObjectShapeKind kind) {
  // Keys every object takes.
  const auto expect = [&](std::initializer_list<const char*> size_keys) {
    std::vector<const char*> keys = {"name",     "primitive",   "scale",
                                     "position", "orientation", "motion",
                                     "appear",   "disappear"};
    keys.insert(keys.end(), size_keys.begin(), size_keys.end());
    // ExpectMap takes an initializer list: check the unknown key here.
    for (const auto& entry : object.node()) {
      const std::string key = entry.first.as<std::string>();
      bool known = false;
      for (const char* k : keys) known = known || key == k;
      if (!known) {
        std::string list;
        for (size_t i = 8; i < keys.size(); ++i) {
          list += (i > 8 ? ", " : "") + std::string(keys[i]);
        }
        object.Child(key).Fail(
            "unknown key for primitive " +
            std::string(ObjectShapeKindName(kind)) +
            (list.empty() ? "" : " (its size keys: " + list + ")"));
      }
    }
  };
  const auto number = [&](const char* key, double* value) {
    const YamlField f = object.Child(key);
    if (f.IsDefined()) *value = f.NumberAbove(0.0);
  };
  switch (kind) {
    case ObjectShapeKind::kBox: {
      expect({"size"});
      const YamlField size = object.Required("size");
      const Eigen::VectorXd s = size.Vector(3);
      for (int i = 0; i < 3; ++i) size.Element(i).NumberAbove(0.0);
      return BoxMesh(s);
    }
    case ObjectShapeKind::kCylinder: {
      expect({"radius", "height"});
      return CylinderMesh(object.Required("radius").NumberAbove(0.0),
                          object.Required("height").NumberAbove(0.0));
    }
    case ObjectShapeKind::kSphere: {
      expect({"radius"});
      return SphereMesh(object.Required("radius").NumberAbove(0.0));
    }
    case ObjectShapeKind::kMug: {
      expect({"radius", "height", "wall", "handle", "handle_radius",
              "handle_thickness"});
      MugSize size;
      number("radius", &size.radius);
      number("height", &size.height);
      number("wall", &size.wall);
      const YamlField handle = object.Child("handle");
      if (handle.IsDefined()) size.handle = handle.Boolean();
      number("handle_radius", &size.handle_radius);
      number("handle_thickness", &size.handle_thickness);
      std::string why;
      if (!size.IsValid(&why)) FailSize(object, "mug", why);
      return MugMesh(size);
    }
    case ObjectShapeKind::kLamp: {
      expect({"base_radius", "base_height", "arm_radius", "arm_length",
              "arm_tilt", "shade_top_radius", "shade_bottom_radius",
              "shade_height"});
      LampSize size;
      number("base_radius", &size.base_radius);
      number("base_height", &size.base_height);
      number("arm_radius", &size.arm_radius);
      number("arm_length", &size.arm_length);
      const YamlField tilt = object.Child("arm_tilt");
      if (tilt.IsDefined()) size.arm_tilt = tilt.NumberAtLeast(0.0);
      number("shade_top_radius", &size.shade_top_radius);
      number("shade_bottom_radius", &size.shade_bottom_radius);
      number("shade_height", &size.shade_height);
      std::string why;
      if (!size.IsValid(&why)) FailSize(object, "lamp", why);
      return LampMesh(size);
    }
    case ObjectShapeKind::kMesh:
      break;
  }
  object.Fail("internal: not a primitive");
}

StreamObject ReadObject(const YamlField& field, int index,
                        const std::string& scene_file) {
  if (!field.node().IsMap()) {
    field.Fail(
        "must be a mapping, e.g. {name: box, primitive: box, "
        "size: [0.1, 0.1, 0.1], position: [0, 0, 0.05]}");
  }
  StreamObject object;
  object.name = "object" + std::to_string(index);
  const YamlField name = field.Child("name");
  if (name.IsDefined()) {
    object.name = name.String();
    if (object.name.empty()) name.Fail("must not be empty");
  }
  const YamlField primitive = field.Child("primitive");
  const YamlField mesh = field.Child("mesh");
  if (primitive.IsDefined() == mesh.IsDefined()) {
    field.Fail(
        "needs exactly one of primitive (box, cylinder, sphere, mug, "
        "lamp) or mesh (an OFF/OBJ/PLY file)");
  }
  if (mesh.IsDefined()) {
    field.ExpectMap({"name", "mesh", "scale", "position", "orientation",
                     "motion", "appear", "disappear"});
    object.kind = ObjectShapeKind::kMesh;
    const std::string path = mesh.String();
    if (path.empty()) mesh.Fail("must not be empty");
    object.mesh_path = ResolveRelativeTo(scene_file, path);
    try {
      object.mesh = ReadMesh(object.mesh_path);
    } catch (const InputError& e) {
      mesh.Fail(e.what());
    }
    if (object.mesh.triangles.cols() == 0) {
      mesh.Fail("'" + object.mesh_path + "' has no triangles");
    }
  } else {
    const std::string kind = primitive.String();
    bool known = false;
    for (ObjectShapeKind k : {ObjectShapeKind::kBox, ObjectShapeKind::kCylinder,
                              ObjectShapeKind::kSphere, ObjectShapeKind::kMug,
                              ObjectShapeKind::kLamp}) {
      if (kind == ObjectShapeKindName(k)) {
        object.kind = k;
        known = true;
      }
    }
    if (!known) {
      primitive.Fail("unknown primitive '" + kind +
                     "' (expected one of: box, cylinder, sphere, mug, lamp)");
    }
    // Unique keys first (ExpectMap reports repeated ones).
    field.ExpectMap({"name",
                     "primitive",
                     "scale",
                     "position",
                     "orientation",
                     "motion",
                     "appear",
                     "disappear",
                     "size",
                     "radius",
                     "height",
                     "wall",
                     "handle",
                     "handle_radius",
                     "handle_thickness",
                     "base_radius",
                     "base_height",
                     "arm_radius",
                     "arm_length",
                     "arm_tilt",
                     "shade_top_radius",
                     "shade_bottom_radius",
                     "shade_height"});
    object.mesh = ReadPrimitive(field, object.kind);
  }
  const YamlField scale = field.Child("scale");
  if (scale.IsDefined()) {
    object.scale = scale.ScalarOrVector(3);
    if (!(object.scale.array() > 0.0).all()) {
      scale.Fail("must be > 0 (a number or 3 numbers)");
    }
    object.mesh.vertices = object.scale.asDiagonal() * object.mesh.vertices;
  }
  const YamlField position = field.Child("position");
  if (position.IsDefined()) object.position = Vector3(position);
  const YamlField orientation = field.Child("orientation");
  if (orientation.IsDefined()) object.orientation = ReadQuaternion(orientation);
  const YamlField motion = field.Child("motion");
  if (motion.IsDefined()) {
    bool from_waypoints = false;
    object.motion = ReadMotion(motion, &from_waypoints);
    if (from_waypoints && !position.IsDefined()) {
      object.position = object.motion.waypoints.front().position;
    }
  }
  const YamlField appear = field.Child("appear");
  if (appear.IsDefined()) object.appear = appear.Number();
  const YamlField disappear = field.Child("disappear");
  if (disappear.IsDefined()) {
    object.disappear = disappear.Number();
    if (!(object.disappear > object.appear)) {
      disappear.Fail("must be > appear (" + FormatNumber(object.appear) +
                     "), got " + FormatNumber(object.disappear));
    }
  }
  return object;
}

RobotSpec ReadRobot(const YamlField& field) {
  field.ExpectMap(
      {"start", "target", "target_waypoints", "ds", "rate", "max_speed"});
  RobotSpec robot;
  robot.start = Vector3(field.Required("start"));
  const YamlField target = field.Child("target");
  const YamlField waypoints = field.Child("target_waypoints");
  if (target.IsDefined() && waypoints.IsDefined()) {
    field.Fail("takes target or target_waypoints, not both");
  }
  robot.ds = ReadDsSpec(field.Required("ds"), 3);
  if (waypoints.IsDefined()) {
    const int n = waypoints.SequenceSize();
    if (n == 0) waypoints.Fail("must have at least one waypoint");
    for (int i = 0; i < n; ++i) {
      const YamlField w = waypoints.Element(i);
      w.ExpectMap({"t", "position"});
      TargetWaypoint waypoint;
      const YamlField t = w.Required("t");
      waypoint.t = t.Number();
      if (i > 0 && !(waypoint.t > robot.target_waypoints.back().t)) {
        t.Fail("must be > the previous waypoint's t (" +
               FormatNumber(robot.target_waypoints.back().t) + "), got " +
               FormatNumber(waypoint.t));
      }
      waypoint.position = Vector3(w.Required("position"));
      robot.target_waypoints.push_back(waypoint);
    }
    robot.target = robot.target_waypoints.front().position;
  } else if (target.IsDefined()) {
    robot.target = Vector3(target);
  } else if (robot.ds.target_given) {
    robot.target = robot.ds.target;
  } else {
    target.Fail(
        "required key is missing (or give target_waypoints, or "
        "ds.target)");
  }
  if (robot.ds.target_given && (target.IsDefined() || waypoints.IsDefined()) &&
      (robot.ds.target - robot.target).norm() != 0.0) {
    field.Child("ds").Child("target").Fail(
        "differs from the robot's target; give the target once");
  }
  robot.ds.target = robot.target;
  robot.ds.target_given = true;
  OptionalNumber(field, "rate", 0.0, true, &robot.rate);
  OptionalNumber(field, "max_speed", 0.0, true, &robot.max_speed);
  return robot;
}

}  // namespace

const char* CameraNoiseModelName(CameraNoiseModel model) {
  switch (model) {
    case CameraNoiseModel::kKinect:
      return "kinect";
    case CameraNoiseModel::kStereo:
      return "stereo";
    case CameraNoiseModel::kNone:
      return "none";
  }
  return "unknown";
}

const char* ObjectShapeKindName(ObjectShapeKind kind) {
  switch (kind) {
    case ObjectShapeKind::kBox:
      return "box";
    case ObjectShapeKind::kCylinder:
      return "cylinder";
    case ObjectShapeKind::kSphere:
      return "sphere";
    case ObjectShapeKind::kMug:
      return "mug";
    case ObjectShapeKind::kLamp:
      return "lamp";
    case ObjectShapeKind::kMesh:
      return "mesh";
  }
  return "unknown";
}

namespace {

StreamScene ParseScene(const std::string& yaml_text,
                       const std::string& source_name, bool robot_file) {
  const YamlField root(ParseYamlDocument(yaml_text, source_name), source_name,
                       "");
  root.ExpectMap({"version", "description", "camera", "objects", "robot",
                  "duration", "seed"});
  StreamScene scene;
  scene.source_path = source_name;
  const YamlField version = root.Child("version");
  if (version.IsDefined() && version.Integer() != 1) {
    version.Fail("only version 1 is supported, got " + version.String());
  }
  const YamlField description = root.Child("description");
  if (description.IsDefined()) scene.description = description.String();
  const YamlField camera = root.Child("camera");
  if (camera.IsDefined()) {
    scene.camera = ReadCamera(camera);
  } else {
    // The defaults, with their pose.
    scene.camera = ReadCamera(
        YamlField(YAML::Node(YAML::NodeType::Map), source_name, "camera"));
  }
  const YamlField objects =
      robot_file ? root.Child("objects") : root.Required("objects");
  const int n = objects.IsDefined() ? objects.SequenceSize() : 0;
  std::set<std::string> names;
  for (int i = 0; i < n; ++i) {
    const YamlField field = objects.Element(i);
    StreamObject object = ReadObject(field, i, source_name);
    if (!names.insert(object.name).second) {
      (field.Child("name").IsDefined() ? field.Child("name") : field)
          .Fail("duplicate object name '" + object.name + "'");
    }
    scene.objects.push_back(std::move(object));
  }
  const YamlField robot = root.Child("robot");
  if (robot_file) {
    scene.robot = ReadRobot(root.Required("robot"));
  } else if (robot.IsDefined()) {
    scene.robot = ReadRobot(robot);
  }
  OptionalNumber(root, "duration", 0.0, true, &scene.duration);
  const YamlField seed = root.Child("seed");
  if (seed.IsDefined()) {
    scene.seed = static_cast<std::uint64_t>(seed.IntegerIn(0, INT_MAX));
  }
  return scene;
}

}  // namespace

StreamScene ParseStreamScene(const std::string& yaml_text,
                             const std::string& source_name) {
  return ParseScene(yaml_text, source_name, false);
}

StreamScene LoadStreamScene(const std::string& path) {
  return ParseStreamScene(ReadYamlFile(path), path);
}

StreamScene ParseStreamRobotFile(const std::string& yaml_text,
                                 const std::string& source_name) {
  return ParseScene(yaml_text, source_name, true);
}

StreamScene LoadStreamRobotFile(const std::string& path) {
  return ParseStreamRobotFile(ReadYamlFile(path), path);
}

bool IsPresent(const StreamObject& object, double t) {
  return t >= object.appear && t < object.disappear;
}

Eigen::Isometry3d ObjectPose(const StreamObject& object, double t) {
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  const ObjectMotion& motion = object.motion;
  switch (motion.type) {
    case ObjectMotion::Type::kStatic:
      X_WO.linear() = object.orientation.toRotationMatrix();
      X_WO.translation() = object.position;
      break;
    case ObjectMotion::Type::kVelocity: {
      const double dt = t - object.appear;
      const Eigen::Vector3d rotation = motion.angular_velocity * dt;
      const double angle = rotation.norm();
      const Eigen::Matrix3d R_spin =
          angle > 0.0
              ? Eigen::AngleAxisd(angle, rotation / angle).toRotationMatrix()
              : Eigen::Matrix3d::Identity();
      X_WO.linear() = R_spin * object.orientation.toRotationMatrix();
      X_WO.translation() = object.position + motion.velocity * dt;
      break;
    }
    case ObjectMotion::Type::kWaypoints: {
      const std::vector<Waypoint>& w = motion.waypoints;
      const auto orientation = [&](const Waypoint& p) {
        return p.orientation.value_or(object.orientation);
      };
      size_t k = 0;
      while (k + 1 < w.size() && w[k + 1].t <= t) ++k;
      if (t <= w.front().t || k + 1 == w.size()) {
        const Waypoint& held = t <= w.front().t ? w.front() : w.back();
        X_WO.linear() = orientation(held).toRotationMatrix();
        X_WO.translation() = held.position;
        break;
      }
      const double s = (t - w[k].t) / (w[k + 1].t - w[k].t);
      X_WO.linear() =
          orientation(w[k]).slerp(s, orientation(w[k + 1])).toRotationMatrix();
      X_WO.translation() = (1.0 - s) * w[k].position + s * w[k + 1].position;
      break;
    }
  }
  return X_WO;
}

Eigen::Vector3d ObjectVelocity(const StreamObject& object, double t) {
  const ObjectMotion& motion = object.motion;
  switch (motion.type) {
    case ObjectMotion::Type::kStatic:
      return Eigen::Vector3d::Zero();
    case ObjectMotion::Type::kVelocity:
      return motion.velocity;
    case ObjectMotion::Type::kWaypoints: {
      const std::vector<Waypoint>& w = motion.waypoints;
      if (t < w.front().t || t >= w.back().t) return Eigen::Vector3d::Zero();
      size_t k = 0;
      while (k + 1 < w.size() && w[k + 1].t <= t) ++k;
      return (w[k + 1].position - w[k].position) / (w[k + 1].t - w[k].t);
    }
  }
  return Eigen::Vector3d::Zero();
}

Eigen::Vector3d RobotTarget(const RobotSpec& robot, double t) {
  const std::vector<TargetWaypoint>& w = robot.target_waypoints;
  if (w.empty()) return robot.target;
  if (t <= w.front().t) return w.front().position;
  if (t >= w.back().t) return w.back().position;
  size_t k = 0;
  while (k + 1 < w.size() && w[k + 1].t <= t) ++k;
  const double s = (t - w[k].t) / (w[k + 1].t - w[k].t);
  return (1.0 - s) * w[k].position + s * w[k + 1].position;
}

}  // namespace dsavoid
