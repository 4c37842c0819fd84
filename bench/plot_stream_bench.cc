// The stream run's outputs (plot/stream_overview.h, plot/depth_video.h) on
// the default stream scene (configs/streams/default.yaml, the cluttered
// desk): the overview figure of a 300-frame run, one depth frame with its
// envelope overlay, and what writing them costs (PNG encoding, one MJPEG
// video frame). docs/stream.md ("Overview figure and video") has the
// figures.
//
//   build/bin/plot_stream_bench --benchmark_min_time=1
//   build/bin/plot_stream_bench --sample=DIR   (writes DIR/overview.png and
//                                               DIR/overlay.png, no timing)
//
// The run is synthetic (no perception or control here): the true meshes are
// the scene's at each frame time, the "envelopes" bounding spheres of them
// (eta 1.1), the robot path a smooth arc from the scene's start to its
// target, its clearance the distance to the nearest bounding sphere.

#include <cmath>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "dsavoid/core/sphere.h"
#include "dsavoid/io/stream_scene.h"
#include "dsavoid/plot/depth_video.h"
#include "dsavoid/plot/image.h"
#include "dsavoid/plot/stream_overview.h"
#include "dsavoid/sensor/depth_renderer.h"

namespace dsavoid {
namespace {

using plot::DepthOverlayFrame;
using plot::Image;
using plot::OverviewSnapshot;
using plot::StreamOverviewInput;

constexpr int kFrames = 300;
constexpr int kRobotPoints = 5000;  // 10 s at 500 Hz

const StreamScene& Scene() {
  static const StreamScene scene = LoadStreamScene(
      std::string(DSAVOID_SOURCE_DIR) + "/configs/streams/default.yaml");
  return scene;
}

// The scene's objects at time t: meshes in W and their bounding spheres as
// envelopes (the desk excluded: it is the supporting plane).
OverviewSnapshot SnapshotAt(double t) {
  OverviewSnapshot snapshot;
  snapshot.time_s = t;
  for (const StreamObject& object : Scene().objects) {
    if (!IsPresent(object, t)) continue;
    const Eigen::Isometry3d X_WO = ObjectPose(object, t);
    Mesh mesh = object.mesh;
    for (Eigen::Index i = 0; i < mesh.vertices.cols(); ++i) {
      mesh.vertices.col(i) = X_WO * mesh.vertices.col(i);
    }
    if (object.name != "desk") {
      const Eigen::Vector3d c = mesh.vertices.rowwise().mean();
      const double r =
          (mesh.vertices.colwise() - c).colwise().norm().maxCoeff();
      Obstacle<3> envelope(std::make_unique<Sphere>(3, r));
      envelope.SetPose(c, Eigen::Matrix3d::Identity());
      envelope.set_safety_factor(1.1);
      snapshot.envelopes_W.push_back(std::move(envelope));
    }
    snapshot.true_meshes_W.push_back(std::move(mesh));
  }
  return snapshot;
}

const StreamOverviewInput& Run() {
  static const StreamOverviewInput input = [] {
    StreamOverviewInput run;
    run.title =
        "default scene (synthetic run, " + std::to_string(kFrames) + " frames)";
    const double rate = Scene().camera.rate;
    for (int k = 0; k < kFrames; ++k)
      run.snapshots.push_back(SnapshotAt(k / rate));
    const Eigen::Vector3d start = Scene().robot->start;
    const Eigen::Vector3d target = Scene().robot->target;
    run.robot_W.resize(3, kRobotPoints);
    run.clearance_m.resize(kRobotPoints);
    for (int i = 0; i < kRobotPoints; ++i) {
      const double s = static_cast<double>(i) / (kRobotPoints - 1);
      const int k = static_cast<int>(std::lround(s * (kFrames - 1)));
      Eigen::Vector3d p = start + s * (target - start);
      p.z() += 0.15 * std::sin(M_PI * s);
      run.robot_W.col(i) = p;
      double clearance = 1e9;
      for (const Obstacle<3>& e : run.snapshots[k].envelopes_W) {
        const double r =
            e.shape().SurfacePoint(Eigen::Vector3d::UnitX()).norm();
        clearance = std::min(clearance, (p - e.center()).norm() - r);
      }
      run.clearance_m[i] = clearance;
    }
    run.target_W = target;
    return run;
  }();
  return input;
}

// Depth of frame 60 (t = 2 s) of the scene, exact (no noise).
const DepthImage& Depth() {
  static const DepthImage depth = [] {
    StreamSceneRenderer renderer(Scene());
    renderer.SetTime(2.0);
    DepthImage image;
    renderer.RenderExact(&image);
    return image;
  }();
  return depth;
}

DepthOverlayFrame OverlayFrame() {
  const CameraSpec& camera = Scene().camera;
  DepthOverlayFrame frame;
  frame.depth_m = Depth().depth_m.data();
  frame.width = Depth().width;
  frame.height = Depth().height;
  frame.near_m = camera.range_min;
  frame.far_m = camera.range_max;
  frame.K << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1;
  frame.X_WC = camera.X_WC;
  frame.envelopes_W = SnapshotAt(2.0).envelopes_W;
  frame.time_s = 2.0;
  return frame;
}

void BM_StreamOverview(benchmark::State& state) {
  const StreamOverviewInput& input = Run();
  for (auto _ : state) {
    const Image image = plot::DrawStreamOverview(input);
    benchmark::DoNotOptimize(image.rgb.data());
  }
  state.SetLabel(std::to_string(input.snapshots.size()) + " snapshots, " +
                 std::to_string(input.robot_W.cols()) + " robot points");
}
BENCHMARK(BM_StreamOverview)->Unit(benchmark::kMillisecond)->UseRealTime();

// Baseline: the PNG encoding of the same figure (what writing it costs).
void BM_OverviewPng(benchmark::State& state) {
  const Image image = plot::DrawStreamOverview(Run());
  for (auto _ : state) {
    const std::vector<std::uint8_t> png = plot::EncodePng(image);
    benchmark::DoNotOptimize(png.data());
  }
}
BENCHMARK(BM_OverviewPng)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_DepthOverlay(benchmark::State& state) {
  DepthOverlayFrame frame = OverlayFrame();
  if (state.range(0) == 0) frame.envelopes_W.clear();
  for (auto _ : state) {
    const Image image = plot::RenderDepthOverlay(frame);
    benchmark::DoNotOptimize(image.rgb.data());
  }
  state.SetLabel(std::to_string(frame.envelopes_W.size()) + " envelopes, " +
                 std::to_string(frame.width) + "x" +
                 std::to_string(frame.height));
}
BENCHMARK(BM_DepthOverlay)
    ->ArgName("envelopes")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// One MJPEG frame appended to an AVI (in the temp folder).
void BM_VideoFrame(benchmark::State& state) {
  const Image image = plot::RenderDepthOverlay(OverlayFrame());
  const std::string path =
      (std::filesystem::temp_directory_path() / "dsavoid_plot_bench.avi")
          .string();
  {
    plot::DepthVideoWriter writer(path, image.width, image.height, 30.0);
    for (auto _ : state) writer.Write(image);
    writer.Close();
  }
  std::filesystem::remove(path);
}
BENCHMARK(BM_VideoFrame)->Unit(benchmark::kMillisecond)->UseRealTime();

// --sample=DIR: the figures of the benchmark, for docs/stream.md.
int WriteSample(const std::string& dir) {
  std::filesystem::create_directories(dir);
  plot::WritePng(plot::DrawStreamOverview(Run()), dir + "/overview.png");
  plot::WritePng(plot::RenderDepthOverlay(OverlayFrame()),
                 dir + "/overlay.png");
  std::cout << "wrote " << dir << "/overview.png and " << dir
            << "/overlay.png\n";
  return 0;
}

}  // namespace
}  // namespace dsavoid

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--sample=", 9) == 0) {
      return dsavoid::WriteSample(argv[i] + 9);
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
