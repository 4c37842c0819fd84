#include "dsavoid/sensor/depth_renderer.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "dsavoid/geometry/primitive_mesh.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;

// A camera at the origin looking along +z with y down: X_WC = identity.
const char kCamera[] =
    "camera: {width: 64, height: 48, fx: 50, fy: 50, position: [0, 0, 0], "
    "look_at: [0, 0, 1], up: [0, -1, 0], range: [0.1, 10], "
    "noise: {model: none}}\n";

StreamScene Scene(const std::string& objects) {
  return ParseStreamScene(std::string(kCamera) + "objects:\n" + objects,
                          "test.yaml");
}

// A wall at z = 2 behind everything.
const char kWall[] =
    "  - {name: wall, primitive: box, size: [20, 20, 0.1], "
    "position: [0, 0, 2.05]}\n";

TEST(DepthRendererTest, WallAtTwoMetresEverywhere) {
  const StreamScene scene = Scene(kWall);
  EXPECT_TRUE(scene.camera.X_WC.isApprox(Eigen::Isometry3d::Identity()));
  StreamSceneRenderer renderer(scene);
  DepthImage image;
  renderer.RenderExact(&image);
  ASSERT_EQ(image.width, 64);
  ASSERT_EQ(image.height, 48);
  for (float z : image.depth_m) ASSERT_NEAR(z, 2.0f, 1e-5f);
  const PointCloud cloud = DepthImageToCloud(
      image, renderer.camera().intrinsics, renderer.camera().X_WC);
  EXPECT_EQ(cloud.size(), 64 * 48);
  EXPECT_NEAR(cloud.points.row(2).minCoeff(), 2.0, 1e-5);
  EXPECT_NEAR(cloud.points.row(2).maxCoeff(), 2.0, 1e-5);
}

TEST(DepthRendererTest, SphereSilhouetteAndNearestPoint) {
  const StreamScene scene =
      Scene(std::string(kWall) +
            "  - {name: ball, primitive: sphere, radius: 0.5, position: [0, 0, "
            "1]}\n");
  DepthRenderOptions options;
  options.labels = true;
  // cx, cy = 31.5, 23.5: shift the ball onto a pixel centre.
  StreamScene centred = scene;
  centred.objects[1].position = Eigen::Vector3d(0.5 / 50.0, 0.5 / 50.0, 1.0);
  StreamSceneRenderer renderer(centred, options);
  const DepthImage image = renderer.RenderFrame(0);
  // Pixel (32, 24) looks at the ball's pole: depth 0.5.
  // Within the sag of the facets near the pole (< 1 mm here).
  EXPECT_NEAR(image.at(24, 32), 0.5f, 1e-3f);
  EXPECT_EQ(image.labels[24 * 64 + 32], 1);
  EXPECT_EQ(image.labels[0], 0);
  // The silhouette: angular radius asin(0.5 / 1) = 30 degrees, tan = 0.577,
  // 28.9 px at f = 50; along the row every pixel within 27 px sees the ball.
  for (int col = 0; col < 64; ++col) {
    const double du = std::abs(col - 32);
    const bool on_ball = image.labels[24 * 64 + col] == 1;
    if (du <= 27) EXPECT_TRUE(on_ball) << col;
    if (du >= 31) EXPECT_FALSE(on_ball) << col;
  }
}

