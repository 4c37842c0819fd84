// The recognizer's accuracy on the shipped library (configs/library), the
// table of docs/library.md ("Recognition accuracy"): single depth views of
// each entry's true surface at random poses, rendered with the Kinect-like
// depth camera (sensor/depth_renderer.h, sensor/depth_camera.h noise), and of
// objects that are not in the library (spheres, boxes, cylinders, a glass,
// scaled copies of the entries), all recognised against the whole library
// with the default options, as `dsavoid fit --library` does.
//
// ctest runs a few views per object (under ~40 s); the table of the docs is
//   RECOGNITION_EVAL_VIEWS=30 RECOGNITION_EVAL_UNKNOWN_VIEWS=10 \
//     build/bin/recognition_accuracy_test
// (fixed seeds: the same figures on every run on one build).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/quantile.h"
#include "dsavoid/core/constants.h"
#include "dsavoid/geometry/envelope_mesh.h"
#include "dsavoid/geometry/primitive_mesh.h"
#include "dsavoid/geometry/surface_sampling.h"
#include "dsavoid/library/library_perception.h"
#include "dsavoid/library/object_library.h"
#include "dsavoid/perception/recognition.h"
#include "dsavoid/sensor/depth_camera.h"
#include "dsavoid/sensor/depth_renderer.h"

