// The world model and the per-frame ObjectPipeline in Python: observations
// or clouds in, tracked and inflated obstacles out, and the control side's
// modulated velocity, Gamma_min, clearance and quasi-static ratio at points.

#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "dsavoid/core/obstacle.h"
#include "dsavoid/io/point_cloud.h"
#include "dsavoid/library/object_pipeline.h"
#include "dsavoid/library/observation.h"
#include "dsavoid/library/world_model.h"
#include "dsavoid/perception/perception_config.h"
#include "dsavoid/perception/pipeline.h"
#include "dsavoid/sensor/depth_camera.h"
#include "dsavoid/stream/stream_recognition.h"
#include "python/bindings.h"

namespace dsavoid {
namespace python {
namespace {

using DynamicObstacle = Obstacle<Eigen::Dynamic>;

const char* StatusName(TrackStatus status) {
  switch (status) {
    case TrackStatus::kTentative:
      return "tentative";
    case TrackStatus::kConfirmed:
      return "confirmed";
    case TrackStatus::kCoasting:
      return "coasting";
  }
  return "?";
}

const char* PointStatusName(PointStatus status) {
  switch (status) {
    case PointStatus::kFree:
      return "free";
    case PointStatus::kInside:
      return "inside";
    case PointStatus::kContact:
      return "contact";
  }
  return "?";
}

double Number(const py::handle& value, const std::string& key) {
  if (py::isinstance<py::bool_>(value)) {
    throw py::value_error(key + " must be a number, got a bool");
  }
  double v = 0.0;
  try {
    v = value.cast<double>();
  } catch (const py::cast_error&) {
    throw py::value_error(
        key + " must be a number, got " +
        std::string(py::str(py::type::of(value).attr("__name__"))));
  }
  if (!std::isfinite(v)) throw py::value_error(key + " must be finite");
  return v;
}

int Integer(const py::handle& value, const std::string& key) {
  const double v = Number(value, key);
  if (v != std::floor(v) || std::abs(v) > 1e9) {
    throw py::value_error(key + " must be a whole number");
  }
  return static_cast<int>(v);
}

bool Flag(const py::handle& value, const std::string& key) {
  if (!py::isinstance<py::bool_>(value)) {
    throw py::value_error(key + " must be True or False");
  }
  return value.cast<bool>();
}

Vec<3> Vector3(const py::handle& value, const std::string& key) {
  Array a = Array::ensure(value);
  if (!a || a.ndim() != 1 || a.shape(0) != 3) {
    throw py::value_error(key + " must be 3 numbers");
  }
  const Vec<3> v(a.at(0), a.at(1), a.at(2));
  if (!v.allFinite()) throw py::value_error(key + " must be finite");
  return v;
}

// Number or 3 numbers.
Vec<3> Scalar3(const py::handle& value, const std::string& key) {
  if (py::isinstance<py::float_>(value) || py::isinstance<py::int_>(value)) {
    return Vec<3>::Constant(Number(value, key));
  }
  return Vector3(value, key);
}

Mat<3> Rotation4x4(const py::handle& value, const std::string& key,
                   Vec<3>* translation) {
  Array a = Array::ensure(value);
  if (!a || a.ndim() != 2 || a.shape(0) != 4 || a.shape(1) != 4) {
    throw py::value_error(key + " must be a 4 x 4 matrix (T_WC)");
  }
  Eigen::Matrix4d T;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) T(i, j) = a.at(i, j);
  }
  if (!T.allFinite()) throw py::value_error(key + " must be finite");
  const Mat<3> R = T.topLeftCorner<3, 3>();
  if (!(R.transpose() * R).isIdentity(1e-6) || R.determinant() < 0.0 ||
      !T.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1))) {
    throw py::value_error(key +
                          " must be a rigid transform: its 3 x 3 part "
                          "a rotation, last row (0, 0, 0, 1)");
  }
  *translation = T.topRightCorner<3, 1>();
  return R;
}

