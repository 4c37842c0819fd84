#include "dsavoid/perception/pipeline.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/shared_data.h"
#include "common/temp_dir.h"
#include "concave_shapes.h"
#include "dsavoid/core/constants.h"
#include "dsavoid/core/sphere.h"
#include "dsavoid/io/pcd_reader.h"
#include "dsavoid/io/pcd_writer.h"
#include "synthetic_scene.h"
#include "synthetic_shapes.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

std::string DataFile(const std::string& name) {
  return testing_data::SharedData("pcd/" + name).string();
}

double GammaAt(const PerceivedObject& object, const Eigen::Vector3d& p) {
  return object.obstacle->Gamma(Vec<Eigen::Dynamic>(p));
}

// Every envelope contains every point of its cluster, and the result is
// consistent (labels, counts, timing).
void ExpectConsistent(const PerceptionResult& r) {
  ASSERT_EQ(r.status, PerceptionStatus::kOk) << r.message;
  int clustered = 0;
  for (std::size_t k = 0; k < r.objects.size(); ++k) {
    const PerceivedObject& object = r.objects[k];
    EXPECT_EQ(object.id, static_cast<int>(k));
    ASSERT_TRUE(object.obstacle.has_value()) << object.id;
    EXPECT_EQ(object.envelope.coverage, 1.0);
    EXPECT_EQ(object.obstacle->name(), "object" + std::to_string(k));
    for (Eigen::Index i = 0; i < object.points_C.cols(); ++i) {
      ASSERT_LE(GammaAt(object, object.points_C.col(i)), 1.0)
          << "object " << k << " point " << i;
    }
    EXPECT_GT(object.envelope.volume, 0.0);
    clustered +=
        static_cast<int>(object.points_C.cols()) + object.outliers.count;
  }
  EXPECT_EQ(clustered, r.counts.clustered_points);
  ASSERT_EQ(r.labels.size(),
            static_cast<std::size_t>(r.filtered_points_C.cols()));
  int plane_labels = 0;
  std::vector<int> per_object(r.objects.size(), 0);
  for (int label : r.labels) {
    if (label == kLabelPlane) ++plane_labels;
    if (label >= 0) ++per_object.at(static_cast<std::size_t>(label));
  }
  EXPECT_EQ(plane_labels, r.counts.plane_inliers);
  for (std::size_t k = 0; k < r.objects.size(); ++k) {
    EXPECT_EQ(per_object[k], r.objects[k].points_C.cols());
  }
  const PerceptionTiming& t = r.timing;
  EXPECT_GT(t.total_ms, 0.0);
  EXPECT_NEAR(t.segment_ms, t.plane_ms + t.cluster_ms, 1e-9);
  EXPECT_GE(t.total_ms, t.filter_ms + t.segment_ms + t.fit_ms - 1e-6);
  // The obstacles: table first, then the objects, then the enclosed small
  // clusters.
  const std::vector<Obstacle<Eigen::Dynamic>> obstacles = r.Obstacles();
  ASSERT_EQ(obstacles.size(),
            r.objects.size() + (r.plane ? 1 : 0) + r.counts.small_enclosed);
  if (r.plane) EXPECT_EQ(obstacles.front().name(), "table");
  ASSERT_EQ(r.small_clusters.size(),
            static_cast<std::size_t>(r.clustering.small_clusters));
  EXPECT_EQ(r.counts.small_enclosed + r.counts.small_noise,
            r.clustering.small_clusters);
}

// The scene goes through a PCD file (binary, as written by our writer and
// read back by our reader), as the CLI sees it.
PointCloud ThroughPcd(const PointCloud& cloud) {
  testing::TempDir dir;
  const std::string path = dir.File("scene.pcd");
  WritePcd(cloud, path);
  return ReadPcd(path);
}

