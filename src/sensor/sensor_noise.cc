#include "dsavoid/sensor/sensor_noise.h"

#include <algorithm>
#include <cmath>

namespace dsavoid {
namespace {

bool NonNegative(double value, const char* name, std::string* why) {
  if (std::isfinite(value) && value >= 0.0) return true;
  if (why != nullptr) {
    *why = std::string(name) + " must be finite and >= 0 (is " +
           std::to_string(value) + ")";
  }
  return false;
}

}  // namespace

bool SensorNoiseOptions::IsValid(std::string* why) const {
  if (!NonNegative(kinect_a, "kinect_a", why) ||
      !NonNegative(kinect_b, "kinect_b", why) ||
      !NonNegative(kinect_z0, "kinect_z0", why) ||
      !NonNegative(quadratic_k, "quadratic_k", why) ||
      !NonNegative(lateral_pixels, "lateral_pixels", why)) {
    return false;
  }
  if (!(std::isfinite(focal_length_pixels) && focal_length_pixels > 0.0)) {
    if (why != nullptr) {
      *why = "focal_length_pixels must be finite and > 0 (is " +
             std::to_string(focal_length_pixels) + ")";
    }
    return false;
  }
  return true;
}

double AxialSigma(const SensorNoiseOptions& options, double z) {
  z = std::max(z, 0.0);
  if (options.model == DepthNoiseModel::kQuadratic) {
    return options.quadratic_k * z * z;
  }
  const double beyond = std::max(z - options.kinect_z0, 0.0);
  return options.kinect_a + options.kinect_b * beyond * beyond;
}

double LateralSigma(const SensorNoiseOptions& options, double z) {
  return options.lateral_pixels * std::max(z, 0.0) /
         options.focal_length_pixels;
}

Mat<3> PointCovariance(const SensorNoiseOptions& options, const Vec<3>& p_W,
                       const Vec<3>& sensor_W) {
  const Vec<3> ray = p_W - sensor_W;
  const double z = ray.norm();
  const double axial = AxialSigma(options, z);
  if (!(z > 0.0)) return Mat<3>::Identity() * (axial * axial);
  const double lateral = LateralSigma(options, z);
  const Vec<3> u = ray / z;
  const Mat<3> along = u * u.transpose();
  return axial * axial * along +
         lateral * lateral * (Mat<3>::Identity() - along);
}

}  // namespace dsavoid
