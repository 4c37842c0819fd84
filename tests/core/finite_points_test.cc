#include "dsavoid/core/finite_points.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace dsavoid {
namespace {

using ::testing::ThrowsMessage;

TEST(CheckFinitePointsTest, AcceptsFiniteAndEmptyPointSets) {
  EXPECT_NO_THROW(CheckFinitePoints(Eigen::Matrix3Xd(3, 0), "F"));
  EXPECT_NO_THROW(CheckFinitePoints(Eigen::Matrix3Xd::Random(3, 10), "F"));
}

TEST(CheckFinitePointsTest, NamesTheFirstBadPointAndItsValues) {
  Eigen::Matrix3Xd points = Eigen::Matrix3Xd::Zero(3, 6);
  points.col(2) << 1.5, -2, 3;
  points(1, 4) = std::numeric_limits<double>::quiet_NaN();
  points(0, 5) = std::numeric_limits<double>::infinity();
  points(0, 4) = 0.25;
  EXPECT_THAT([&] { CheckFinitePoints(points, "Caller"); },
              ThrowsMessage<std::invalid_argument>(
                  "Caller: point 4 is not finite (0.25, nan, 0)"));
  points(1, 4) = 1.0;
  EXPECT_THAT([&] { CheckFinitePoints(points, "Caller"); },
              ThrowsMessage<std::invalid_argument>(
                  "Caller: point 5 is not finite (inf, 0, 0)"));
}

}  // namespace
}  // namespace dsavoid
