#include "dsavoid/sensor/depth_png.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/temp_dir.h"
#include "dsavoid/io/input_error.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;

TEST(DepthPngTest, RoundTripInMillimetres) {
  testing::TempDir dir;
  DepthImage image;
  image.width = 3;
  image.height = 2;
  image.depth_m = {1.2344f, std::numeric_limits<float>::quiet_NaN(),
                   0.0001f, 70.0f,
                   0.5f,    -1.0f};
  const std::string path = dir.File("d.png");
  WriteDepthPng(image, path);
  const DepthImage back = ReadDepthPng(path);
  ASSERT_EQ(back.width, 3);
  ASSERT_EQ(back.height, 2);
  EXPECT_FLOAT_EQ(back.depth_m[0], 1.234f);
  EXPECT_TRUE(std::isnan(back.depth_m[1]));
  EXPECT_TRUE(std::isnan(back.depth_m[2]));   // below 0.5 mm
  EXPECT_FLOAT_EQ(back.depth_m[3], 65.535f);  // clamped
  EXPECT_FLOAT_EQ(back.depth_m[4], 0.5f);
  EXPECT_TRUE(std::isnan(back.depth_m[5]));  // negative: no return
}

TEST(DepthPngTest, BadImagesAndFilesThrow) {
  DepthImage empty;
  EXPECT_THROW(EncodeDepthPng(empty), std::invalid_argument);
  DepthImage short_image;
  short_image.width = 2;
  short_image.height = 2;
  short_image.depth_m = {1.0f};
  try {
    EncodeDepthPng(short_image);
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("got 2x2 with 1"));
  }
  testing::TempDir dir;
  try {
    ReadDepthPng(dir.File("missing.png"));
    ADD_FAILURE() << "no throw";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("missing.png"));
  }
  dir.Write("text.png", "not a png");
  try {
    ReadDepthPng(dir.File("text.png"));
    ADD_FAILURE() << "no throw";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("text.png: (file): cannot read it as a "
                                    "PNG image"));
  }
  // A valid 1x1 8-bit grey PNG.
  const char kGrey8[] =
      "\x89\x50\x4e\x47\x0d\x0a\x1a\x0a\x00\x00\x00\x0d\x49\x48\x44\x52"
      "\x00\x00\x00\x01\x00\x00\x00\x01\x08\x00\x00\x00\x00\x3a\x7e\x9b"
      "\x55\x00\x00\x00\x0a\x49\x44\x41\x54\x78\x9c\x63\x68\x00\x00\x00"
      "\x82\x00\x81\x77\xcd\x72\xb6\x00\x00\x00\x00\x49\x45\x4e\x44\xae"
      "\x42\x60\x82";
  dir.Write("grey8.png", std::string(kGrey8, sizeof(kGrey8) - 1));
  try {
    ReadDepthPng(dir.File("grey8.png"));
    ADD_FAILURE() << "no throw";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("grey8.png: (file): expected a 16-bit "
                                    "single-channel depth PNG, found 1 "
                                    "channel(s) of 8 bits"));
  }
  // No partial file where the folder does not exist.
  DepthImage one;
  one.width = 1;
  one.height = 1;
  one.depth_m = {1.0f};
  EXPECT_THROW(WriteDepthPng(one, dir.File("no/such/d.png")), InputError);
}

}  // namespace
}  // namespace dsavoid
