#include "dsavoid/io/point_cloud.h"

#include <stdexcept>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cloud_test_util.h"
#include "dsavoid/io/pcd_reader.h"
#include "dsavoid/io/ply_reader.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;

const char kPcd[] =
    "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\n"
    "POINTS 1\nDATA ascii\n1 2 3\n";
const char kPly[] =
    "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
    "property float y\nproperty float z\nend_header\n4 5 6\n";

TEST(PointCloudTest, ReadPointCloudChoosesTheReaderByExtension) {
  TempDir dir;
  EXPECT_EQ(ReadPointCloud(dir.Write("a.pcd", kPcd)).points.col(0),
            Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(ReadPointCloud(dir.Write("b.PLY", kPly)).points.col(0),
            Eigen::Vector3d(4, 5, 6));
  // The extension decides, not the contents.
  EXPECT_THAT([&] { ReadPointCloud(dir.Write("c.pcd", kPly)); },
              ::testing::ThrowsMessage<CloudError>(
                  HasSubstr("line 1: expected a PCD header keyword")));
}

TEST(PointCloudTest, ReadPointCloudRejectsOtherExtensions) {
  TempDir dir;
  const std::string xyz = dir.Write("c.xyz", "1 2 3\n");
  EXPECT_THAT([&] { ReadPointCloud(xyz); },
              ::testing::ThrowsMessage<CloudError>(
                  xyz + ": (file): expected a .pcd or .ply point cloud file, "
                        "found '.xyz'"));
  const std::string bare = dir.Write("cloud", kPcd);
  EXPECT_THAT(
      [&] { ReadPointCloud(bare); },
      ::testing::ThrowsMessage<CloudError>(HasSubstr("found no extension")));
  EXPECT_THAT([&] { ReadPointCloud(dir.path()); },
              ::testing::ThrowsMessage<CloudError>(
                  dir.path() + ": (file): expected a .pcd or .ply point "
                               "cloud file, found a directory"));
}

TEST(PointCloudTest, ReadOptionsRejectANegativeMaxPoints) {
  CloudReadOptions options;
  std::string why;
  EXPECT_TRUE(options.IsValid(&why)) << why;
  options.max_points = 0;
  EXPECT_TRUE(options.IsValid(&why)) << why;
  options.max_points = -1;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_EQ(why, "max_points must be >= 0, got -1");
  EXPECT_FALSE(options.IsValid(nullptr));
  // Every reader refuses them, before reading the file.
  TempDir dir;
  const std::string pcd = dir.Write("a.pcd", kPcd);
  const std::string ply = dir.Write("b.ply", kPly);
  const std::string problem = ": options: max_points must be >= 0, got -1";
  using ::testing::ThrowsMessage;
  EXPECT_THAT([&] { ReadPointCloud(pcd, options); },
              ThrowsMessage<std::invalid_argument>("ReadPcd" + problem));
  EXPECT_THAT([&] { ReadPointCloud(ply, options); },
              ThrowsMessage<std::invalid_argument>("ReadPly" + problem));
  EXPECT_THAT([&] { ReadPcd(pcd, options); },
              ThrowsMessage<std::invalid_argument>("ReadPcd" + problem));
  EXPECT_THAT([&] { ParsePcd(kPcd, "a.pcd", options); },
              ThrowsMessage<std::invalid_argument>("ParsePcd" + problem));
  EXPECT_THAT([&] { ParsePly(kPly, "b.ply", options); },
              ThrowsMessage<std::invalid_argument>("ParsePlyData" + problem));
  EXPECT_THAT([&] { ParsePlyData(kPly, "b.ply", options); },
              ThrowsMessage<std::invalid_argument>("ParsePlyData" + problem));
}

TEST(PointCloudTest, CloudErrorIsAnInputError) {
  const CloudError error("f.pcd", "line 3 (SIZE)", "4 values", "3");
  const InputError& base = error;
  EXPECT_STREQ(base.what(), "f.pcd: line 3 (SIZE): expected 4 values, found 3");
  EXPECT_EQ(base.file(), "f.pcd");
  EXPECT_EQ(base.field(), "line 3 (SIZE)");
  EXPECT_EQ(base.problem(), "expected 4 values, found 3");
}

}  // namespace
}  // namespace dsavoid
