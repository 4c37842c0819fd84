// `dsavoid render`, run as the real binary.

#include <cmath>
#include <filesystem>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_test_util.h"
#include "dsavoid/io/point_cloud.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;
using testing::ReadAll;
using testing::RunDsavoid;
using testing::RunResult;
using testing::TempDir;

const char kScene[] = R"(camera: {width: 80, height: 60, fx: 70, fy: 70,
         position: [0, -1, 0.8], look_at: [0, 0, 0], rate: 10,
         noise: {model: kinect, dropout: 0.01}}
objects:
  - {name: table, primitive: box, size: [1, 1, 0.04], position: [0, 0, -0.02]}
  - {name: mug, primitive: mug, position: [0, 0, 0]}
  - {name: ball, primitive: sphere, radius: 0.05, position: [0.3, 0, 0.2],
     motion: {velocity: [-0.5, 0, 0]}}
duration: 1
)";

// Width, height and bit depth from a PNG's IHDR, or zeros.
struct PngHeader {
  int width = 0;
  int height = 0;
  int bits = 0;
  int colour = -1;
};

PngHeader ReadPngHeader(const std::string& path) {
  const std::string bytes = ReadAll(path);
  PngHeader header;
  if (bytes.size() < 26 || bytes.compare(1, 3, "PNG") != 0) return header;
  const auto u32 = [&](size_t at) {
    return (static_cast<unsigned char>(bytes[at]) << 24) |
           (static_cast<unsigned char>(bytes[at + 1]) << 16) |
           (static_cast<unsigned char>(bytes[at + 2]) << 8) |
           static_cast<unsigned char>(bytes[at + 3]);
  };
  header.width = static_cast<int>(u32(16));
  header.height = static_cast<int>(u32(20));
  header.bits = static_cast<unsigned char>(bytes[24]);
  header.colour = static_cast<unsigned char>(bytes[25]);
  return header;
}

TEST(RenderCommandTest, WritesDepthPngsCloudsAndASummary) {
  TempDir dir;
  dir.Write("scene.yaml", kScene);
  const RunResult r =
      RunDsavoid(dir, "render scene.yaml --out out --frames 3 --pcd");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const nlohmann::json json = nlohmann::json::parse(r.out);
  EXPECT_EQ(json["width"], 80);
  EXPECT_EQ(json["height"], 60);
  ASSERT_EQ(json["frames"].size(), 3u);
  EXPECT_DOUBLE_EQ(json["frames"][2]["time"].get<double>(), 0.2);
  EXPECT_GT(json["frames"][0]["valid_pixels"].get<int>(), 1000);
  for (int k = 0; k < 3; ++k) {
    const std::string png =
        dir.File("out/depth_00000" + std::to_string(k) + ".png");
    const PngHeader header = ReadPngHeader(png);
    EXPECT_EQ(header.width, 80);
    EXPECT_EQ(header.height, 60);
    EXPECT_EQ(header.bits, 16);
    EXPECT_EQ(header.colour, 0);  // grey
  }
  const PointCloud cloud = ReadPointCloud(dir.File("out/cloud_000000.pcd"));
  EXPECT_TRUE(cloud.organized);
  EXPECT_EQ(cloud.width, 80);
  EXPECT_EQ(cloud.height, 60);
  EXPECT_EQ(cloud.size(), json["frames"][0]["valid_pixels"].get<int>());
  EXPECT_TRUE(
      cloud.viewpoint_origin.isApprox(Eigen::Vector3d(0, -1, 0.8), 1e-6));
  // World frame: from the table's sides (z >= -0.04) to the ball's top
  // (0.25), give or take the noise (at f = 70 px one 1/8 px disparity step
  // is 4 cm at 1.3 m).
  EXPECT_GT(cloud.points.row(2).minCoeff(), -0.1);
  EXPECT_LT(cloud.points.row(2).maxCoeff(), 0.35);
}

TEST(RenderCommandTest, OneTimeExactIsTheSameForAnyModeAndThreads) {
  TempDir dir;
  dir.Write("scene.yaml", kScene);
  const RunResult a =
      RunDsavoid(dir,
                 "render scene.yaml --out a --time 0.5 --exact --mode single "
                 "--threads 1");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const RunResult b =
      RunDsavoid(dir,
                 "render scene.yaml --out b --time 0.5 --exact --mode stream "
                 "--threads 2");
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_EQ(ReadAll(dir.File("a/depth.png")), ReadAll(dir.File("b/depth.png")));
  EXPECT_FALSE(std::filesystem::exists(dir.File("a/cloud.pcd")));
}

TEST(RenderCommandTest, NoiseIsSeeded) {
  TempDir dir;
  dir.Write("scene.yaml", kScene);
  ASSERT_EQ(RunDsavoid(dir, "render scene.yaml --out a").exit_code, 0);
  ASSERT_EQ(RunDsavoid(dir, "render scene.yaml --out b").exit_code, 0);
  EXPECT_EQ(ReadAll(dir.File("a/depth_000000.png")),
            ReadAll(dir.File("b/depth_000000.png")));
  ASSERT_EQ(RunDsavoid(dir, "render scene.yaml --out c --exact").exit_code, 0);
  EXPECT_NE(ReadAll(dir.File("a/depth_000000.png")),
            ReadAll(dir.File("c/depth_000000.png")));
}

TEST(RenderCommandTest, BadInputExitsWithTwoAndWritesNothing) {
  TempDir dir;
  dir.Write("scene.yaml", kScene);
  dir.Write("bad.yaml", "objects: [{primitive: cone}]\n");
  dir.Write("file", "x");
  const struct {
    const char* args;
    const char* message;
  } cases[] = {
      {"render missing.yaml --out o", "missing.yaml"},
      {"render bad.yaml --out o",
       "bad.yaml: objects[0].primitive: unknown primitive 'cone'"},
      {"render scene.yaml --out o --time 1 --frames 2",
       "command line: --time: give --time or --frames, not both"},
      {"render scene.yaml --out o --time -1",
       "--time: expected a finite time >= 0 (s), got '-1'"},
      {"render scene.yaml --out o --time nan", "--time: expected a finite"},
      {"render scene.yaml --out o --frames 0",
       "--frames: expected a whole number in [1, 1000000], got '0'"},
      {"render scene.yaml --out o --frames 2.5", "--frames: expected a whole"},
      {"render scene.yaml --out o --mode fast",
       "--mode: expected single, packet4, packet8, packet16 or stream, got "
       "'fast'"},
      {"render scene.yaml --out o --threads -1",
       "--threads: expected a whole number in [0, 1024]"},
      {"render scene.yaml --out file", "--out: 'file' is not a folder"},
      {"render scene.yaml --out ''", "--out: must not be empty"},
      {"render scene.yaml", "--out is required"},
      {"render --out o", "scene is required"},
  };
  for (const auto& c : cases) {
    const RunResult r = RunDsavoid(dir, c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args;
    EXPECT_THAT(r.err, HasSubstr(c.message)) << c.args;
    EXPECT_EQ(r.out, "") << c.args;
    EXPECT_FALSE(std::filesystem::exists(dir.File("o"))) << c.args;
  }
}

}  // namespace
}  // namespace dsavoid
