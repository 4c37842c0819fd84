#include "dsavoid/sim/boundary_equilibria.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "dsavoid/core/sphere.h"
#include "dsavoid/core/superellipsoid.h"
#include "dsavoid/sim/linear_dynamics.h"
#include "sim_test_utils.h"

namespace dsavoid {
namespace {

using ::dsavoid::testing::ErrorOf;
using ::dsavoid::testing::V;
using Kind = BoundaryEquilibriumKind;

using ::dsavoid::testing::Fig4Obstacles;

// The equilibria sorted by obstacle, then x, then y.
std::vector<BoundaryEquilibrium> Sorted(std::vector<BoundaryEquilibrium> e) {
  std::sort(e.begin(), e.end(), [](const auto& a, const auto& b) {
    if (a.obstacle != b.obstacle) return a.obstacle < b.obstacle;
    if (a.x_W.x() != b.x_W.x()) return a.x_W.x() < b.x_W.x();
    return a.x_W.y() < b.x_W.y();
  });
  return e;
}

// xdot1 = -x1 + 3, xdot2 = -gain2 x2.
LinearDynamics Fig4Dynamics(double gain2) {
  Eigen::Matrix2d a = Eigen::Matrix2d::Identity();
  a(1, 1) = gain2;
  return LinearDynamics(a, V({3, 0}));
}

TEST(BoundaryEquilibriaTest, Fig4aHasTwoSaddles) {
  const std::vector<BoundaryEquilibrium> found =
      Sorted(FindBoundaryEquilibria(Fig4Dynamics(1.0), Fig4Obstacles()));
  // Paper Fig. 4a: saddles at (-3, 0) and (1, 0).
  ASSERT_EQ(found.size(), 2u);
  EXPECT_NEAR(found[0].x_W.x(), -3.0, 1e-9);
  EXPECT_NEAR(found[0].x_W.y(), 0.0, 1e-9);
  EXPECT_EQ(found[0].kind, Kind::kSaddle);
  EXPECT_NEAR(found[0].normal_flow, -1.0, 1e-9);  // flows straight in
  EXPECT_EQ(found[0].obstacle, 0);
  EXPECT_NEAR(found[1].x_W.x(), 1.0, 1e-9);
  EXPECT_NEAR(found[1].x_W.y(), 0.0, 1e-9);
  EXPECT_EQ(found[1].kind, Kind::kSaddle);
  EXPECT_NEAR(found[1].normal_flow, 1.0, 1e-9);  // leaves the obstacle
}

TEST(BoundaryEquilibriaTest, Fig4bHasALocalMinimumBetweenTwoSaddles) {
  const std::vector<BoundaryEquilibrium> found =
      Sorted(FindBoundaryEquilibria(Fig4Dynamics(3.0), Fig4Obstacles()));
  // Paper Fig. 4b: the local minimum (-3, 0), saddles at
  // (-2.6757, +-1.2120): there f is normal to (x/3)^4 + (y/2)^2 = 1, i.e.
  // x^3 - 3.375 x + 10.125 = 0; and the saddle (1, 0) behind.
  ASSERT_EQ(found.size(), 4u);
  EXPECT_EQ(found[0].kind, Kind::kMinimum);
  EXPECT_NEAR(found[0].x_W.x(), -3.0, 1e-9);
  EXPECT_NEAR(found[0].x_W.y(), 0.0, 1e-9);
  for (int i : {1, 2}) {
    EXPECT_EQ(found[i].kind, Kind::kSaddle);
    EXPECT_NEAR(found[i].x_W.x(), -2.6757, 1e-4);
    EXPECT_NEAR(std::abs(found[i].x_W.y()), 1.2120, 1e-4);
    const double x = found[i].x_W.x();
    EXPECT_NEAR(x * x * x - 3.375 * x + 10.125, 0.0, 1e-8);
  }
  EXPECT_LT(found[1].x_W.y(), 0.0);
  EXPECT_EQ(found[3].kind, Kind::kSaddle);
  EXPECT_NEAR(found[3].x_W.x(), 1.0, 1e-9);
}

TEST(BoundaryEquilibriaTest, SafetyFactorAndTailEffect) {
  // A unit sphere inflated by eta = 2 in a uniform flow f = (1, 0) (a
  // linear DS with a far target): equilibria at (-2, 0) and (2, 0).
  std::vector<Obstacle<2>> obstacles;
  obstacles.emplace_back(std::make_unique<Sphere>(2, 1.0));
  obstacles[0].set_safety_factor(2.0);
  const LinearDynamics far(Eigen::Matrix2d::Identity() * 1e-6, V({1e6, 0}));
  std::vector<BoundaryEquilibrium> found =
      Sorted(FindBoundaryEquilibria(far, obstacles));
  ASSERT_EQ(found.size(), 2u);
  EXPECT_NEAR(found[0].x_W.x(), -2.0, 1e-9);
  EXPECT_EQ(found[0].kind, Kind::kSaddle);
  EXPECT_NEAR(found[1].x_W.x(), 2.0, 1e-9);
  // Without the tail effect the flow leaves the back freely (lambda_1 = 1).
  obstacles[0].set_tail_effect(false);
  found = FindBoundaryEquilibria(far, obstacles);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_NEAR(found[0].x_W.x(), -2.0, 1e-9);
}

TEST(BoundaryEquilibriaTest, PointsInsideAnotherObstacleAreSkipped) {
  std::vector<Obstacle<2>> obstacles;
  obstacles.emplace_back(std::make_unique<Sphere>(2, 1.0));
  obstacles.emplace_back(std::make_unique<Sphere>(2, 0.5));
  obstacles[1].SetPose(Eigen::Vector2d(-1.0, 0.0), Eigen::Matrix2d::Identity());
  const LinearDynamics far(Eigen::Matrix2d::Identity() * 1e-6, V({1e6, 0}));
  const std::vector<BoundaryEquilibrium> found =
      Sorted(FindBoundaryEquilibria(far, obstacles));
  // (-1, 0) of the first is inside the second; the second's (-1.5, 0)
  // and (-0.5, 0): the latter is inside the first.
  ASSERT_EQ(found.size(), 2u);
  EXPECT_EQ(found[0].obstacle, 0);
  EXPECT_NEAR(found[0].x_W.x(), 1.0, 1e-9);
  EXPECT_EQ(found[1].obstacle, 1);
  EXPECT_NEAR(found[1].x_W.x(), -1.5, 1e-9);
}

TEST(BoundaryEquilibriaTest, RejectsBadArguments) {
  BoundaryEquilibriaOptions options;
  std::string why;
  EXPECT_TRUE(options.IsValid(&why)) << why;
  options.samples = 4;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_EQ(why, "samples must be >= 8, got 4");
  EXPECT_FALSE(options.IsValid(nullptr));
  EXPECT_EQ(ErrorOf<std::invalid_argument>([&] {
              FindBoundaryEquilibria(Fig4Dynamics(1.0), Fig4Obstacles(),
                                     options);
            }),
            "FindBoundaryEquilibria: options: samples must be >= 8, got 4");
  options = {};
  options.time = NAN;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_EQ(why, "time must be finite, got nan");
  EXPECT_EQ(ErrorOf<std::invalid_argument>([&] {
              FindBoundaryEquilibria(Fig4Dynamics(1.0), Fig4Obstacles(),
                                     options);
            }),
            "FindBoundaryEquilibria: options: time must be finite, got nan");
  EXPECT_STREQ(BoundaryEquilibriumKindName(Kind::kMinimum), "minimum");
  EXPECT_STREQ(BoundaryEquilibriumKindName(Kind::kSaddle), "saddle");
  EXPECT_STREQ(BoundaryEquilibriumKindName(Kind::kSource), "source");
}

}  // namespace
}  // namespace dsavoid
