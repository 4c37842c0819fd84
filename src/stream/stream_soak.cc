#include "dsavoid/stream/stream_soak.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <initializer_list>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <Eigen/Geometry>

#include "dsavoid/io/shortest_double.h"

namespace dsavoid {
namespace {

// The camera: 80 x 60 pixels with the field of view of a 640 x 480 Kinect
// (fx = 525 / 8), 30 Hz.
constexpr int kWidth = 80;
constexpr int kHeight = 60;
constexpr double kFocal = 65.625;
constexpr double kRate = 30.0;
// Fairness (stream_soak.h): clearance of the bounding spheres from the
// start and target, from each other, and of an appearing object from the
// segment start-target, m; the largest object speed, m/s.
constexpr double kEndClearance = 0.05;
constexpr double kObjectGap = 0.01;
constexpr double kAppearClearance = 0.15;
constexpr double kMaxSpeed = 0.15;
constexpr int kMaxDraws = 50;

double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}
bool Coin(std::mt19937_64& rng, double p) {
  return std::bernoulli_distribution(p)(rng);
}
int Integer(std::mt19937_64& rng, int lo, int hi) {
  return std::uniform_int_distribution<int>(lo, hi)(rng);
}
// Values are drawn at 0.1 mm (or 1e-4 of their unit) so that the scene
// file is short and reads back exactly.
double Round4(double x) { return std::round(x * 1e4) / 1e4; }
double Draw(std::mt19937_64& rng, double lo, double hi) {
  return Round4(Uniform(rng, lo, hi));
}

std::string Num(double x) {
  char buf[kShortestDoubleRoom];
  return std::string(buf, WriteShortestDouble(buf, x));
}
std::string Vec3(const Eigen::Vector3d& v) {
  return "[" + Num(v.x()) + ", " + Num(v.y()) + ", " + Num(v.z()) + "]";
}

enum class Motion { kStatic, kVelocity, kWaypoints, kAppear };

struct ObjectDraw {
  ObjectShapeKind kind = ObjectShapeKind::kBox;
  std::string shape;    // the primitive's keys
  double radius = 0.0;  // bounding sphere, m
  // The bounding sphere's centre above the object's origin (z of O; the
  // objects that are rotated off the vertical have it at the origin).
  double center_z = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Motion motion = Motion::kStatic;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  double spin = 0.0;  // angular velocity about z, rad/s
  std::vector<std::pair<double, Eigen::Vector3d>> waypoints;
  double appear = 0.0;
  double disappear = std::numeric_limits<double>::infinity();

  bool Present(double t) const { return appear <= t && t < disappear; }
  // The bounding sphere's centre at t (W).
  Eigen::Vector3d Center(double t) const {
    Eigen::Vector3d p = position;
    if (motion == Motion::kVelocity) {
      p = position + velocity * (t - appear);
    } else if (motion == Motion::kWaypoints) {
      p = waypoints.back().second;
      if (t <= waypoints.front().first) p = waypoints.front().second;
      for (std::size_t i = 0; i + 1 < waypoints.size(); ++i) {
        const auto& [t0, p0] = waypoints[i];
        const auto& [t1, p1] = waypoints[i + 1];
        if (t >= t0 && t < t1) p = p0 + (t - t0) / (t1 - t0) * (p1 - p0);
      }
    }
    return p + Eigen::Vector3d(0.0, 0.0, center_z);
  }
};

struct SceneDraw {
  std::string yaml;
  std::string what;
  std::vector<ObjectDraw> objects;
  std::vector<InjectedFault> faults;
  int redrawn = 0;
  int dropped = 0;
};

double SegmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                       const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double s = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (a + s * ab)).norm();
}

