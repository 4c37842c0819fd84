#include "dsavoid/io/point_cloud.h"

#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cloud_test_util.h"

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