TEST(PipelineTest, TableWithThreeObjects) {
  testing::TableScene scene;
  scene.objects = testing::DefaultObjects();
  const PointCloud cloud = ThroughPcd(testing::MakeTableScene(scene, 7));
  EXPECT_EQ(cloud.viewpoint_origin, scene.viewpoint_C);
  const PerceptionResult r = RunPerception(cloud, PerceptionConfig{});
  ExpectConsistent(r);
  ASSERT_EQ(r.plane_status, PlaneStatus::kFound) << r.plane_message;
  ASSERT_TRUE(r.plane.has_value());
  EXPECT_GT(r.plane->plane.normal_C.z(), 0.999);
  EXPECT_NEAR(r.plane->plane.offset, 0.0, 0.003);
  EXPECT_EQ(r.plane->envelope.coverage, 1.0);
  // Every plane inlier is inside the table envelope.
  const Obstacle<Eigen::Dynamic> table = r.plane->envelope.ToObstacle("t");
  for (Eigen::Index i = 0; i < r.filtered_points_C.cols(); ++i) {
    if (r.labels[i] == kLabelPlane) {
      ASSERT_LE(table.Gamma(Vec<Eigen::Dynamic>(r.filtered_points_C.col(i))),
                1.0);
    }
  }
  ASSERT_EQ(r.objects.size(), 3u);
  // Each true object centre lies inside exactly one envelope.
  for (const testing::SceneObject& truth : scene.objects) {
    int inside = 0;
    for (const PerceivedObject& object : r.objects) {
      if (GammaAt(object, truth.center_C) < 1.0) ++inside;
    }
    EXPECT_EQ(inside, 1) << truth.center_C.transpose();
  }
  // Outliers above the table stay out of the objects (SOR, min_points).
  EXPECT_LE(r.counts.clustered_points, r.counts.object_points);
}

TEST(PipelineTest, HeavyOutliersAndNoiseStillGiveThreeObjects) {
  testing::TableScene scene;
  scene.objects = testing::DefaultObjects();
  scene.noise_sigma = 0.002;
  scene.outlier_fraction = 0.05;
  const PerceptionResult r =
      RunPerception(testing::MakeTableScene(scene, 11), PerceptionConfig{});
  ExpectConsistent(r);
  EXPECT_TRUE(r.plane.has_value());
  EXPECT_EQ(r.objects.size(), 3u);
}

// One box seen from a viewpoint, no table: its faces are not supports.
TEST(PipelineTest, SingleObjectWithoutPlane) {
  testing::TableScene scene;
  scene.with_table = false;
  scene.outlier_fraction = 0.0;
  testing::SceneObject box;
  box.shape.kind = testing::TrueShape::kBox;
  box.shape.half = Eigen::Vector3d(0.035, 0.045, 0.1);
  box.center_C = Eigen::Vector3d(0.0, 0.0, 0.1);
  box.yaw = 0.5;
  box.num_points = 6000;
  scene.objects = {box};
  const PerceptionResult r = RunPerception(
      ThroughPcd(testing::MakeTableScene(scene, 5)), PerceptionConfig{});
  ExpectConsistent(r);
  EXPECT_FALSE(r.plane.has_value());
  EXPECT_NE(r.plane_status, PlaneStatus::kFound);
  ASSERT_EQ(r.objects.size(), 1u);
  EXPECT_EQ(r.counts.plane_inliers, 0);
}

// One object sampled all around (MakeCluster), randomly turned, as the
// only content of a cloud whose viewpoint is the origin.
PointCloud OneObject(const testing::ClusterSpec& spec,
                     const Eigen::Vector3d& center_C, unsigned seed) {
  std::mt19937 rng(seed);
  PointCloud cloud;
  cloud.points =
      testing::MakeCluster(spec, center_C, testing::RandomRotation3(&rng), &rng)
          .points_C;
  return cloud;
}