// The fairness rules of stream_soak.h for `o` against the robot and the
// objects already placed, at every 50 ms of the run.
bool Fair(const ObjectDraw& o, const std::vector<ObjectDraw>& placed,
          const Eigen::Vector3d& start, const Eigen::Vector3d& target,
          double duration) {
  if (o.appear > 0.0 && SegmentDistance(o.Center(o.appear), start, target) <
                            o.radius + kAppearClearance) {
    return false;
  }
  const int n = static_cast<int>(std::ceil(duration / 0.05));
  for (int i = 0; i <= n; ++i) {
    const double t = std::min(duration, i * 0.05);
    // The instants of appearing count too.
    for (const double s : {t, o.appear}) {
      if (!o.Present(s)) continue;
      const Eigen::Vector3d c = o.Center(s);
      if ((c - start).norm() < o.radius + kEndClearance ||
          (c - target).norm() < o.radius + kEndClearance) {
        return false;
      }
      for (const ObjectDraw& q : placed) {
        if (q.Present(s) &&
            (c - q.Center(s)).norm() < o.radius + q.radius + kObjectGap) {
          return false;
        }
      }
    }
  }
  return true;
}

ObjectDraw DrawObject(std::mt19937_64& rng, const Eigen::Vector2d& half,
                      double duration) {
  ObjectDraw o;
  o.kind = static_cast<ObjectShapeKind>(Integer(rng, 0, 4));
  // Resting on the table: the origin's height; may float: box, cylinder,
  // sphere (a ball in the air, a box held up).
  double rest_z = 0.0;
  bool may_float = true;
  bool upright = true;
  switch (o.kind) {
    case ObjectShapeKind::kBox: {
      const Eigen::Vector3d s(Draw(rng, 0.03, 0.2), Draw(rng, 0.03, 0.2),
                              Draw(rng, 0.03, 0.2));
      o.shape = "primitive: box, size: " + Vec3(s);
      o.radius = 0.5 * s.norm();
      rest_z = 0.5 * s.z();
      break;
    }
    case ObjectShapeKind::kCylinder: {
      const double r = Draw(rng, 0.02, 0.08), h = Draw(rng, 0.05, 0.25);
      o.shape =
          "primitive: cylinder, radius: " + Num(r) + ", height: " + Num(h);
      o.radius = std::hypot(r, 0.5 * h);
      rest_z = 0.5 * h;
      break;
    }
    case ObjectShapeKind::kSphere: {
      const double r = Draw(rng, 0.03, 0.08);
      o.shape = "primitive: sphere, radius: " + Num(r);
      o.radius = r;
      rest_z = r;
      break;
    }
    case ObjectShapeKind::kMug: {
      const double r = Draw(rng, 0.03, 0.05), h = Draw(rng, 0.08, 0.12);
      const bool handle = Coin(rng, 0.7);
      o.shape = "primitive: mug, radius: " + Num(r) + ", height: " + Num(h) +
                ", handle: " + (handle ? "true" : "false");
      // The handle (radius 0.03, thickness 0.008) reaches r + 0.038 on +x.
      o.radius = std::hypot(r + (handle ? 0.04 : 0.0), 0.5 * h);
      o.center_z = 0.5 * h;
      may_float = false;
      break;
    }
    case ObjectShapeKind::kLamp:
    default: {
      const double s = Draw(rng, 0.6, 1.0);
      o.shape = "primitive: lamp, scale: " + Num(s);
      // Default lamp: 0.52 m high, reaching 0.2 m sideways from its axis.
      o.radius = 0.35 * s;
      o.center_z = 0.26 * s;
      may_float = false;
      break;
    }
  }
  const bool floating = may_float && Coin(rng, 0.3);
  if (floating) {
    // Any orientation; the bounding sphere is about the origin.
    std::normal_distribution<double> gauss(0.0, 1.0);
    Eigen::Vector4d q(gauss(rng), gauss(rng), gauss(rng), gauss(rng));
    q.normalize();
    for (int i = 0; i < 4; ++i) q[i] = Round4(q[i]);
    q.normalize();
    o.orientation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
    upright = false;
    o.center_z = 0.0;
  } else {
    const double yaw = Draw(rng, -M_PI, M_PI);
    o.orientation =
        Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  }
  const double z =
      floating ? Round4(o.radius + Uniform(rng, 0.01, 0.2)) : Round4(rest_z);
  o.position = Eigen::Vector3d(Draw(rng, -0.85, 0.85) * half.x(),
                               Draw(rng, -0.85, 0.85) * half.y(), z);
  o.position.x() = Round4(o.position.x());
  o.position.y() = Round4(o.position.y());
  const double pick = Uniform(rng, 0.0, 1.0);
  o.motion = pick < 0.4   ? Motion::kStatic
             : pick < 0.6 ? Motion::kVelocity
             : pick < 0.8 ? Motion::kWaypoints
                          : Motion::kAppear;
  if (o.motion == Motion::kVelocity) {
    const double heading = Uniform(rng, -M_PI, M_PI);
    const double speed = Uniform(rng, 0.03, kMaxSpeed);
    o.velocity = Eigen::Vector3d(Round4(speed * std::cos(heading)),
                                 Round4(speed * std::sin(heading)), 0.0);
    if (upright && Coin(rng, 0.5)) o.spin = Draw(rng, -1.0, 1.0);
  } else if (o.motion == Motion::kWaypoints) {
    const int n = Integer(rng, 2, 3);
    double t = 0.0;
    Eigen::Vector3d p = o.position;
    o.waypoints.emplace_back(0.0, p);
    for (int i = 1; i < n; ++i) {
      const double dt = Draw(rng, 0.3, duration / (n - 1));
      const double heading = Uniform(rng, -M_PI, M_PI);
      const double step = Uniform(rng, 0.0, kMaxSpeed * dt);
      t = Round4(t + dt);
      p = Eigen::Vector3d(Round4(p.x() + step * std::cos(heading)),
                          Round4(p.y() + step * std::sin(heading)), p.z());
      o.waypoints.emplace_back(t, p);
    }
  } else if (o.motion == Motion::kAppear) {
    o.appear = Draw(rng, 0.2, 0.6 * duration);
    if (Coin(rng, 0.5)) o.disappear = Round4(o.appear + Draw(rng, 0.3, 1.0));
  }
  return o;
}

