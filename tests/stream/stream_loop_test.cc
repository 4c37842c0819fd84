#include "dsavoid/stream/stream_loop.h"

#include <cmath>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/shared_data.h"
#include "common/temp_dir.h"
#include "dsavoid/io/pcd_writer.h"
#include "dsavoid/io/point_cloud.h"
#include "dsavoid/io/recorded_frames.h"
#include "dsavoid/io/stream_scene.h"
#include "dsavoid/sensor/depth_renderer.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;

// A small, fast scene: a 160 x 120 camera over a table with a ball; the
// robot passes beside the ball. `extra_objects` are appended.
StreamScene SmallScene(const std::string& extra_objects = "",
                       double duration = 1.0,
                       const std::string& robot =
                           "{start: [-0.35, 0.05, 0.12], target: [0.35, 0.05, "
                           "0.12], ds: {type: linear, gain: [2, 2, 2]}}") {
  return ParseStreamScene(
      "camera: {width: 160, height: 120, fx: 131.25, fy: 131.25, rate: 30,\n"
      "         position: [0, -1.0, 0.8], look_at: [0, 0, 0.1], latency: "
      "0.03,\n"
      "         noise: {model: kinect, dropout: 0.01}}\n"
      "objects:\n"
      "  - {name: table, primitive: box, size: [1.0, 0.8, 0.04],\n"
      "     position: [0, 0, -0.02]}\n"
      "  - {name: ball, primitive: sphere, radius: 0.06, position: [0, 0.1, "
      "0.06]}\n" +
          extra_objects + "robot: " + robot +
          "\n"
          "duration: " +
          std::to_string(duration) + "\nseed: 3\n",
      "small.yaml");
}

TEST(StreamLoopTest, RunsTheSmallSceneSafely) {
  const StreamScene scene = SmallScene();
  int observed = 0;
  const StreamResult r =
      RunStream(scene, StreamOptions(), [&](const StreamFrameView& view) {
        EXPECT_EQ(view.frame, observed);
        EXPECT_EQ(view.depth->width, 160);
        EXPECT_EQ(view.depth->height, 120);
        EXPECT_NE(view.obstacles, nullptr);
        ++observed;
      });
  // Frames 0..29 of 1 s; frame 30 would be visible after the end.
  EXPECT_EQ(r.frames, 30);
  EXPECT_EQ(observed, 30);
  EXPECT_EQ(r.control_steps, 500);
  EXPECT_EQ(r.penetrations, 0);
  EXPECT_GT(r.min_clearance_m, 0.0);
  EXPECT_FALSE(r.target_unreachable);
  // Small clusters are completed along the viewing rays
  // (AppendSmallClusters), except the fragments of the table (its far
  // edge's noise): those never cover the target.
  EXPECT_EQ(r.target_unreachable_steps, 0);
  EXPECT_EQ(r.snapshots.size(), 30u);
  EXPECT_EQ(r.true_poses.size(), 30u);
  EXPECT_EQ(r.trajectory.size(), 501u);  // every step and the final state
  // The robot waits for the first world (frame 0, visible at 0.03 s).
  EXPECT_EQ(r.faults.waiting_steps, 15);
  bool table = false;
  bool ball = false;
  for (const StreamTrack& track : r.tracks) {
    if (track.label == "table") table = true;
    if (track.nearest_object == "ball" && track.frames >= 25) ball = true;
  }
  EXPECT_TRUE(table);
  EXPECT_TRUE(ball);
  EXPECT_FALSE(r.snapshots.back().obstacles.empty());
  EXPECT_GT(r.perception_hz, 0.0);
  EXPECT_GT(r.control_hz, 0.0);
  EXPECT_EQ(r.control_step_us.count, 500);
}

TEST(StreamLoopTest, ReportsATargetInsideAnEnvelopeAsUnreachable) {
  // The target is the ball's centre: the robot waits outside the ball's
  // inflated envelope; the run did not stall, its target was unreachable.
  const StreamScene scene = SmallScene(
      "", 1.0,
      "{start: [-0.35, 0.1, 0.06], target: [0, 0.1, 0.06], ds: {type: "
      "linear, gain: [2, 2, 2]}}");
  const StreamResult r = RunStream(scene, StreamOptions());
  EXPECT_FALSE(r.reached);
  EXPECT_TRUE(r.target_unreachable);
  EXPECT_GT(r.target_unreachable_steps, 0);
  EXPECT_EQ(r.escapes, 0);
  EXPECT_EQ(r.penetrations, 0);
}