namespace dsavoid {
namespace {

// How an object's pose error is measured: in its symmetry frame S (pose
// T_OS in O), the translation error is that of S's origin; the rotation
// error is the smallest angle of R_true^T R_est g over the proper
// rotations g (in S) that map the surface onto itself, or, for a surface
// of revolution about S's z axis, the angle between the two z axes (also
// against -z if `flip`).
struct Symmetry {
  Eigen::Isometry3d T_OS = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Matrix3d> rotations{Eigen::Matrix3d::Identity()};
  bool revolution = false;
  bool flip = false;
  std::string text;
};

struct EvalObject {
  std::string name;
  Mesh mesh_O;  // the true surface in O
  Symmetry symmetry;
  int entry = -1;  // library entry index, -1 if unknown
};

Eigen::Matrix3d Rot(double angle, const Eigen::Vector3d& axis) {
  return Eigen::AngleAxisd(angle, axis).toRotationMatrix();
}

// D2: identity and the half turns about x, y, z.
std::vector<Eigen::Matrix3d> D2() {
  return {Eigen::Matrix3d::Identity(), Rot(kPi, Eigen::Vector3d::UnitX()),
          Rot(kPi, Eigen::Vector3d::UnitY()),
          Rot(kPi, Eigen::Vector3d::UnitZ())};
}

// Quarter turns about `axis`, each optionally followed by a half turn
// about `perpendicular` (D4, 8 rotations) or not (C4).
std::vector<Eigen::Matrix3d> Quarter(const Eigen::Vector3d& axis,
                                     const Eigen::Vector3d* perpendicular) {
  std::vector<Eigen::Matrix3d> out;
  for (int k = 0; k < 4; ++k) {
    out.push_back(Rot(k * kPi / 2, axis));
    if (perpendicular != nullptr) {
      out.push_back(Rot(k * kPi / 2, axis) * Rot(kPi, *perpendicular));
    }
  }
  return out;
}

double RotationAngle(const Eigen::Matrix3d& r) {
  return std::acos(std::clamp(0.5 * (r.trace() - 1.0), -1.0, 1.0));
}

struct PoseError {
  double translation = 0.0;  // m
  double rotation = 0.0;     // rad
};

PoseError Error(const Symmetry& s, const Eigen::Isometry3d& est_CO,
                const Eigen::Isometry3d& true_CO) {
  const Eigen::Isometry3d est = est_CO * s.T_OS;
  const Eigen::Isometry3d truth = true_CO * s.T_OS;
  PoseError e;
  e.translation = (est.translation() - truth.translation()).norm();
  if (s.revolution) {
    const double c = est.linear().col(2).dot(truth.linear().col(2));
    e.rotation = std::acos(std::clamp(s.flip ? std::abs(c) : c, -1.0, 1.0));
    return e;
  }
  e.rotation = std::numeric_limits<double>::infinity();
  for (const Eigen::Matrix3d& g : s.rotations) {
    e.rotation = std::min(e.rotation, RotationAngle(truth.linear().transpose() *
                                                    est.linear() * g));
  }
  return e;
}

Eigen::Isometry3d EnvelopePose(const LibraryEntry& entry) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = entry.envelope_O.rotation();
  T.translation() = entry.envelope_O.center();
  return T;
}

Mesh Transformed(Mesh mesh, const Eigen::Isometry3d& T) {
  for (Eigen::Index i = 0; i < mesh.vertices.cols(); ++i) {
    mesh.vertices.col(i) = T * Eigen::Vector3d(mesh.vertices.col(i));
  }
  return mesh;
}

Mesh Scaled(Mesh mesh, double s) {
  mesh.vertices *= s;
  return mesh;
}

const ObjectLibrary& Library() {
  static const ObjectLibrary* library = new ObjectLibrary(ObjectLibrary::Load(
      std::string(DSAVOID_SOURCE_DIR) + "/configs/library"));
  return *library;
}

// The recognizer as `dsavoid fit --library` builds it (default options;
// RECOGNITION_EVAL_OPTIONS="field=value,..." changes some, to explore).
const Recognizer& TheRecognizer() {
  static const Recognizer* recognizer = [] {
    RecognitionOptions o;
    if (const char* env = std::getenv("RECOGNITION_EVAL_OPTIONS")) {
      std::string text = env;
      std::size_t at = 0;
      while (at < text.size()) {
        std::size_t end = text.find(',', at);
        if (end == std::string::npos) end = text.size();
        const std::string item = text.substr(at, end - at);
        const std::size_t eq = item.find('=');
        const std::string key = item.substr(0, eq);
        const double v = std::stod(item.substr(eq + 1));
        if (key == "min_fitness")
          o.min_fitness = v;
        else if (key == "ppf_scene_step_relative")
          o.ppf_scene_step_relative = v;
        else if (key == "pose_hypotheses")
          o.pose_hypotheses = int(v);
        else if (key == "rotation_starts")
          o.rotation_starts = int(v);
        else if (key == "refined_hypotheses")
          o.refined_hypotheses = int(v);
        else if (key == "inlier_sigmas")
          o.inlier_sigmas = v;
        else if (key == "max_rms_sigmas")
          o.max_rms_sigmas = v;
        else if (key == "icp_iterations")
          o.icp_iterations = int(v);
        else if (key == "max_cluster_points")
          o.max_cluster_points = int(v);
        else if (key == "coverage_min_cosine")
          o.coverage_min_cosine = v;
        else if (key == "coverage_radius_relative")
          o.coverage_radius_relative = v;
        else
          ADD_FAILURE() << "RECOGNITION_EVAL_OPTIONS: unknown " << key;
        at = end + 1;
      }
    }
    return new Recognizer(MakeRecognitionModels(Library()), o);
  }();
  return *recognizer;
}

// CPU time of the calling thread, ms (the machine is shared: wall time
// counts other processes).
double ThreadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) +
         1e-6 * static_cast<double>(t.tv_nsec);
}

// The entries with a true surface a camera can see whole: the envelope
// surface for envelope entries (drawer, mug, box: the model IS that
// surface), the procedural meshes of scripts/library_fixtures.sh for can
// and carton (in O: cylinder axis z, box long axis x, as their stored
// samples show). The 6 x 6 m table is left out: no view within the
// camera's 4 m range shows it whole.
std::vector<EvalObject> LibraryObjects() {
  const ObjectLibrary& library = Library();
  std::vector<EvalObject> out;
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  for (int k = 0; k < library.size(); ++k) {
    const LibraryEntry& e = library.entry(k);
    EvalObject o;
    o.name = e.name;
    o.entry = k;
    if (e.name == "drawer" || e.name == "box") {
      o.mesh_O = SurfaceMesh(e.envelope_O, 160, 320);
      o.symmetry.T_OS = EnvelopePose(e);
      o.symmetry.rotations = D2();
      o.symmetry.text = "D2 (half turns about its axes)";
    } else if (e.name == "mug") {
      o.mesh_O = SurfaceMesh(e.envelope_O, 160, 320);
      o.symmetry.T_OS = EnvelopePose(e);
      const Eigen::Vector3d y = Eigen::Vector3d::UnitY();
      o.symmetry.rotations = Quarter(y, nullptr);
      o.symmetry.text = "C4 (quarter turns about y)";
    } else if (e.name == "can") {
      o.mesh_O = CylinderMesh(0.034, 0.102, 96);
      o.symmetry.revolution = true;
      o.symmetry.flip = true;
      o.symmetry.text = "revolution about z, and upside down";
    } else if (e.name == "carton") {
      o.mesh_O = BoxMesh(Eigen::Vector3d(0.195, 0.07, 0.07));
      o.symmetry.rotations = Quarter(x, &z);
      o.symmetry.text = "D4 (quarter turns about x, upside down)";
    } else {
      continue;
    }
    out.push_back(std::move(o));
  }
  return out;
}

