#include "dsavoid/sensor/scene_cloud.h"

#include <cmath>
#include <memory>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "dsavoid/core/sphere.h"
#include "dsavoid/core/superellipsoid.h"
#include "dsavoid/core/superquadric.h"
#include "sim/sim_test_utils.h"

namespace dsavoid {
namespace {

using testing::ErrorOf;
using ::testing::HasSubstr;

Obstacle<3> SphereAt(const Eigen::Vector3d& c, double r) {
  Obstacle<3> o(std::make_unique<Sphere>(3, r));
  o.SetPose(c, Eigen::Matrix3d::Identity());
  return o;
}

// A box-like superquadric, a sphere and a yawed ellipsoid over z = 0.
std::vector<Obstacle<3>> Tabletop() {
  std::vector<Obstacle<3>> obstacles;
  Obstacle<3> box(std::make_unique<Superquadric>(
      Eigen::Vector3d(0.05, 0.04, 0.08), 0.2, 0.2));
  box.set_name("box");
  box.SetPose(
      Eigen::Vector3d(-0.2, 0.1, 0.08),
      Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix());
  box.set_safety_factor(1.5);  // ignored: the sensor sees the object
  obstacles.push_back(box);
  Obstacle<3> ball = SphereAt(Eigen::Vector3d(0.15, 0.0, 0.05), 0.05);
  ball.set_name("ball");
  obstacles.push_back(ball);
  Obstacle<3> egg(std::make_unique<Superellipsoid>(
      std::vector<double>{0.06, 0.03, 0.04}, std::vector<double>{1, 1, 1}));
  egg.set_name("egg");
  egg.SetPose(
      Eigen::Vector3d(0.0, 0.25, 0.04),
      Eigen::AngleAxisd(-0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix());
  obstacles.push_back(egg);
  return obstacles;
}

SceneCloudOptions TabletopOptions() {
  SceneCloudOptions options;
  options.viewpoint = Eigen::Vector3d(0.0, -0.8, 0.7);
  options.points_per_obstacle = 800;
  options.table = TableRectangle{};
  options.table->min_xy = Eigen::Vector2d(-0.4, -0.3);
  options.table->max_xy = Eigen::Vector2d(0.4, 0.4);
  options.table_points = 3000;
  options.seed = 7;
  return options;
}

// Gamma of obstacle k's physical surface (no safety factor).
double ShapeGamma(const Obstacle<3>& o, const Eigen::Vector3d& x) {
  const Eigen::Vector3d x_O = o.rotation().transpose() * (x - o.center());
  return o.shape().Gamma(x_O);
}

TEST(SceneCloudTest, CountsLabelsAndViewpoint) {
  const std::vector<Obstacle<3>> obstacles = Tabletop();
  const SceneCloud s = SampleSceneCloud(obstacles, TabletopOptions());
  EXPECT_EQ(s.status, SceneCloudStatus::kOk) << s.message;
  ASSERT_EQ(s.surfaces.size(), 4u);
  EXPECT_EQ(s.surfaces[0].name, "box");
  EXPECT_EQ(s.surfaces[3].name, "table");
  for (const SurfaceSampleStats& stats : s.surfaces) {
    EXPECT_EQ(stats.kept, stats.requested) << stats.name;
    EXPECT_EQ(stats.draws, stats.kept + stats.back_facing + stats.occluded);
  }
  EXPECT_GT(s.surfaces[0].back_facing, 0);
  EXPECT_GT(s.surfaces[3].occluded, 0);  // the objects shadow the table
  EXPECT_EQ(s.cloud.size(), 3 * 800 + 3000);
  EXPECT_EQ(s.labels.size(), s.cloud.size());
  EXPECT_EQ(s.outliers, 0);
  EXPECT_EQ(s.cloud.width, s.cloud.size());
  EXPECT_EQ(s.cloud.height, 1);
  EXPECT_EQ(s.cloud.stats.points_valid, s.cloud.size());
  EXPECT_TRUE(s.cloud.viewpoint_origin.isApprox(Eigen::Vector3d(0, -0.8, 0.7)));
}

TEST(SceneCloudTest, PointsLieOnVisibleSurfaces) {
  const std::vector<Obstacle<3>> obstacles = Tabletop();
  const SceneCloudOptions options = TabletopOptions();
  const SceneCloud s = SampleSceneCloud(obstacles, options);
  const Eigen::Vector3d v = options.viewpoint;
  for (Eigen::Index i = 0; i < s.cloud.size(); ++i) {
    const Eigen::Vector3d p = s.cloud.points.col(i);
    const int k = s.labels[i];
    if (k == 3) {
      EXPECT_NEAR(p.z(), 0.0, 1e-12);
      EXPECT_GE(p.x(), -0.4);
      EXPECT_LE(p.y(), 0.4);
    } else {
      ASSERT_GE(k, 0);
      ASSERT_LT(k, 3);
      EXPECT_NEAR(ShapeGamma(obstacles[k], p), 1.0, 1e-6) << i;
      // Facing the sensor.
      Eigen::Vector3d n;
      const Obstacle<3>& o = obstacles[k];
      Eigen::VectorXd g(3);
      o.shape().GammaAndGradient(o.rotation().transpose() * (p - o.center()),
                                 g);
      n = o.rotation() * Eigen::Vector3d(g);
      EXPECT_GT(n.dot(v - p), 0.0) << i;
    }
    // Nothing on the way to the sensor (dense check along the segment).
    for (int j = 0; j < 3; ++j) {
      if (j == k) continue;
      for (int step = 0; step <= 400; ++step) {
        const Eigen::Vector3d x = p + (step / 400.0) * (v - p);
        ASSERT_GE(ShapeGamma(obstacles[j], x), 1.0)
            << "point " << i << " of surface " << k << " hidden by " << j;
      }
    }
  }
}

TEST(SceneCloudTest, OccludedSphereBehindAnother) {
  // A small ball right behind a big one, as seen from the sensor.
  std::vector<Obstacle<3>> obstacles;
  obstacles.push_back(SphereAt(Eigen::Vector3d(0, 0, 0), 0.2));
  obstacles.push_back(SphereAt(Eigen::Vector3d(0, 1, 0), 0.05));
  SceneCloudOptions options;
  options.viewpoint = Eigen::Vector3d(0, -2, 0);
  options.points_per_obstacle = 50;
  options.max_draws_per_point = 4;
  const SceneCloud s = SampleSceneCloud(obstacles, options);
  EXPECT_EQ(s.status, SceneCloudStatus::kPartial);
  EXPECT_THAT(s.message, HasSubstr("'obstacle1'"));
  EXPECT_EQ(s.surfaces[0].kept, 50);
  EXPECT_EQ(s.surfaces[1].kept, 0);
  EXPECT_EQ(s.surfaces[1].draws, 200);
  EXPECT_GT(s.surfaces[1].occluded, 0);
}

TEST(SceneCloudTest, SphereFrontHalfIsAreaUniform) {
  // Seen from far away, the visible cap of a sphere is ~ a hemisphere whose
  // points have a uniform height along the view axis (Archimedes).
  std::vector<Obstacle<3>> obstacles;
  obstacles.push_back(SphereAt(Eigen::Vector3d::Zero(), 1.0));
  SceneCloudOptions options;
  options.viewpoint = Eigen::Vector3d(0, 0, 1e6);
  options.points_per_obstacle = 20000;
  const SceneCloud s = SampleSceneCloud(obstacles, options);
  int low = 0;
  for (Eigen::Index i = 0; i < s.cloud.size(); ++i) {
    EXPECT_GT(s.cloud.points(2, i), 0.0);
    if (s.cloud.points(2, i) < 0.5) ++low;
  }
  EXPECT_NEAR(low / 20000.0, 0.5, 0.02);
  EXPECT_NEAR(
      static_cast<double>(s.surfaces[0].back_facing) / s.surfaces[0].draws, 0.5,
      0.02);
}

TEST(SceneCloudTest, BoxFacesGetPointsInProportionToTheirArea) {
  // A flat box seen along (1, 1, 1) from far away: the faces +x, +y, +z are
  // fully visible, with areas in the ratio 1 : 2 : 5.
  const Eigen::Vector3d h(0.1, 0.05, 0.02);
  std::vector<Obstacle<3>> obstacles;
  obstacles.emplace_back(std::make_unique<Superquadric>(h, 0.1, 0.1));
  SceneCloudOptions options;
  options.viewpoint = Eigen::Vector3d::Constant(1e6);
  options.points_per_obstacle = 6000;
  const SceneCloud s = SampleSceneCloud(obstacles, options);
  int face[3] = {0, 0, 0};
  for (Eigen::Index i = 0; i < s.cloud.size(); ++i) {
    Eigen::Index axis = 0;
    (s.cloud.points.col(i).cwiseQuotient(h)).maxCoeff(&axis);
    ++face[axis];
  }
  EXPECT_NEAR(face[0] / 6000.0, 1.0 / 8.0, 0.02);
  EXPECT_NEAR(face[1] / 6000.0, 2.0 / 8.0, 0.02);
  EXPECT_NEAR(face[2] / 6000.0, 5.0 / 8.0, 0.02);
}

TEST(SceneCloudTest, PartlyHiddenSphere) {
  std::vector<Obstacle<3>> obstacles;
  obstacles.push_back(SphereAt(Eigen::Vector3d(0, 0, 0), 0.2));
  obstacles.push_back(SphereAt(Eigen::Vector3d(0.25, 0.6, 0), 0.1));
  SceneCloudOptions options;
  options.viewpoint = Eigen::Vector3d(0, -2, 0);
  options.points_per_obstacle = 2000;
  const SceneCloud s = SampleSceneCloud(obstacles, options);
  EXPECT_EQ(s.status, SceneCloudStatus::kOk);
  EXPECT_GT(s.surfaces[1].occluded, 100);
  EXPECT_EQ(s.surfaces[0].occluded, 0);
  const Eigen::Vector3d v = options.viewpoint;
  for (Eigen::Index i = 0; i < s.cloud.size(); ++i) {
    if (s.labels[i] != 1) continue;
    const Eigen::Vector3d p = s.cloud.points.col(i);
    for (int step = 0; step <= 1000; ++step) {
      ASSERT_GE(ShapeGamma(obstacles[0], p + (step / 1000.0) * (v - p)), 1.0)
          << i;
    }
  }
}

TEST(SceneCloudTest, NoiseAndOutliers) {
  const std::vector<Obstacle<3>> obstacles = Tabletop();
  SceneCloudOptions options = TabletopOptions();
  options.noise_sigma = 0.002;
  options.outlier_fraction = 0.05;
  const SceneCloud s = SampleSceneCloud(obstacles, options);
  const int clean = 3 * 800 + 3000;
  EXPECT_EQ(s.outliers, static_cast<int>(std::lround(0.05 / 0.95 * clean)));
  EXPECT_EQ(s.cloud.size(), clean + s.outliers);
  double sum_sq = 0.0;
  int table = 0;
  for (Eigen::Index i = 0; i < s.cloud.size(); ++i) {
    if (s.labels[i] == 3) {
      // Depth noise moves table points along the ray: |dz| <= |noise|.
      sum_sq += s.cloud.points(2, i) * s.cloud.points(2, i);
      ++table;
    }
    if (s.labels[i] == -1) {
      EXPECT_GE(s.cloud.points(0, i), -0.41);
      EXPECT_LE(s.cloud.points(0, i), 0.41);
    }
  }
  const double rms_z = std::sqrt(sum_sq / table);
  EXPECT_GT(rms_z, 0.0005);
  EXPECT_LT(rms_z, 0.002);
}

TEST(SceneCloudTest, DeterministicForASeed) {
  const std::vector<Obstacle<3>> obstacles = Tabletop();
  SceneCloudOptions options = TabletopOptions();
  options.noise_sigma = 0.001;
  options.outlier_fraction = 0.01;
  const SceneCloud a = SampleSceneCloud(obstacles, options);
  const SceneCloud b = SampleSceneCloud(obstacles, options);
  EXPECT_EQ(a.cloud.points, b.cloud.points);
  EXPECT_EQ(a.labels, b.labels);
  options.seed = 8;
  const SceneCloud c = SampleSceneCloud(obstacles, options);
  EXPECT_NE(a.cloud.points.col(0), c.cloud.points.col(0));
}

TEST(SceneCloudTest, TableSeenFromBelowHasNoPoints) {
  SceneCloudOptions options;
  options.viewpoint = Eigen::Vector3d(0, 0, -1);
  options.table = TableRectangle{};
  options.table_points = 10;
  options.max_draws_per_point = 2;
  const SceneCloud s = SampleSceneCloud({}, options);
  EXPECT_EQ(s.status, SceneCloudStatus::kPartial);
  EXPECT_EQ(s.cloud.size(), 0);
  EXPECT_EQ(s.surfaces[0].back_facing, 20);
}

TEST(SceneCloudTest, BadOptionsThrow) {
  const std::vector<Obstacle<3>> none;
  // Each bad option, and the message IsValid and SampleSceneCloud give.
  const auto expect_rejected = [&](const SceneCloudOptions& o,
                                   const std::string& why) {
    std::string got;
    EXPECT_FALSE(o.IsValid(&got));
    EXPECT_EQ(got, why);
    EXPECT_FALSE(o.IsValid(nullptr));
    EXPECT_EQ(
        ErrorOf<std::invalid_argument>([&] { SampleSceneCloud(none, o); }),
        "SampleSceneCloud: options: " + why);
  };
  SceneCloudOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.table = TableRectangle{};
  EXPECT_TRUE(o.IsValid(nullptr));
  o = SceneCloudOptions{};
  o.points_per_obstacle = -1;
  expect_rejected(o, "points_per_obstacle must be >= 0, got -1");
  o = SceneCloudOptions{};
  o.table_points = -3;
  expect_rejected(o, "table_points must be >= 0, got -3");
  o = SceneCloudOptions{};
  o.noise_sigma = -0.1;
  expect_rejected(
      o, "noise_sigma must be finite and >= 0, got -0.10000000000000001");
  o.noise_sigma = INFINITY;
  expect_rejected(o, "noise_sigma must be finite and >= 0, got inf");
  o = SceneCloudOptions{};
  o.outlier_fraction = 1.0;
  expect_rejected(o, "outlier_fraction must be in [0, 1), got 1");
  o.outlier_fraction = -0.5;
  expect_rejected(o, "outlier_fraction must be in [0, 1), got -0.5");
  o = SceneCloudOptions{};
  o.viewpoint.x() = NAN;
  expect_rejected(o, "viewpoint must be finite, got (nan, -1, 1)");
  o = SceneCloudOptions{};
  o.max_draws_per_point = 0;
  expect_rejected(o, "max_draws_per_point must be >= 1, got 0");
  o = SceneCloudOptions{};
  o.table = TableRectangle{};
  o.table->max_xy.x() = -1.0;
  expect_rejected(o,
                  "table needs min_xy < max_xy in x and y, got min_xy (-0.5, "
                  "-0.5), max_xy (-1, 0.5)");
  o = SceneCloudOptions{};
  o.table = TableRectangle{};
  o.table->height = NAN;
  expect_rejected(o,
                  "table must be finite, got min_xy (-0.5, -0.5), max_xy "
                  "(0.5, 0.5), height nan");
  o = SceneCloudOptions{};
  o.viewpoint = Eigen::Vector3d::Zero();
  EXPECT_THAT(ErrorOf<std::invalid_argument>([&] {
                SampleSceneCloud({SphereAt(Eigen::Vector3d::Zero(), 1)}, o);
              }),
              HasSubstr("viewpoint (0, 0, 0) is inside obstacle 'obstacle0' "
                        "(Gamma = 0 < 1)"));
}

}  // namespace
}  // namespace dsavoid