TEST(DepthRendererTest, EveryRayModeAndThreadCountAgree) {
  const StreamScene scene =
      Scene(std::string(kWall) +
            "  - {primitive: mug, position: [0.1, 0.05, 0.8], "
            "orientation: [0.7071067811865476, -0.7071067811865476, 0, 0]}\n"
            "  - {primitive: lamp, position: [-0.3, 0.2, 1.2], orientation: "
            "[0.7071067811865476, -0.7071067811865476, 0, 0]}\n");
  DepthRenderOptions reference_options;
  reference_options.mode = RayMode::kSingle;
  reference_options.threads = 1;
  StreamSceneRenderer reference(scene, reference_options);
  DepthImage expected;
  reference.RenderExact(&expected);
  int on_objects = 0;
  for (float z : expected.depth_m) on_objects += z < 1.9f ? 1 : 0;
  EXPECT_GT(on_objects, 50);
  for (RayMode mode : {RayMode::kSingle, RayMode::kPacket4, RayMode::kPacket8,
                       RayMode::kPacket16, RayMode::kStream}) {
    for (int threads : {1, 2}) {
      for (int tile : {4, 12, 32}) {
        DepthRenderOptions options;
        options.mode = mode;
        options.threads = threads;
        options.tile = tile;
        StreamSceneRenderer renderer(scene, options);
        DepthImage image;
        renderer.RenderExact(&image);
        int differ = 0;
        for (size_t i = 0; i < image.depth_m.size(); ++i) {
          const float a = image.depth_m[i];
          const float b = expected.depth_m[i];
          if (!(std::abs(a - b) <= 1e-5f)) ++differ;
        }
        EXPECT_EQ(differ, 0)
            << RayModeName(mode) << " threads " << threads << " tile " << tile;
      }
    }
  }
}

TEST(DepthRendererTest, InstancesMoveAppearAndDisappear) {
  const StreamScene scene =
      Scene(std::string(kWall) +
            "  - {name: ball, primitive: sphere, radius: 0.2, position: "
            "[-1, 0, 1], motion: {velocity: [1, 0, 0]}, appear: 0.5, "
            "disappear: 1.5}\n");
  DepthRenderOptions options;
  options.labels = true;
  StreamSceneRenderer renderer(scene, options);
  EXPECT_EQ(renderer.renderer().instance_count(), 2);
  EXPECT_EQ(renderer.renderer().mesh_count(), 2);
  const auto ball_pixels = [&](double t, double* mean_col) {
    renderer.SetTime(t);
    DepthImage image;
    renderer.RenderExact(&image);
    int n = 0;
    double cols = 0.0;
    for (int row = 0; row < image.height; ++row) {
      for (int col = 0; col < image.width; ++col) {
        if (image.labels[row * image.width + col] == 1) {
          ++n;
          cols += col;
        }
      }
    }
    if (mean_col != nullptr) *mean_col = n > 0 ? cols / n : -1.0;
    return n;
  };
  double col = 0.0;
  EXPECT_EQ(ball_pixels(0.2, nullptr), 0);  // not there yet
  // The motion starts at `appear` (0.5 s) from x = -1: at t = 1.5 - eps it
  // is at x = 0 (col 31.5), at t = 1.2 at x = -0.3 (col 31.5 - 15).
  EXPECT_GT(ball_pixels(1.4999, &col), 50);
  EXPECT_NEAR(col, 31.5, 0.5);
  EXPECT_GT(ball_pixels(1.2, &col), 50);
  EXPECT_NEAR(col, 16.5, 1.0);
  EXPECT_EQ(ball_pixels(1.6, nullptr), 0);  // gone
}

TEST(DepthRendererTest, EqualMeshesShareOnePrototype) {
  const StreamScene scene = Scene(
      "  - {primitive: sphere, radius: 0.1, position: [0, 0, 1]}\n"
      "  - {primitive: sphere, radius: 0.1, position: [0.2, 0, 1]}\n"
      "  - {primitive: sphere, radius: 0.2, position: [-0.2, 0, 1]}\n");
  StreamSceneRenderer renderer(scene);
  EXPECT_EQ(renderer.renderer().instance_count(), 3);
  EXPECT_EQ(renderer.renderer().mesh_count(), 2);
  EXPECT_EQ(renderer.renderer().triangle_count(),
            2 * SphereMesh(1.0).triangles.cols());
}

