#include "dsavoid/sensor/depth_camera.h"

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace dsavoid {
namespace {

using ::testing::HasSubstr;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

DepthImage Constant(const CameraIntrinsics& k, float depth) {
  DepthImage image;
  image.width = k.width;
  image.height = k.height;
  image.depth_m.assign(static_cast<size_t>(k.width) * k.height, depth);
  return image;
}

DepthCamera ExactCamera(const CameraIntrinsics& k) {
  DepthCamera camera;
  camera.intrinsics = k;
  camera.noise.enabled = false;
  return camera;
}

TEST(DepthCameraTest, ProjectUnprojectRoundTrip) {
  const CameraIntrinsics k;
  const Eigen::Vector3d p_C(0.3, -0.2, 1.7);
  const std::optional<Eigen::Vector2d> uv = Project(k, p_C);
  ASSERT_TRUE(uv.has_value());
  EXPECT_NEAR(uv->x(), 525.0 * 0.3 / 1.7 + 319.5, 1e-12);
  EXPECT_TRUE(Unproject(k, uv->x(), uv->y(), 1.7).isApprox(p_C, 1e-12));
  EXPECT_FALSE(Project(k, Eigen::Vector3d(0, 0, 0)).has_value());
  EXPECT_FALSE(Project(k, Eigen::Vector3d(0, 0, -1)).has_value());
  // The principal point sees the optical axis.
  EXPECT_TRUE(Unproject(k, k.cx, k.cy, 2.0).isApprox(Eigen::Vector3d(0, 0, 2)));
}

TEST(DepthCameraTest, CloudIsOrganizedInCOrW) {
  CameraIntrinsics k;
  k.width = 4;
  k.height = 3;
  k.cx = 1.5;
  k.cy = 1.0;
  DepthImage image = Constant(k, 2.0f);
  image.depth_m[5] = kNaN;  // row 1, col 1
  const PointCloud in_C = DepthImageToCloud(image, k);
  EXPECT_TRUE(in_C.organized);
  EXPECT_EQ(in_C.width, 4);
  EXPECT_EQ(in_C.height, 3);
  EXPECT_EQ(in_C.size(), 11);
  EXPECT_EQ(in_C.stats.points_dropped_nonfinite, 1);
  EXPECT_EQ(in_C.pixels.col(5), Eigen::Vector2i(1, 2));
  EXPECT_TRUE((in_C.points.row(2).array() == 2.0).all());
  EXPECT_TRUE(in_C.points.col(5).isApprox(Unproject(k, 2, 1, 2.0)));
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.translation() = Eigen::Vector3d(1, 2, 3);
  X_WC.linear() =
      Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const PointCloud in_W = DepthImageToCloud(image, k, X_WC);
  EXPECT_TRUE(in_W.points.col(7).isApprox(X_WC * in_C.points.col(7)));
  EXPECT_TRUE(in_W.viewpoint_origin.isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_TRUE(
      in_W.viewpoint_orientation.toRotationMatrix().isApprox(X_WC.linear()));
}

TEST(DepthCameraTest, CloudRejectsAMismatchedImage) {
  const CameraIntrinsics k;
  DepthImage image = Constant(k, 1.0f);
  image.width = 10;
  try {
    DepthImageToCloud(image, k);
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("DepthImageToCloud: the image is 10x480"));
  }
}

TEST(DepthCameraTest, InvalidOptionsNameTheField) {
  std::string why;
  CameraIntrinsics k;
  k.width = 0;
  EXPECT_FALSE(k.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("width and height must be >= 1"));
  k = CameraIntrinsics();
  k.fy = std::nan("");
  EXPECT_FALSE(k.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("fy must be finite and > 0"));
  k = CameraIntrinsics();
  k.cx = INFINITY;
  EXPECT_FALSE(k.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("cx and cy must be finite"));
  DepthNoiseOptions n;
  n.dropout = 2.0;
  EXPECT_FALSE(n.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("dropout must be in [0, 1], got 2"));
  n = DepthNoiseOptions();
  n.baseline = 0.0;
  EXPECT_FALSE(n.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("baseline must be finite and > 0"));
  n = DepthNoiseOptions();
  n.disparity_step = -1.0;
  EXPECT_FALSE(n.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("disparity_step"));
  n = DepthNoiseOptions();
  n.flying_pixel_probability = std::nan("");
  EXPECT_FALSE(n.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("flying_pixel_probability"));
  n = DepthNoiseOptions();
  n.edge_threshold = 0.0;
  EXPECT_FALSE(n.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("edge_threshold"));
  n = DepthNoiseOptions();
  n.sensor.kinect_a = -1.0;
  EXPECT_FALSE(n.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("sensor: "));
  DepthCamera camera;
  camera.range_min = 5.0;
  EXPECT_FALSE(camera.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("range must satisfy 0 <= range_min < range_max"));
  camera = DepthCamera();
  camera.X_WC.translation().x() = std::nan("");
  EXPECT_FALSE(camera.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("X_WC must be finite"));
  EXPECT_TRUE(DepthCamera().IsValid(&why));
}

TEST(DepthCameraTest, FromSpecMapsEveryNoiseKey) {
  CameraSpec spec;
  spec.fx = 600.0;
  spec.noise.model = CameraNoiseModel::kStereo;
  spec.noise.stereo_k = 0.003;
  spec.noise.lateral = 0.5;
  spec.noise.quantisation = 0.25;
  spec.noise.baseline = 0.1;
  spec.noise.flying_pixels = 0.2;
  spec.noise.edge_threshold = 0.03;
  spec.noise.dropout = 0.05;
  spec.range_min = 0.5;
  const DepthCamera camera = DepthCameraFromSpec(spec);
  EXPECT_TRUE(camera.noise.enabled);
  EXPECT_EQ(camera.noise.sensor.model, DepthNoiseModel::kQuadratic);
  EXPECT_DOUBLE_EQ(camera.noise.sensor.quadratic_k, 0.003);
  EXPECT_DOUBLE_EQ(camera.noise.sensor.lateral_pixels, 0.5);
  EXPECT_DOUBLE_EQ(camera.noise.sensor.focal_length_pixels, 600.0);
  EXPECT_DOUBLE_EQ(camera.noise.disparity_step, 0.25);
  EXPECT_DOUBLE_EQ(camera.noise.baseline, 0.1);
  EXPECT_DOUBLE_EQ(camera.noise.flying_pixel_probability, 0.2);
  EXPECT_DOUBLE_EQ(camera.noise.edge_threshold, 0.03);
  EXPECT_DOUBLE_EQ(camera.noise.dropout, 0.05);
  EXPECT_DOUBLE_EQ(camera.range_min, 0.5);
  EXPECT_DOUBLE_EQ(camera.intrinsics.fx, 600.0);
  spec.noise.model = CameraNoiseModel::kNone;
  EXPECT_FALSE(DepthCameraFromSpec(spec).noise.enabled);
}

TEST(DepthCameraTest, ExactNoiseOnlyClipsTheRange) {
  CameraIntrinsics k;
  k.width = 3;
  k.height = 1;
  DepthImage image = Constant(k, 1.0f);
  image.depth_m = {0.1f, 1.0f, 9.0f};
  ApplyDepthNoise(ExactCamera(k), 1, &image);
  EXPECT_TRUE(std::isnan(image.depth_m[0]));
  EXPECT_EQ(image.depth_m[1], 1.0f);
  EXPECT_TRUE(std::isnan(image.depth_m[2]));
}

// Statistics of the axial noise on a flat image at depth z.
void ExpectAxialSigma(DepthNoiseModel model, double z, double expected) {
  CameraIntrinsics k;
  DepthCamera camera = ExactCamera(k);
  camera.noise.enabled = true;
  camera.noise.sensor.model = model;
  camera.noise.sensor.lateral_pixels = 0.0;
  camera.noise.disparity_step = 0.0;
  DepthImage image = Constant(k, static_cast<float>(z));
  ApplyDepthNoise(camera, 7, &image);
  double sum = 0.0;
  double sum2 = 0.0;
  for (float d : image.depth_m) {
    sum += d - z;
    sum2 += (d - z) * (d - z);
  }
  const double n = static_cast<double>(image.depth_m.size());
  EXPECT_NEAR(sum / n, 0.0, 0.05 * expected);
  EXPECT_NEAR(std::sqrt(sum2 / n), expected, 0.02 * expected);
}

TEST(DepthCameraTest, AxialNoiseFollowsTheModels) {
  // Kinect at 2 m: 0.0012 + 0.0019 * 1.6^2.
  ExpectAxialSigma(DepthNoiseModel::kKinect, 2.0, 0.0012 + 0.0019 * 2.56);
  // Stereo, k = 1.5e-3, at 3 m.
  ExpectAxialSigma(DepthNoiseModel::kQuadratic, 3.0, 1.5e-3 * 9.0);
}

TEST(DepthCameraTest, DisparityIsQuantised) {
  CameraIntrinsics k;
  k.width = 50;
  k.height = 1;
  DepthCamera camera = ExactCamera(k);
  camera.noise.enabled = true;
  camera.noise.sensor.kinect_a = 0.0;
  camera.noise.sensor.kinect_b = 0.0;
  camera.noise.sensor.lateral_pixels = 0.0;
  DepthImage image = Constant(k, 1.0f);
  for (int i = 0; i < 50; ++i) image.depth_m[i] = 1.0f + 0.001f * i;
  ApplyDepthNoise(camera, 1, &image);
  const double fb = 525.0 * 0.075;
  for (float z : image.depth_m) {
    const double steps = fb / z / 0.125;
    EXPECT_NEAR(steps, std::round(steps), 1e-3);
  }
  // At 1 m one step of 1/8 px is z^2 / (f b) / 8 = 3.2 mm: 50 mm of depths
  // take about 16 distinct values.
  std::set<float> distinct(image.depth_m.begin(), image.depth_m.end());
  EXPECT_GE(distinct.size(), 14u);
  EXPECT_LE(distinct.size(), 18u);
}

TEST(DepthCameraTest, DropoutFractionAndDeterminism) {
  const CameraIntrinsics k;
  DepthCamera camera = ExactCamera(k);
  camera.noise.enabled = true;
  camera.noise.dropout = 0.1;
  DepthImage a = Constant(k, 1.5f);
  DepthImage b = a;
  DepthImage c = a;
  ApplyDepthNoise(camera, 3, &a);
  ApplyDepthNoise(camera, 3, &b);
  ApplyDepthNoise(camera, 4, &c);
  const double n = static_cast<double>(a.depth_m.size());
  EXPECT_NEAR(1.0 - a.ValidCount() / n, 0.1, 0.005);
  for (size_t i = 0; i < a.depth_m.size(); ++i) {
    ASSERT_TRUE(a.depth_m[i] == b.depth_m[i] ||
                (std::isnan(a.depth_m[i]) && std::isnan(b.depth_m[i])));
  }
  int differ = 0;
  for (size_t i = 0; i < a.depth_m.size(); ++i) {
    differ += a.depth_m[i] != c.depth_m[i] ? 1 : 0;
  }
  EXPECT_GT(differ, a.depth_m.size() / 2);
}

TEST(DepthCameraTest, FlyingPixelsLieBetweenTheSidesOfAnEdge) {
  CameraIntrinsics k;
  k.width = 20;
  k.height = 10;
  DepthCamera camera = ExactCamera(k);
  camera.noise.enabled = true;
  camera.noise.sensor.kinect_a = 0.0;
  camera.noise.sensor.kinect_b = 0.0;
  camera.noise.sensor.lateral_pixels = 0.0;
  camera.noise.disparity_step = 0.0;
  camera.noise.flying_pixel_probability = 1.0;
  // Left half at 1 m, right half at 2 m.
  DepthImage image = Constant(k, 2.0f);
  for (int row = 0; row < 10; ++row) {
    for (int col = 0; col < 10; ++col) image.depth_m[row * 20 + col] = 1.0f;
  }
  ApplyDepthNoise(camera, 5, &image);
  int between = 0;
  for (int row = 0; row < 10; ++row) {
    for (int col = 0; col < 20; ++col) {
      const float z = image.at(row, col);
      if (col == 9 || col == 10) {
        EXPECT_GE(z, 1.0f);
        EXPECT_LE(z, 2.0f);
        between += (z > 1.0f && z < 2.0f) ? 1 : 0;
      } else {
        EXPECT_EQ(z, col < 10 ? 1.0f : 2.0f);  // no edge: unchanged
      }
    }
  }
  EXPECT_EQ(between, 20);
}

TEST(DepthCameraTest, LateralNoiseMovesEdgesNotFlatAreas) {
  CameraIntrinsics k;
  k.width = 40;
  k.height = 40;
  DepthCamera camera = ExactCamera(k);
  camera.noise.enabled = true;
  camera.noise.sensor.kinect_a = 0.0;
  camera.noise.sensor.kinect_b = 0.0;
  camera.noise.disparity_step = 0.0;
  camera.noise.sensor.lateral_pixels = 0.8;
  DepthImage image = Constant(k, 2.0f);
  for (int row = 0; row < 40; ++row) {
    for (int col = 0; col < 20; ++col) image.depth_m[row * 40 + col] = 1.0f;
  }
  ApplyDepthNoise(camera, 9, &image);
  int moved = 0;
  for (int row = 0; row < 40; ++row) {
    for (int col = 0; col < 40; ++col) {
      const float z = image.at(row, col);
      if (col < 17) EXPECT_EQ(z, 1.0f);
      if (col > 22) EXPECT_EQ(z, 2.0f);
      moved += (col == 19 && z == 2.0f) || (col == 20 && z == 1.0f) ? 1 : 0;
    }
  }
  // sigma 0.8 px: a pixel next to the edge crosses it with p ~ 0.27.
  EXPECT_GT(moved, 5);
  EXPECT_LT(moved, 40);
}

TEST(DepthCameraTest, ApplyNoiseRejectsBadInput) {
  const CameraIntrinsics k;
  DepthCamera camera = ExactCamera(k);
  DepthImage image = Constant(k, 1.0f);
  camera.noise.dropout = -1.0;
  EXPECT_THROW(
      {
        try {
          ApplyDepthNoise(camera, 1, &image);
        } catch (const std::invalid_argument& e) {
          EXPECT_THAT(e.what(), HasSubstr("ApplyDepthNoise: camera: noise: "
                                          "dropout must be in [0, 1]"));
          throw;
        }
      },
      std::invalid_argument);
  camera = ExactCamera(k);
  image.depth_m.pop_back();
  EXPECT_THROW(ApplyDepthNoise(camera, 1, &image), std::invalid_argument);
}

}  // namespace
}  // namespace dsavoid