// The keyword options shared by WorldModel and ObjectPipeline; `kwargs`
// keys are consumed (what is left is unknown).
WorldModelOptions ParseWorldOptions(std::map<std::string, py::object>* kw) {
  WorldModelOptions o;
  const auto take = [&](const char* key) -> std::optional<py::object> {
    const auto it = kw->find(key);
    if (it == kw->end()) return std::nullopt;
    py::object v = it->second;
    kw->erase(it);
    if (v.is_none()) return std::nullopt;
    return v;
  };
  if (auto v = take("inflation"); v && !Flag(*v, "inflation")) {
    o.inflation.safety_factor = Vec<3>::Ones();
    o.inflation.reactivity = 1.0;
  }
  if (auto v = take("safety_factor")) {
    o.inflation.safety_factor = Scalar3(*v, "safety_factor");
  }
  if (auto v = take("reactivity")) {
    o.inflation.reactivity = Number(*v, "reactivity");
  }
  const std::pair<const char*, double*> numbers[] = {
      {"confidence", &o.inflation.confidence},
      {"perception_latency", &o.inflation.perception_latency},
      {"control_period", &o.inflation.control_period},
      {"frame_period", &o.inflation.frame_period},
      {"max_margin", &o.inflation.max_margin},
      {"max_safety_factor", &o.inflation.max_safety_factor},
      {"base_reactivity", &o.inflation.base_reactivity},
      {"reference_speed", &o.inflation.reference_speed},
      {"max_reactivity", &o.inflation.max_reactivity},
      {"relevance_threshold", &o.modulation.relevance_threshold},
      {"max_ratio", &o.quasi_static.max_ratio},
      {"min_robot_speed", &o.quasi_static.min_robot_speed},
      {"min_significance", &o.quasi_static.min_significance},
      {"centroid_sigma", &o.tracker.centroid_sigma},
      {"max_speed", &o.tracker.max_speed},
      {"gate_distance", &o.tracker.gate_distance},
  };
  for (const auto& [key, field] : numbers) {
    if (auto v = take(key)) *field = Number(*v, key);
  }
  if (auto v = take("frames_to_confirm")) {
    o.tracker.frames_to_confirm = Integer(*v, "frames_to_confirm");
  }
  if (auto v = take("max_missed_frames")) {
    o.tracker.max_missed_frames = Integer(*v, "max_missed_frames");
  }
  if (auto v = take("culling"); v && !Flag(*v, "culling")) {
    o.modulation.relevance_threshold = 0.0;
    o.modulation.ignore_irrelevant = false;
  }
  const std::pair<const char*, bool*> flags[] = {
      {"ignore_irrelevant", &o.modulation.ignore_irrelevant},
      {"prefilter", &o.modulation.prefilter},
      {"use_obstacle_velocity", &o.use_obstacle_velocity},
      {"publish_tentative", &o.publish_tentative},
      {"tail_effect", &o.tail_effect},
  };
  for (const auto& [key, field] : flags) {
    if (auto v = take(key)) *field = Flag(*v, key);
  }
  if (auto v = take("interior_policy")) {
    const std::string p = py::str(*v);
    if (p == "escape_normal") {
      o.modulation.interior_policy = InteriorPolicy::kEscapeNormal;
    } else if (p == "clamp") {
      o.modulation.interior_policy = InteriorPolicy::kClamp;
    } else {
      throw py::value_error(
          "interior_policy must be 'escape_normal' or 'clamp', got '" + p +
          "'");
    }
  }
  std::string why;
  if (!o.IsValid(&why)) throw py::value_error(why);
  return o;
}

std::map<std::string, py::object> Keywords(const py::kwargs& kwargs) {
  std::map<std::string, py::object> kw;
  for (const auto& [key, value] : kwargs) {
    kw[py::str(key)] = py::reinterpret_borrow<py::object>(value);
  }
  return kw;
}

void RejectUnknown(const std::map<std::string, py::object>& kw,
                   const char* what) {
  if (kw.empty()) return;
  throw py::value_error(std::string(what) + ": unknown option '" +
                        kw.begin()->first + "'");
}

Obstacle<3> Envelope3(const py::handle& value, const std::string& key) {
  if (!py::isinstance<DynamicObstacle>(value)) {
    throw py::value_error(key + " must be a dsavoid.Obstacle");
  }
  const DynamicObstacle& o = value.cast<const DynamicObstacle&>();
  if (o.dimension() != 3) {
    throw py::value_error(key + " must be a 3-D obstacle, got dimension " +
                          std::to_string(o.dimension()));
  }
  return ConvertObstacle<3>(o);
}