TEST(StreamLoopTest, IsDeterministic) {
  StreamOptions options;
  options.frames = 12;
  const StreamScene scene = SmallScene();
  const StreamResult a = RunStream(scene, options);
  const StreamResult b = RunStream(scene, options);
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  for (size_t i = 0; i < a.trajectory.size(); ++i) {
    EXPECT_EQ(a.trajectory[i].x, b.trajectory[i].x) << i;
    EXPECT_EQ(a.trajectory[i].world_age, b.trajectory[i].world_age) << i;
  }
  EXPECT_EQ(a.control_steps, 200);
}

TEST(StreamLoopTest, CountsFaultsAndStaysSafe) {
  StreamOptions options;
  options.faults = {{3, FrameFault::kDrop, 0.0},
                    {5, FrameFault::kBlank, 0.0},
                    {7, FrameFault::kNan, 0.0},
                    {9, FrameFault::kDelay, 0.1}};
  const StreamResult r = RunStream(SmallScene(), options);
  EXPECT_EQ(r.faults.dropped_frames, 1);
  EXPECT_EQ(r.faults.empty_frames, 1);
  EXPECT_EQ(r.faults.corrupt_frames, 1);
  EXPECT_GT(r.faults.invalid_pixels, 100);
  EXPECT_EQ(r.faults.late_frames, 1);
  EXPECT_EQ(r.faults.perception_failures, 0);
  EXPECT_EQ(r.frames, 29);  // the dropped one is not delivered
  EXPECT_EQ(r.penetrations, 0);
  // The late frame 9 (0.3 + 0.03 + 0.1 s) holds frames 10-12 back: the
  // world the controller sees ages meanwhile.
  double max_age = 0.0;
  for (const TrajectorySample& s : r.trajectory) {
    if (s.t > 0.3 && s.t < 0.5) max_age = std::max(max_age, s.world_age);
  }
  EXPECT_GT(max_age, 0.1);
  EXPECT_LT(max_age, 0.5);  // still within max_world_age: it kept moving
}

TEST(StreamLoopTest, ObjectAppearingInsideTheMarginIsCountedAndLeftSafely) {
  // The robot is parked at its target; at t = 0.4 s a box appears with its
  // face 1.5 cm from it.
  const StreamScene scene = SmallScene(
      "  - {name: intruder, primitive: box, size: [0.1, 0.1, 0.1],\n"
      "     position: [0.065, -0.2, 0.15], appear: 0.4}\n",
      1.2,
      "{start: [0, -0.2, 0.15], target: [0, -0.2, 0.15], ds: {type: linear, "
      "gain: [1, 1, 1]}}");
  const StreamResult r = RunStream(scene, StreamOptions());
  EXPECT_GE(r.faults.inside_margin, 1);
  EXPECT_GT(r.faults.inside_steps, 0);
  EXPECT_EQ(r.penetrations, 0);
  // It left the inflated envelope again.
  EXPECT_GE(r.trajectory.back().gamma_min, 1.0);
}

TEST(StreamLoopTest, RejectsASceneWithoutRobotAndBadOptions) {
  const StreamScene no_robot = ParseStreamScene("objects: []\n", "r.yaml");
  EXPECT_THAT([&] { RunStream(no_robot, StreamOptions()); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("r.yaml: robot")));
  StreamOptions options;
  options.frames = -1;
  EXPECT_THAT(
      [&] { RunStream(SmallScene(), options); },
      ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("frames")));
  options = StreamOptions();
  options.faults = {{2, FrameFault::kDelay, 0.0}};
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("faults[0].delay"));
  options.faults = {{-1, FrameFault::kDrop, 0.0}};
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("faults[0].frame"));
  options = StreamOptions();
  options.trajectory_stride = 0;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("trajectory_stride"));
}