std::string ObjectYaml(const ObjectDraw& o, int i) {
  std::ostringstream y;
  const Eigen::Quaterniond& q = o.orientation;
  y << "  - {name: " << ObjectShapeKindName(o.kind) << i << ", " << o.shape
    << ",\n     position: " << Vec3(o.position) << ", orientation: ["
    << Num(q.w()) << ", " << Num(q.x()) << ", " << Num(q.y()) << ", "
    << Num(q.z()) << "]";
  if (o.motion == Motion::kVelocity) {
    y << ",\n     motion: {velocity: " << Vec3(o.velocity);
    if (o.spin != 0.0) {
      y << ", angular_velocity: " << Vec3(Eigen::Vector3d(0, 0, o.spin));
    }
    y << "}";
  } else if (o.motion == Motion::kWaypoints) {
    y << ",\n     motion: {waypoints: [";
    for (std::size_t j = 0; j < o.waypoints.size(); ++j) {
      y << (j ? ", " : "") << "{t: " << Num(o.waypoints[j].first)
        << ", position: " << Vec3(o.waypoints[j].second) << "}";
    }
    y << "]}";
  } else if (o.motion == Motion::kAppear) {
    y << ", appear: " << Num(o.appear);
    if (std::isfinite(o.disappear)) y << ", disappear: " << Num(o.disappear);
  }
  y << "}\n";
  return y.str();
}

const char* MotionName(Motion m) {
  switch (m) {
    case Motion::kVelocity:
      return "velocity";
    case Motion::kWaypoints:
      return "waypoints";
    case Motion::kAppear:
      return "appear";
    case Motion::kStatic:
    default:
      return "static";
  }
}