// An ellipsoid sampled all around (a merged scan), its PCD VIEWPOINT the
// default origin 1 m away: a full view, fitted without mirroring. Before
// the view decision it was completed as a single view and came out with
// eps (0.91, 0.83) and 3.5 times its volume. The plane search is off: with
// it, the flattish back of this ellipsoid (750 points within 1 cm of a
// plane, nothing behind it) passes as a support, a wall the object stands
// against, and only the front is left (`fit --single` has no plane).
TEST(PipelineTest, CloudAllAroundAnObjectIsNotCompleted) {
  testing::ClusterSpec spec;
  spec.shape.kind = testing::TrueShape::kSuperquadric;
  spec.shape.half = Eigen::Vector3d(0.05, 0.06, 0.07);
  spec.num_points = 3000;
  const PointCloud cloud =
      OneObject(spec, Eigen::Vector3d(0.1, 0.0, 1.0), 1111);
  PerceptionConfig config;
  config.filter.voxel_size = 0.0;
  config.plane.enabled = false;
  const PerceptionResult r = RunPerception(ThroughPcd(cloud), config);
  ExpectConsistent(r);
  ASSERT_EQ(r.objects.size(), 1u);
  const PerceivedObject& o = r.objects[0];
  EXPECT_EQ(o.view.mode, ViewMode::kFullView) << o.view.reason;
  EXPECT_EQ(o.envelope.num_virtual_points, 0);
  ASSERT_TRUE(o.envelope.superquadric.has_value())
      << o.envelope.fallback_reason;
  EXPECT_NEAR(o.envelope.superquadric->eps1(), 1.0, 0.05);
  EXPECT_NEAR(o.envelope.superquadric->eps2(), 1.0, 0.05);
  EXPECT_LT(o.envelope.volume / spec.shape.Volume(), 1.3);
  // Disabling the detection gives the old completion.
  config.fit.detect_full_view = false;
  const PerceptionResult old = RunPerception(ThroughPcd(cloud), config);
  ASSERT_EQ(old.objects.size(), 1u);
  EXPECT_EQ(old.objects[0].view.mode, ViewMode::kSingleView);
  EXPECT_GT(old.objects[0].envelope.num_virtual_points, 0);
  EXPECT_GT(old.objects[0].envelope.volume / spec.shape.Volume(), 2.0);
}

// Clusters below min_points: reported; a sparse object gets a small
// enclosing ellipsoid, a speck of noise does not.
TEST(PipelineTest, SmallClustersAreReportedAndEnclosedUnlessNoise) {
  std::mt19937 rng(1113);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  PointCloud cloud;
  cloud.points.resize(3, 64 + 3);
  // A sparse 6 cm object of 64 points (below min_points = 100).
  for (int i = 0; i < 64; ++i) {
    cloud.points.col(i) = Eigen::Vector3d(0.3, 0.0, 1.0) +
                          0.03 * Eigen::Vector3d(u(rng), u(rng), u(rng));
  }
  // A speck: 3 points within 1 cm, far from it.
  for (int i = 64; i < 67; ++i) {
    cloud.points.col(i) = Eigen::Vector3d(-0.3, 0.0, 1.0) +
                          0.005 * Eigen::Vector3d(u(rng), u(rng), u(rng));
  }
  PerceptionConfig config;
  config.filter.voxel_size = 0.0;
  config.filter.outlier_removal = false;
  const PerceptionResult r = RunPerception(cloud, config);
  ExpectConsistent(r);
  EXPECT_TRUE(r.objects.empty());
  ASSERT_EQ(r.small_clusters.size(), 2u);
  EXPECT_EQ(r.counts.small_enclosed, 1);
  EXPECT_EQ(r.counts.small_noise, 1);
  for (const SmallCluster& s : r.small_clusters) {
    if (s.num_points == 64) {
      EXPECT_FALSE(s.noise);
      EXPECT_GT(s.extent.maxCoeff(), 0.05);
      ASSERT_TRUE(s.envelope.has_value());
      ASSERT_TRUE(s.obstacle.has_value());
      EXPECT_EQ(s.envelope->coverage, 1.0);
      for (Eigen::Index i = 0; i < s.points_C.cols(); ++i) {
        EXPECT_LE(s.obstacle->Gamma(Vec<Eigen::Dynamic>(s.points_C.col(i))),
                  1.0);
      }
    } else {
      EXPECT_EQ(s.num_points, 3);
      EXPECT_TRUE(s.noise);
      EXPECT_FALSE(s.envelope.has_value());
      EXPECT_LT(s.extent.maxCoeff(), 0.02);
    }
  }
  ASSERT_EQ(r.Obstacles().size(), 1u);
  EXPECT_THAT(r.Obstacles()[0].name(), ::testing::StartsWith("small"));
  // Without enclosing they are still reported.
  config.clustering.enclose_small = false;
  const PerceptionResult reported = RunPerception(cloud, config);
  EXPECT_EQ(reported.small_clusters.size(), 2u);
  EXPECT_TRUE(reported.Obstacles().empty());
}

