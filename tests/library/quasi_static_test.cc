// The quasi-static ratio.

#include "dsavoid/library/quasi_static.h"

#include <cmath>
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

TEST(QuasiStaticTest, AViolationNeedsASignificantApproach) {
  const Vec<3> x(1.0, 0.0, 0.0);
  const Vec<3> c = Vec<3>::Zero();
  const QuasiStaticOptions options;  // max_ratio 0.1, 2 sigma
  // 0.3 m/s toward a robot at rest; velocity sigma 0.1 m/s on x only.
  const Mat<3> P = Vec<3>(0.01, 4.0, 4.0).asDiagonal();
  QuasiStaticCheck check =
      CheckQuasiStatic(x, Vec<3>::Zero(), c, Vec<3>(0.3, 0, 0), P, options);
  EXPECT_NEAR(check.ratio, 30.0, 1e-12);
  EXPECT_NEAR(check.approach, 0.3, 1e-15);
  EXPECT_NEAR(check.approach_sigma, 0.1, 1e-15);  // along u = +x only
  EXPECT_TRUE(check.exceeded);
  EXPECT_TRUE(check.violation);
  // 0.15 m/s: above the ratio, within 2 sigma: raw only.
  check =
      CheckQuasiStatic(x, Vec<3>::Zero(), c, Vec<3>(0.15, 0, 0), P, options);
  EXPECT_TRUE(check.exceeded);
  EXPECT_FALSE(check.violation);
  // min_significance 0: every exceeded ratio is a violation.
  QuasiStaticOptions raw = options;
  raw.min_significance = 0.0;
  EXPECT_TRUE(CheckQuasiStatic(x, Vec<3>::Zero(), c, Vec<3>(0.15, 0, 0), P, raw)
                  .violation);
  // Significant, but the robot comes on 10 times faster: no violation.
  check =
      CheckQuasiStatic(x, Vec<3>(-3.0, 0, 0), c, Vec<3>(0.3, 0, 0), P, options);
  EXPECT_NEAR(check.ratio, 0.1, 1e-15);
  EXPECT_FALSE(check.exceeded);
  EXPECT_FALSE(check.violation);
  // Receding, or at the centre: nothing.
  check =
      CheckQuasiStatic(x, Vec<3>::Zero(), c, Vec<3>(-0.3, 0, 0), P, options);
  EXPECT_EQ(check.ratio, 0.0);
  EXPECT_FALSE(check.exceeded);
  check = CheckQuasiStatic(c, Vec<3>::Zero(), c, Vec<3>(0.3, 0, 0), P, options);
  EXPECT_EQ(check.ratio, 0.0);
  // The ratio is QuasiStaticRatio's.
  EXPECT_EQ(
      CheckQuasiStatic(x, Vec<3>(0, 1, 0), c, Vec<3>(0.2, 0.1, 0), P, options)
          .ratio,
      QuasiStaticRatio(x, Vec<3>(0, 1, 0), c, Vec<3>(0.2, 0.1, 0),
                       options.min_robot_speed));
}

TEST(QuasiStaticTest, OptionsExplain) {
  QuasiStaticOptions options;
  std::string why;
  EXPECT_TRUE(options.IsValid(&why));
  options.min_robot_speed = 0.0;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("min_robot_speed"), std::string::npos);
  for (const double k : {-1.0, double{NAN}, double{INFINITY}}) {
    options = QuasiStaticOptions();
    options.min_significance = k;
    EXPECT_FALSE(options.IsValid(&why)) << k;
    EXPECT_NE(why.find("min_significance"), std::string::npos);
  }
  options = QuasiStaticOptions();
  options.min_significance = 0.0;
  EXPECT_TRUE(options.IsValid(&why));
}

}  // namespace
}  // namespace dsavoid
