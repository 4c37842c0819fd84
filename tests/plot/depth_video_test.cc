#include "dsavoid/plot/depth_video.h"

#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <stdexcept>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "common/temp_dir.h"
#include "dsavoid/core/sphere.h"

namespace dsavoid {
namespace plot {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr int kW = 100;
constexpr int kH = 100;
constexpr double kF = 100.0;
constexpr double kC = 49.5;  // the image centre: pixel (49.5, 49.5)

Obstacle<3> Ball(const Eigen::Vector3d& center, double radius) {
  Obstacle<3> ball(std::make_unique<Sphere>(3, radius));
  ball.SetPose(center, Eigen::Matrix3d::Identity());
  return ball;
}

DepthOverlayFrame Frame(const std::vector<float>& depth) {
  DepthOverlayFrame frame;
  frame.depth_m = depth.data();
  frame.width = kW;
  frame.height = kH;
  frame.near_m = 1.0;
  frame.far_m = 5.0;
  frame.K << kF, 0, kC, 0, kF, kC, 0, 0, 1;
  return frame;
}

int Distance(const Rgb& a, const Rgb& b) {
  return std::abs(a.r - b.r) + std::abs(a.g - b.g) + std::abs(a.b - b.b);
}

// Columns of row `row` whose colour is within `tolerance` of `colour`.
std::vector<int> ColumnsOf(const Image& image, int row, const Rgb& colour,
                           int tolerance) {
  std::vector<int> columns;
  for (int c = 0; c < image.width; ++c) {
    if (Distance(image.At(c, row), colour) <= tolerance) columns.push_back(c);
  }
  return columns;
}

TEST(DepthOverlayTest, ColourisesDepthAndMarksMissingPixels) {
  std::vector<float> depth(kW * kH, 3.0f);
  depth[60 * kW + 70] = std::numeric_limits<float>::quiet_NaN();
  depth[60 * kW + 71] = 0.0f;
  depth[60 * kW + 72] = 0.5f;  // nearer than near_m: the near colour
  const Image image = RenderDepthOverlay(Frame(depth));
  ASSERT_EQ(image.width, kW);
  ASSERT_EQ(image.height, kH);
  EXPECT_EQ(image.At(50, 50), DepthColour(3.0f, 1.0, 5.0));
  EXPECT_EQ(image.At(70, 60), kNoDepthColour);
  EXPECT_EQ(image.At(71, 60), kNoDepthColour);
  EXPECT_EQ(image.At(72, 60), DepthColour(1.0f, 1.0, 5.0));
  // Near is red, far is blue (Turbo).
  const Rgb near = DepthColour(1.0f, 1.0, 5.0);
  const Rgb far = DepthColour(5.0f, 1.0, 5.0);
  EXPECT_GT(near.r, near.b);
  EXPECT_GT(far.b, far.r);
  EXPECT_EQ(DepthColour(9.0f, 1.0, 5.0), far);
}

// A ball of radius r at distance d on the optical axis: its silhouette is a
// circle of radius f r / sqrt(d^2 - r^2) pixels about the principal point.
TEST(DepthOverlayTest, OutlinesAnEnvelopeWhereItProjects) {
  const std::vector<float> depth(kW * kH, 3.0f);
  DepthOverlayFrame frame = Frame(depth);
  frame.envelopes_W.push_back(Ball({0.0, 0.0, 2.0}, 0.2));
  const Image image = RenderDepthOverlay(frame);
  const double radius = kF * 0.2 / std::sqrt(4.0 - 0.04);  // 10.05 px
  const Rgb outline = EnvelopeOutlineColour(0);
  for (const int row : {49, 50}) {
    const std::vector<int> columns = ColumnsOf(image, row, outline, 60);
    ASSERT_FALSE(columns.empty()) << row;
    for (const int c : columns) {
      EXPECT_NEAR(std::abs(c - kC), radius, 1.6) << "row " << row;
    }
    EXPECT_LT(columns.front(), kC);
    EXPECT_GT(columns.back(), kC);
  }
  // Same in the columns through the centre; inside and outside untouched.
  for (const int row : {39, 60}) {
    EXPECT_LE(Distance(image.At(49, row), outline), 60) << row;
  }
  EXPECT_EQ(image.At(49, 49), DepthColour(3.0f, 1.0, 5.0));
  EXPECT_EQ(image.At(49, 75), DepthColour(3.0f, 1.0, 5.0));
}

TEST(DepthOverlayTest, UsesTheCameraPoseAndTheSafetyFactor) {
  const std::vector<float> depth(kW * kH, 3.0f);
  DepthOverlayFrame frame = Frame(depth);
  // Camera at (1, 0, -1) looking along +z of W; the ball 2 m ahead and
  // 0.5 m to its right: centre at u = 49.5 + 100 * 0.25 = 74.5.
  frame.X_WC.translation() = Eigen::Vector3d(1.0, 0.0, -1.0);
  Obstacle<3> ball = Ball({1.5, 0.0, 1.0}, 0.1);
  ball.set_safety_factor(1.5);  // inflated radius 0.15
  frame.envelopes_W.push_back(std::move(ball));
  const Image image = RenderDepthOverlay(frame);
  const std::vector<int> columns =
      ColumnsOf(image, 50, EnvelopeOutlineColour(0), 60);
  ASSERT_FALSE(columns.empty());
  // Off-axis the circle becomes an ellipse; its extent along u is
  // f (tan(atan(0.25) + asin(0.15 / |c|)) ...): compute both edges.
  const double distance = std::hypot(0.5, 2.0);
  const double centre = std::atan2(0.5, 2.0);
  const double half = std::asin(0.15 / distance);
  const double left = kC + kF * std::tan(centre - half);
  const double right = kC + kF * std::tan(centre + half);
  EXPECT_NEAR(columns.front(), left, 1.6);
  EXPECT_NEAR(columns.back(), right, 1.6);
}

TEST(DepthOverlayTest, EnvelopesBehindTheCameraDrawNothing) {
  const std::vector<float> depth(kW * kH, 3.0f);
  DepthOverlayFrame frame = Frame(depth);
  const Image plain = RenderDepthOverlay(frame);
  frame.envelopes_W.push_back(Ball({0.0, 0.0, -2.0}, 0.5));
  EXPECT_EQ(RenderDepthOverlay(frame).rgb, plain.rgb);
  // One the camera sits in: clipped at the camera, covers the whole image
  // (its outline then runs along the border), no throw.
  frame.envelopes_W.push_back(Ball({0.0, 0.0, 0.0}, 0.5));
  const Image inside = RenderDepthOverlay(frame);
  EXPECT_EQ(inside.At(50, 50), plain.At(50, 50));
}

TEST(DepthOverlayTest, PrintsTheTime) {
  const std::vector<float> depth(kW * kH, 3.0f);
  DepthOverlayFrame frame = Frame(depth);
  frame.time_s = 1.25;
  const Image image = RenderDepthOverlay(frame);
  // The stamp's box is black with white text in the top-left corner.
  EXPECT_EQ(image.At(0, 0), (Rgb{0, 0, 0}));
  int white = 0;
  for (int r = 0; r < 20; ++r) {
    for (int c = 0; c < 60; ++c) {
      const Rgb p = image.At(c, r);
      white += p.r > 160 && p.g > 160 && p.b > 160;
    }
  }
  EXPECT_GT(white, 5);
}

TEST(DepthOverlayTest, RejectsBadInput) {
  const std::vector<float> depth(kW * kH, 3.0f);
  const auto fails = [](const DepthOverlayFrame& frame, const char* what) {
    EXPECT_THAT([&] { RenderDepthOverlay(frame); },
                ThrowsMessage<std::invalid_argument>(HasSubstr(what)))
        << what;
  };
  DepthOverlayFrame frame = Frame(depth);
  frame.depth_m = nullptr;
  fails(frame, "no depth buffer");
  frame = Frame(depth);
  frame.width = 0;
  fails(frame, "image size");
  frame = Frame(depth);
  frame.near_m = 5.0;
  fails(frame, "colour scale");
  frame = Frame(depth);
  frame.far_m = std::numeric_limits<double>::infinity();
  fails(frame, "colour scale");
  frame = Frame(depth);
  frame.K(0, 0) = 0.0;
  fails(frame, "intrinsics");
  frame = Frame(depth);
  frame.K(1, 2) = std::numeric_limits<double>::quiet_NaN();
  fails(frame, "intrinsics");
  frame = Frame(depth);
  frame.X_WC.translation().x() = std::numeric_limits<double>::quiet_NaN();
  fails(frame, "camera pose");
  frame = Frame(depth);
  frame.time_s = std::numeric_limits<double>::quiet_NaN();
  fails(frame, "time_s");
  EXPECT_THROW(DepthColour(1.0f, 2.0, 1.0), std::invalid_argument);
}

Image Solid(int width, int height, const Rgb& colour) {
  Image image;
  image.width = width;
  image.height = height;
  for (int i = 0; i < width * height; ++i) {
    image.rgb.insert(image.rgb.end(), {colour.r, colour.g, colour.b});
  }
  return image;
}

TEST(DepthVideoWriterTest, WritesAnAviThatReadsBack) {
  testing::TempDir dir;
  for (const cv::Size size : {cv::Size(64, 48), cv::Size(63, 47)}) {
    const std::string name = "depth" + std::to_string(size.width) + ".avi";
    const std::string path = dir.File(name);
    {
      DepthVideoWriter writer(path, size.width, size.height, 30.0);
      for (int k = 0; k < 7; ++k) {
        writer.Write(Solid(size.width, size.height,
                           k % 2 == 0 ? Rgb{200, 30, 30} : Rgb{30, 30, 200}));
      }
      EXPECT_EQ(writer.frames(), 7);
      // Nothing under the final name until Close.
      EXPECT_FALSE(std::filesystem::exists(path));
      writer.Close();
    }
    EXPECT_EQ(dir.Entries().size(), size.width == 64 ? 1u : 2u);
    EXPECT_TRUE(std::filesystem::exists(path));
    cv::VideoCapture capture(path, cv::CAP_OPENCV_MJPEG);
    ASSERT_TRUE(capture.isOpened());
    EXPECT_EQ(capture.get(cv::CAP_PROP_FRAME_COUNT), 7);
    EXPECT_EQ(capture.get(cv::CAP_PROP_FRAME_WIDTH), size.width);
    EXPECT_EQ(capture.get(cv::CAP_PROP_FRAME_HEIGHT), size.height);
    EXPECT_NEAR(capture.get(cv::CAP_PROP_FPS), 30.0, 1e-6);
    int frames = 0;
    cv::Mat bgr;
    while (capture.read(bgr)) {
      ASSERT_EQ(bgr.cols, size.width);
      ASSERT_EQ(bgr.rows, size.height);
      const cv::Scalar mean = cv::mean(bgr);  // B, G, R
      if (frames % 2 == 0) {
        EXPECT_GT(mean[2], 150.0) << frames;
        EXPECT_LT(mean[0], 80.0) << frames;
      } else {
        EXPECT_GT(mean[0], 150.0) << frames;
        EXPECT_LT(mean[2], 80.0) << frames;
      }
      ++frames;
    }
    EXPECT_EQ(frames, 7);
  }
}

TEST(DepthVideoWriterTest, LeavesNoFileWithoutClose) {
  testing::TempDir dir;
  {
    DepthVideoWriter writer(dir.File("partial.avi"), 32, 32, 10.0);
    writer.Write(Solid(32, 32, Rgb{1, 2, 3}));
    EXPECT_EQ(dir.Entries().size(), 1u);  // the temporary file
  }
  EXPECT_TRUE(dir.Entries().empty());
}

TEST(DepthVideoWriterTest, RejectsBadArguments) {
  testing::TempDir dir;
  const std::string path = dir.File("v.avi");
  EXPECT_THROW(DepthVideoWriter(path, 0, 10, 30.0), std::invalid_argument);
  EXPECT_THROW(DepthVideoWriter(path, 10, -1, 30.0), std::invalid_argument);
  EXPECT_THROW(DepthVideoWriter(path, 10, 10, 0.0), std::invalid_argument);
  EXPECT_THROW(
      DepthVideoWriter(path, 10, 10, std::numeric_limits<double>::quiet_NaN()),
      std::invalid_argument);
  EXPECT_THROW(
      DepthVideoWriter(path, 10, 10, std::numeric_limits<double>::infinity()),
      std::invalid_argument);
  const std::string missing = dir.File("no/such/folder/v.avi");
  EXPECT_THAT([&] { DepthVideoWriter(missing, 10, 10, 30.0); },
              ThrowsMessage<std::runtime_error>(HasSubstr(missing)));
  EXPECT_THAT([&] { DepthVideoWriter(dir.path(), 10, 10, 30.0); },
              ThrowsMessage<std::runtime_error>(HasSubstr("is a directory")));
  DepthVideoWriter writer(path, 10, 10, 30.0);
  EXPECT_THROW(writer.Write(Solid(11, 10, Rgb{})), std::invalid_argument);
  Image short_buffer = Solid(10, 10, Rgb{});
  short_buffer.rgb.pop_back();
  EXPECT_THROW(writer.Write(short_buffer), std::invalid_argument);
  writer.Write(Solid(10, 10, Rgb{}));
  writer.Close();
  EXPECT_THROW(writer.Close(), std::logic_error);
  EXPECT_THROW(writer.Write(Solid(10, 10, Rgb{})), std::logic_error);
  EXPECT_TRUE(std::filesystem::exists(path));
}

}  // namespace
}  // namespace plot
}  // namespace dsavoid
