// PerceivedObject (camera frame C) -> ObservedObject (world frame W) with a
// known camera pose, and the coverage measure of an envelope.

#include "dsavoid/library/observation.h"

#include <cmath>
#include <limits>
#include <memory>
#include <random>

#include <gtest/gtest.h>

#include "dsavoid/core/sphere.h"
#include "dsavoid/core/superellipsoid.h"
#include "library/cloud_samples.h"

namespace dsavoid {
namespace {

Eigen::Isometry3d CameraPose() {
  Eigen::Isometry3d T_WC = Eigen::Isometry3d::Identity();
  T_WC.linear() =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, -2.0, 0.5).normalized())
          .toRotationMatrix();
  T_WC.translation() = Eigen::Vector3d(0.3, -1.2, 1.5);
  return T_WC;
}

Eigen::Matrix3d RotationCE() {
  return Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

PerceivedObject Perceived(std::mt19937* rng) {
  PerceivedObject object;
  const Vec<3> center_C(0.1, 0.2, 1.1);
  const Vec<3> axes(0.05, 0.08, 0.03);
  // An ellipsoid with its axes along E, rotated by R_CE in C.
  const Eigen::Matrix3d R_CE = RotationCE();
  const Eigen::Matrix3Xd local =
      testing_clouds::Ellipsoid(Vec<3>::Zero(), axes, 500, 0.0, rng);
  object.points_C = (R_CE * local).colwise() + center_C;
  Obstacle<Eigen::Dynamic> envelope(std::make_unique<Superellipsoid>(
      std::vector<double>{0.06, 0.09, 0.04}, std::vector<double>{1, 1, 1}));
  envelope.SetPose(Eigen::VectorXd(center_C), Eigen::MatrixXd(R_CE));
  envelope.set_name("object0");
  object.obstacle = std::move(envelope);
  return object;
}

TEST(ObservationTest, MovesPointsAndEnvelopeToTheWorld) {
  std::mt19937 rng(3);
  const PerceivedObject object = Perceived(&rng);
  const Eigen::Isometry3d T_WC = CameraPose();
  const Vec<3> sensor_C(0.0, 0.0, 0.0);
  const ObservedObject o = ToObservedObject(object, T_WC, sensor_C);

  const Eigen::Matrix3Xd points_W = T_WC * object.points_C;
  const Vec<3> centroid_C = object.points_C.rowwise().mean();
  EXPECT_LT((o.centroid_W - T_WC * centroid_C).norm(), 1e-12);
  const Vec<3> half =
      0.5 * (points_W.rowwise().maxCoeff() - points_W.rowwise().minCoeff());
  EXPECT_LT((o.half_extent_W - half).norm(), 1e-12);
  EXPECT_LT((o.sensor_W - T_WC.translation()).norm(), 1e-12);

  ASSERT_TRUE(o.envelope.has_value());
  EXPECT_EQ(o.envelope->name(), "object0");
  EXPECT_LT((o.envelope->center() - T_WC * Vec<3>(0.1, 0.2, 1.1)).norm(),
            1e-12);
  EXPECT_LT((o.envelope->rotation() - T_WC.linear() * RotationCE()).norm(),
            1e-12);
  // Gamma is invariant: each point has the same Gamma in W as in C.
  const Obstacle<3> envelope_C = ConvertObstacle<3>(*object.obstacle);
  for (int j = 0; j < 500; j += 7) {
    EXPECT_NEAR(o.envelope->Gamma(points_W.col(j)),
                envelope_C.Gamma(object.points_C.col(j)), 1e-9);
  }
  // The points are inside the envelope, 1 cm from its surface or less:
  // covered, so no fit residual (it counts points outside only).
  EXPECT_EQ(o.coverage_margin, 0.0);
  EXPECT_EQ(o.fit_residual, 0.0);
}

TEST(ObservationTest, WithoutEnvelopeAndForAWholeResult) {
  std::mt19937 rng(4);
  PerceptionResult result;
  result.objects.push_back(Perceived(&rng));
  result.objects.push_back(Perceived(&rng));
  result.objects[1].obstacle.reset();
  const std::vector<ObservedObject> observations =
      ToObservedObjects(result, CameraPose());
  ASSERT_EQ(observations.size(), 2u);
  EXPECT_TRUE(observations[0].envelope.has_value());
  EXPECT_FALSE(observations[1].envelope.has_value());
  EXPECT_EQ(observations[1].fit_residual, 0.0);
}

TEST(ObservationTest, CoverageOfPointsOutside) {
  Obstacle<3> ball(std::make_unique<Sphere>(3, 0.1));
  ball.SetPose(Vec<3>(1.0, 0.0, 0.0), Mat<3>::Identity());
  Eigen::Matrix3Xd points(3, 4);
  points.col(0) = Vec<3>(1.099, 0.0, 0.0);  // just inside
  points.col(1) = Vec<3>(1.0, 0.12, 0.0);   // 2 cm outside (first order:
                                            // (1.44 - 1) / 24 = 1.83 cm)
  points.col(2) = Vec<3>(1.0, 0.0, 0.0);    // the centre
  points.col(3) = Vec<3>(1.001, 0.0, 0.0);  // 1 mm from the centre
  const EnvelopeCoverage c = MeasureCoverage(ball, points);
  EXPECT_EQ(c.num_points, 4);
  EXPECT_EQ(c.num_outside, 1);
  EXPECT_NEAR(c.max_outside, 0.44 / 24.0, 1e-12);
  // Near the centre the first-order distance explodes (here about
  // -0.1^2 / (2 * 0.001) = -5 m, whatever the shape's exponent): the
  // two-sided RMS says metres, the one-sided residual only the point
  // outside.
  EXPECT_GT(c.rms_distance, 1.0);
  EXPECT_NEAR(c.rms_outside, std::sqrt(std::pow(0.44 / 24.0, 2) / 4.0), 1e-12);
}

TEST(ObservationTest, RejectsBadInput) {
  std::mt19937 rng(5);
  PerceivedObject object = Perceived(&rng);
  Eigen::Isometry3d T_WC = CameraPose();
  T_WC.linear() *= 2.0;  // not a rotation
  EXPECT_THROW(ToObservedObject(object, T_WC), std::invalid_argument);
  T_WC = CameraPose();
  T_WC.translation().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(ToObservedObject(object, T_WC), std::invalid_argument);
  object.points_C(1, 3) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(ToObservedObject(object, CameraPose()), std::invalid_argument);
  EXPECT_THROW(
      ObserveCluster(Eigen::Matrix3Xd(3, 0), std::nullopt, Vec<3>::Zero()),
      std::invalid_argument);
  Obstacle<3> ball(std::make_unique<Sphere>(3, 0.1));
  EXPECT_THROW(MeasureCoverage(ball, Eigen::Matrix3Xd::Constant(3, 2, NAN)),
               std::invalid_argument);
  EXPECT_THROW(ObserveCluster(Eigen::Matrix3Xd::Zero(3, 2), std::nullopt,
                              Vec<3>::Constant(std::nan(""))),
               std::invalid_argument);
}

}  // namespace
}  // namespace dsavoid
