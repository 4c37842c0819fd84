#include "dsavoid/perception/organized_segmentation.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/shared_data.h"
#include "dsavoid/io/pcd_reader.h"
#include "perception/synthetic_room.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(std::abs(a.normalized().dot(b.normalized())), 0.0,
                              1.0)) /
         kDeg;
}

// All planes of a result: the support first, then the others.
std::vector<const PerceivedPlane*> AllPlanes(const PerceptionResult& r) {
  std::vector<const PerceivedPlane*> planes;
  if (r.plane) planes.push_back(&*r.plane);
  for (const PerceivedPlane& p : r.other_planes) planes.push_back(&p);
  return planes;
}

bool Inside(const Obstacle<Eigen::Dynamic>& obstacle,
            const Eigen::Vector3d& p) {
  return obstacle.Gamma(Vec<Eigen::Dynamic>(p)) <= 1.0;
}

class OrganizedRoomTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    room_ = new testing_room::Room(testing_room::MakeRoom(7));
    result_ = new PerceptionResult(RunPerception(room_->cloud, {}));
  }
  static void TearDownTestSuite() {
    delete result_;
    delete room_;
  }
  static testing_room::Room* room_;
  static PerceptionResult* result_;
};
testing_room::Room* OrganizedRoomTest::room_ = nullptr;
PerceptionResult* OrganizedRoomTest::result_ = nullptr;

TEST_F(OrganizedRoomTest, TakesTheGridPath) {
  const PerceptionResult& r = *result_;
  ASSERT_EQ(r.status, PerceptionStatus::kOk) << r.message;
  EXPECT_EQ(r.path, SegmentationPath::kOrganized);
  EXPECT_GE(r.block_size, 1);
  EXPECT_EQ(r.filtered_points_C.cols(),
            static_cast<Eigen::Index>(r.labels.size()));
  std::cout << "room: block " << r.block_size << ", cells "
            << r.counts.filter.after_outliers << ", filter "
            << r.timing.filter_ms << " ms, planes " << r.timing.plane_ms
            << " ms, objects " << r.timing.cluster_ms << " ms, fit "
            << r.timing.fit_ms << " ms, total " << r.timing.total_ms << " ms\n";
}

// Floor, table top, back wall, left wall: four planes with the true
// normals; the floor or the table is the support.
TEST_F(OrganizedRoomTest, FindsEveryPlaneWithItsNormal) {
  const PerceptionResult& r = *result_;
  const std::vector<const PerceivedPlane*> planes = AllPlanes(r);
  for (const PerceivedPlane* p : planes) {
    std::cout << "plane n = " << p->plane.normal_C.transpose() << ", inliers "
              << p->plane.num_inliers << ", half extents "
              << p->plane.half_extents.transpose() << ", axes "
              << p->envelope.axes.transpose() << "\n";
  }
  for (const Eigen::Vector3d& n : room_->plane_normals_C) {
    std::cout << "true normal " << n.transpose() << "\n";
  }
  ASSERT_EQ(planes.size(), 4u);
  ASSERT_TRUE(r.plane.has_value());
  EXPECT_EQ(r.plane_status, PlaneStatus::kFound);
  // Every true plane is matched by one found plane (within 3 degrees; the
  // floor and the table share a normal, so they are told apart by height).
  const std::vector<Eigen::Vector3d>& truth = room_->plane_normals_C;
  int horizontal = 0;
  int walls = 0;
  for (const PerceivedPlane* p : planes) {
    const double to_floor = AngleDeg(p->plane.normal_C, truth[0]);
    const double to_back = AngleDeg(p->plane.normal_C, truth[2]);
    const double to_left = AngleDeg(p->plane.normal_C, truth[3]);
    EXPECT_LT(std::min({to_floor, to_back, to_left}), 3.0)
        << p->plane.normal_C.transpose();
    if (to_floor < 3.0) ++horizontal;
    if (to_back < 3.0 || to_left < 3.0) ++walls;
    // Oriented into the room (towards the sensor).
    EXPECT_GT(p->plane.normal_C.dot(-p->plane.origin_C), 0.0);
  }
  EXPECT_EQ(horizontal, 2);
  EXPECT_EQ(walls, 2);
  EXPECT_LT(AngleDeg(r.plane->plane.normal_C, truth[0]), 3.0);
}