Eigen::Matrix3Xd Points3(const py::handle& value, const std::string& key) {
  const Array a = Table(value, 3, key.c_str());
  if (a.shape(0) == 0) throw py::value_error(key + " has no point");
  Eigen::Matrix3Xd p =
      Eigen::Map<const Eigen::Matrix3Xd>(a.data(), 3, a.shape(0));
  if (!p.allFinite()) {
    throw py::value_error(key + " has non-finite coordinates");
  }
  return p;
}

// One observation: an Obstacle (its envelope; centroid its centre, extent
// the half-sizes of its box in W), an (N, 3) array of points, or a dict.
ObservedObject Observation(const py::handle& item, std::size_t j) {
  const std::string where = "observations[" + std::to_string(j) + "]";
  if (py::isinstance<DynamicObstacle>(item)) {
    ObservedObject o;
    o.envelope = Envelope3(item, where);
    o.centroid_W = o.envelope->center();
    const Vec<3> h = EnvelopeHalfSizes(o.envelope->shape());
    o.envelope_half_sizes = h;
    o.half_extent_W = o.envelope->rotation().cwiseAbs() * h;
    return o;
  }
  if (!py::isinstance<py::dict>(item)) {
    return ObserveCluster(Points3(item, where), std::nullopt, Vec<3>::Zero());
  }
  std::map<std::string, py::object> d;
  for (const auto& [key, value] : item.cast<py::dict>()) {
    d[py::str(key)] = py::reinterpret_borrow<py::object>(value);
  }
  const auto take = [&](const char* key) -> std::optional<py::object> {
    const auto it = d.find(key);
    if (it == d.end() || it->second.is_none()) {
      if (it != d.end()) d.erase(it);
      return std::nullopt;
    }
    py::object v = it->second;
    d.erase(it);
    return v;
  };
  std::optional<Obstacle<3>> envelope;
  if (auto v = take("envelope")) envelope = Envelope3(*v, where + ".envelope");
  Vec<3> sensor = Vec<3>::Zero();
  if (auto v = take("sensor")) sensor = Vector3(*v, where + ".sensor");
  ObservedObject o;
  if (auto v = take("points")) {
    o = ObserveCluster(Points3(*v, where + ".points"), envelope, sensor);
  } else if (auto c = take("centroid")) {
    o.centroid_W = Vector3(*c, where + ".centroid");
    o.sensor_W = sensor;
    o.envelope = envelope;
    if (auto h = take("half_extent")) {
      o.half_extent_W = Vector3(*h, where + ".half_extent");
      if ((o.half_extent_W.array() < 0.0).any()) {
        throw py::value_error(where + ".half_extent must be >= 0");
      }
    } else if (envelope) {
      const Vec<3> h = EnvelopeHalfSizes(envelope->shape());
      o.half_extent_W = envelope->rotation().cwiseAbs() * h;
    } else {
      throw py::value_error(where +
                            ": give half_extent (or an envelope) with "
                            "centroid");
    }
  } else if (envelope) {
    o.envelope = envelope;
    o.centroid_W = envelope->center();
    o.sensor_W = sensor;
    const Vec<3> h = EnvelopeHalfSizes(envelope->shape());
    o.half_extent_W = envelope->rotation().cwiseAbs() * h;
  } else {
    throw py::value_error(where + ": give points, centroid or envelope");
  }
  if (auto v = take("fit_residual")) {
    o.fit_residual = Number(*v, where + ".fit_residual");
  }
  if (auto v = take("coverage_margin")) {
    o.coverage_margin = Number(*v, where + ".coverage_margin");
  }
  if (o.fit_residual < 0.0 || o.coverage_margin < 0.0) {
    throw py::value_error(where +
                          ": fit_residual and coverage_margin must be >= 0");
  }
  if (auto v = take("safety_factor")) {
    o.safety_factor = Scalar3(*v, where + ".safety_factor");
  }
  if (auto v = take("reactivity")) {
    o.reactivity = Number(*v, where + ".reactivity");
  }
  if (!d.empty()) {
    throw py::value_error(where + ": unknown key '" + d.begin()->first +
                          "' (points, centroid, half_extent, envelope, "
                          "sensor, fit_residual, coverage_margin, "
                          "safety_factor, reactivity)");
  }
  return o;
}

double Time(const py::handle& value) { return Number(value, "time"); }