TEST(StreamLoopTest, RealtimeRunsAtWallPace) {
  StreamOptions options;
  options.realtime = true;
  options.frames = 6;  // 0.2 s
  const StreamResult r = RunStream(SmallScene(), options);
  EXPECT_GE(r.wall_s, 0.2 - 1e-3);
  EXPECT_EQ(r.control_steps, 100);
  EXPECT_EQ(r.penetrations, 0);
  EXPECT_EQ(r.frames + r.faults.dropped_frames, 6);
}

// Writes frames 0..n-1 of `scene` as organized PCDs in W (VIEWPOINT = the
// camera), as `dsavoid render --pcd` does, named with timestamps 1/30 s
// apart when `stamped`, else cloud_<k>.pcd.
void WriteSequence(const StreamScene& scene, int n, bool stamped,
                   const std::string& dir) {
  StreamSceneRenderer renderer(scene);
  for (int k = 0; k < n; ++k) {
    const DepthImage image = renderer.RenderFrame(k);
    char name[64];
    if (stamped) {
      // 12:00:00 + k / 30 s, 6 decimals.
      std::snprintf(name, sizeof(name), "frame_20121214T1200%02d.%06d.pcd",
                    k / 30, static_cast<int>((k % 30) * 1e6 / 30.0));
    } else {
      std::snprintf(name, sizeof(name), "cloud_%03d.pcd", k);
    }
    PcdWriteOptions options;
    options.format = PcdFormat::kBinaryCompressed;
    WritePcd(DepthImageToCloud(image, renderer.camera().intrinsics,
                               renderer.camera().X_WC),
             dir + "/" + name, options);
  }
}

TEST(StreamReplayTest, ReplaysARenderedSequenceWithTheRobot) {
  const StreamScene scene = SmallScene();
  testing::TempDir dir;
  WriteSequence(scene, 12, true, dir.path());
  dir.Write("notes.txt", "not a frame\n");  // ignored: not .pcd
  ReplayInput input;
  input.source = dir.path();
  input.frames = ListRecordedFrames(dir.path(), 30.0);
  ASSERT_EQ(input.frames.size(), 12u);
  EXPECT_NEAR(input.frames[11].time_s, 11.0 / 30.0, 1e-5);
  input.robot = scene.robot;
  input.latency = 0.03;
  int observed = 0;
  const StreamResult r =
      RunReplay(input, StreamOptions(), [&](const StreamFrameView& view) {
        EXPECT_EQ(view.depth, nullptr);
        ASSERT_NE(view.cloud, nullptr);
        EXPECT_TRUE(view.cloud->organized);
        EXPECT_EQ(view.cloud->width, 160);
        ++observed;
      });
  EXPECT_TRUE(r.replay);
  EXPECT_FALSE(r.ground_truth);
  EXPECT_TRUE(r.has_robot);
  EXPECT_EQ(r.frames, 12);
  EXPECT_EQ(observed, 12);
  EXPECT_EQ(r.load_ms.count, 12);
  EXPECT_EQ(r.render_ms.count, 0);
  EXPECT_TRUE(std::isnan(r.min_clearance_m));
  EXPECT_EQ(r.penetrations, 0);
  EXPECT_TRUE(r.true_poses.empty());
  // The run: one period after the last frame is visible, at 500 Hz.
  EXPECT_NEAR(r.duration, 11.0 / 30.0 + 0.03 + 1.0 / 30.0, 1e-5);
  EXPECT_EQ(r.control_steps, 214);
  // It waits for frame 0 (visible at 0.03 s), then moves to the target.
  EXPECT_EQ(r.faults.waiting_steps, 15);
  EXPECT_TRUE(std::isnan(r.trajectory.back().clearance));
  const Vec<3> start = scene.robot->start;
  EXPECT_LT((r.trajectory.back().x - scene.robot->target).norm(),
            (start - scene.robot->target).norm() - 0.05);
  // The same perception and tracking: the table as a plane and the ball
  // (at (0, 0.1, 0.06) in W, the clouds' frame) as an object seen in most
  // frames.
  bool table = false;
  bool ball = false;
  for (const StreamTrack& track : r.tracks) {
    if (track.label == "table") table = true;
    if (!track.plane && track.frames >= 10 &&
        (track.position_W - Vec<3>(0.0, 0.1, 0.06)).norm() < 0.05) {
      ball = true;
    }
    EXPECT_EQ(track.nearest_object, "");
  }
  EXPECT_TRUE(table);
  EXPECT_TRUE(ball);
  EXPECT_GT(r.perception_hz, 0.0);
}

