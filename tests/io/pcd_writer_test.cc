#include "dsavoid/io/pcd_writer.h"

#include <cmath>
#include <filesystem>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cloud_test_util.h"
#include "dsavoid/io/pcd_reader.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;

// An unorganized cloud with values that are exact floats.
PointCloud FloatCloud(int n, bool colour, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-5.0f, 5.0f);
  PointCloud cloud;
  cloud.points.resize(3, n);
  for (int i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) cloud.points(a, i) = u(rng);
  }
  if (colour) {
    cloud.rgb.resize(3, n);
    for (int i = 0; i < n; ++i) {
      for (int c = 0; c < 3; ++c) {
        cloud.rgb(c, i) = static_cast<std::uint8_t>((i * 37 + c * 101) % 256);
      }
    }
  }
  cloud.width = n;
  cloud.height = 1;
  cloud.viewpoint_origin = Eigen::Vector3d(0.25, -1, 2);
  cloud.viewpoint_orientation = Eigen::Quaterniond(0, 1, 0, 0);
  return cloud;
}

void ExpectSameCloud(const PointCloud& read, const PointCloud& written) {
  ASSERT_EQ(read.size(), written.size());
  EXPECT_EQ(read.points, written.points);
  EXPECT_EQ(read.has_rgb(), written.has_rgb());
  if (written.has_rgb()) EXPECT_EQ(read.rgb, written.rgb);
  EXPECT_EQ(read.organized, written.organized);
  EXPECT_EQ(read.pixels, written.pixels);
  EXPECT_EQ(read.viewpoint_origin, written.viewpoint_origin);
  EXPECT_TRUE(read.viewpoint_orientation.coeffs().isApprox(
      written.viewpoint_orientation.coeffs(), 1e-15));
}

const PcdFormat kFormats[] = {PcdFormat::kAscii, PcdFormat::kBinary,
                              PcdFormat::kBinaryCompressed};

TEST(PcdWriterTest, RoundTripsInEveryFormat) {
  TempDir dir;
  for (const PcdFormat format : kFormats) {
    for (bool colour : {false, true}) {
      SCOPED_TRACE(static_cast<int>(format) * 2 + colour);
      const PointCloud cloud = FloatCloud(1000, colour, 3);
      PcdWriteOptions options;
      options.format = format;
      const std::string path = dir.File("cloud.pcd");
      WritePcd(cloud, path, options);
      const PointCloud read = ReadPcd(path);
      ExpectSameCloud(read, cloud);
      EXPECT_EQ(read.stats.points_declared, 1000);
      EXPECT_EQ(read.width, 1000);
    }
  }
}

TEST(PcdWriterTest, DoublePrecisionIsExact) {
  PointCloud cloud = FloatCloud(50, false, 4);
  cloud.points.col(0) << 0.1, 1.0 / 3.0, -1e-300;
  for (const PcdFormat format : kFormats) {
    PcdWriteOptions options;
    options.format = format;
    options.double_precision = true;
    ExpectSameCloud(ParsePcd(FormatPcd(cloud, options), "mem"), cloud);
  }
}

TEST(PcdWriterTest, SinglePrecisionRoundsToFloat) {
  PointCloud cloud = FloatCloud(1, false, 5);
  cloud.points.col(0) << 0.1, 0.2, 0.3;
  for (const PcdFormat format : kFormats) {
    PcdWriteOptions options;
    options.format = format;
    const PointCloud read = ParsePcd(FormatPcd(cloud, options), "mem");
    EXPECT_EQ(read.points.col(0),
              cloud.points.col(0).cast<float>().cast<double>());
  }
}

TEST(PcdWriterTest, OrganizedCloudRoundTripsWithEmptyPixels) {
  // A 4 x 3 grid with 5 points: the other 7 cells are written as NaN.
  PointCloud cloud;
  cloud.width = 4;
  cloud.height = 3;
  cloud.organized = true;
  cloud.points.resize(3, 5);
  cloud.pixels.resize(2, 5);
  cloud.rgb.resize(3, 5);
  const int cells[5][2] = {{0, 0}, {0, 3}, {1, 1}, {2, 0}, {2, 3}};
  for (int i = 0; i < 5; ++i) {
    cloud.pixels.col(i) << cells[i][0], cells[i][1];
    cloud.points.col(i) << cells[i][1] * 0.5, cells[i][0] * 0.25, 1.0 + i;
    cloud.rgb.col(i) << 10 * i, 20 * i, 30 * i;
  }
  for (const PcdFormat format : kFormats) {
    PcdWriteOptions options;
    options.format = format;
    const PointCloud read = ParsePcd(FormatPcd(cloud, options), "mem");
    ExpectSameCloud(read, cloud);
    EXPECT_EQ(read.width, 4);
    EXPECT_EQ(read.height, 3);
    EXPECT_EQ(read.stats.points_declared, 12);
    EXPECT_EQ(read.stats.points_dropped_nonfinite, 7);
  }
}