py::dict WorldUpdateDict(const WorldUpdate& u) {
  const py::ssize_t k = static_cast<py::ssize_t>(u.obstacles.size());
  Array position({k, py::ssize_t{3}}), velocity({k, py::ssize_t{3}}),
      eta({k, py::ssize_t{3}}), margin({k, py::ssize_t{3}}), rho(k);
  py::array_t<int> ids(k);
  py::list status;
  for (py::ssize_t i = 0; i < k; ++i) {
    const WorldObstacle& o = u.obstacles[i];
    ids.mutable_at(i) = o.id;
    status.append(StatusName(o.status));
    for (int a = 0; a < 3; ++a) {
      position.mutable_at(i, a) = o.position_W[a];
      velocity.mutable_at(i, a) = o.velocity_W[a];
      eta.mutable_at(i, a) = o.inflation.safety_factor[a];
      margin.mutable_at(i, a) = o.inflation.margin[a];
    }
    rho.mutable_at(i) = o.inflation.reactivity;
  }
  py::dict d;
  d["ids"] = ids;
  d["status"] = status;
  d["position"] = position;
  d["velocity"] = velocity;
  d["safety_factor"] = eta;
  d["margin"] = margin;
  d["reactivity"] = rho;
  d["obstacles"] = ConvertObstacles<Eigen::Dynamic>(u.published);
  py::dict t;
  t["time"] = u.tracker.time;
  t["dt"] = u.tracker.dt;
  t["observation_track"] = u.tracker.observation_track;
  t["associated"] = u.tracker.num_associated;
  t["started"] = u.tracker.num_started;
  t["confirmed_now"] = u.tracker.num_confirmed_now;
  t["deleted"] = u.tracker.num_deleted;
  t["confirmed"] = u.tracker.num_confirmed;
  t["coasting"] = u.tracker.num_coasting;
  d["tracker"] = t;
  return d;
}

// The control side of a WorldModel from Python: one call at a time (the
// control side is single-threaded), never blocking the perception side.
py::dict Velocity(WorldModel& world, std::mutex& control,
                  const py::handle& points_object,
                  const py::handle& nominal_object, double time) {
  if (!std::isfinite(time)) throw py::value_error("time must be finite");
  const Array points = Table(points_object, 3, "points");
  const Array nominal = Table(nominal_object, 3, "nominal");
  const py::ssize_t n = points.shape(0);
  if (nominal.shape(0) != n) {
    throw py::value_error("nominal must have as many rows as points (" +
                          std::to_string(n) + "), got " +
                          std::to_string(nominal.shape(0)));
  }
  const Eigen::Map<const Eigen::Matrix3Xd> x(points.data(), 3, n);
  const Eigen::Map<const Eigen::Matrix3Xd> f(nominal.data(), 3, n);
  if (!x.allFinite()) throw py::value_error("points must be finite");
  if (!f.allFinite()) throw py::value_error("nominal must be finite");
  Array v({n, py::ssize_t{3}}), gamma(n), ratio(n), age(n);
  py::array_t<int> closest(n), worst(n), violations(n), raw(n);
  std::vector<PointStatus> status(n);
  {
    py::gil_scoped_release release;
    const std::lock_guard<std::mutex> lock(control);
    for (py::ssize_t j = 0; j < n; ++j) {
      const ControlStep s = world.ModulatedVelocity(x.col(j), f.col(j), time);
      for (int a = 0; a < 3; ++a) v.mutable_at(j, a) = s.modulated.velocity[a];
      gamma.mutable_at(j) = s.modulated.gamma_min;
      closest.mutable_at(j) = s.modulated.closest >= 0
                                  ? world.obstacle_id(s.modulated.closest)
                                  : -1;
      status[j] = s.modulated.status;
      ratio.mutable_at(j) = s.max_quasi_static_ratio;
      worst.mutable_at(j) = s.worst_id;
      violations.mutable_at(j) = s.quasi_static_violations;
      raw.mutable_at(j) = s.quasi_static_raw_violations;
      age.mutable_at(j) = s.world_age;
    }
  }
  py::list names;
  for (PointStatus s : status) names.append(PointStatusName(s));
  py::dict d;
  d["velocity"] = v;
  d["gamma_min"] = gamma;
  d["closest_id"] = closest;
  d["status"] = names;
  d["quasi_static_ratio"] = ratio;
  d["worst_id"] = worst;
  d["quasi_static_violations"] = violations;
  d["quasi_static_raw_violations"] = raw;
  d["world_age"] = age;
  return d;
}