SceneDraw DrawScene(std::int64_t k, const StreamSoakOptions& options) {
  const auto u = static_cast<std::uint64_t>(k);
  std::seed_seq seq{static_cast<std::uint32_t>(options.seed),
                    static_cast<std::uint32_t>(options.seed >> 32),
                    static_cast<std::uint32_t>(u),
                    static_cast<std::uint32_t>(u >> 32), 0x57eau};
  std::mt19937_64 rng(seq);
  SceneDraw scene;
  const double duration = options.duration;
  // The table, top at z = 0.
  const Eigen::Vector2d half(Draw(rng, 0.45, 0.7), Draw(rng, 0.35, 0.55));
  // The camera on the -y side, looking down at the table.
  const Eigen::Vector3d look_at(Draw(rng, -0.1, 0.1), Draw(rng, -0.1, 0.1),
                                0.1);
  const double distance = Uniform(rng, 0.9, 1.4);
  const double elevation = Uniform(rng, 0.45, 1.0);
  const double azimuth = -M_PI / 2 + Uniform(rng, -0.6, 0.6);
  Eigen::Vector3d camera =
      look_at +
      distance * Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth),
                                 std::cos(elevation) * std::sin(azimuth),
                                 std::sin(elevation));
  for (int i = 0; i < 3; ++i) camera[i] = Round4(camera[i]);
  const double latency = Draw(rng, 0.0, 0.05);
  const double dropout = Draw(rng, 0.0, 0.03);
  const double flying = Coin(rng, 0.5) ? Draw(rng, 0.0, 0.3) : 0.0;
  // The robot: start and target above the table, at least 0.3 m apart,
  // above the table's inflated slab (about 0.1 m thick in these views).
  Eigen::Vector3d start, target;
  do {
    for (Eigen::Vector3d* p : {&start, &target}) {
      *p = Eigen::Vector3d(Draw(rng, -0.8, 0.8) * half.x(),
                           Draw(rng, -0.8, 0.8) * half.y(),
                           Draw(rng, 0.14, 0.35));
      for (int i = 0; i < 3; ++i) (*p)[i] = Round4((*p)[i]);
    }
  } while ((target - start).norm() < 0.3);
  // The objects, each drawn again (at most kMaxDraws times) until fair.
  const int wanted = Integer(rng, 1, 6);
  for (int i = 0; i < wanted; ++i) {
    bool placed = false;
    for (int draw = 0; draw < kMaxDraws && !placed; ++draw) {
      ObjectDraw o = DrawObject(rng, half, duration);
      if (Fair(o, scene.objects, start, target, duration)) {
        scene.objects.push_back(std::move(o));
        placed = true;
      } else {
        ++scene.redrawn;
      }
    }
    if (!placed) ++scene.dropped;
  }
  // Injected faults: 0-2 frames, from frame 3 on.
  const int frames = static_cast<int>(std::floor(duration * kRate));
  const int n_faults = frames > 4 ? Integer(rng, 0, 2) : 0;
  for (int i = 0; i < n_faults; ++i) {
    InjectedFault f;
    f.frame = Integer(rng, 3, frames - 1);
    f.fault = static_cast<FrameFault>(Integer(rng, 0, 3));
    if (f.fault == FrameFault::kDelay) f.delay = Draw(rng, 0.02, 0.1);
    bool duplicate = false;
    for (const InjectedFault& g : scene.faults) duplicate |= g.frame == f.frame;
    if (!duplicate) scene.faults.push_back(f);
  }
  std::ostringstream what;
  what << "scene " << k << ": " << scene.objects.size() << " objects (";
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    what << (i ? ", " : "") << ObjectShapeKindName(scene.objects[i].kind) << " "
         << MotionName(scene.objects[i].motion);
  }
  what << "), faults [";
  for (std::size_t i = 0; i < scene.faults.size(); ++i) {
    what << (i ? ", " : "") << ToString(scene.faults[i].fault) << "@"
         << scene.faults[i].frame;
  }
  what << "]";
  scene.what = what.str();

  std::ostringstream y;
  y << "# dsavoid soak --stream, seed " << options.seed << ", scene " << k
    << ", duration " << Num(duration) << " s.\n# Injected faults (not part "
    << "of a scene file):";
  for (const InjectedFault& f : scene.faults) {
    y << " " << ToString(f.fault) << " at frame " << f.frame;
    if (f.fault == FrameFault::kDelay) y << " (" << Num(f.delay) << " s)";
    y << ";";
  }
  if (scene.faults.empty()) y << " none";
  y << "\ndescription: \"" << scene.what << "\"\n"
    << "camera: {width: " << kWidth << ", height: " << kHeight
    << ", fx: " << Num(kFocal) << ", fy: " << Num(kFocal)
    << ", cx: " << Num(0.5 * (kWidth - 1))
    << ", cy: " << Num(0.5 * (kHeight - 1)) << ", rate: " << Num(kRate)
    << ",\n         position: " << Vec3(camera)
    << ", look_at: " << Vec3(look_at)
    << ", up: [0, 0, 1], range: [0.3, 4.0], latency: " << Num(latency)
    << ",\n         noise: {model: kinect, dropout: " << Num(dropout)
    << ", flying_pixels: " << Num(flying) << "}}\n"
    << "objects:\n"
    << "  - {name: table, primitive: box, size: "
    << Vec3(Eigen::Vector3d(2 * half.x(), 2 * half.y(), 0.04))
    << ", position: [0, 0, -0.02]}\n";
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    y << ObjectYaml(scene.objects[i], static_cast<int>(i));
  }
  y << "robot: {start: " << Vec3(start) << ", target: " << Vec3(target)
    << ",\n        ds: {type: linear, gain: [4, 4, 4]}, rate: 500, "
       "max_speed: 0.5}\n"
    << "duration: " << Num(duration) << "\nseed: " << (k + 1) << "\n";
  scene.yaml = y.str();
  return scene;
}

