#include "dsavoid/stream/stream_figures.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <utility>

namespace dsavoid {

namespace {

// The clearance drawn for a step with no true object (+inf): far above any
// colour scale.
constexpr double kNoObjectClearance = 1e3;

}  // namespace

plot::StreamOverviewInput StreamOverviewOf(const StreamScene& scene,
                                           const StreamResult& result) {
  if (result.snapshots.empty() || result.trajectory.empty()) {
    throw std::invalid_argument(
        "StreamOverviewOf: the run kept no snapshot or trajectory");
  }
  plot::StreamOverviewInput input;
  input.title = result.scene;
  // The true poses by frame, to pair with the snapshots.
  std::size_t pose = 0;
  for (const ObstacleSnapshot& snapshot : result.snapshots) {
    plot::OverviewSnapshot out;
    out.time_s = snapshot.time;
    out.envelopes_W = snapshot.obstacles;
    while (pose < result.true_poses.size() &&
           result.true_poses[pose].frame < snapshot.frame) {
      ++pose;
    }
    if (pose < result.true_poses.size() &&
        result.true_poses[pose].frame == snapshot.frame) {
      const TruePoses& poses = result.true_poses[pose];
      if (poses.present.size() != scene.objects.size()) {
        throw std::invalid_argument(
            "StreamOverviewOf: the scene does not match the run");
      }
      for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        if (!poses.present[i]) continue;
        Mesh mesh = scene.objects[i].mesh;
        for (Eigen::Index j = 0; j < mesh.vertices.cols(); ++j) {
          mesh.vertices.col(j) = poses.X_WO[i] * mesh.vertices.col(j);
        }
        out.true_meshes_W.push_back(std::move(mesh));
      }
    }
    input.snapshots.push_back(std::move(out));
  }
  const Eigen::Index n = static_cast<Eigen::Index>(result.trajectory.size());
  input.robot_W.resize(3, n);
  input.target_W.resize(3, n);
  input.clearance_m.resize(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    const TrajectorySample& s = result.trajectory[static_cast<std::size_t>(i)];
    input.robot_W.col(i) = s.x;
    input.target_W.col(i) = s.target;
    input.clearance_m[static_cast<std::size_t>(i)] =
        std::isfinite(s.clearance) ? s.clearance : kNoObjectClearance;
  }
  return input;
}

StreamObserver DepthVideoObserver(const CameraSpec& camera,
                                  plot::DepthVideoWriter* writer,
                                  StreamObserver next) {
  if (writer == nullptr) {
    throw std::invalid_argument("DepthVideoObserver: no writer");
  }
  struct Scale {
    bool set = false;
    double near_m = 0.0;
    double far_m = 0.0;
  };
  auto scale = std::make_shared<Scale>();
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  K(0, 0) = camera.fx;
  K(1, 1) = camera.fy;
  K(0, 2) = camera.cx;
  K(1, 2) = camera.cy;
  const double range_min = camera.range_min;
  const double range_max = camera.range_max;
  return [writer, scale, K, range_min, range_max,
          next = std::move(next)](const StreamFrameView& view) {
    if (view.depth != nullptr && view.obstacles != nullptr) {
      const DepthImage& depth = *view.depth;
      if (!scale->set) {
        // The colour scale: the depths of the first frame with returns
        // (the camera's range if it has none), kept for the whole video.
        double lo = std::numeric_limits<double>::infinity();
        double hi = -lo;
        for (float z : depth.depth_m) {
          if (!std::isfinite(z)) continue;
          lo = std::min(lo, static_cast<double>(z));
          hi = std::max(hi, static_cast<double>(z));
        }
        if (lo < hi) {
          scale->near_m = lo;
          scale->far_m = hi;
          scale->set = true;
        } else {
          scale->near_m = range_min;
          scale->far_m = range_max;
        }
      }
      plot::DepthOverlayFrame frame;
      frame.depth_m = depth.depth_m.data();
      frame.width = depth.width;
      frame.height = depth.height;
      frame.near_m = scale->near_m;
      frame.far_m = scale->far_m;
      frame.K = K;
      frame.X_WC = view.X_WC;
      frame.envelopes_W = *view.obstacles;
      frame.time_s = view.time;
      writer->Write(plot::RenderDepthOverlay(frame));
    }
    if (next) next(view);
  };
}

}  // namespace dsavoid