py::dict Query(WorldModel& world, std::mutex& control,
               const py::handle& points_object) {
  const Array points = Table(points_object, 3, "points");
  const py::ssize_t n = points.shape(0);
  const Eigen::Map<const Eigen::Matrix3Xd> x(points.data(), 3, n);
  if (!x.allFinite()) throw py::value_error("points must be finite");
  Array gamma(n), clearance(n);
  py::array_t<int> closest(n);
  {
    py::gil_scoped_release release;
    const std::lock_guard<std::mutex> lock(control);
    for (py::ssize_t j = 0; j < n; ++j) {
      const WorldQuery q = world.Query(x.col(j));
      gamma.mutable_at(j) = q.gamma_min;
      closest.mutable_at(j) = q.closest_id;
      clearance.mutable_at(j) = q.clearance;
    }
  }
  py::dict d;
  d["gamma_min"] = gamma;
  d["closest_id"] = closest;
  d["clearance"] = clearance;
  return d;
}

py::dict QuasiStatic(const WorldModel& world, std::mutex& control) {
  const std::lock_guard<std::mutex> lock(control);
  const QuasiStaticSummary& s = world.quasi_static_summary();
  py::dict d;
  d["steps"] = s.steps;
  d["violating_steps"] = s.violating_steps;
  d["violations"] = s.violations;
  d["raw_violations"] = s.raw_violations;
  d["max_ratio"] = s.max_ratio;
  return d;
}

py::list Tracks(const WorldModel& world) {
  py::list list;
  for (const Track& t : world.tracker().tracks()) {
    py::dict d;
    d["id"] = t.id;
    d["status"] = StatusName(t.status);
    d["position"] = Eigen::Vector3d(t.position_W());
    d["velocity"] = Eigen::Vector3d(t.velocity_W());
    list.append(d);
  }
  return list;
}

struct PyWorldModel {
  std::unique_ptr<WorldModel> world;
  std::mutex perception;
  std::mutex control;
};

// The ObjectPipeline with its perception settings, camera pose and
// optional library recognition.
struct PyObjectPipeline {
  PerceptionConfig config;
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  py::object library;  // keeps the PyLibrary alive
  std::unique_ptr<ObjectPipeline> pipeline;
  std::mutex perception;
  std::mutex control;
};

const char* SourceName(EnvelopeSource s) { return ToString(s); }

// The cloud of a frame: an (H, W, 3) organized array (NaN rows: no
// return), an (N, 3) array, or an (H, W) depth image with intrinsics.
PointCloud FrameCloud(const py::handle& cloud_object,
                      const std::optional<std::vector<double>>& intrinsics) {
  Array a = Array::ensure(cloud_object);
  if (!a) throw py::value_error("cloud must be a float array");
  if (intrinsics) {
    if (a.ndim() != 2) {
      throw py::value_error(
          "with intrinsics, cloud must be an (H, W) depth "
          "image in metres");
    }
    if (intrinsics->size() != 4) {
      throw py::value_error("intrinsics must be (fx, fy, cx, cy)");
    }
    CameraIntrinsics k;
    k.height = static_cast<int>(a.shape(0));
    k.width = static_cast<int>(a.shape(1));
    k.fx = (*intrinsics)[0];
    k.fy = (*intrinsics)[1];
    k.cx = (*intrinsics)[2];
    k.cy = (*intrinsics)[3];
    std::string why;
    if (!k.IsValid(&why)) throw py::value_error("intrinsics: " + why);
    DepthImage image;
    image.width = k.width;
    image.height = k.height;
    image.depth_m.resize(static_cast<std::size_t>(a.size()));
    for (py::ssize_t i = 0; i < a.size(); ++i) {
      const double z = a.data()[i];
      // No return: NaN, +-inf, zero or negative depths.
      image.depth_m[i] = std::isfinite(z) && z > 0.0
                             ? static_cast<float>(z)
                             : std::numeric_limits<float>::quiet_NaN();
    }
    return DepthImageToCloud(image, k);
  }
  PointCloud cloud;
  if (a.ndim() == 3 && a.shape(2) == 3) {
    const py::ssize_t h = a.shape(0), w = a.shape(1);
    if (h < 2 || w < 1) {
      throw py::value_error("an organized cloud needs at least 2 rows");
    }
    cloud.organized = true;
    cloud.width = static_cast<int>(w);
    cloud.height = static_cast<int>(h);
    std::vector<Eigen::Vector3d> points;
    std::vector<Eigen::Vector2i> pixels;
    for (py::ssize_t r = 0; r < h; ++r) {
      for (py::ssize_t c = 0; c < w; ++c) {
        const Eigen::Vector3d p(a.at(r, c, 0), a.at(r, c, 1), a.at(r, c, 2));
        if (!p.allFinite()) continue;  // no return
        points.push_back(p);
        pixels.emplace_back(static_cast<int>(r), static_cast<int>(c));
      }
    }
    const auto n = static_cast<Eigen::Index>(points.size());
    cloud.points.resize(3, n);
    cloud.pixels.resize(2, n);
    for (Eigen::Index i = 0; i < n; ++i) {
      cloud.points.col(i) = points[i];
      cloud.pixels.col(i) = pixels[i];
    }
    cloud.stats.points_declared = h * w;
    cloud.stats.points_valid = n;
    cloud.stats.points_dropped_nonfinite = h * w - n;
    return cloud;
  }
  if (a.ndim() == 2 && a.shape(1) == 3) {
    cloud.points = Eigen::Map<const Eigen::Matrix3Xd>(a.data(), 3, a.shape(0));
    if (!cloud.points.allFinite()) {
      throw py::value_error("cloud has non-finite coordinates");
    }
    cloud.width = static_cast<int>(a.shape(0));
    cloud.height = 1;
    return cloud;
  }
  throw py::value_error(
      "cloud must be (H, W, 3), (N, 3), or (H, W) depth "
      "with intrinsics");
}

