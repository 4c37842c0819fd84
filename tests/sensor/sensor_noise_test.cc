// The range-sensor noise models.

#include "dsavoid/sensor/sensor_noise.h"

#include <cmath>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

namespace dsavoid {
namespace {

TEST(SensorNoiseTest, KinectAxialModelOfNguyenIzadiLovell) {
  const SensorNoiseOptions kinect;
  EXPECT_NEAR(AxialSigma(kinect, 0.4), 0.0012, 1e-15);
  EXPECT_NEAR(AxialSigma(kinect, 2.4), 0.0012 + 0.0019 * 4.0, 1e-15);
  // Held at its minimum below z0, so monotone over all ranges.
  EXPECT_NEAR(AxialSigma(kinect, 0.1), 0.0012, 1e-15);
  double previous = 0.0;
  for (double z = 0.0; z < 6.0; z += 0.05) {
    EXPECT_GE(AxialSigma(kinect, z), previous);
    previous = AxialSigma(kinect, z);
  }
}

TEST(SensorNoiseTest, QuadraticAndLateralModels) {
  SensorNoiseOptions stereo;
  stereo.model = DepthNoiseModel::kQuadratic;
  stereo.quadratic_k = 2e-3;
  EXPECT_NEAR(AxialSigma(stereo, 3.0), 2e-3 * 9.0, 1e-15);
  EXPECT_NEAR(LateralSigma(stereo, 2.0), 0.8 * 2.0 / 525.0, 1e-15);
}

TEST(SensorNoiseTest, CovarianceIsAxialAlongTheRayAndLateralAcross) {
  const SensorNoiseOptions kinect;
  const Vec<3> sensor(0.0, 0.0, 1.0);
  const Vec<3> p(0.0, 2.0, 1.0);  // 2 m along +y
  const Mat<3> sigma = PointCovariance(kinect, p, sensor);
  const double axial = AxialSigma(kinect, 2.0);
  const double lateral = LateralSigma(kinect, 2.0);
  EXPECT_NEAR(sigma(1, 1), axial * axial, 1e-15);
  EXPECT_NEAR(sigma(0, 0), lateral * lateral, 1e-15);
  EXPECT_NEAR(sigma(2, 2), lateral * lateral, 1e-15);
  EXPECT_NEAR(sigma(0, 1), 0.0, 1e-15);
  EXPECT_TRUE(PointCovariance(kinect, sensor, sensor)
                  .isApprox(Mat<3>::Identity() * 0.0012 * 0.0012));
}

TEST(SensorNoiseTest, IsValidExplains) {
  SensorNoiseOptions options;
  std::string why;
  EXPECT_TRUE(options.IsValid(&why));
  options.kinect_b = -1.0;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("kinect_b"), std::string::npos) << why;
  options = SensorNoiseOptions();
  options.focal_length_pixels = 0.0;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("focal_length_pixels"), std::string::npos) << why;
}

}  // namespace
}  // namespace dsavoid