// Walls are thin slabs as large as the wall, not blobs around the room.
TEST_F(OrganizedRoomTest, WallsAreThinSlabs) {
  const PerceptionResult& r = *result_;
  int slabs = 0;
  for (const PerceivedPlane& p : r.other_planes) {
    const Eigen::Vector3d& axes = p.envelope.axes;  // a, b in-plane, c across
    EXPECT_LT(2.0 * axes[2], 0.12) << axes.transpose();
    EXPECT_GT(std::min(axes[0], axes[1]), 10.0 * axes[2]) << axes.transpose();
    EXPECT_DOUBLE_EQ(p.envelope.coverage, 1.0);
    ++slabs;
  }
  EXPECT_EQ(slabs, 3);
  // The obstacles: the support, three slabs, one per object.
  const std::vector<Obstacle<Eigen::Dynamic>> obstacles = r.Obstacles();
  EXPECT_EQ(obstacles.size(), 4 + r.objects.size());
  EXPECT_EQ(obstacles[0].name(), "table");
  EXPECT_EQ(obstacles[1].name(), "plane1");
  // The room's middle (above the table, under the ceiling) is free.
  const Eigen::Vector3d free_C = room_->ToC(Eigen::Vector3d(0.3, 0.6, 1.3));
  for (const Obstacle<Eigen::Dynamic>& obstacle : obstacles) {
    EXPECT_FALSE(Inside(obstacle, free_C)) << obstacle.name();
  }
}

// Three boxes, each found once, its centre in exactly one envelope, and
// every cell of every cluster inside its envelope (clusters over 500
// cells are fitted on hull vertices and a subsample).
TEST_F(OrganizedRoomTest, FindsEveryBoxAboveItsPlane) {
  const PerceptionResult& r = *result_;
  for (const PerceivedObject& o : r.objects) {
    std::cout << "object " << o.id << ": " << o.points_C.cols()
              << " cells, centre " << o.envelope.center_C.transpose() << ", "
              << ToString(o.envelope.type) << ", fit " << o.envelope.time_ms
              << " ms\n";
  }
  ASSERT_EQ(r.objects.size(), 3u);
  for (const Eigen::Vector3d& center : room_->box_centers_C) {
    int containing = 0;
    for (const PerceivedObject& o : r.objects) {
      ASSERT_TRUE(o.obstacle.has_value());
      if (Inside(*o.obstacle, center)) ++containing;
    }
    EXPECT_EQ(containing, 1) << center.transpose();
  }
  for (const PerceivedObject& o : r.objects) {
    for (Eigen::Index i = 0; i < o.points_C.cols(); ++i) {
      ASSERT_TRUE(Inside(*o.obstacle, o.points_C.col(i)))
          << "object " << o.id << " cell " << i;
    }
    // Labels follow the clusters.
    int labelled = 0;
    for (int label : r.labels) labelled += label == o.id ? 1 : 0;
    EXPECT_EQ(labelled, o.points_C.cols());
  }
}

TEST_F(OrganizedRoomTest, ThreadsDoNotChangeTheResult) {
  PerceptionConfig config;
  config.organized.threads = 1;
  const PerceptionResult one = RunPerception(room_->cloud, config);
  const PerceptionResult& two = *result_;
  ASSERT_EQ(one.objects.size(), two.objects.size());
  EXPECT_EQ(one.labels, two.labels);
  for (std::size_t k = 0; k < one.objects.size(); ++k) {
    EXPECT_EQ(one.objects[k].envelope.center_C,
              two.objects[k].envelope.center_C);
  }
}

TEST(OrganizedSegmentationTest, DecimationFollowsTheVoxelSize) {
  const testing_room::Room room = testing_room::MakeRoom(3);
  PerceptionConfig config;
  const OrganizedSegmentation auto_block = SegmentOrganized(room.cloud, config);
  // f = 525 is recovered from the pixel map.
  EXPECT_NEAR(auto_block.focal_length, 525.0, 0.5);
  // The smallest block whose footprint at the median range reaches 5 mm
  // and whose averaged noise is within 5 mm.
  const double pixel = auto_block.median_range / auto_block.focal_length;
  const double d = auto_block.median_range - 0.4;
  const double sigma = 0.0012 + 0.0019 * d * d;
  const int b = auto_block.block_size;
  EXPECT_GE(b * pixel, config.filter.voxel_size);
  EXPECT_LE(sigma / b, config.filter.voxel_size);
  EXPECT_TRUE((b - 1) * pixel < config.filter.voxel_size ||
              sigma / (b - 1) > config.filter.voxel_size);
  config.organized.block_size = 4;
  const OrganizedSegmentation four = SegmentOrganized(room.cloud, config);
  EXPECT_EQ(four.block_size, 4);
  EXPECT_EQ(four.grid_width, 160);
  EXPECT_EQ(four.grid_height, 120);
  EXPECT_LE(four.points_C.cols(), 160 * 120);
  EXPECT_EQ(four.planes.size(), 4u);
  EXPECT_EQ(four.objects.clusters.size(), 3u);
}

TEST(OrganizedSegmentationTest, WithoutPlanesEverythingIsAnObject) {
  const testing_room::Room room = testing_room::MakeRoom(5);
  PerceptionConfig config;
  config.plane.enabled = false;
  config.clustering.max_points = 1000000;
  const PerceptionResult r = RunPerception(room.cloud, config);
  EXPECT_EQ(r.plane_status, PlaneStatus::kDisabled);
  EXPECT_FALSE(r.plane.has_value());
  EXPECT_TRUE(r.other_planes.empty());
  // The room's surfaces are connected into one component.
  EXPECT_GE(r.objects.size(), 1u);
}