std::vector<EvalObject> UnknownObjects() {
  std::vector<EvalObject> out;
  const auto add = [&](std::string name, Mesh mesh) {
    EvalObject o;
    o.name = std::move(name);
    o.mesh_O = std::move(mesh);
    out.push_back(std::move(o));
  };
  for (double r : {0.03, 0.045, 0.06, 0.08, 0.12}) {
    add("sphere r" + std::to_string(r).substr(0, 5), SphereMesh(r, 32, 64));
  }
  add("box 10x8x6", BoxMesh(Eigen::Vector3d(0.10, 0.08, 0.06)));
  add("box 5x5x5", BoxMesh(Eigen::Vector3d(0.05, 0.05, 0.05)));
  add("box 20x15x10", BoxMesh(Eigen::Vector3d(0.20, 0.15, 0.10)));
  add("box 30x20x15", BoxMesh(Eigen::Vector3d(0.30, 0.20, 0.15)));
  add("box 7x7x12", BoxMesh(Eigen::Vector3d(0.07, 0.07, 0.12)));
  add("box 24x36x12", BoxMesh(Eigen::Vector3d(0.24, 0.36, 0.12)));
  add("cyl r2 h24", CylinderMesh(0.02, 0.24, 64));
  add("cyl r5 h10", CylinderMesh(0.05, 0.10, 64));
  add("cyl r3.4 h20", CylinderMesh(0.034, 0.20, 64));
  add("cyl r6 h6", CylinderMesh(0.06, 0.06, 64));
  MugSize glass;
  glass.handle = false;
  add("glass", MugMesh(glass));
  struct ScaledEntry {
    std::string name;
    double scale;
  };
  const std::vector<EvalObject> entries = LibraryObjects();
  for (const ScaledEntry& s : std::vector<ScaledEntry>{{"can", 0.8},
                                                       {"can", 1.25},
                                                       {"carton", 0.8},
                                                       {"carton", 1.25},
                                                       {"mug", 0.8},
                                                       {"mug", 1.25},
                                                       {"box", 0.8}}) {
    for (const EvalObject& o : entries) {
      if (o.name != s.name) continue;
      add(s.name + " x" + std::to_string(s.scale).substr(0, 4),
          Scaled(o.mesh_O, s.scale));
    }
  }
  return out;
}

struct View {
  Eigen::Matrix3Xd points_C;
  Eigen::Isometry3d pose_CO = Eigen::Isometry3d::Identity();
  double visible_fraction = 0.0;  // share of the surface area seen
};

double Diagonal(const Mesh& mesh) {
  return (mesh.vertices.rowwise().maxCoeff() -
          mesh.vertices.rowwise().minCoeff())
      .norm();
}

