// The Python module `dsavoid` (stage python/): scenes, the batch field,
// scene simulation and the perception fit, over NumPy arrays. Thin: every
// computation is the library's; errors are the CLI's messages raised as
// ValueError (bad input) or OSError (unreadable files).

#include <cmath>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "dsavoid/core/modulator.h"
#include "dsavoid/core/obstacle.h"
#include "dsavoid/core/sphere.h"
#include "dsavoid/core/superellipsoid.h"
#include "dsavoid/io/input_error.h"
#include "dsavoid/io/obstacle_yaml.h"
#include "dsavoid/io/point_cloud.h"
#include "dsavoid/io/scene.h"
#include "dsavoid/io/yaml_field.h"
#include "dsavoid/library/library_perception.h"
#include "dsavoid/library/object_library.h"
#include "dsavoid/perception/envelope_fit.h"
#include "dsavoid/perception/perception_config.h"
#include "dsavoid/perception/pipeline.h"
#include "dsavoid/perception/plane_segmentation.h"
#include "dsavoid/perception/recognition.h"
#include "dsavoid/sim/batch_field.h"
#include "dsavoid/sim/dynamics.h"
#include "dsavoid/sim/scene_simulation.h"
#include "dsavoid/sim/trajectory_io.h"

#include "python/bindings.h"

namespace py = pybind11;

namespace dsavoid {
namespace python {

using DynamicObstacle = Obstacle<Eigen::Dynamic>;

// A scene with its nominal DS made once.
struct PyScene {
  Scene scene;
  std::shared_ptr<const Dynamics> dynamics;

