#include "dsavoid/stream/stream_soak.h"

#include <stdexcept>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "dsavoid/io/stream_scene.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;

std::string Describe(const StreamSoakCounts& c) {
  std::string out;
  for (const StreamSoakFailure& f : c.failures) {
    out += "scene " + std::to_string(f.scene) + ": " + f.kind + ": " +
           f.detail + "\n";
  }
  return out;
}

// The CI slice of the stream soak (scripts/soak.sh --stream runs the full
// count): about 0.7 s of CPU per scene.
TEST(StreamSoakTest, SliceNeverPenetratesTheTrueGeometry) {
  StreamSoakOptions options;
  options.scenes = 6;
  options.max_threads = 2;
  const StreamSoakCounts c = RunStreamSoak(options);
  EXPECT_EQ(c.scenes, 6);
  EXPECT_GT(c.objects, 6);
  EXPECT_GT(c.frames, 6 * 50);
  EXPECT_EQ(c.control_steps, 6 * 1000);  // 2 s at 500 Hz
  EXPECT_EQ(c.penetrations, 0) << Describe(c);
  EXPECT_EQ(c.penetrating_scenes, 0);
  EXPECT_GT(c.min_clearance_m, 0.0);
  EXPECT_EQ(c.non_finite, 0) << Describe(c);
  EXPECT_EQ(c.exceptions, 0) << Describe(c);
  EXPECT_EQ(c.failure_count, 0) << Describe(c);
  EXPECT_EQ(c.reached + c.target_unreachable + c.not_reached, 6);
  EXPECT_GT(c.reached, 0);
  EXPECT_GT(c.cpu_seconds, 0.0);
}

TEST(StreamSoakTest, SceneIsAPureFunctionOfSeedAndIndexAndParses) {
  StreamSoakOptions options;
  std::vector<InjectedFault> faults;
  const std::string a = StreamSoakSceneYaml(17, options, &faults);
  EXPECT_EQ(a, StreamSoakSceneYaml(17, options));
  EXPECT_NE(a, StreamSoakSceneYaml(18, options));
  options.seed = 2;
  EXPECT_NE(a, StreamSoakSceneYaml(17, options));
  EXPECT_LE(faults.size(), 2u);
  for (std::int64_t k = 0; k < 40; ++k) {
    const StreamScene scene = ParseStreamScene(
        StreamSoakSceneYaml(k, StreamSoakOptions()), "soak.yaml");
    ASSERT_TRUE(scene.robot.has_value()) << k;
    EXPECT_EQ(scene.camera.width, 80);
    EXPECT_EQ(scene.camera.height, 60);
    EXPECT_GE(scene.objects.size(), 2u) << k;  // the table and 1-6 objects
    EXPECT_LE(scene.objects.size(), 7u) << k;
    EXPECT_EQ(scene.objects[0].name, "table");
    EXPECT_GE(scene.robot->start.z(), 0.14) << k;
    EXPECT_GE((scene.robot->target - scene.robot->start).norm(), 0.3) << k;
  }
}

TEST(StreamSoakTest, ShardsAddUpToTheSingleRun) {
  StreamSoakOptions options;
  options.scenes = 3;
  options.duration = 0.4;
  const StreamSoakCounts whole = RunStreamSoak(options);
  StreamSoakCounts merged;
  options.shard_count = 2;
  for (int i = 0; i < 2; ++i) {
    options.shard_index = i;
    merged.Add(RunStreamSoak(options));
  }
  EXPECT_EQ(whole.scenes, 3);
  EXPECT_EQ(merged.scenes, 3);
  EXPECT_EQ(whole.objects, merged.objects);
  EXPECT_EQ(whole.frames, merged.frames);
  EXPECT_EQ(whole.control_steps, merged.control_steps);
  EXPECT_EQ(whole.fits, merged.fits);
  EXPECT_EQ(whole.min_clearance_m, merged.min_clearance_m);
  EXPECT_EQ(whole.injected_nan + whole.injected_blank,
            merged.injected_nan + merged.injected_blank);
  StreamSoakOptions single;
  single.duration = options.duration;
  EXPECT_EQ(RunStreamSoakScene(1, options).objects,
            RunStreamSoakScene(1, single).objects);
}

TEST(StreamSoakTest, RejectsBadOptions) {
  StreamSoakOptions options;
  options.duration = 0.0;
  EXPECT_THAT(options.Validate(), HasSubstr("duration"));
  EXPECT_THROW(RunStreamSoak(options), std::invalid_argument);
  options = StreamSoakOptions();
  options.shard_index = 2;
  options.shard_count = 2;
  EXPECT_THAT(options.Validate(), HasSubstr("shard"));
  options = StreamSoakOptions();
  options.scenes = -1;
  EXPECT_THAT(options.Validate(), HasSubstr("scenes"));
  EXPECT_THROW(RunStreamSoakScene(-1, StreamSoakOptions()),
               std::invalid_argument);
  EXPECT_THROW(StreamSoakSceneYaml(-1, StreamSoakOptions()),
               std::invalid_argument);
}

}  // namespace
}  // namespace dsavoid
