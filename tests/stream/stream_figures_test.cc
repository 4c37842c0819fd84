#include "dsavoid/stream/stream_figures.h"

#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "common/temp_dir.h"
#include "dsavoid/core/sphere.h"
#include "dsavoid/io/stream_scene.h"

namespace dsavoid {
namespace {

StreamScene TinyScene() {
  return ParseStreamScene(
      "camera: {width: 80, height: 60, fx: 65, fy: 65, rate: 10,\n"
      "         position: [0, -1.0, 0.8], look_at: [0, 0, 0.1]}\n"
      "objects:\n"
      "  - {name: ball, primitive: sphere, radius: 0.05,\n"
      "     position: [0.2, 0, 0.1], motion: {velocity: [-0.1, 0, 0]}}\n"
      "  - {name: late, primitive: box, size: [0.1, 0.1, 0.1],\n"
      "     position: [0, 0.3, 0.05], appear: 0.5}\n"
      "robot: {start: [-0.4, 0, 0.2], target: [0.4, 0, 0.2],\n"
      "        ds: {type: linear, gain: [1, 1, 1]}}\n"
      "duration: 1\n",
      "tiny.yaml");
}

// A run of two frames, by hand: the ball moved 1 cm between them, the box
// absent in the first.
StreamResult TinyResult(const StreamScene& scene) {
  StreamResult result;
  result.scene = "tiny";
  for (int frame = 0; frame < 2; ++frame) {
    const double t = 0.1 * frame;
    ObstacleSnapshot snapshot;
    snapshot.frame = frame;
    snapshot.time = t;
    Obstacle<3> envelope(std::make_unique<Sphere>(3, 0.06));
    envelope.SetPose(Vec<3>(0.2 - 0.1 * t, 0.0, 0.1), Mat<3>::Identity());
    snapshot.obstacles.push_back(envelope);
    result.snapshots.push_back(snapshot);
    TruePoses poses;
    poses.frame = frame;
    poses.time = t;
    for (const StreamObject& object : scene.objects) {
      poses.present.push_back(IsPresent(object, t));
      poses.X_WO.push_back(ObjectPose(object, t));
    }
    result.true_poses.push_back(poses);
  }
  for (int i = 0; i < 3; ++i) {
    TrajectorySample s;
    s.t = 0.05 * i;
    s.x = Vec<3>(-0.4 + 0.02 * i, 0.0, 0.2);
    s.target = Vec<3>(0.4, 0.0, 0.2);
    s.clearance = i == 2 ? std::numeric_limits<double>::infinity() : 0.3;
    result.trajectory.push_back(s);
  }
  return result;
}

TEST(StreamFiguresTest, OverviewInputPosesTheTrueMeshesPerSnapshot) {
  const StreamScene scene = TinyScene();
  const StreamResult result = TinyResult(scene);
  const plot::StreamOverviewInput input = StreamOverviewOf(scene, result);
  ASSERT_EQ(input.snapshots.size(), 2u);
  // Only the ball is present at t = 0 and 0.1 (the box appears at 0.5).
  ASSERT_EQ(input.snapshots[1].true_meshes_W.size(), 1u);
  const Mesh& ball = input.snapshots[1].true_meshes_W[0];
  const Eigen::Vector3d centre = ball.vertices.rowwise().mean();
  EXPECT_NEAR(centre.x(), 0.2 - 0.1 * 0.1, 1e-9);
  EXPECT_NEAR(centre.z(), 0.1, 1e-9);
  EXPECT_EQ(input.snapshots[1].envelopes_W.size(), 1u);
  EXPECT_EQ(input.robot_W.cols(), 3);
  EXPECT_EQ(input.target_W.col(0), Eigen::Vector3d(0.4, 0.0, 0.2));
  // No true object nearby (+inf) is drawn as far, never as a NaN.
  EXPECT_TRUE(std::isfinite(input.clearance_m[2]));
  EXPECT_GT(input.clearance_m[2], input.clearance_scale_m);
  // The figure draws it.
  const plot::Image image = plot::DrawStreamOverview(input, 800, 400);
  EXPECT_EQ(image.width, 800);
}

TEST(StreamFiguresTest, OverviewNeedsSnapshotsAndATrajectory) {
  const StreamScene scene = TinyScene();
  StreamResult result = TinyResult(scene);
  result.trajectory.clear();
  EXPECT_THROW(StreamOverviewOf(scene, result), std::invalid_argument);
  result = TinyResult(scene);
  result.true_poses[0].present.pop_back();
  EXPECT_THROW(StreamOverviewOf(scene, result), std::invalid_argument);
}

TEST(StreamFiguresTest, VideoObserverWritesOneFramePerView) {
  const StreamScene scene = TinyScene();
  testing::TempDir dir;
  const std::string path = dir.path() + "/depth.avi";
  int next_calls = 0;
  {
    plot::DepthVideoWriter writer(path, scene.camera.width, scene.camera.height,
                                  scene.camera.rate);
    const StreamObserver observer = DepthVideoObserver(
        scene.camera, &writer, [&](const StreamFrameView&) { ++next_calls; });
    DepthImage depth;
    depth.width = scene.camera.width;
    depth.height = scene.camera.height;
    depth.depth_m.assign(depth.width * depth.height, 1.0f);
    depth.depth_m[0] = std::numeric_limits<float>::quiet_NaN();
    depth.depth_m[1] = 2.0f;
    const std::vector<Obstacle<3>> obstacles =
        TinyResult(scene).snapshots[0].obstacles;
    for (int k = 0; k < 3; ++k) {
      StreamFrameView view;
      view.frame = k;
      view.time = 0.1 * k;
      view.depth = &depth;
      view.X_WC = scene.camera.X_WC;
      view.obstacles = &obstacles;
      observer(view);
    }
    EXPECT_EQ(writer.frames(), 3);
    writer.Close();
  }
  EXPECT_EQ(next_calls, 3);
  EXPECT_GT(std::filesystem::file_size(path), 100u);
  EXPECT_THROW(DepthVideoObserver(scene.camera, nullptr),
               std::invalid_argument);
}

}  // namespace
}  // namespace dsavoid
