#pragma once
/// @file
/// Range-sensor noise at a given range: how well a depth camera locates a
/// point, the first of the unknowns that inflate an obstacle
/// (docs/world_model.md, term 1).

#include <string>

#include "dsavoid/core/types.h"

namespace dsavoid {

/// How the axial (along the viewing ray) depth noise grows with range z.
enum class DepthNoiseModel {
  /// Kinect v1 (Nguyen, Izadi, Lovell 2012):
  ///   sigma_z(z) = a + b (z - z0)^2,  a = 0.0012 m, b = 0.0019 1/m,
  ///   z0 = 0.4 m,
  /// held at its minimum a below z0 (outside the sensor's range), so it is
  /// monotone in z.
  kKinect,
  /// Structured light / stereo: sigma_z(z) = k z^2 (depth from disparity,
  /// k = sigma_disparity / (f b)).
  kQuadratic,
};

/// Noise of one range sensor, with its defaults (a Kinect v1).
struct SensorNoiseOptions {
  DepthNoiseModel model = DepthNoiseModel::kKinect;
  double kinect_a = 0.0012;     ///< m
  double kinect_b = 0.0019;     ///< 1/m
  double kinect_z0 = 0.4;       ///< m
  double quadratic_k = 1.5e-3;  ///< 1/m, for kQuadratic
  /// Lateral noise sigma_L = lateral_pixels * z / focal_length_pixels (m).
  double lateral_pixels = 0.8;
  double focal_length_pixels = 525.0;

  /// True if every coefficient is finite and >= 0 (the focal length > 0);
  /// otherwise `why` says which is not.
  bool IsValid(std::string* why) const;
};

/// Axial standard deviation sigma_z at range `z` (m, >= 0), in m.
double AxialSigma(const SensorNoiseOptions& options, double z);

/// Lateral standard deviation sigma_L = lateral_pixels z / f at range `z`
/// (m, >= 0), in m.
double LateralSigma(const SensorNoiseOptions& options, double z);

/// Covariance in W of a point p_W seen from the sensor origin `sensor_W`:
///
///   Sigma = sigma_z^2 u u^T + sigma_L^2 (I - u u^T),  u = (p - s) / |p - s|,
///
/// with the range z taken as |p - s| (the depth along the optical axis is
/// at most that: a conservative choice). At p = s, Sigma = sigma_z(0)^2 I.
Mat<3> PointCovariance(const SensorNoiseOptions& options, const Vec<3>& p_W,
                       const Vec<3>& sensor_W);

}  // namespace dsavoid
