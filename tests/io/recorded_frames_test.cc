#include "dsavoid/io/recorded_frames.h"

#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/shared_data.h"
#include "common/temp_dir.h"

namespace dsavoid {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using testing::TempDir;
using ::testing::ThrowsMessage;

std::vector<std::string> Names(const std::vector<RecordedFrame>& frames) {
  std::vector<std::string> names;
  for (const RecordedFrame& frame : frames) {
    names.push_back(std::filesystem::path(frame.path).filename().string());
  }
  return names;
}

TEST(RecordedFramesTest, KinectSequenceTimesFromNames) {
  const std::filesystem::path dir =
      testing_data::SharedData("pcd/kinect_sequence");
  DSAVOID_REQUIRE_SHARED(dir);
  const std::vector<RecordedFrame> frames =
      ListRecordedFrames(dir.string(), 30.0);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(Names(frames),
            (std::vector<std::string>{"frame_20121214T142255.814212.pcd",
                                      "frame_20121214T142256.068683.pcd",
                                      "frame_20121214T142256.332395.pcd"}));
  EXPECT_EQ(frames[0].time_s, 0.0);
  EXPECT_NEAR(frames[1].time_s, 0.254471, 1e-9);
  EXPECT_NEAR(frames[2].time_s, 0.518183, 1e-9);
  for (const RecordedFrame& frame : frames) {
    EXPECT_TRUE(std::filesystem::is_regular_file(frame.path)) << frame.path;
  }
}

TEST(RecordedFramesTest, SortsByNameAndUsesTheRateWithoutStamps) {
  TempDir dir;
  dir.Write("b.pcd", "");
  dir.Write("a.pcd", "");
  dir.Write("c.PCD", "");
  dir.Write("notes.txt", "");
  dir.Write("d.pcd.bak", "");
  std::filesystem::create_directory(dir.File("e.pcd"));  // not a file
  const std::vector<RecordedFrame> frames = ListRecordedFrames(dir.path(), 4.0);
  EXPECT_EQ(Names(frames),
            (std::vector<std::string>{"a.pcd", "b.pcd", "c.PCD"}));
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[0].time_s, 0.0);
  EXPECT_EQ(frames[1].time_s, 0.25);
  EXPECT_EQ(frames[2].time_s, 0.5);
  EXPECT_EQ(frames[0].path, dir.File("a.pcd"));
}

TEST(RecordedFramesTest, StampsAcrossMidnightAndMonthEnds) {
  TempDir dir;
  dir.Write("x_20120229T235959.5.pcd", "");  // leap day
  dir.Write("x_20120301T000000.25.pcd", "");
  dir.Write("x_20120301T000001.pcd", "");  // no fraction
  const std::vector<RecordedFrame> frames = ListRecordedFrames(dir.path(), 1.0);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[0].time_s, 0.0);
  EXPECT_NEAR(frames[1].time_s, 0.75, 1e-12);
  EXPECT_NEAR(frames[2].time_s, 1.5, 1e-12);
}

TEST(RecordedFramesTest, OneNameWithoutStampFallsBackToTheRate) {
  TempDir dir;
  dir.Write("frame_20121214T142255.814212.pcd", "");
  dir.Write("frame_20121214T142256.068683.pcd", "");
  dir.Write("frame_last.pcd", "");
  const std::vector<RecordedFrame> frames =
      ListRecordedFrames(dir.path(), 10.0);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[1].time_s, 0.1);
  EXPECT_EQ(frames[2].time_s, 0.2);
}

TEST(RecordedFramesTest, InvalidCalendarDatesAreNotStamps) {
  TempDir dir;
  // February 30th and hour 24 are not times: both names fall back.
  dir.Write("a_20120230T101010.pcd", "");
  dir.Write("b_20120301T241010.pcd", "");
  const std::vector<RecordedFrame> frames = ListRecordedFrames(dir.path(), 2.0);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[1].time_s, 0.5);
}

TEST(RecordedFramesTest, RejectsStampsThatDoNotIncrease) {
  TempDir dir;
  dir.Write("a_20121214T142256.000000.pcd", "");
  dir.Write("b_20121214T142255.000000.pcd", "");
  EXPECT_THAT([&] { ListRecordedFrames(dir.path(), 30.0); },
              ThrowsMessage<std::invalid_argument>(AllOf(
                  HasSubstr(dir.path()), HasSubstr("not strictly increasing"),
                  HasSubstr("b_20121214T142255.000000.pcd"))));
  TempDir same;
  same.Write("a_20121214T142256.5.pcd", "");
  same.Write("b_20121214T142256.5.pcd", "");
  EXPECT_THROW(ListRecordedFrames(same.path(), 30.0), std::invalid_argument);
}

TEST(RecordedFramesTest, RejectsBadFoldersAndRates) {
  TempDir dir;
  const std::string missing = dir.File("missing");
  EXPECT_THAT([&] { ListRecordedFrames(missing, 30.0); },
              ThrowsMessage<std::invalid_argument>(
                  AllOf(HasSubstr(missing), HasSubstr("no such directory"))));
  const std::string file = dir.Write("a.pcd", "");
  EXPECT_THAT([&] { ListRecordedFrames(file, 30.0); },
              ThrowsMessage<std::invalid_argument>(
                  AllOf(HasSubstr(file), HasSubstr("not a directory"))));
  TempDir empty;
  empty.Write("a.ply", "");
  EXPECT_THAT([&] { ListRecordedFrames(empty.path(), 30.0); },
              ThrowsMessage<std::invalid_argument>(AllOf(
                  HasSubstr(empty.path()), HasSubstr("holds no .pcd file"))));
  for (const double rate : {0.0, -1.0, std::numeric_limits<double>::infinity(),
                            std::numeric_limits<double>::quiet_NaN()}) {
    EXPECT_THAT([&] { ListRecordedFrames(dir.path(), rate); },
                ThrowsMessage<std::invalid_argument>(
                    AllOf(HasSubstr(dir.path()), HasSubstr("frame rate"))))
        << rate;
  }
}

}  // namespace
}  // namespace dsavoid