// plane.fragment_bands: a small cluster lying on the table within that many
// inlier bands (a fragment of it, or noise on it) is enclosed as it is; one
// farther off is completed along its viewing rays, behind it (a small object
// whose back the sensor cannot see).
TEST(PipelineTest, SmallClusterOnThePlaneIsAFragmentNotCompleted) {
  testing::TableScene scene;
  scene.outlier_fraction = 0.0;
  scene.noise_sigma = 0.0005;
  PointCloud cloud = testing::MakeTableScene(scene, 31);
  // 64 points in a 6 x 6 cm patch 1.3-1.7 cm above the table: off its
  // inliers (distance_threshold 1 cm), within 3 bands of it.
  std::mt19937 rng(32);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Index n0 = cloud.points.cols();
  cloud.points.conservativeResize(3, n0 + 64);
  for (int i = 0; i < 64; ++i) {
    cloud.points.col(n0 + i) = Eigen::Vector3d(
        0.1 + 0.03 * u(rng), 0.1 + 0.03 * u(rng), 0.015 + 0.002 * u(rng));
  }
  cloud.width = cloud.points.cols();
  cloud.stats.points_declared = cloud.stats.points_valid = cloud.width;
  PerceptionConfig config;
  config.filter.voxel_size = 0.0;
  config.filter.outlier_removal = false;
  const auto patch = [&](const PerceptionResult& r) -> const SmallCluster* {
    for (const SmallCluster& s : r.small_clusters) {
      if (s.num_points == 64) return &s;
    }
    return nullptr;
  };
  const PerceptionResult on_plane = RunPerception(cloud, config);
  ExpectConsistent(on_plane);
  ASSERT_TRUE(on_plane.plane.has_value());
  const SmallCluster* fragment = patch(on_plane);
  ASSERT_NE(fragment, nullptr);
  ASSERT_TRUE(fragment->envelope.has_value());
  config.plane.fragment_bands = 1.0;  // the patch is off the plane now
  const PerceptionResult off_plane = RunPerception(cloud, config);
  ExpectConsistent(off_plane);
  const SmallCluster* object = patch(off_plane);
  ASSERT_NE(object, nullptr);
  ASSERT_TRUE(object->envelope.has_value());
  // Both contain the patch; only the object's reaches behind it, away from
  // the sensor (down through the table here).
  for (const SmallCluster* s : {fragment, object}) {
    for (Eigen::Index i = 0; i < s->points_C.cols(); ++i) {
      EXPECT_LE(s->obstacle->Gamma(Vec<Eigen::Dynamic>(s->points_C.col(i))),
                1.0);
    }
  }
  const Eigen::Vector3d behind =
      Eigen::Vector3d(0.1, 0.1, 0.015) +
      0.04 *
          (Eigen::Vector3d(0.1, 0.1, 0.015) - scene.viewpoint_C).normalized();
  EXPECT_GT(fragment->obstacle->Gamma(Vec<Eigen::Dynamic>(behind)), 1.0);
  EXPECT_LT(object->obstacle->Gamma(Vec<Eigen::Dynamic>(behind)), 1.0);
  EXPECT_GT(object->envelope->volume, 2.0 * fragment->envelope->volume);
}

