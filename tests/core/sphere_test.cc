#include "dsavoid/core/sphere.h"

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace dsavoid {
namespace {

TEST(SphereTest, GammaAndGradient) {
  const Sphere s(3, 2.0);
  const Eigen::Vector3d x(2.0, 2.0, 1.0);
  Eigen::VectorXd g(3);
  EXPECT_DOUBLE_EQ(s.GammaAndGradient(x, g), 9.0 / 4.0);
  EXPECT_TRUE(g.isApprox(Eigen::Vector3d(1.0, 1.0, 0.5)));
  EXPECT_NEAR(s.Gamma(s.SurfacePoint(Eigen::Vector3d(1, 1, 1))), 1.0, 1e-12);
}

TEST(SphereTest, OverflowStaysFinite) {
  const Sphere s(2, 1e-3);
  Eigen::VectorXd g(2);
  EXPECT_EQ(s.GammaAndGradient(Eigen::Vector2d(1e300, -1e300), g), kGammaMax);
  ASSERT_TRUE(g.allFinite());
  EXPECT_GT(g[0], 0);
  EXPECT_LT(g[1], 0);
}

TEST(SphereTest, RejectsBadArguments) {
  using ::testing::HasSubstr;
  using ::testing::ThrowsMessage;
  EXPECT_THAT([] { Sphere(3, 0.0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("radius = 0")));
  EXPECT_THAT([] { Sphere(3, INFINITY); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("radius = inf")));
  EXPECT_THAT([] { Sphere(1, 1.0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("dimension = 1")));
  EXPECT_THAT([] { Sphere(17, 1.0); }, ThrowsMessage<std::invalid_argument>(
                                           HasSubstr("dimension = 17")));
}

}  // namespace
}  // namespace dsavoid