TEST(StreamReplayTest, WithoutRobotAndWithoutStampsUsesTheRate) {
  const StreamScene scene = SmallScene();
  testing::TempDir dir;
  WriteSequence(scene, 4, false, dir.path());
  ReplayInput input;
  input.source = dir.path();
  input.rate_hz = 10.0;
  input.frames = ListRecordedFrames(dir.path(), input.rate_hz);
  ASSERT_EQ(input.frames.size(), 4u);
  EXPECT_DOUBLE_EQ(input.frames[3].time_s, 0.3);
  StreamOptions options;
  options.frames = 3;
  const StreamResult r = RunReplay(input, options);
  EXPECT_FALSE(r.has_robot);
  EXPECT_EQ(r.frames, 3);
  EXPECT_EQ(r.control_steps, 0);
  EXPECT_TRUE(r.trajectory.empty());
  EXPECT_NEAR(r.duration, 0.3, 1e-12);
  EXPECT_EQ(r.snapshots.size(), 3u);
  // Confirmed after 3 frames: the table and the ball are published.
  EXPECT_GE(r.snapshots.back().obstacles.size(), 2u);
  // A blank frame is counted and not fed to the tracker.
  options.frames = 2;
  options.faults = {{1, FrameFault::kBlank, 0.0}};
  const StreamResult blank = RunReplay(input, options);
  EXPECT_EQ(blank.frames, 2);
  EXPECT_EQ(blank.faults.empty_frames, 1);
}

TEST(StreamReplayTest, AMalformedFrameStopsTheRunNamingTheFile) {
  const StreamScene scene = SmallScene();
  testing::TempDir dir;
  WriteSequence(scene, 2, false, dir.path());
  const std::string bad = dir.Write("cloud_001.pcd", "VERSION 0.7\nFIELDS x\n");
  ReplayInput input;
  input.source = dir.path();
  input.frames = ListRecordedFrames(dir.path(), 30.0);
  input.robot = scene.robot;
  EXPECT_THAT([&] { RunReplay(input, StreamOptions()); },
              ::testing::ThrowsMessage<CloudError>(HasSubstr(bad)));
  ReplayInput empty;
  empty.source = dir.path();
  EXPECT_THROW(RunReplay(empty, StreamOptions()), std::invalid_argument);
  input.rate_hz = std::nan("");
  EXPECT_THROW(RunReplay(input, StreamOptions()), std::invalid_argument);
}

TEST(StreamReplayTest, ReplaysTheRealKinectSequence) {
  const std::filesystem::path folder =
      testing_data::SharedData("pcd/kinect_sequence");
  DSAVOID_REQUIRE_SHARED(folder);
  ReplayInput input;
  input.source = folder.string();
  input.frames = ListRecordedFrames(input.source, 30.0);
  ASSERT_EQ(input.frames.size(), 3u);
  const StreamResult r = RunReplay(input, StreamOptions());
  EXPECT_EQ(r.frames, 3);
  EXPECT_EQ(r.faults.perception_failures, 0);
  EXPECT_EQ(r.faults.empty_frames, 0);
  EXPECT_NEAR(r.duration, 0.518183 + 1.0 / 30.0, 1e-5);
  bool table = false;
  int objects_seen_thrice = 0;
  for (const StreamTrack& track : r.tracks) {
    if (track.label == "table") table = true;
    if (!track.plane && track.label == "object" && track.frames == 3) {
      ++objects_seen_thrice;
    }
  }
  EXPECT_TRUE(table);
  // The desk's objects are tracked through the three frames (5 today).
  EXPECT_GE(objects_seen_thrice, 3);
  EXPECT_FALSE(r.snapshots.back().obstacles.empty());
}

}  // namespace
}  // namespace dsavoid