  explicit PyScene(Scene s) : scene(std::move(s)) {
    // Checks the obstacles against the dimension and the options.
    const Modulator<Eigen::Dynamic> check(scene.obstacles, scene.modulation);
    if (check.dimension() != 0 && check.dimension() != scene.dimension) {
      throw std::invalid_argument(
          "obstacles of dimension " + std::to_string(check.dimension()) +
          " in a scene of dimension " + std::to_string(scene.dimension));
    }
    dynamics = MakeSceneDynamics(scene);
  }
};

// An (N, columns) C-order float64 view of `array`, or ValueError naming it.
Array Table(const py::handle& object, Eigen::Index columns, const char* name) {
  Array array = Array::ensure(object);
  if (!array) {
    throw py::value_error(std::string(name) + " must be a float array");
  }
  if (array.ndim() != 2 || array.shape(1) != columns) {
    std::string shape = "(";
    for (py::ssize_t i = 0; i < array.ndim(); ++i) {
      shape += (i == 0 ? "" : ", ") + std::to_string(array.shape(i));
    }
    throw py::value_error(std::string(name) + " must have shape (N, " +
                          std::to_string(columns) + "), got " + shape +
                          (array.ndim() == 1 ? ",)" : ")"));
  }
  return array;
}

Eigen::VectorXd FiniteVector(const std::vector<double>& values,
                             const char* name) {
  Eigen::VectorXd v = Eigen::Map<const Eigen::VectorXd>(
      values.data(), static_cast<Eigen::Index>(values.size()));
  if (!v.allFinite()) {
    throw py::value_error(std::string(name) + " must be finite");
  }
  return v;
}

py::object FromJson(const std::string& text) {
  return py::module_::import("json").attr("loads")(text);
}

const Recognizer& PyLibrary::Get() {
  std::call_once(built, [&] {
    recognizer = std::make_unique<Recognizer>(MakeRecognitionModels(library));
  });
  return *recognizer;
}

namespace {

DynamicObstacle Posed(std::unique_ptr<Shape> shape,
                      const std::vector<double>& center,
                      const std::optional<Eigen::MatrixXd>& rotation,
                      const py::object& safety_factor, double reactivity,
                      bool tail_effect) {
  DynamicObstacle obstacle(std::move(shape));
  const int d = obstacle.dimension();
  const Eigen::VectorXd c = FiniteVector(center, "center");
  if (c.size() != d) {
    throw py::value_error("center must have " + std::to_string(d) +
                          " entries, got " + std::to_string(c.size()));
  }
  const Eigen::MatrixXd R =
      rotation ? *rotation : Eigen::MatrixXd::Identity(d, d);
  if (R.rows() != d || R.cols() != d) {
    throw py::value_error("rotation must be " + std::to_string(d) + " x " +
                          std::to_string(d));
  }
  obstacle.SetPose(c, R);
  if (py::isinstance<py::float_>(safety_factor) ||
      py::isinstance<py::int_>(safety_factor)) {
    obstacle.set_safety_factor(safety_factor.cast<double>());
  } else {
    const Eigen::VectorXd eta = FiniteVector(
        safety_factor.cast<std::vector<double>>(), "safety_factor");
    if (eta.size() != d) {
      throw py::value_error("safety_factor must be a number or " +
                            std::to_string(d) + " numbers");
    }
    obstacle.set_safety_factor(eta);
  }
  obstacle.set_reactivity(reactivity);
  obstacle.set_tail_effect(tail_effect);
  return obstacle;
}

py::object Field(const PyScene& self, const py::handle& points_object,
                 bool nominal, bool gamma, double time, int threads) {
  if (!std::isfinite(time)) throw py::value_error("time must be finite");
  const Eigen::Index d = self.scene.dimension;
  const Array points = Table(points_object, d, "points");
  const Eigen::Index n = points.shape(0);
  Array v({n, d});
  Array f({n, d});
  Array g(n);
  const Eigen::Map<const Eigen::MatrixXd> points_W(points.data(), d, n);
  FieldBatchOutput out{v.mutable_data(), f.mutable_data(), g.mutable_data()};
  FieldBatchOptions options;
  options.max_threads = threads;
  FieldBatchResult result;
  {
    py::gil_scoped_release release;
    result = EvaluateSceneField(self.scene, *self.dynamics, time, points_W, out,
                                options);
  }
  if (!result.ok()) {
    const Eigen::Index j = result.first_nonfinite_nominal;
    std::string label = "point " + std::to_string(j + 1) + " (";
    for (Eigen::Index i = 0; i < d; ++i) {
      label += (i == 0 ? "" : ", ") + FormatNumber(points_W(i, j));
    }
    throw py::value_error(label +
                          "): the nominal velocity is not finite there");
  }
  if (!nominal && !gamma) return std::move(v);
  py::list parts;
  parts.append(v);
  if (nominal) parts.append(f);
  if (gamma) parts.append(g);
  return py::tuple(parts);
}

py::dict Simulate(const PyScene& self, const py::object& starts_object,
                  std::optional<double> duration, std::optional<double> dt) {
  SimulationSpec spec = self.scene.simulation.value_or(SimulationSpec{});
  if (!starts_object.is_none()) {
    const Array starts = Table(starts_object, self.scene.dimension, "starts");
    spec.starts.clear();
    for (py::ssize_t j = 0; j < starts.shape(0); ++j) {
      spec.starts.push_back(Eigen::Map<const Eigen::VectorXd>(
          starts.data(j, 0), self.scene.dimension));
    }
  } else if (!self.scene.simulation) {
    throw py::value_error(
        "the scene has no simulation key: give starts=(N, d) array");
  }
  if (duration) spec.options.duration = *duration;
  if (dt) spec.options.dt = *dt;
  SceneSimulation simulation;
  {
    py::gil_scoped_release release;
    simulation = SimulateScene(self.scene, spec);
  }
  py::list trajectories;
  for (const std::vector<TrajectorySample>& samples : simulation.trajectories) {
    const py::ssize_t m = static_cast<py::ssize_t>(samples.size());
    Array t(m), x({m, static_cast<py::ssize_t>(simulation.dimension)}),
        gamma_min(m);
    for (py::ssize_t i = 0; i < m; ++i) {
      t.mutable_at(i) = samples[i].t;
      gamma_min.mutable_at(i) = samples[i].gamma_min;
      for (int k = 0; k < simulation.dimension; ++k) {
        x.mutable_at(i, k) = samples[i].x[k];
      }
    }
    py::dict trajectory;
    trajectory["t"] = t;
    trajectory["x"] = x;
    trajectory["gamma_min"] = gamma_min;
    trajectories.append(trajectory);
  }
  py::dict result;
  result["trajectories"] = trajectories;
  result["summary"] = FromJson(FormatSummaryJson(simulation.summaries));
  return result;
}

py::dict Fit(const py::handle& cloud_object,
             const std::optional<std::string>& config_path) {
  const Array cloud = Table(cloud_object, 3, "cloud");
  PointCloud input;
  input.points =
      Eigen::Map<const Eigen::Matrix3Xd>(cloud.data(), 3, cloud.shape(0));
  if (!input.points.allFinite()) {
    throw py::value_error("cloud has non-finite coordinates");
  }
  input.width = cloud.shape(0);
  input.height = 1;
  const PerceptionConfig config =
      config_path ? LoadPerceptionConfig(*config_path) : PerceptionConfig{};
  PerceptionResult r;
  {
    py::gil_scoped_release release;
    r = RunPerception(input, config);
  }
  py::dict report;
  report["status"] = r.status == PerceptionStatus::kOk ? "ok" : "failed";
  report["message"] = r.message;
  report["plane_status"] = ToString(r.plane_status);
  report["plane_message"] = r.plane_message;
  py::list objects;
  for (const PerceivedObject& o : r.objects) {
    py::dict object;
    object["id"] = o.id;
    const EnvelopeResult& e = o.envelope;
    object["envelope"] = o.obstacle ? py::object(py::str(ToString(e.type)))
                                    : py::object(py::none());
    object["coverage"] = e.coverage;
    object["volume"] = e.volume;
    object["hull_volume"] = e.hull_volume;
    object["fit_ms"] = e.time_ms;
    object["fit_status"] = ToString(e.fit.status);
    object["fallback_reason"] = e.fallback_reason.empty()
                                    ? py::object(py::none())
                                    : py::object(py::str(e.fallback_reason));
    objects.append(object);
  }
  report["objects"] = objects;
  report["total_ms"] = r.timing.total_ms;
  const std::vector<DynamicObstacle> obstacles = r.Obstacles();
  py::dict result;
  result["obstacles"] = obstacles;
  result["obstacles_yaml"] =
      obstacles.empty() ? std::string() : ObstaclesToYaml(obstacles);
  result["report"] = report;
  return result;
}

Scene BuildScene(std::vector<DynamicObstacle> obstacles,
                 const std::vector<double>& target, const py::object& gain,
                 const std::optional<Eigen::MatrixXd>& matrix,
                 const std::string& interior_policy,
                 double relevance_threshold) {
  Scene scene;
  scene.source_path = "(python)";
  scene.dimension = static_cast<int>(target.size());
  if (scene.dimension < 2 || scene.dimension > kMaxDynamicDimension) {
    throw py::value_error("target must have 2 to 16 entries, got " +
                          std::to_string(target.size()));
  }
  const int d = scene.dimension;
  scene.ds.type = DsType::kLinear;
  scene.ds.target = FiniteVector(target, "target");
  scene.ds.target_given = true;
  if (matrix) {
    if (matrix->rows() != d || matrix->cols() != d || !matrix->allFinite()) {
      throw py::value_error("matrix must be a finite " + std::to_string(d) +
                            " x " + std::to_string(d) + " array");
    }
    scene.ds.matrix = *matrix;
  } else if (py::isinstance<py::float_>(gain) ||
             py::isinstance<py::int_>(gain)) {
    scene.ds.matrix = Eigen::MatrixXd::Identity(d, d) *
                      FiniteVector({gain.cast<double>()}, "gain")[0];
  } else {
    const Eigen::VectorXd g =
        FiniteVector(gain.cast<std::vector<double>>(), "gain");
    if (g.size() != d) {
      throw py::value_error("gain must be a number or " + std::to_string(d) +
                            " numbers");
    }
    scene.ds.matrix = g.asDiagonal();
  }
  if (interior_policy == "escape_normal") {
    scene.modulation.interior_policy = InteriorPolicy::kEscapeNormal;
  } else if (interior_policy == "clamp") {
    scene.modulation.interior_policy = InteriorPolicy::kClamp;
  } else {
    throw py::value_error(
        "interior_policy must be 'escape_normal' or 'clamp', got '" +
        interior_policy + "'");
  }
  scene.modulation.relevance_threshold = relevance_threshold;
  scene.obstacles = std::move(obstacles);
  return scene;
}

py::dict EntryDict(const LibraryEntry& entry) {
  py::dict d;
  d["name"] = entry.name;
  d["envelope"] = entry.envelope_O;
  d["source"] = entry.source;
  d["file"] = entry.file;
  d["descriptor"] = ToString(entry.descriptor.from);
  py::dict preferences;
  const ObjectPreferences& p = entry.preferences;
  preferences["safety_factor"] =
      p.safety_factor ? py::cast(Eigen::VectorXd(*p.safety_factor))
                      : py::object(py::none());
  preferences["reactivity"] =
      p.reactivity ? py::cast(*p.reactivity) : py::object(py::none());
  preferences["tail_effect"] =
      p.tail_effect ? py::cast(*p.tail_effect) : py::object(py::none());
  d["preferences"] = preferences;
  return d;
}

// Recognizer::Recognize on an (N, 3) cluster seen from `viewpoint`.
py::dict Recognize(PyLibrary& self, const py::handle& points_object,
                   const std::vector<double>& viewpoint) {
  const Array points = Table(points_object, 3, "points");
  const Eigen::Matrix3Xd cluster =
      Eigen::Map<const Eigen::Matrix3Xd>(points.data(), 3, points.shape(0));
  if (!cluster.allFinite()) {
    throw py::value_error("points has non-finite coordinates");
  }
  const Eigen::VectorXd o = FiniteVector(viewpoint, "viewpoint");
  if (o.size() != 3) throw py::value_error("viewpoint must have 3 entries");
  RecognitionResult r;
  {
    py::gil_scoped_release release;
    r = self.Get().Recognize(cluster, o);
  }
  py::dict d;
  const bool recognised = r.status == RecognitionStatus::kRecognised;
  d["status"] = ToString(r.status);
  d["name"] = recognised
                  ? py::object(py::str(self.library.entry(r.model_index).name))
                  : py::object(py::none());
  d["pose"] = recognised ? py::cast(Eigen::Matrix4d(r.pose_CO.matrix()))
                         : py::object(py::none());
  d["obstacle"] =
      recognised
          ? py::cast(self.library.entry(r.model_index)
                         .PlacedObstacle(
                             r.pose_CO, self.library.entry(r.model_index).name))
          : py::object(py::none());
  d["fitness"] = r.fitness;
  d["inlier_fraction"] = r.inlier_fraction;
  d["coverage"] = r.coverage;
  d["rms"] = r.rms;
  d["candidates"] = r.candidates;
  d["time_ms"] = r.time_ms;
  d["reason"] = r.reason;
  return d;
}

}  // namespace
}  // namespace python
}  // namespace dsavoid

