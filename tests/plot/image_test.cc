#include "dsavoid/plot/image.h"

#include <sys/stat.h>

#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/temp_dir.h"
#include "dsavoid/io/input_error.h"

namespace dsavoid {
namespace plot {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

Image Gradient(int w, int h) {
  Image image;
  image.width = w;
  image.height = h;
  image.rgb.resize(static_cast<size_t>(w) * h * 3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const size_t i = (static_cast<size_t>(y) * w + x) * 3;
      image.rgb[i] = static_cast<std::uint8_t>(x);
      image.rgb[i + 1] = static_cast<std::uint8_t>(y);
      image.rgb[i + 2] = 200;
    }
  }
  return image;
}

TEST(ImageTest, PngRoundTripIsLossless) {
  const Image image = Gradient(40, 30);
  const std::vector<std::uint8_t> png = EncodePng(image);
  ASSERT_GE(png.size(), 8u);
  EXPECT_EQ(png[1], 'P');
  EXPECT_EQ(png[2], 'N');
  EXPECT_EQ(png[3], 'G');
  const Image back = DecodePng(png);
  EXPECT_EQ(back.width, 40);
  EXPECT_EQ(back.height, 30);
  EXPECT_EQ(back.rgb, image.rgb);
  EXPECT_EQ(back.At(5, 7), (Rgb{5, 7, 200}));
}

TEST(ImageTest, WritesAndReadsFiles) {
  const dsavoid::testing::TempDir scratch;
  const std::string path = scratch.File("out.png");
  WritePng(Gradient(20, 10), path);
  const Image back = ReadPng(path);
  EXPECT_EQ(back.width, 20);
  EXPECT_EQ(back.height, 10);
}

TEST(ImageTest, FailedWriteLeavesNoFile) {
  const dsavoid::testing::TempDir scratch;
  const std::string path = scratch.File("missing/out.png");
  EXPECT_THAT([&] { WritePng(Gradient(4, 4), path); },
              ThrowsMessage<InputError>(HasSubstr(path)));
  struct stat info;
  EXPECT_NE(stat(path.c_str(), &info), 0);
  // A bad image never touches an existing file.
  const std::string existing = scratch.File("keep.png");
  { std::ofstream(existing) << "old"; }
  Image broken = Gradient(4, 4);
  broken.rgb.pop_back();
  EXPECT_THAT([&] { WritePng(broken, existing); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("expected")));
  std::ifstream in(existing);
  std::string contents;
  in >> contents;
  EXPECT_EQ(contents, "old");
}

TEST(ImageTest, RejectsBadInput) {
  EXPECT_THAT([] { EncodePng(Image{}); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("image.width > 0 && image.height > 0")));
  EXPECT_THAT(
      [] {
        DecodePng({1, 2, 3});
      },
      ThrowsMessage<std::runtime_error>(HasSubstr("not a decodable")));
  EXPECT_THAT([] { ReadPng("/nonexistent/x.png"); },
              ThrowsMessage<std::runtime_error>(
                  HasSubstr("cannot read /nonexistent/x.png")));
  EXPECT_THAT([] { Gradient(3, 3).At(3, 0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("x, y, width")));
}

}  // namespace
}  // namespace plot
}  // namespace dsavoid
