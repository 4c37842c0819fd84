// Stream scenes in Python: load one, render its depth frames, and run the
// closed loop of `dsavoid stream` with the summary and trajectory back as
// a dict and arrays.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <system_error>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "dsavoid/io/input_error.h"
#include "dsavoid/io/stream_scene.h"
#include "dsavoid/library/library_perception.h"
#include "dsavoid/plot/image.h"
#include "dsavoid/plot/stream_overview.h"
#include "dsavoid/sensor/depth_renderer.h"
#include "dsavoid/stream/stream_figures.h"
#include "dsavoid/stream/stream_loop.h"
#include "dsavoid/stream/stream_output.h"
#include "dsavoid/stream/stream_recognition.h"
#include "python/bindings.h"

namespace dsavoid {
namespace python {
namespace {

namespace fs = std::filesystem;

constexpr int kMaxFrames = 10000000;

// A stream scene and its renderers (built at the first render_depth; the
// renderer is not thread-safe, hence the lock).
struct PyStreamScene {
  StreamScene scene;
  std::mutex render;
  std::unique_ptr<StreamSceneRenderer> noisy;
  std::unique_ptr<StreamSceneRenderer> exact;
  int noisy_threads = 0;
  int exact_threads = 0;
};

py::dict CameraDict(const CameraSpec& c) {
  py::dict d;
  d["width"] = c.width;
  d["height"] = c.height;
  d["fx"] = c.fx;
  d["fy"] = c.fy;
  d["cx"] = c.cx;
  d["cy"] = c.cy;
  d["rate"] = c.rate;
  d["latency"] = c.latency;
  d["range"] = py::make_tuple(c.range_min, c.range_max);
  d["noise"] = CameraNoiseModelName(c.noise.model);
  d["pose"] = Eigen::Matrix4d(c.X_WC.matrix());
  return d;
}

py::array_t<float> RenderDepth(PyStreamScene& self, double t, bool exact,
                               int threads) {
  if (!std::isfinite(t) || t < 0.0) {
    throw py::value_error("t must be a finite time >= 0 (s)");
  }
  if (threads < 0) throw py::value_error("threads must be >= 0");
  const CameraSpec& c = self.scene.camera;
  py::array_t<float> depth(
      {static_cast<py::ssize_t>(c.height), static_cast<py::ssize_t>(c.width)});
  {
    py::gil_scoped_release release;
    const std::lock_guard<std::mutex> lock(self.render);
    std::unique_ptr<StreamSceneRenderer>& renderer =
        exact ? self.exact : self.noisy;
    int& built_threads = exact ? self.exact_threads : self.noisy_threads;
    if (!renderer || built_threads != threads) {
      built_threads = threads;
      StreamScene scene = self.scene;
      if (exact) scene.camera.noise.model = CameraNoiseModel::kNone;
      DepthRenderOptions options;
      options.threads = threads;
      renderer = std::make_unique<StreamSceneRenderer>(scene, options);
    }
    // The seed of `dsavoid render --time t`.
    const std::uint64_t seed = renderer->FrameSeed(
        static_cast<int>(std::min(t * self.scene.camera.rate, 1e9)));
    DepthImage image;
    renderer->Render(t, seed, &image);
    std::copy(image.depth_m.begin(), image.depth_m.end(), depth.mutable_data());
  }
  return depth;
}

void MakeFolder(const std::string& dir, const char* what) {
  if (dir.empty()) throw py::value_error(std::string(what) + " is empty");
  std::error_code error;
  const fs::path path(dir);
  if (fs::exists(path, error) && !fs::is_directory(path, error)) {
    throw InputError(dir, kWholeFile, "is not a folder");
  }
  fs::create_directories(path, error);
  if (error) {
    throw InputError(dir, kWholeFile, "cannot create: " + error.message());
  }
}

py::dict TrajectoryArrays(const StreamResult& result) {
  const py::ssize_t m = static_cast<py::ssize_t>(result.trajectory.size());
  Array t(m), clearance(m), gamma(m), age(m);
  Array x({m, py::ssize_t{3}}), xdot({m, py::ssize_t{3}}),
      target({m, py::ssize_t{3}});
  py::array_t<bool> waiting(m), escaping(m);
  for (py::ssize_t i = 0; i < m; ++i) {
    const TrajectorySample& s = result.trajectory[i];
    t.mutable_at(i) = s.t;
    clearance.mutable_at(i) = s.clearance;
    gamma.mutable_at(i) = s.gamma_min;
    age.mutable_at(i) = s.world_age;
    waiting.mutable_at(i) = s.waiting;
    escaping.mutable_at(i) = s.escaping;
    for (int a = 0; a < 3; ++a) {
      x.mutable_at(i, a) = s.x[a];
      xdot.mutable_at(i, a) = s.xdot[a];
      target.mutable_at(i, a) = s.target[a];
    }
  }
  py::dict d;
  d["t"] = t;
  d["x"] = x;
  d["xdot"] = xdot;
  d["target"] = target;
  d["clearance"] = clearance;
  d["gamma_min"] = gamma;
  d["world_age"] = age;
  d["waiting"] = waiting;
  d["escaping"] = escaping;
  return d;
}

py::dict Stream(const py::object& scene_object, const py::object& frames,
                const py::object& out, const py::object& library_object,
                bool realtime, bool depth, int stride) {
  StreamScene owned;
  const StreamScene* scene = nullptr;
  if (py::isinstance<PyStreamScene>(scene_object)) {
    scene = &scene_object.cast<PyStreamScene&>().scene;
  } else if (py::isinstance<py::str>(scene_object) ||
             py::hasattr(scene_object, "__fspath__")) {
    owned = LoadStreamScene(
        py::str(py::module_::import("os").attr("fspath")(scene_object)));
    scene = &owned;
  } else {
    throw py::value_error(
        "scene must be a StreamScene (load_stream_scene) or a path");
  }
  if (!scene->robot) {
    throw InputError(scene->source_path, "robot",
                     "missing: the closed loop needs a robot (start, target, "
                     "ds); this scene is for `dsavoid render` only");
  }
  StreamOptions options;
  options.realtime = realtime;
  if (!frames.is_none()) {
    if (!py::isinstance<py::int_>(frames) ||
        py::isinstance<py::bool_>(frames)) {
      throw py::value_error("frames must be a whole number or None");
    }
    const long long n = frames.cast<long long>();
    if (n < 1 || n > kMaxFrames) {
      throw py::value_error("frames must be in [1, " +
                            std::to_string(kMaxFrames) + "], got " +
                            std::to_string(n));
    }
    options.frames = static_cast<int>(n);
  }
  if (stride < 1) throw py::value_error("trajectory_stride must be >= 1");
  options.trajectory_stride = stride;
  py::object keep_library;  // alive during the run
  PyLibrary* library = nullptr;
  if (!library_object.is_none()) {
    if (py::isinstance<PyLibrary>(library_object)) {
      keep_library = library_object;
    } else {
      keep_library = py::module_::import("dsavoid").attr("load_library")(
          py::module_::import("os").attr("fspath")(library_object));
    }
    library = &keep_library.cast<PyLibrary&>();
    if (library->library.size() == 0) {
      throw InputError(library->folder, kWholeFile,
                       "the library has no entry (*.yaml)");
    }
  }
  std::string out_dir;
  if (!out.is_none()) {
    out_dir = py::str(py::module_::import("os").attr("fspath")(out));
    MakeFolder(out_dir, "out");
  }
  StreamResult result;
  {
    py::gil_scoped_release release;
    if (library) {
      options.recognize = LibraryRecognizeFunction(
          library->library, library->Get(), scene->camera.X_WC);
    }
    StreamObserver observer;
    if (!out_dir.empty() && depth) {
      const std::string depth_dir = (fs::path(out_dir) / "depth").string();
      MakeFolder(depth_dir, "out");
      observer = DepthPngObserver(depth_dir);
    }
    result = RunStream(*scene, options, observer);
    if (!out_dir.empty()) {
      WriteStreamOutputs(result, options.realtime, out_dir);
      if (!result.snapshots.empty() && !result.trajectory.empty()) {
        plot::WritePng(
            plot::DrawStreamOverview(StreamOverviewOf(*scene, result)),
            (fs::path(out_dir) / "overview.png").string());
      }
    }
  }
  py::dict d = FromJson(StreamSummaryJson(result, options.realtime));
  d["trajectory"] = TrajectoryArrays(result);
  return d;
}

}  // namespace

void RegisterStream(py::module_& m) {
  py::class_<PyStreamScene>(
      m, "StreamScene",
      "A stream scene (docs/stream.md): a simulated depth camera, the true "
      "objects and their motion, the robot point (load_stream_scene).")
      .def_property_readonly(
          "path", [](const PyStreamScene& s) { return s.scene.source_path; })
      .def_property_readonly(
          "duration", [](const PyStreamScene& s) { return s.scene.duration; })
      .def_property_readonly(
          "frame_count",
          [](const PyStreamScene& s) {
            return static_cast<int>(
                       std::floor(s.scene.duration * s.scene.camera.rate)) +
                   1;
          })
      .def_property_readonly(
          "camera",
          [](const PyStreamScene& s) { return CameraDict(s.scene.camera); },
          "width, height, fx, fy, cx, cy, rate, latency, range, noise and "
          "pose (4 x 4 T_WC: the optical frame, z forward, y down, in W).")
      .def_property_readonly(
          "intrinsics",
          [](const PyStreamScene& s) {
            const CameraSpec& c = s.scene.camera;
            return py::make_tuple(c.fx, c.fy, c.cx, c.cy);
          },
          "(fx, fy, cx, cy) for ObjectPipeline.process(depth, intrinsics=)")
      .def_property_readonly("objects",
                             [](const PyStreamScene& s) {
                               std::vector<std::string> names;
                               for (const StreamObject& o : s.scene.objects) {
                                 names.push_back(o.name);
                               }
                               return names;
                             })
      .def_property_readonly("has_robot", [](const PyStreamScene& s) {
        return s.scene.robot.has_value();
      });
  m.def(
      "load_stream_scene",
      [](const py::object& path) {
        auto s = std::make_unique<PyStreamScene>();
        s->scene = LoadStreamScene(
            py::str(py::module_::import("os").attr("fspath")(path)));
        return s;
      },
      py::arg("path"), "Reads a stream scene YAML file (`dsavoid stream`'s).");
  m.def("render_depth", &RenderDepth, py::arg("scene"), py::arg("t"),
        py::arg("exact") = false, py::arg("threads") = 0,
        "The camera's depth image at time t (s): (height, width) float32 "
        "metres along the optical axis, NaN where there is no return; the "
        "sensor noise of the scene with the seed of `dsavoid render --time "
        "t` (exact=True: none, the range still applies). Releases the GIL.");
  m.def("stream", &Stream, py::arg("scene"), py::arg("frames") = py::none(),
        py::arg("out") = py::none(), py::arg("library") = py::none(),
        py::arg("realtime") = false, py::arg("depth") = false,
        py::arg("trajectory_stride") = 1,
        "Runs the closed loop of `dsavoid stream` on a StreamScene or a "
        "path: the first `frames` frames (None: the whole duration), "
        "recognising the objects of `library` (a Library or a folder). "
        "Returns the summary.json dict plus 'trajectory': {'t', 'x', "
        "'xdot', 'target' (M, 3), 'clearance', 'gamma_min', 'world_age', "
        "'waiting', 'escaping'}. With `out` also writes summary.json, "
        "trajectory.csv and overview.png there (depth=True: depth/*.png). "
        "Releases the GIL for the run.");
}

}  // namespace python
}  // namespace dsavoid
