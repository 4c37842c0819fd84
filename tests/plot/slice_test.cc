#include "dsavoid/plot/slice.h"

#include <cmath>
#include <memory>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "dsavoid/core/constants.h"
#include "dsavoid/core/rotation.h"
#include "dsavoid/core/sphere.h"
#include "dsavoid/core/superellipsoid.h"

namespace dsavoid {
namespace plot {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

SliceView View(int d, int ax, int ay) {
  SliceView view;
  view.axis_x = ax;
  view.axis_y = ay;
  view.point = Eigen::VectorXd::Zero(d);
  return view;
}

TEST(SliceViewTest, LiftsAndProjects) {
  SliceView view = View(4, 2, 0);
  view.point << 1, 2, 3, 4;
  const Eigen::VectorXd x = view.Lift({7, 8});
  EXPECT_EQ(x, (Eigen::VectorXd(4) << 8, 2, 7, 4).finished());
  EXPECT_EQ(view.Project(x), Eigen::Vector2d(7, 8));
}

TEST(SliceViewTest, ValidatesAxes) {
  std::string why;
  EXPECT_FALSE(View(3, 0, 3).IsValid(&why));
  EXPECT_THAT(why, HasSubstr("axes 1,4 out of range 1..3"));
  EXPECT_FALSE(View(3, 1, 1).IsValid(&why));
  EXPECT_THAT(why, HasSubstr("must differ"));
  SliceView bad = View(2, 0, 1);
  bad.point[0] = INFINITY;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("finite"));
}

TEST(SliceOutlineTest, CircleIsExactAndCounterClockwise) {
  const Sphere sphere(2, 1.5);
  const GammaFunction g = [&](const Eigen::VectorXd& x) {
    return sphere.Gamma(x - Eigen::Vector2d(1, -1));
  };
  const auto outline =
      SliceOutline(g, View(2, 0, 1), {0, 0}, {-5, 5, -5, 5}, 64);
  ASSERT_GE(outline.size(), 64u);
  double area = 0.0;
  for (size_t i = 0; i < outline.size(); ++i) {
    const Eigen::Vector2d& a = outline[i];
    const Eigen::Vector2d& b = outline[(i + 1) % outline.size()];
    EXPECT_NEAR((a - Eigen::Vector2d(1, -1)).norm(), 1.5, 1e-9);
    area += 0.5 * (a.x() * b.y() - b.x() * a.y());
  }
  EXPECT_GT(area, 0.0);  // counter-clockwise
  EXPECT_NEAR(area, kPi * 1.5 * 1.5, 0.01);
}

TEST(SliceOutlineTest, SliceOfAHigherDimensionalSphere) {
  // A 7-D sphere of radius 1 cut 0.6 off its centre along axis 4: a circle
  // of radius 0.8 in the (x1, x2) plane.
  const Sphere sphere(7, 1.0);
  const GammaFunction g = [&](const Eigen::VectorXd& x) {
    return sphere.Gamma(x);
  };
  SliceView view = View(7, 0, 1);
  view.point[3] = 0.6;
  const auto outline = SliceOutline(g, view, {0, 0}, {-2, 2, -2, 2});
  ASSERT_FALSE(outline.empty());
  for (const Eigen::Vector2d& p : outline) EXPECT_NEAR(p.norm(), 0.8, 1e-9);
  view.point[3] = 1.2;  // misses the sphere
  EXPECT_TRUE(SliceOutline(g, view, {0, 0}, {-2, 2, -2, 2}).empty());
}

TEST(SliceOutlineTest, ThinLongRegionKeepsItsEnds) {
  // Fig. 19's joint-limit obstacle in the (theta1, theta2) plane: 20 wide,
  // 0.2 high. Gaps are refined, so the ends at +-10 are reached.
  const Superellipsoid band({10, 0.1}, {2, 2});
  const GammaFunction g = [&](const Eigen::VectorXd& x) {
    return band.Gamma(x);
  };
  const auto outline = SliceOutline(g, View(2, 0, 1), {0, 0}, {-1, 1, -1, 1});
  double x_max = 0.0;
  for (const Eigen::Vector2d& p : outline) x_max = std::max(x_max, p.x());
  EXPECT_NEAR(x_max, 10.0, 0.05);
}

TEST(SliceOutlineTest, RejectsBadInput) {
  const GammaFunction g = [](const Eigen::VectorXd& x) {
    return x.squaredNorm();
  };
  EXPECT_THAT(
      [&] {
        SliceOutline(g, View(2, 0, 0), {0, 0}, {-1, 1, -1, 1});
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("must differ")));
  EXPECT_THAT(
      [&] {
        SliceOutline(g, View(2, 0, 1), {0, 0}, {1, -1, -1, 1});
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("xmin < xmax")));
  EXPECT_THAT(
      [&] {
        SliceOutline(g, View(2, 0, 1), {0, NAN}, {-1, 1, -1, 1});
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("hint.allFinite()")));
  EXPECT_THAT(
      [&] {
        SliceOutline(g, View(2, 0, 1), {0, 0}, {-1, 1, -1, 1}, 4);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("num_points >= 8")));
}

TEST(OutlineObstacleTest, BodyAndInflatedMarginOfARotatedEllipse) {
  Obstacle<Eigen::Dynamic> obstacle(std::make_unique<Superellipsoid>(
      std::vector<double>{2, 1}, std::vector<double>{1, 1}));
  Eigen::VectorXd c(2);
  c << 1, 2;
  obstacle.SetPose(c, Rotation2D(kPi / 2));  // long axis along x2
  Eigen::VectorXd eta(2);
  eta << 1.5, 1.0;
  obstacle.set_safety_factor(eta);
  const ObstacleOutline out =
      OutlineObstacle(obstacle, View(2, 0, 1), {-5, 5, -5, 5});
  ASSERT_FALSE(out.body.empty());
  ASSERT_FALSE(out.margin.empty());
  double body_top = -1e9;
  double margin_top = -1e9;
  double margin_right = -1e9;
  for (const auto& p : out.body) body_top = std::max(body_top, p.y());
  for (const auto& p : out.margin) {
    margin_top = std::max(margin_top, p.y());
    margin_right = std::max(margin_right, p.x());
  }
  EXPECT_NEAR(body_top, 4.0, 1e-6);      // c2 + a1
  EXPECT_NEAR(margin_top, 5.0, 1e-6);    // c2 + eta1 a1
  EXPECT_NEAR(margin_right, 2.0, 1e-6);  // c1 + eta2 a2
}

TEST(OutlineObstacleTest, NoMarginWithoutInflation) {
  Obstacle<Eigen::Dynamic> obstacle(std::make_unique<Sphere>(2, 1.0));
  const ObstacleOutline out =
      OutlineObstacle(obstacle, View(2, 0, 1), {-5, 5, -5, 5});
  EXPECT_FALSE(out.body.empty());
  EXPECT_TRUE(out.margin.empty());
}

TEST(OutlineObstacleTest, RejectsDimensionMismatch) {
  Obstacle<Eigen::Dynamic> obstacle(std::make_unique<Sphere>(3, 1.0));
  EXPECT_THAT(
      [&] {
        OutlineObstacle(obstacle, View(2, 0, 1), {-1, 1, -1, 1});
      },
      ThrowsMessage<std::invalid_argument>(
          HasSubstr("obstacle.dimension() == view.dimension()")));
}

}  // namespace
}  // namespace plot
}  // namespace dsavoid