// Scene-mode outliers (off by default): on, a cluster's isolated
// off-surface points are left out and labelled unassigned.
TEST(PipelineTest, ObjectOutliersInSceneModeWhenEnabled) {
  testing::ClusterSpec spec;
  spec.shape.kind = testing::TrueShape::kSuperquadric;
  spec.shape.half = Eigen::Vector3d(0.08, 0.06, 0.07);
  spec.num_points = 2500;
  spec.outlier_fraction = 0.1;
  const PointCloud cloud =
      OneObject(spec, Eigen::Vector3d(0.0, 0.1, 1.0), 1115);
  const int num_outliers = 250;  // 10 % of 2500 (MakeCluster)
  PerceptionConfig config;
  config.filter.voxel_size = 0.0;
  config.filter.outlier_removal = false;
  const PerceptionResult off = RunPerception(cloud, config);
  ASSERT_EQ(off.objects.size(), 1u);
  EXPECT_EQ(off.objects[0].outliers.count, 0);
  EXPECT_EQ(off.objects[0].outliers.rule, "disabled");
  config.fit.outliers.enabled = true;
  const PerceptionResult on = RunPerception(cloud, config);
  ExpectConsistent(on);
  ASSERT_EQ(on.objects.size(), 1u);
  const PerceivedObject& o = on.objects[0];
  EXPECT_GT(o.outliers.count, num_outliers / 3);
  EXPECT_EQ(on.counts.object_outliers, o.outliers.count);
  EXPECT_EQ(o.points_C.cols() + o.outliers.count, on.counts.clustered_points);
  EXPECT_LT(o.envelope.volume, off.objects[0].envelope.volume);
}

// fit.decomposition: an L block alone (no plane) is split into part
// obstacles named object0_part<k> that replace object0 in Obstacles() and
// together enclose every point; AssignObjectIds renames them.
TEST(PipelineTest, ConvexDecompositionGivesPartObstacles) {
  PointCloud cloud;
  cloud.points = testing::SampleBoxUnion(testing::LShape(), 4000, 31);
  cloud.viewpoint_origin = Eigen::Vector3d(0.15, 0.15, 1.0);
  PerceptionConfig config;
  config.plane.enabled = false;
  config.fit.detect_full_view = false;
  config.fit.envelope.partial_view.enabled = false;
  const PerceptionResult off = RunPerception(cloud, config);
  ASSERT_EQ(off.objects.size(), 1u);
  EXPECT_FALSE(off.objects[0].decomposition.has_value());
  ASSERT_EQ(off.Obstacles().size(), 1u);

  config.fit.decomposition.max_parts = 4;
  // (Not ExpectConsistent: it counts one obstacle per object.)
  PerceptionResult r = RunPerception(cloud, config);
  ASSERT_EQ(r.objects.size(), 1u);
  const PerceivedObject& o = r.objects[0];
  ASSERT_TRUE(o.decomposition.has_value());
  ASSERT_TRUE(o.decomposition->decomposed) << o.decomposition->reason;
  ASSERT_GE(o.part_obstacles.size(), 2u);
  EXPECT_EQ(o.obstacle->name(), "object0");
  const std::vector<Obstacle<Eigen::Dynamic>> obstacles = r.Obstacles();
  ASSERT_EQ(obstacles.size(), o.part_obstacles.size());
  for (std::size_t k = 0; k < obstacles.size(); ++k) {
    EXPECT_EQ(obstacles[k].name(), "object0_part" + std::to_string(k));
  }
  for (Eigen::Index i = 0; i < o.points_C.cols(); ++i) {
    double gamma = HUGE_VAL;
    for (const Obstacle<Eigen::Dynamic>& part : obstacles) {
      gamma = std::min(gamma, part.Gamma(Eigen::VectorXd(o.points_C.col(i))));
    }
    ASSERT_LE(gamma, 1.0) << "point " << i;
  }
  AssignObjectIds({7}, &r);
  EXPECT_EQ(r.Obstacles()[1].name(), "object7_part1");
}

TEST(PipelineTest, EmptyCloud) {
  PointCloud cloud;
  cloud.points.resize(3, 0);
  const PerceptionResult r = RunPerception(cloud, PerceptionConfig{});
  ExpectConsistent(r);
  EXPECT_EQ(r.plane_status, PlaneStatus::kTooFewPoints);
  EXPECT_TRUE(r.objects.empty());
}