py::dict Process(PyObjectPipeline& self, const py::handle& cloud_object,
                 const py::handle& time_object,
                 const std::optional<std::vector<double>>& intrinsics) {
  const double time = Time(time_object);
  const PointCloud cloud = FrameCloud(cloud_object, intrinsics);
  PerceptionResult perceived;
  ObjectFrame frame;
  std::vector<Cluster> clusters;
  {
    py::gil_scoped_release release;
    const std::lock_guard<std::mutex> lock(self.perception);
    if (cloud.points.cols() > 0) {
      perceived = RunPerception(cloud, self.config);
      if (perceived.status == PerceptionStatus::kOk) {
        clusters = ObjectPipeline::ClustersOf(perceived, self.X_WC);
      }
    }
    frame = self.pipeline->Process(clusters, time);
  }
  py::list objects;
  for (std::size_t i = 0; i < frame.clusters.size(); ++i) {
    const ClusterOutcome& c = frame.clusters[i];
    py::dict d;
    d["track_id"] = c.track_id;
    d["source"] = SourceName(c.source);
    d["label"] =
        c.recognised_name.empty() ? std::string("object") : c.recognised_name;
    d["recognised"] = c.recognised_name.empty()
                          ? py::object(py::none())
                          : py::object(py::str(c.recognised_name));
    d["refit_reason"] = ToString(c.reason);
    d["refits"] = c.refits;
    d["fitness"] = c.fitness;
    d["coverage_margin"] = c.coverage_margin;
    d["points"] = clusters[i].points_W.cols();
    // The envelope it was given: the published obstacle of its track.
    py::object envelope = py::none();
    for (std::size_t k = 0; k < frame.world.obstacles.size(); ++k) {
      if (frame.world.obstacles[k].id == c.track_id) {
        envelope =
            py::cast(ConvertObstacle<Eigen::Dynamic>(frame.world.published[k]));
      }
    }
    d["envelope"] = envelope;
    objects.append(d);
  }
  py::dict d;
  d["time"] = frame.time;
  d["objects"] = objects;
  d["perception_status"] =
      perceived.status == PerceptionStatus::kOk ? "ok" : "failed";
  d["perception_message"] = perceived.message;
  d["recognised"] = frame.num_recognised;
  d["cached"] = frame.num_cached;
  d["fitted"] = frame.num_fitted;
  d["default"] = frame.num_default;
  d["world"] = WorldUpdateDict(frame.world);
  py::dict ms;
  ms["associate"] = frame.associate_ms;
  ms["recognise"] = frame.recognise_ms;
  ms["cache"] = frame.cache_ms;
  ms["fit"] = frame.fit_ms;
  ms["update"] = frame.update_ms;
  ms["total"] = frame.total_ms;
  ms["segment"] = perceived.timing.total_ms;
  d["timing_ms"] = ms;
  return d;
}

}  // namespace