TEST(DepthRendererTest, FramesAreNoisyDeterministicAndTimed) {
  // A Kinect's intrinsics (at f = 50 px one 1/8 px disparity step would be
  // 13 cm at 2 m and swallow the axial noise).
  StreamScene scene = ParseStreamScene(
      std::string("camera: {position: [0, 0, 0], look_at: [0, 0, 1], "
                  "up: [0, -1, 0]}\nobjects:\n") +
          kWall,
      "test.yaml");
  scene.camera.rate = 10.0;
  scene.duration = 2.0;
  StreamSceneRenderer renderer(scene);
  EXPECT_DOUBLE_EQ(renderer.FrameTime(3), 0.3);
  EXPECT_EQ(renderer.FrameCount(), 21);
  const DepthImage a = renderer.RenderFrame(1);
  const DepthImage b = renderer.RenderFrame(1);
  const DepthImage c = renderer.RenderFrame(2);
  EXPECT_EQ(a.depth_m, b.depth_m);
  EXPECT_NE(a.depth_m, c.depth_m);
  double sum2 = 0.0;
  for (float z : a.depth_m) sum2 += (z - 2.0) * (z - 2.0);
  const double rms = std::sqrt(sum2 / a.depth_m.size());
  // Kinect sigma at 2 m: 6.1 mm (plus about 1.1 mm of quantisation).
  EXPECT_GT(rms, 0.0055);
  EXPECT_LT(rms, 0.0075);
  EXPECT_THROW(renderer.RenderFrame(-1), std::invalid_argument);
}

TEST(DepthRendererTest, NothingToSeeIsAllNaN) {
  StreamSceneRenderer renderer(Scene("  []\n"));
  const DepthImage image = renderer.RenderFrame(0);
  EXPECT_EQ(image.ValidCount(), 0);
}

TEST(DepthRendererTest, BadInputThrows) {
  const auto message = [](const auto& call) {
    try {
      call();
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  CameraIntrinsics bad;
  bad.fx = 0.0;
  EXPECT_THAT(message([&] { DepthRenderer r(bad); }),
              HasSubstr("DepthRenderer: intrinsics: fx must be finite"));
  DepthRenderOptions options;
  options.tile = 6;
  EXPECT_THAT(message([&] { DepthRenderer r(CameraIntrinsics(), options); }),
              HasSubstr("tile must be a multiple of 4 in [4, 256], got 6"));
  options = DepthRenderOptions();
  options.threads = -1;
  EXPECT_THAT(message([&] { DepthRenderer r(CameraIntrinsics(), options); }),
              HasSubstr("threads must be >= 0, got -1"));
  DepthRenderer renderer(CameraIntrinsics{});
  EXPECT_THAT(message([&] { renderer.AddMesh(Mesh()); }),
              HasSubstr("AddMesh: no triangles"));
  Mesh mesh = BoxMesh(Eigen::Vector3d::Ones());
  mesh.vertices(0, 0) = NAN;
  EXPECT_THAT(message([&] { renderer.AddMesh(mesh); }),
              HasSubstr("vertices must be finite"));
  mesh = BoxMesh(Eigen::Vector3d::Ones());
  mesh.triangles(0, 0) = 8;
  EXPECT_THAT(message([&] { renderer.AddMesh(mesh); }),
              HasSubstr("a triangle index is outside [0, 8)"));
  EXPECT_THAT(message([&] { renderer.AddInstance(0); }),
              HasSubstr("AddInstance: no mesh 0"));
  const int box = renderer.AddMesh(BoxMesh(Eigen::Vector3d::Ones()));
  const int instance = renderer.AddInstance(box);
  EXPECT_THAT(message([&] { renderer.SetInstanceVisible(1, false); }),
              HasSubstr("SetInstanceVisible: no instance 1 (there are 1)"));
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation().x() = INFINITY;
  EXPECT_THAT(message([&] { renderer.SetInstancePose(instance, X); }),
              HasSubstr("the pose must be finite"));
  EXPECT_THAT(message([&] { renderer.Render(X); }),
              HasSubstr("Render: X_WC must be finite"));
  StreamScene scene = Scene(kWall);
  scene.camera.range_min = 20.0;
  EXPECT_THAT(message([&] { StreamSceneRenderer r(scene); }),
              HasSubstr("StreamSceneRenderer: camera: range must satisfy"));
}

}  // namespace
}  // namespace dsavoid