TEST(PipelineTest, FilterFailureIsAStatusNamingTheField) {
  PointCloud cloud;
  cloud.points.resize(3, 2);
  cloud.points << 0, 500, 0, 500, 0, 500;
  PerceptionConfig config;
  config.filter.voxel_size = 0.001;
  const PerceptionResult r = RunPerception(cloud, config);
  EXPECT_EQ(r.status, PerceptionStatus::kFailed);
  EXPECT_THAT(r.message, ::testing::StartsWith("filter.voxel_size: 0.001 m "
                                               "is too small"));
  EXPECT_TRUE(r.objects.empty());
}

TEST(PipelineTest, InvalidConfigThrows) {
  PerceptionConfig config;
  config.plane.min_inliers = 0;
  EXPECT_THAT([&] { RunPerception(PointCloud{}, config); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  "RunPerception: invalid config: plane.min_inliers: must be "
                  ">= 3, got 0"));
}

// Real scans (skipped without ../shared/data).

// table_scene_mug_stereo_textured.pcd: a stereo scan of a mug on a table
// (PCL's test data). PCL's cylinder segmentation tutorial reports, for this
// file, the table plane 0.0161902 x - 0.837667 y - 0.545941 z + 0.528862
// = 0 and the mug as a cylinder of radius 0.031 around the axis through
// (0.0585246, 0.0573773, 0.774763) along (-0.00186, 0.838651, 0.544719).
// We check: the table plane is found within 2 degrees and 1 cm of that
// plane, with the sensor (VIEWPOINT origin) on its normal's side; one
// envelope contains the mug's axis from 1 cm above the table up to the top
// of its cluster, and is mug-sized (every axis < 12 cm); every envelope
// contains all its cluster points.
TEST(PipelineRealScanTest, TableSceneGivesTheTableAndTheMug) {
  const std::string path = DataFile("table_scene_mug_stereo_textured.pcd");
  DSAVOID_REQUIRE_SHARED(path);
  const PointCloud cloud = ReadPcd(path);
  const PerceptionResult r = RunPerception(cloud, PerceptionConfig{});
  ExpectConsistent(r);
  ASSERT_TRUE(r.plane.has_value()) << r.plane_message;
  const SupportingPlane& plane = r.plane->plane;
  const Eigen::Vector3d pcl_normal =
      Eigen::Vector3d(0.0161902, -0.837667, -0.545941).normalized();
  EXPECT_GT(plane.normal_C.dot(pcl_normal), std::cos(2.0 * kPi / 180.0));
  EXPECT_NEAR(plane.offset, 0.528862, 0.01);
  EXPECT_GT(plane.Height(cloud.viewpoint_origin), 0.0);

  const Eigen::Vector3d axis_point(0.0585246, 0.0573773, 0.774763);
  const Eigen::Vector3d up = plane.normal_C;
  const Eigen::Vector3d foot = axis_point - plane.Height(axis_point) * up;
  const PerceivedObject* mug = nullptr;
  for (const PerceivedObject& object : r.objects) {
    if (GammaAt(object, foot + 0.05 * up) < 1.0) mug = &object;
  }
  ASSERT_NE(mug, nullptr) << "no envelope around the mug";
  EXPECT_EQ(mug->view.mode, ViewMode::kSingleView) << mug->view.reason;
  double top = 0.0;
  for (Eigen::Index i = 0; i < mug->points_C.cols(); ++i) {
    top = std::max(top, plane.Height(mug->points_C.col(i)));
  }
  EXPECT_GT(top, 0.08);  // the mug is about 10 cm tall
  for (double h = 0.01; h <= top; h += 0.005) {
    EXPECT_LT(GammaAt(*mug, foot + h * up), 1.0) << "axis at height " << h;
  }
  EXPECT_LT(mug->envelope.Axes().maxCoeff(), 0.12);
  EXPECT_GT(mug->points_C.cols(), 300);
}