TEST(PcdWriterTest, EmptyCloud) {
  for (const PcdFormat format : kFormats) {
    PcdWriteOptions options;
    options.format = format;
    const PointCloud read = ParsePcd(FormatPcd(PointCloud(), options), "mem");
    EXPECT_EQ(read.size(), 0);
  }
}

TEST(PcdWriterTest, CompressedOutputIsSmallForStructuredClouds) {
  // A flat 100 x 100 grid compresses well (repeated z and step patterns).
  PointCloud cloud;
  cloud.points.resize(3, 10000);
  for (int i = 0; i < 10000; ++i) {
    cloud.points.col(i) << (i % 100) * 0.01, (i / 100) * 0.01, 0.75;
  }
  PcdWriteOptions binary, compressed;
  compressed.format = PcdFormat::kBinaryCompressed;
  EXPECT_LT(FormatPcd(cloud, compressed).size(),
            FormatPcd(cloud, binary).size() / 2);
}

TEST(PcdWriterTest, HeaderIsReadableByPcl) {
  // PCL's field conventions: x y z rgb (F 4 packed colour), COUNT, VIEWPOINT.
  const std::string text = FormatPcd(FloatCloud(2, true, 6), {});
  EXPECT_THAT(text, HasSubstr("VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\n"
                              "TYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 2\n"
                              "HEIGHT 1\nVIEWPOINT 0.25 -1 2 0 1 0 0\n"
                              "POINTS 2\nDATA binary\n"));
}

TEST(PcdWriterTest, RejectsInconsistentClouds) {
  using ::testing::ThrowsMessage;
  PointCloud colour = FloatCloud(3, true, 7);
  colour.rgb.resize(3, 2);
  EXPECT_THAT([&] { FormatPcd(colour); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("(cloud.rgb.cols(), n = 2, 3)")));
  PointCloud organized = FloatCloud(3, false, 8);
  organized.organized = true;
  organized.width = 2;
  organized.height = 2;
  EXPECT_THAT([&] { FormatPcd(organized); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("cloud.pixels.cols() == n failed")));
  organized.pixels.resize(2, 3);
  organized.pixels << 0, 0, 1, 0, 1, 2;
  EXPECT_THAT([&] { FormatPcd(organized); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("(i, row, col, w, h = 2, 1, 2, 2, 2)")));
  organized.pixels << 0, 0, 0, 0, 1, 1;
  EXPECT_THAT([&] { FormatPcd(organized); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("!used[cell] failed (i, row, col = 2, 0, 1)")));
  organized.width = 0;
  EXPECT_THAT([&] { FormatPcd(organized); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("(w, h = 0, 2)")));
  PointCloud view = FloatCloud(1, false, 9);
  view.viewpoint_orientation.coeffs() << 0, 0, 0, 2;
  EXPECT_THAT([&] { FormatPcd(view); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("q_norm = 2")));
  view = FloatCloud(1, false, 9);
  view.viewpoint_origin.x() = std::nan("");
  EXPECT_THAT([&] { FormatPcd(view); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("cloud.viewpoint_origin.allFinite() failed")));
}

TEST(PcdWriterTest, RejectsAnUnknownFormat) {
  PcdWriteOptions options;
  std::string why;
  for (PcdFormat format :
       {PcdFormat::kAscii, PcdFormat::kBinary, PcdFormat::kBinaryCompressed}) {
    options.format = format;
    EXPECT_TRUE(options.IsValid(&why)) << why;
  }
  options.format = static_cast<PcdFormat>(7);
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_EQ(why, "format must be ascii, binary or binary_compressed, got 7");
  EXPECT_FALSE(options.IsValid(nullptr));
  EXPECT_THAT([&] { FormatPcd(FloatCloud(1, false, 9), options); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  "FormatPcd: options: format must be ascii, binary or "
                  "binary_compressed, got 7"));
}

TEST(PcdWriterTest, UnwritablePathLeavesNothingBehind) {
  TempDir dir;
  const std::string path =
      (std::filesystem::path(dir.path()) / "missing" / "out.pcd").string();
  EXPECT_THAT([&] { WritePcd(FloatCloud(2, false, 10), path); },
              ::testing::ThrowsMessage<InputError>(HasSubstr(path)));
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

}  // namespace
}  // namespace dsavoid
