// The quasi-static ratio.

#include "dsavoid/library/quasi_static.h"

#include <string>

#include <gtest/gtest.h>

namespace dsavoid {
namespace {

TEST(QuasiStaticTest, RatioOfApproachSpeedToRobotSpeedAlongTheLine) {
  const Vec<3> x(1.0, 0.0, 0.0);
  const Vec<3> c = Vec<3>::Zero();
  // Obstacle approaching at 0.1 m/s, robot moving towards it at 1 m/s.
  EXPECT_NEAR(QuasiStaticRatio(x, Vec<3>(-1.0, 0.5, 0.0), c,
                               Vec<3>(0.1, 0.3, 0.0), 0.01),
              0.1, 1e-15);
  // Receding or still: 0.
  EXPECT_EQ(QuasiStaticRatio(x, Vec<3>(-1, 0, 0), c, Vec<3>(-0.5, 0, 0), 0.01),
            0.0);
  EXPECT_EQ(QuasiStaticRatio(x, Vec<3>(-1, 0, 0), c, Vec<3>::Zero(), 0.01),
            0.0);
  EXPECT_EQ(QuasiStaticRatio(c, Vec<3>(-1, 0, 0), c, Vec<3>(1, 0, 0), 0.01),
            0.0);
  // A robot moving across the line counts at min_robot_speed.
  EXPECT_NEAR(QuasiStaticRatio(x, Vec<3>(0.0, 1.0, 0.0), c,
                               Vec<3>(0.1, 0.0, 0.0), 0.01),
              10.0, 1e-12);
}

TEST(QuasiStaticTest, OptionsExplain) {
  QuasiStaticOptions options;
  std::string why;
  EXPECT_TRUE(options.IsValid(&why));
  options.min_robot_speed = 0.0;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("min_robot_speed"), std::string::npos);
}

}  // namespace
}  // namespace dsavoid
