#include "dsavoid/core/rotation.h"

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "dsavoid/core/constants.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(RotationTest, Planar) {
  const Eigen::Matrix2d R = Rotation2D(kPi / 2);
  EXPECT_TRUE((R * Eigen::Vector2d(1, 0)).isApprox(Eigen::Vector2d(0, 1)));
  EXPECT_NO_THROW(ValidateRotation(R));
  EXPECT_THAT([] { Rotation2D(NAN); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("angle = nan")));
}

TEST(RotationTest, Quaternion) {
  const double h = std::sqrt(0.5);
  const Eigen::Matrix3d R = RotationFromQuaternion(h, 0, 0, h);  // 90 deg z
  EXPECT_TRUE(
      (R * Eigen::Vector3d(1, 0, 0)).isApprox(Eigen::Vector3d(0, 1, 0)));
  // Typed with few digits: normalised.
  EXPECT_NO_THROW(
      ValidateRotation(RotationFromQuaternion(0.7071, 0, 0, 0.7071)));
  EXPECT_THAT([] { RotationFromQuaternion(1, 0, 0, 1); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("norm = 1.414")));
  EXPECT_THAT([] { RotationFromQuaternion(1, 0, INFINITY, 0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("isfinite")));
}

TEST(RotationTest, ValidateRejects) {
  Eigen::Matrix3d reflection = Eigen::Matrix3d::Identity();
  reflection(2, 2) = -1;
  EXPECT_THAT(
      [&] { ValidateRotation(reflection); },
      ThrowsMessage<std::invalid_argument>(HasSubstr("determinant = -1")));
  EXPECT_THAT([] { ValidateRotation(2.0 * Eigen::Matrix3d::Identity()); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("orthogonality_error = 3")));
  EXPECT_THAT(
      [] { ValidateRotation(Eigen::MatrixXd::Identity(2, 3)); },
      ThrowsMessage<std::invalid_argument>(HasSubstr("R.rows() == R.cols()")));
  Eigen::Matrix2d bad = Eigen::Matrix2d::Identity();
  bad(0, 1) = NAN;
  EXPECT_THAT([&] { ValidateRotation(bad); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("allFinite")));
}

}  // namespace
}  // namespace dsavoid