TEST(OrganizedSegmentationTest, UnorganizedCloudsKeepTheOldPath) {
  testing_room::Room room = testing_room::MakeRoom(5);
  // Every 10th point, unorganized (the voxel path is slow on all of them).
  PointCloud cloud;
  cloud.points =
      room.cloud.points(Eigen::all, Eigen::seq(0, room.cloud.size() - 1, 10));
  cloud.height = 1;
  cloud.width = cloud.size();
  const PerceptionResult r = RunPerception(cloud, {});
  EXPECT_EQ(r.path, SegmentationPath::kUnorganized);
  EXPECT_TRUE(r.other_planes.empty());
  PerceptionConfig off;
  off.organized.enabled = false;
  EXPECT_EQ(RunPerception(room.cloud, off).path,
            SegmentationPath::kUnorganized);
}

// A frame with every pixel missing: no plane, no object, no failure.
TEST(OrganizedSegmentationTest, AnEmptyFrameGivesNothing) {
  PointCloud empty = testing_room::MakeRoom(5).cloud;
  empty.points.resize(3, 0);
  empty.pixels.resize(2, 0);
  const PerceptionResult r = RunPerception(empty, {});
  EXPECT_EQ(r.status, PerceptionStatus::kOk);
  EXPECT_EQ(r.path, SegmentationPath::kOrganized);
  EXPECT_FALSE(r.plane.has_value());
  EXPECT_TRUE(r.other_planes.empty());
  EXPECT_TRUE(r.objects.empty());
  EXPECT_EQ(r.filtered_points_C.cols(), 0);
}

TEST(OrganizedSegmentationTest, RejectsCloudsThatAreNotAGrid) {
  testing_room::Room room = testing_room::MakeRoom(5, 1.0, 0.5);
  PointCloud flat = room.cloud;
  flat.organized = false;
  EXPECT_THROW(SegmentOrganized(flat, {}), std::invalid_argument);
  PointCloud outside = room.cloud;
  outside.pixels(1, 10) = 640;
  try {
    SegmentOrganized(outside, {});
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("outside the 640 x 480 grid"));
  }
  PointCloud nan = room.cloud;
  nan.points(2, 3) = std::nan("");
  try {
    SegmentOrganized(nan, {});
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("not finite"));
  }
  PointCloud short_map = room.cloud;
  short_map.pixels.conservativeResize(2, 3);
  EXPECT_THROW(SegmentOrganized(short_map, {}), std::invalid_argument);
  PerceptionConfig bad;
  bad.organized.threads = 0;
  try {
    SegmentOrganized(room.cloud, bad);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("organized.threads"));
  }
}

// PCL's table scene (organized 640 x 480) on the grid path: the same table
// and the same single object (the mug) as the unorganized path.
TEST(OrganizedRealScanTest, TableSceneGivesTheTableAndTheMug) {
  const std::string path =
      testing_data::SharedData("pcd/table_scene_mug_stereo_textured.pcd")
          .string();
  DSAVOID_REQUIRE_SHARED(path);
  const PointCloud cloud = ReadPcd(path);
  ASSERT_TRUE(cloud.organized);
  const PerceptionResult r = RunPerception(cloud, {});
  ASSERT_EQ(r.path, SegmentationPath::kOrganized);
  ASSERT_TRUE(r.plane.has_value());
  // The plane PCL's cylinder tutorial reports for this file.
  const Eigen::Vector3d tutorial(0.0161902, -0.837667, -0.545941);
  EXPECT_LT(AngleDeg(r.plane->plane.normal_C, tutorial), 2.0);
  EXPECT_NEAR(r.plane->plane.offset, 0.528862, 0.01);
  ASSERT_EQ(r.objects.size(), 1u);
  const PerceivedObject& mug = r.objects[0];
  EXPECT_NEAR(mug.envelope.center_C.x(), 0.05, 0.03);
  EXPECT_NEAR(mug.envelope.center_C.y(), 0.07, 0.03);
  EXPECT_NEAR(mug.envelope.center_C.z(), 0.79, 0.03);
  for (Eigen::Index i = 0; i < mug.points_C.cols(); ++i) {
    ASSERT_TRUE(Inside(*mug.obstacle, mug.points_C.col(i))) << i;
  }
  EXPECT_LT(mug.envelope.Axes().maxCoeff(), 0.12);
  std::cout << "table scene: block " << r.block_size << ", filter "
            << r.timing.filter_ms << " ms, segment " << r.timing.segment_ms
            << " ms, fit " << r.timing.fit_ms << " ms, mug "
            << mug.points_C.cols() << " cells\n";
}

}  // namespace
}  // namespace dsavoid