// milk.pcd: one milk carton seen from one viewpoint (two faces visible),
// no table. We check: no plane (both faces fail the support test), one
// object, its envelope contains every point; with the default choice
// (superquadric_factor 1.1) the hull polytope, the box-like superquadric
// (both exponents <= 0.6) being 1.43 / 1.26 = 1.14 times its volume; with a
// factor of 2 the superquadric (envelope_fit_test.cc checks its ratio).
TEST(PipelineRealScanTest, MilkCartonGivesOneBoxLikeEnvelope) {
  const std::string path = DataFile("milk.pcd");
  DSAVOID_REQUIRE_SHARED(path);
  const PointCloud cloud = ReadPcd(path);
  const PerceptionResult r = RunPerception(cloud, PerceptionConfig{});
  ExpectConsistent(r);
  EXPECT_FALSE(r.plane.has_value());
  ASSERT_EQ(r.objects.size(), 1u);
  const PerceivedObject& carton = r.objects[0];
  EXPECT_EQ(carton.view.mode, ViewMode::kSingleView) << carton.view.reason;
  std::printf("[ view ] milk: %s\n", carton.view.reason.c_str());
  EXPECT_EQ(carton.envelope.type, EnvelopeType::kPolytope);
  EXPECT_THAT(carton.envelope.fallback_reason,
              ::testing::StartsWith("larger than the polytope"));
  PerceptionConfig config;
  config.fit.envelope.superquadric_factor = 2.0;
  const PerceptionResult sq_run = RunPerception(cloud, config);
  ASSERT_EQ(sq_run.objects.size(), 1u);
  const EnvelopeResult& e = sq_run.objects[0].envelope;
  EXPECT_EQ(e.type, EnvelopeType::kSuperquadric) << e.fallback_reason;
  if (e.type == EnvelopeType::kSuperquadric) {
    ASSERT_TRUE(e.superquadric.has_value());
    const Superquadric& sq = *e.superquadric;
    EXPECT_LE(std::max(sq.eps1(), sq.eps2()), 0.6)
        << sq.eps1() << " " << sq.eps2();
    EXPECT_LT(carton.envelope.volume, e.volume);
  }
}

// A tracker's ids replace the cluster ranks everywhere they appear.
TEST(AssignObjectIdsTest, RenamesObjectsObstaclesAndLabels) {
  PerceptionResult r;
  for (int k = 0; k < 2; ++k) {
    PerceivedObject object;
    object.id = k;
    object.obstacle.emplace(std::make_unique<Sphere>(3, 1.0));
    object.obstacle->set_name("object" + std::to_string(k));
    r.objects.push_back(std::move(object));
  }
  r.labels = {0, 1, kLabelPlane, kLabelUnassigned, 1};
  AssignObjectIds({7, 3}, &r);
  EXPECT_EQ(r.objects[0].id, 7);
  EXPECT_EQ(r.objects[1].id, 3);
  EXPECT_EQ(r.objects[0].obstacle->name(), "object7");
  EXPECT_EQ(r.objects[1].obstacle->name(), "object3");
  EXPECT_EQ(r.labels,
            (std::vector<int>{7, 3, kLabelPlane, kLabelUnassigned, 3}));
  // Swapping back is a relabelling too (old and new ids overlap).
  AssignObjectIds({3, 7}, &r);
  EXPECT_EQ(r.labels,
            (std::vector<int>{3, 7, kLabelPlane, kLabelUnassigned, 7}));
  EXPECT_EQ(r.Obstacles()[0].name(), "object3");
}

TEST(AssignObjectIdsTest, RejectsWrongCountsNegativeAndRepeatedIds) {
  PerceptionResult r;
  r.objects.resize(2);
  r.objects[1].id = 1;
  EXPECT_THAT([&] { AssignObjectIds({1}, &r); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("ids.size() == objects.size() failed "
                            "(ids.size(), objects.size() = 1, 2)")));
  EXPECT_THAT(
      [&] {
        AssignObjectIds({0, -1}, &r);
      },
      ThrowsMessage<std::invalid_argument>(
          HasSubstr("ids[k] >= 0 failed (k, ids[k] = 1, -1)")));
  EXPECT_THAT(
      [&] {
        AssignObjectIds({4, 4}, &r);
      },
      ThrowsMessage<std::invalid_argument>(
          "AssignObjectIds: id 4 given twice"));
  EXPECT_THAT(
      [&] {
        AssignObjectIds({0, 1}, nullptr);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("result")));
}

}  // namespace
}  // namespace dsavoid