void RegisterWorld(py::module_& m) {
  py::class_<PyWorldModel>(
      m, "WorldModel",
      "The world model the controller reads (docs/world_model.md): "
      "observed objects are tracked (constant-velocity Kalman filter), "
      "inflated (eta, rho from what is not known) and published as one "
      "obstacle set. Keyword options: inflation (False: eta = 1, rho = 1), "
      "safety_factor, reactivity (manual values), confidence, "
      "perception_latency, control_period, frame_period, max_margin, "
      "max_safety_factor, base_reactivity, reference_speed, "
      "max_reactivity; culling (False: no far-obstacle culling), "
      "relevance_threshold, ignore_irrelevant, prefilter, interior_policy; "
      "use_obstacle_velocity, publish_tentative, tail_effect; "
      "frames_to_confirm, max_missed_frames, centroid_sigma, max_speed, "
      "gate_distance; max_ratio, min_robot_speed, min_significance "
      "(quasi-static check).")
      .def(py::init([](const py::kwargs& kwargs) {
        std::map<std::string, py::object> kw = Keywords(kwargs);
        const WorldModelOptions options = ParseWorldOptions(&kw);
        RejectUnknown(kw, "WorldModel");
        auto self = std::make_unique<PyWorldModel>();
        self->world = std::make_unique<WorldModel>(options);
        return self;
      }))
      .def(
          "update",
          [](PyWorldModel& self, const py::iterable& observations,
             const py::handle& time_object) {
            const double time = Time(time_object);
            std::vector<ObservedObject> objects;
            std::size_t j = 0;
            for (const py::handle item : observations) {
              objects.push_back(Observation(item, j++));
            }
            WorldUpdate update;
            {
              py::gil_scoped_release release;
              const std::lock_guard<std::mutex> lock(self.perception);
              update = self.world->Update(objects, time);
            }
            return WorldUpdateDict(update);
          },
          py::arg("observations"), py::arg("time"),
          "One frame of observations at `time` (s, increasing): each an "
          "Obstacle (3-D envelope in W), an (N, 3) array of cluster points, "
          "or a dict with points (N, 3) or centroid + half_extent, and "
          "optionally envelope, sensor, fit_residual, coverage_margin, "
          "safety_factor, reactivity. Velocities are the tracker's "
          "estimates. Returns {'ids', 'status', 'position' (K, 3), "
          "'velocity' (K, 3), 'safety_factor' (K, 3), 'margin' (K, 3), "
          "'reactivity' (K,), 'obstacles' [Obstacle], 'tracker': counts}.")
      .def(
          "velocity",
          [](PyWorldModel& self, const py::handle& points,
             const py::handle& nominal, double time) {
            return Velocity(*self.world, self.control, points, nominal, time);
          },
          py::arg("points"), py::arg("nominal"), py::arg("time") = 0.0,
          "The control step at each point (N, 3) for the nominal velocities "
          "(N, 3) at control time `time`: {'velocity' (N, 3), 'gamma_min', "
          "'closest_id', 'status', 'quasi_static_ratio' (largest over the "
          "obstacles), 'worst_id', 'quasi_static_violations' (significant "
          "approach), 'quasi_static_raw_violations', 'world_age'}. "
          "Each point counts as one control step of the quasi-static "
          "summary. Releases the GIL.")
      .def(
          "query",
          [](PyWorldModel& self, const py::handle& points) {
            return Query(*self.world, self.control, points);
          },
          py::arg("points"),
          "Gamma_min, the id of that obstacle and the clearance (m, "
          "first-order) at each point (N, 3).")
      .def_property_readonly("quasi_static_summary",
                             [](PyWorldModel& self) {
                               return QuasiStatic(*self.world, self.control);
                             })
      .def_property_readonly("tracks", [](PyWorldModel& self) {
        const std::lock_guard<std::mutex> lock(self.perception);
        return Tracks(*self.world);
      });

  py::class_<PyObjectPipeline>(
      m, "ObjectPipeline",
      "The per-frame perception of the loop (docs/world_model.md): a cloud "
      "is segmented (RunPerception, the organized path for (H, W, 3) "
      "clouds and depth images), its clusters moved to W by camera_pose "
      "(4 x 4 T_WC), associated to tracks, given an envelope (recognised "
      "from `library`, the track's cached one, or a fit) and fed to a "
      "world model. Keyword options: those of WorldModel, and "
      "coverage_tolerance, coverage_points, extent_tolerance, "
      "extent_tolerance_ratio (the refit cache).")
      .def(py::init([](const py::object& config, const py::object& pose,
                       const py::object& library, const py::kwargs& kwargs) {
             std::map<std::string, py::object> kw = Keywords(kwargs);
             ObjectPipelineOptions options;
             const std::pair<const char*, double*> numbers[] = {
                 {"coverage_tolerance", &options.coverage_tolerance},
                 {"extent_tolerance", &options.extent_tolerance},
                 {"extent_tolerance_ratio", &options.extent_tolerance_ratio}};
             for (const auto& [key, field] : numbers) {
               const auto it = kw.find(key);
               if (it == kw.end()) continue;
               *field = Number(it->second, key);
               kw.erase(it);
             }
             if (const auto it = kw.find("coverage_points"); it != kw.end()) {
               options.coverage_points = Integer(it->second, "coverage_points");
               kw.erase(it);
             }
             options.world = ParseWorldOptions(&kw);
             RejectUnknown(kw, "ObjectPipeline");
             std::string why;
             if (!options.IsValid(&why)) throw py::value_error(why);
             auto self = std::make_unique<PyObjectPipeline>();
             self->config = config.is_none()
                                ? PerceptionConfig{}
                                : LoadPerceptionConfig(py::str(config));
             self->config.fit.envelopes = false;  // the pipeline fits
             if (!pose.is_none()) {
               Vec<3> t;
               const Mat<3> R = Rotation4x4(pose, "camera_pose", &t);
               self->X_WC.linear() = R;
               self->X_WC.translation() = t;
             }
             RecognizeFunction recognize;
             if (!library.is_none()) {
               if (!py::isinstance<PyLibrary>(library)) {
                 throw py::value_error(
                     "library must be a dsavoid.Library (load_library)");
               }
               self->library = library;
               PyLibrary& lib = library.cast<PyLibrary&>();
               {
                 py::gil_scoped_release release;
                 lib.Get();
               }
               recognize =
                   LibraryRecognizeFunction(lib.library, lib.Get(), self->X_WC);
             }
             self->pipeline = std::make_unique<ObjectPipeline>(
                 options, FitFunction{}, std::move(recognize));
             return self;
           }),
           py::arg("config") = py::none(), py::arg("camera_pose") = py::none(),
           py::arg("library") = py::none())
      .def("process", &Process, py::arg("cloud"), py::arg("time"),
           py::arg("intrinsics") = py::none(),
           "One frame at `time` (s, increasing): `cloud` (H, W, 3) "
           "organized (NaN: no return) or (N, 3), in the camera frame C "
           "(metres); or an (H, W) depth image (metres; NaN, 0: no return) "
           "with intrinsics=(fx, fy, cx, cy). Returns {'objects': [{"
           "'track_id', 'source' (recognised/cached/fitted/default), "
           "'label', 'recognised' (name or None), 'refit_reason', 'refits', "
           "'fitness', 'coverage_margin', 'points', 'envelope' (Obstacle in "
           "W, inflated, or None until confirmed)}], 'world': as "
           "WorldModel.update, counts, 'timing_ms'}. Planes are segmented "
           "out and not tracked. Releases the GIL.")
      .def(
          "velocity",
          [](PyObjectPipeline& self, const py::handle& points,
             const py::handle& nominal, double time) {
            return Velocity(self.pipeline->world(), self.control, points,
                            nominal, time);
          },
          py::arg("points"), py::arg("nominal"), py::arg("time") = 0.0,
          "WorldModel.velocity on the pipeline's world model.")
      .def(
          "query",
          [](PyObjectPipeline& self, const py::handle& points) {
            return Query(self.pipeline->world(), self.control, points);
          },
          py::arg("points"), "WorldModel.query on the pipeline's world model.")
      .def(
          "refits",
          [](PyObjectPipeline& self, int id) {
            const std::lock_guard<std::mutex> lock(self.perception);
            return self.pipeline->refits(id);
          },
          py::arg("track_id"), "Fits of a track so far.")
      .def_property_readonly("quasi_static_summary",
                             [](PyObjectPipeline& self) {
                               return QuasiStatic(self.pipeline->world(),
                                                  self.control);
                             })
      .def_property_readonly("tracks", [](PyObjectPipeline& self) {
        const std::lock_guard<std::mutex> lock(self.perception);
        return Tracks(self.pipeline->world());
      });
}

}  // namespace python
}  // namespace dsavoid