// One view: a uniform random rotation, the centre at range
// max(0.6, 1.1 diagonal) + U(0, 0.4) m within 12 degrees of the optical
// axis (so that the object is in the picture), Kinect noise (axial
// 0.0012 + 0.0019 (z - 0.4)^2, lateral 0.8 px, 1/8 px disparity steps).
View RenderView(const EvalObject& object, std::mt19937* rng,
                std::uint64_t noise_seed) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::normal_distribution<double> normal;
  View view;
  Eigen::Quaterniond q(normal(*rng), normal(*rng), normal(*rng), normal(*rng));
  view.pose_CO.linear() = q.normalized().toRotationMatrix();
  const double diagonal = Diagonal(object.mesh_O);
  const double range = std::max(0.6, 1.1 * diagonal) + 0.4 * u01(*rng);
  const double tilt = 12.0 * kPi / 180.0 * std::sqrt(u01(*rng));
  const double azimuth = 2 * kPi * u01(*rng);
  view.pose_CO.translation() =
      range * Eigen::Vector3d(std::sin(tilt) * std::cos(azimuth),
                              std::sin(tilt) * std::sin(azimuth),
                              std::cos(tilt));
  DepthCamera camera;
  DepthRenderer renderer(camera.intrinsics);
  const int instance = renderer.AddInstance(renderer.AddMesh(object.mesh_O));
  renderer.SetInstancePose(instance, view.pose_CO);
  renderer.Commit();
  DepthImage exact = renderer.Render(Eigen::Isometry3d::Identity());
  // The visible share of the surface: area-uniform samples that face the
  // camera and are not behind the rendered depth.
  const SurfaceSamples samples = SampleMeshSurface(object.mesh_O, 3000, 5);
  int seen = 0;
  for (Eigen::Index i = 0; i < samples.points.cols(); ++i) {
    const Eigen::Vector3d p =
        view.pose_CO * Eigen::Vector3d(samples.points.col(i));
    if ((view.pose_CO.linear() * samples.normals.col(i)).dot(p) >= 0.0)
      continue;
    const auto uv = Project(camera.intrinsics, p);
    if (!uv) continue;
    const int col = static_cast<int>(std::lround(uv->x()));
    const int row = static_cast<int>(std::lround(uv->y()));
    if (col < 0 || row < 0 || col >= exact.width || row >= exact.height)
      continue;
    const float d = exact.at(row, col);
    if (d > 0.0f && std::isfinite(d) && p.z() < d + 0.003) ++seen;
  }
  view.visible_fraction = double(seen) / double(samples.points.cols());
  ApplyDepthNoise(camera, noise_seed, &exact);
  view.points_C = DepthImageToCloud(exact, camera.intrinsics).points;
  return view;
}

using testing::Quantile;

int EnvInt(const char* name, int fallback) {
  const char* env = std::getenv(name);
  return env != nullptr ? std::max(1, std::atoi(env)) : fallback;
}

constexpr double kMaxTranslation = 0.01;           // m
constexpr double kMaxRotation = 10.0 * kPi / 180;  // rad
constexpr double kMinVisible = 0.30;