void Fail(StreamSoakCounts* counts, std::int64_t k, const char* kind,
          std::string detail) {
  ++counts->failure_count;
  if (static_cast<int>(counts->failures.size()) <
      StreamSoakCounts::kMaxFailures) {
    counts->failures.push_back({k, kind, std::move(detail)});
  }
}

void Check(const StreamSoakOptions& options) {
  const std::string problem = options.Validate();
  if (!problem.empty()) throw std::invalid_argument(problem);
}

}  // namespace

std::string StreamSoakOptions::Validate() const {
  std::ostringstream out;
  if (scenes < 0) {
    out << "StreamSoakOptions: scenes: must be >= 0, got " << scenes;
  } else if (!(duration > 0.0 && duration <= 60.0)) {
    out << "StreamSoakOptions: duration: must be in (0, 60] s, got "
        << duration;
  } else if (shard_count < 1 || shard_index < 0 || shard_index >= shard_count) {
    out << "StreamSoakOptions: shard: expected 0 <= index < count, got "
        << shard_index << "/" << shard_count;
  } else if (max_threads < 0) {
    out << "StreamSoakOptions: max_threads: must be >= 0, got " << max_threads;
  }
  return out.str();
}

void StreamSoakCounts::Add(const StreamSoakCounts& o) {
  using Term = std::pair<std::int64_t*, std::int64_t>;
  for (const auto& [to, from] : std::initializer_list<Term>{
           {&scenes, o.scenes},
           {&objects, o.objects},
           {&boxes, o.boxes},
           {&cylinders, o.cylinders},
           {&spheres, o.spheres},
           {&mugs, o.mugs},
           {&lamps, o.lamps},
           {&static_objects, o.static_objects},
           {&velocity_objects, o.velocity_objects},
           {&waypoint_objects, o.waypoint_objects},
           {&appearing_objects, o.appearing_objects},
           {&disappearing_objects, o.disappearing_objects},
           {&redrawn_objects, o.redrawn_objects},
           {&dropped_objects, o.dropped_objects},
           {&frames, o.frames},
           {&control_steps, o.control_steps},
           {&penetrations, o.penetrations},
           {&penetrating_scenes, o.penetrating_scenes},
           {&reached, o.reached},
           {&target_unreachable, o.target_unreachable},
           {&not_reached, o.not_reached},
           {&scenes_waited, o.scenes_waited},
           {&injected_drop, o.injected_drop},
           {&injected_blank, o.injected_blank},
           {&injected_nan, o.injected_nan},
           {&injected_delay, o.injected_delay},
           {&dropped_frames, o.dropped_frames},
           {&late_frames, o.late_frames},
           {&empty_frames, o.empty_frames},
           {&corrupt_frames, o.corrupt_frames},
           {&invalid_pixels, o.invalid_pixels},
           {&perception_failures, o.perception_failures},
           {&inside_margin, o.inside_margin},
           {&inside_steps, o.inside_steps},
           {&waiting_steps, o.waiting_steps},
           {&unguarded_steps, o.unguarded_steps},
           {&target_unreachable_steps, o.target_unreachable_steps},
           {&quasi_static_violations, o.quasi_static_violations},
           {&quasi_static_raw_violations, o.quasi_static_raw_violations},
           {&escapes, o.escapes},
           {&fits, o.fits},
           {&non_finite, o.non_finite},
           {&exceptions, o.exceptions},
           {&failure_count, o.failure_count},
       }) {
    *to += from;
  }
  min_clearance_m = std::min(min_clearance_m, o.min_clearance_m);
  cpu_seconds += o.cpu_seconds;
  max_scene_cpu_seconds =
      std::max(max_scene_cpu_seconds, o.max_scene_cpu_seconds);
  failures.insert(failures.end(), o.failures.begin(), o.failures.end());
  std::sort(failures.begin(), failures.end(),
            [](const StreamSoakFailure& a, const StreamSoakFailure& b) {
              return a.scene < b.scene;
            });
  if (static_cast<int>(failures.size()) > kMaxFailures) {
    failures.resize(kMaxFailures);
  }
}