PYBIND11_MODULE(dsavoid, m) {
  using namespace dsavoid;
  using namespace dsavoid::python;
  m.doc() =
      "Dynamical-system obstacle avoidance (Khansari-Zadeh & Billard 2012): "
      "scenes, the modulated field over NumPy arrays, simulation, and "
      "obstacles fitted to point clouds.";

  // Unreadable files are OSError, every other bad input ValueError; the
  // message is the CLI's (`<file>: <field>: <problem>`).
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      const std::string what = e.what();
      if (what.find(": cannot read") != std::string::npos ||
          what.find(": cannot write") != std::string::npos ||
          what.find(": cannot create") != std::string::npos ||
          what.find("is not a folder") != std::string::npos) {
        PyErr_SetString(PyExc_OSError, e.what());
      } else {
        PyErr_SetString(PyExc_ValueError, e.what());
      }
    }
  });

  py::class_<DynamicObstacle>(m, "Obstacle",
                              "A convex obstacle with its pose, eta, rho and "
                              "tail effect (build with sphere() or "
                              "superellipsoid(), or from fit()).")
      .def_property_readonly("dimension", &DynamicObstacle::dimension)
      .def_property_readonly(
          "center",
          [](const DynamicObstacle& o) { return Eigen::VectorXd(o.center()); })
      .def_property_readonly("reactivity", &DynamicObstacle::reactivity)
      .def_property_readonly("tail_effect", &DynamicObstacle::tail_effect)
      .def(
          "gamma",
          [](const DynamicObstacle& o, const Eigen::VectorXd& x) {
            if (x.size() != o.dimension() || !x.allFinite()) {
              throw py::value_error("x must be " +
                                    std::to_string(o.dimension()) +
                                    " finite numbers");
            }
            return o.Gamma(Vec<Eigen::Dynamic>(x));
          },
          "Gamma(x) of Eq. (3) at a world point (inflated by eta).");

  m.def(
      "sphere",
      [](const std::vector<double>& center, double radius,
         std::optional<Eigen::MatrixXd> rotation, py::object safety_factor,
         double reactivity, bool tail_effect) {
        return Posed(
            std::make_unique<Sphere>(static_cast<int>(center.size()), radius),
            center, rotation, safety_factor, reactivity, tail_effect);
      },
      py::arg("center"), py::arg("radius"), py::arg("rotation") = py::none(),
      py::arg("safety_factor") = 1.0, py::arg("reactivity") = 1.0,
      py::arg("tail_effect") = true,
      "A sphere of `radius` at `center` (rotation: d x d matrix R_WO).");
  m.def(
      "superellipsoid",
      [](const std::vector<double>& center, const std::vector<double>& axes,
         std::optional<std::vector<double>> powers,
         std::optional<std::vector<double>> axes_negative,
         std::optional<std::vector<double>> powers_negative,
         std::optional<Eigen::MatrixXd> rotation, py::object safety_factor,
         double reactivity, bool tail_effect) {
        const std::vector<double> p =
            powers.value_or(std::vector<double>(axes.size(), 1.0));
        return Posed(std::make_unique<Superellipsoid>(
                         axes, p, axes_negative.value_or(axes),
                         powers_negative.value_or(p)),
                     center, rotation, safety_factor, reactivity, tail_effect);
      },
      py::arg("center"), py::arg("axes"), py::arg("powers") = py::none(),
      py::arg("axes_negative") = py::none(),
      py::arg("powers_negative") = py::none(), py::arg("rotation") = py::none(),
      py::arg("safety_factor") = 1.0, py::arg("reactivity") = 1.0,
      py::arg("tail_effect") = true,
      "A superellipsoid sum (x_i / a_i)^(2 p_i) = 1 (powers default 1: an "
      "ellipsoid; _negative values where x_i < 0).");

  py::class_<PyScene>(m, "Scene",
                      "A scene: obstacles, a nominal DS and the modulation "
                      "options (load_scene() or Scene(obstacles, target)).")
      .def(py::init([](std::vector<DynamicObstacle> obstacles,
                       const std::vector<double>& target, py::object gain,
                       std::optional<Eigen::MatrixXd> matrix,
                       const std::string& interior_policy,
                       double relevance_threshold) {
             return PyScene(BuildScene(std::move(obstacles), target, gain,
                                       matrix, interior_policy,
                                       relevance_threshold));
           }),
           py::arg("obstacles"), py::arg("target"), py::arg("gain") = 1.0,
           py::arg("matrix") = py::none(),
           py::arg("interior_policy") = "escape_normal",
           py::arg("relevance_threshold") = 0.0,
           "Linear DS f = -A (x - target), A = diag(gain) or `matrix`.")
      .def_property_readonly("dimension",
                             [](const PyScene& s) { return s.scene.dimension; })
      .def_property_readonly("obstacles",
                             [](const PyScene& s) { return s.scene.obstacles; })
      .def_property_readonly(
          "ds_type", [](const PyScene& s) { return s.dynamics->type_name(); })
      .def("field", &Field, py::arg("points"), py::arg("nominal") = false,
           py::arg("gamma") = false, py::arg("time") = 0.0,
           py::arg("threads") = 0,
           "Modulated velocities (N, d) at points (N, d) (Table 1, Eq. 27). "
           "With nominal and/or gamma: the tuple (velocity, nominal (N, d), "
           "gamma_min (N,)) of the requested arrays, in that order. Runs "
           "without the GIL on `threads` threads (0: all cores); the same "
           "numbers as `dsavoid field`.")
      .def("simulate", &Simulate, py::arg("starts") = py::none(),
           py::arg("duration") = py::none(), py::arg("dt") = py::none(),
           "Simulates the scene's `simulation` (or `starts` (N, d) with its "
           "settings or the defaults): {'trajectories': [{'t', 'x', "
           "'gamma_min'}], 'summary': the dict of `dsavoid simulate "
           "--summary`}.");

  m.def(
      "load_scene",
      [](const std::string& path) { return PyScene(LoadScene(path)); },
      py::arg("path"), "Reads a scene YAML file (the CLI's format).");
  py::class_<PyLibrary>(
      m, "Library",
      "An object library (a folder of entries, docs/library.md) "
      "and its recognizer")
      .def_property_readonly(
          "names",
          [](const PyLibrary& self) {
            std::vector<std::string> names;
            for (const LibraryEntry& e : self.library.entries()) {
              names.push_back(e.name);
            }
            return names;
          })
      .def_readonly("folder", &PyLibrary::folder)
      .def("__len__", [](const PyLibrary& self) { return self.library.size(); })
      .def(
          "entry",
          [](const PyLibrary& self, const std::string& name) {
            const int k = self.library.Find(name);
            if (k < 0) {
              throw py::key_error("no library entry '" + name + "' in " +
                                  self.folder);
            }
            return EntryDict(self.library.entry(k));
          },
          py::arg("name"),
          "The entry `name` as a dict: name, envelope (Obstacle in the "
          "object frame O), preferences, descriptor, source, file")
      .def("recognize", &Recognize, py::arg("points"),
           py::arg("viewpoint") = std::vector<double>{0.0, 0.0, 0.0},
           "Recognise one segmented cluster ((N, 3) array, frame C) seen "
           "from `viewpoint`: a dict with status, name (None unless "
           "recognised), pose (4 x 4 T_CO), obstacle (the entry's envelope "
           "placed at the pose, with its preferences), fitness, "
           "inlier_fraction, coverage, rms, candidates, time_ms, reason. "
           "The first call builds the recognizer. Releases the GIL.");
  m.def(
      "load_library",
      [](const std::string& folder) {
        auto library = std::make_unique<PyLibrary>();
        library->library = ObjectLibrary::Load(folder);
        library->folder = folder;
        return library;
      },
      py::arg("folder"),
      "Load an object library folder (every *.yaml entry, e.g. "
      "configs/library)");
  m.def("fit", &Fit, py::arg("cloud"), py::arg("config") = py::none(),
        "Runs the perception pipeline on an (N, 3) cloud (metres): "
        "{'obstacles': [Obstacle], 'obstacles_yaml': str, 'report': dict}. "
        "`config`: a perception.yaml path (default: built-in settings).");

  RegisterWorld(m);
  RegisterStream(m);
  RegisterValidate(m);
}