TEST(RecognitionAccuracyTest, LibraryViewsAndUnknownObjects) {
  const int views = EnvInt("RECOGNITION_EVAL_VIEWS", 6);
  const int unknown_views = EnvInt("RECOGNITION_EVAL_UNKNOWN_VIEWS", 2);
  const Recognizer& recognizer = TheRecognizer();
  std::vector<double> times, wall;  // CPU and wall ms per cluster
  std::printf("%-8s %5s %6s %9s %6s %6s %7s %7s %7s %7s  %s\n", "entry",
              "views", "vis30", "right30", "right", "wrong", "t_med", "t_p90",
              "r_med", "r_p90", "symmetry");
  int right30_total = 0, views30_total = 0, wrong_total = 0;
  int entry_seed = 0;
  for (const EvalObject& o : LibraryObjects()) {
    std::mt19937 rng(1000 + entry_seed);
    int right = 0, right30 = 0, views30 = 0, wrong = 0;
    std::vector<double> et, er;
    for (int t = 0; t < views; ++t) {
      const View v = RenderView(o, &rng, 7000 + 100 * entry_seed + t);
      const double cpu0 = ThreadCpuMs();
      const RecognitionResult r = recognizer.Recognize(v.points_C);
      times.push_back(ThreadCpuMs() - cpu0);
      wall.push_back(r.time_ms);
      const bool counted = v.visible_fraction >= kMinVisible;
      views30 += counted;
      bool ok = false;
      if (r.status == RecognitionStatus::kRecognised) {
        if (r.model_index != o.entry) {
          ++wrong;
        } else {
          const PoseError e = Error(o.symmetry, r.pose_CO, v.pose_CO);
          et.push_back(e.translation);
          er.push_back(e.rotation);
          ok = e.translation <= kMaxTranslation && e.rotation <= kMaxRotation;
          if (!ok) ++wrong;
        }
      }
      if (std::getenv("RECOGNITION_EVAL_VERBOSE") != nullptr) {
        std::printf(
            "  %s view %d vis %.2f: %s fit %.3f inl %.3f cov %.3f rms %.4f "
            "sigma %.4f tau %.4f ms %.1f\n",
            o.name.c_str(), t, v.visible_fraction, ToString(r.status),
            r.fitness, r.inlier_fraction, r.coverage, r.rms, r.noise_sigma,
            r.inlier_distance, ThreadCpuMs() - cpu0);
      }
      right += ok;
      right30 += ok && counted;
    }
    std::printf("%-8s %5d %6d %9.2f %6.2f %6.2f %7.1f %7.1f %7.1f %7.1f  %s\n",
                o.name.c_str(), views, views30,
                views30 > 0 ? double(right30) / views30 : 0.0,
                double(right) / views, double(wrong) / views,
                1e3 * Quantile(et, 0.5), 1e3 * Quantile(et, 0.9),
                Quantile(er, 0.5) * 180 / kPi, Quantile(er, 0.9) * 180 / kPi,
                o.symmetry.text.c_str());
    right30_total += right30;
    views30_total += views30;
    wrong_total += wrong;
    ++entry_seed;
  }
  int accepted_total = 0, unknown_total = 0, unknown_seed = 0;
  std::printf("%-14s %5s %8s  %s\n", "unknown", "views", "accepted", "as");
  for (const EvalObject& o : UnknownObjects()) {
    std::mt19937 rng(5000 + unknown_seed);
    int accepted = 0;
    std::string as;
    for (int t = 0; t < unknown_views; ++t) {
      const View v = RenderView(o, &rng, 9000 + 100 * unknown_seed + t);
      const double cpu0 = ThreadCpuMs();
      const RecognitionResult r = recognizer.Recognize(v.points_C);
      times.push_back(ThreadCpuMs() - cpu0);
      wall.push_back(r.time_ms);
      if (std::getenv("RECOGNITION_EVAL_VERBOSE") != nullptr) {
        std::printf(
            "  %s view %d: %s best %d fit %.3f inl %.3f cov %.3f rms %.4f "
            "sigma %.4f tau %.4f ms %.1f\n",
            o.name.c_str(), t, ToString(r.status), r.best_model_index,
            r.fitness, r.inlier_fraction, r.coverage, r.rms, r.noise_sigma,
            r.inlier_distance, ThreadCpuMs() - cpu0);
      }
      if (r.status == RecognitionStatus::kRecognised) {
        ++accepted;
        as += " " + Library().entry(r.model_index).name;
      }
    }
    std::printf("%-14s %5d %8d %s\n", o.name.c_str(), unknown_views, accepted,
                as.c_str());
    accepted_total += accepted;
    unknown_total += unknown_views;
    ++unknown_seed;
  }
  std::printf(
      "library views >= 30%% visible: %d / %d right; wrong accepted %d; "
      "unknown accepted %d / %d; time per cluster median %.1f ms, p90 %.1f "
      "ms CPU (wall %.1f, %.1f)\n",
      right30_total, views30_total, wrong_total, accepted_total, unknown_total,
      Quantile(times, 0.5), Quantile(times, 0.9), Quantile(wall, 0.5),
      Quantile(wall, 0.9));
  RecordProperty("right30", right30_total);
  // The targets of issue 9: no unknown object accepted, no library view
  // accepted with a wrong entry or pose, >= 90% right where >= 30% of the
  // object is visible.
  EXPECT_EQ(accepted_total, 0);
  EXPECT_EQ(wrong_total, 0);
  ASSERT_GT(views30_total, 0);
  EXPECT_GE(double(right30_total) / views30_total, 0.9);
}

}  // namespace
}  // namespace dsavoid