std::string StreamSoakSceneYaml(std::int64_t k,
                                const StreamSoakOptions& options,
                                std::vector<InjectedFault>* faults) {
  Check(options);
  if (k < 0) {
    throw std::invalid_argument(
        "StreamSoakSceneYaml: scene must be >= 0, got " + std::to_string(k));
  }
  SceneDraw draw = DrawScene(k, options);
  if (faults) *faults = draw.faults;
  return draw.yaml;
}

StreamSoakCounts RunStreamSoakScene(std::int64_t k,
                                    const StreamSoakOptions& options) {
  Check(options);
  if (k < 0) {
    throw std::invalid_argument("RunStreamSoakScene: scene must be >= 0, got " +
                                std::to_string(k));
  }
  StreamSoakCounts counts;
  ++counts.scenes;
  SceneDraw draw;
  StreamScene scene;
  try {
    draw = DrawScene(k, options);
    scene = ParseStreamScene(draw.yaml,
                             "stream_soak_" + std::to_string(k) + ".yaml");
  } catch (const std::exception& e) {
    ++counts.exceptions;
    Fail(&counts, k, "exception", std::string("making the scene: ") + e.what());
    return counts;
  }
  counts.redrawn_objects += draw.redrawn;
  counts.dropped_objects += draw.dropped;
  for (const ObjectDraw& o : draw.objects) {
    ++counts.objects;
    switch (o.kind) {
      case ObjectShapeKind::kBox:
        ++counts.boxes;
        break;
      case ObjectShapeKind::kCylinder:
        ++counts.cylinders;
        break;
      case ObjectShapeKind::kSphere:
        ++counts.spheres;
        break;
      case ObjectShapeKind::kMug:
        ++counts.mugs;
        break;
      default:
        ++counts.lamps;
        break;
    }
    switch (o.motion) {
      case Motion::kVelocity:
        ++counts.velocity_objects;
        break;
      case Motion::kWaypoints:
        ++counts.waypoint_objects;
        break;
      case Motion::kAppear:
        ++counts.appearing_objects;
        if (std::isfinite(o.disappear)) ++counts.disappearing_objects;
        break;
      default:
        ++counts.static_objects;
        break;
    }
  }
  for (const InjectedFault& f : draw.faults) {
    switch (f.fault) {
      case FrameFault::kDrop:
        ++counts.injected_drop;
        break;
      case FrameFault::kBlank:
        ++counts.injected_blank;
        break;
      case FrameFault::kNan:
        ++counts.injected_nan;
        break;
      default:
        ++counts.injected_delay;
        break;
    }
  }
  StreamOptions stream_options;
  stream_options.faults = draw.faults;
  stream_options.render_threads = 1;
  stream_options.keep_snapshots = false;
  StreamResult r;
  try {
    r = RunStream(scene, stream_options);
  } catch (const std::exception& e) {
    ++counts.exceptions;
    Fail(&counts, k, "exception", draw.what + ": " + e.what());
    return counts;
  }
  counts.frames += r.frames;
  counts.control_steps += r.control_steps;
  counts.penetrations += r.penetrations;
  counts.min_clearance_m = r.min_clearance_m;
  if (r.reached) {
    ++counts.reached;
  } else if (r.target_unreachable) {
    ++counts.target_unreachable;
  } else {
    ++counts.not_reached;
  }
  const StreamFaults& f = r.faults;
  if (f.waiting_steps > 0) ++counts.scenes_waited;
  counts.dropped_frames += f.dropped_frames;
  counts.late_frames += f.late_frames;
  counts.empty_frames += f.empty_frames;
  counts.corrupt_frames += f.corrupt_frames;
  counts.invalid_pixels += f.invalid_pixels;
  counts.perception_failures += f.perception_failures;
  counts.inside_margin += f.inside_margin;
  counts.inside_steps += f.inside_steps;
  counts.waiting_steps += f.waiting_steps;
  counts.unguarded_steps += f.unguarded_steps;
  counts.target_unreachable_steps += r.target_unreachable_steps;
  counts.quasi_static_violations += r.quasi_static_violations;
  counts.quasi_static_raw_violations += r.quasi_static_raw_violations;
  counts.escapes += r.escapes;
  counts.fits += r.fits;
  counts.cpu_seconds = r.perception_cpu_s + r.control_cpu_s;
  counts.max_scene_cpu_seconds = counts.cpu_seconds;

  bool finite =
      std::isfinite(r.min_clearance_m) && std::isfinite(r.final_distance);
  const TrajectorySample* first_inside = nullptr;
  for (const TrajectorySample& s : r.trajectory) {
    finite = finite && s.x.allFinite() && s.xdot.allFinite() &&
             s.target.allFinite() && !std::isnan(s.clearance);
    if (!first_inside && s.clearance < 0.0) first_inside = &s;
  }
  if (!finite) {
    ++counts.non_finite;
    Fail(&counts, k, "non_finite", draw.what);
  }
  if (r.penetrations > 0) {
    ++counts.penetrating_scenes;
    std::ostringstream detail;
    detail << draw.what << ": " << r.penetrations
           << " control steps inside, min clearance " << r.min_clearance_m
           << " m";
    if (first_inside) {
      const int j = first_inside->nearest_object;
      detail << ", first at t = " << first_inside->t << " s in "
             << (j >= 0 && j < static_cast<int>(r.object_names.size())
                     ? r.object_names[j]
                     : std::string("?"));
    }
    Fail(&counts, k, "penetration", detail.str());
  }
  return counts;
}

StreamSoakCounts RunStreamSoak(const StreamSoakOptions& options) {
  Check(options);
  const std::int64_t first = options.shard_index;
  const std::int64_t stride = options.shard_count;
  const std::int64_t mine = first < options.scenes
                                ? (options.scenes - first + stride - 1) / stride
                                : 0;
  tbb::enumerable_thread_specific<StreamSoakCounts> partial;
  auto body = [&] {
    tbb::parallel_for(std::int64_t{0}, mine, [&](std::int64_t i) {
      partial.local().Add(RunStreamSoakScene(first + i * stride, options));
    });
  };
  if (options.max_threads > 0) {
    tbb::task_arena arena(options.max_threads);
    arena.execute(body);
  } else {
    body();
  }
  StreamSoakCounts total;
  for (const StreamSoakCounts& c : partial) total.Add(c);
  return total;
}

}  // namespace dsavoid
