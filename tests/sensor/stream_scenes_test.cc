// Every shipped stream scene (configs/streams/*.yaml) loads, renders a frame
// at its start and in the middle of its run, and has a robot whose start
// and target are outside every true object.

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "dsavoid/geometry/mesh_topology.h"
#include "dsavoid/io/stream_scene.h"
#include "dsavoid/sensor/depth_renderer.h"
#include "dsavoid/sensor/ground_truth.h"

namespace dsavoid {
namespace {

std::vector<std::string> ShippedScenes() {
  std::vector<std::string> paths;
  for (const auto& entry : std::filesystem::directory_iterator(
           std::string(DSAVOID_SOURCE_DIR) + "/configs/streams")) {
    if (entry.path().extension() == ".yaml") paths.push_back(entry.path());
  }
  std::sort(paths.begin(), paths.end());
  return paths;
}

TEST(StreamScenesTest, TheIssueScenesAreShipped) {
  const std::vector<std::string> paths = ShippedScenes();
  for (const char* name :
       {"default.yaml", "fig14_table_box.yaml", "fig15_moving_target.yaml",
        "fig16_moving_box_target.yaml", "fig17_thrown_ball.yaml"}) {
    EXPECT_TRUE(std::any_of(paths.begin(), paths.end(),
                            [&](const std::string& p) {
                              return std::filesystem::path(p).filename() ==
                                     name;
                            }))
        << name;
  }
}

TEST(StreamScenesTest, EveryShippedSceneLoadsAndRenders) {
  for (const std::string& path : ShippedScenes()) {
    SCOPED_TRACE(path);
    const StreamScene scene = LoadStreamScene(path);
    ASSERT_TRUE(scene.robot.has_value());
    ASSERT_FALSE(scene.objects.empty());
    for (const StreamObject& object : scene.objects) {
      for (const Mesh& part : SplitComponents(object.mesh)) {
        EXPECT_TRUE(IsClosed(part)) << object.name;
      }
    }
    StreamSceneRenderer renderer(scene);
    const int middle = renderer.FrameCount() / 2;
    for (int frame : {0, middle}) {
      const DepthImage image = renderer.RenderFrame(frame);
      EXPECT_EQ(image.width, scene.camera.width);
      // The desk or table fills a good part of the view.
      EXPECT_GT(image.ValidCount(), image.width * image.height / 5) << frame;
    }
    // Start and (every) target clear of the true objects.
    const GroundTruth truth(scene);
    const RobotSpec& robot = *scene.robot;
    EXPECT_GT(truth.Nearest(robot.start, 0.0).distance, 0.02);
    for (double t = 0.0; t <= scene.duration; t += 0.25) {
      EXPECT_GT(truth.Nearest(RobotTarget(robot, t), t).distance, 0.0)
          << "target at t = " << t;
    }
  }
}

}  // namespace
}  // namespace dsavoid
