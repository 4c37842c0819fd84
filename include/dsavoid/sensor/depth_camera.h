#pragma once
/// @file
/// A pinhole depth camera: intrinsics, pose, the depth image it makes, the
/// projection both ways, the organized point cloud of a depth image, and
/// the sensor model that turns an exact depth image into a realistic one
/// (docs/stream.md, "Noise").
///
/// Frames: the optical frame C has z along the viewing direction, x to the
/// right and y down in the image (OpenCV's convention); X_WC is its pose in
/// the world W. Pixel (col, row) has its centre at (u, v) = (col, row);
/// depth is the z of the point in C (not the ray length), metres.
///
///   projection     u = fx x / z + cx,   v = fy y / z + cy
///   back-projection p_C = ((u - cx) d / fx, (v - cy) d / fy, d)
///
/// Noise model, in this order on each pixel (deterministic given the seed;
/// each pixel draws from its own counter-based stream, so the result does
/// not depend on the number of threads):
/// 1. lateral: the pixel takes the depth of the pixel nearest to (u + du,
///    v + dv), du, dv ~ N(0, sigma_L^2) with sigma_L = `lateral_pixels`
///    (sigma_L = lateral_pixels z / f metres: Nguyen, Izadi, Lovell 2012);
/// 2. flying pixels: a pixel whose depth differs from a 4-neighbour's by
///    more than edge_threshold becomes, with probability
///    flying_pixel_probability, z_near + s (z_far - z_near), s ~ U(0, 1),
///    between the two sides of the edge;
/// 3. axial: z += N(0, sigma_z(z)^2), sigma_z from sensor_noise.h (Kinect:
///    0.0012 + 0.0019 (z - 0.4)^2; quadratic (stereo): k z^2);
/// 4. disparity quantisation: the disparity d = f b / z (pixels, f = fx,
///    b = baseline) is rounded to a multiple of disparity_step, z = f b / d;
/// 5. range: depths outside [range_min, range_max] become NaN (no return);
/// 6. dropout: a valid pixel becomes NaN with probability `dropout`.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dsavoid/io/point_cloud.h"
#include "dsavoid/io/stream_scene.h"
#include "dsavoid/sensor/sensor_noise.h"

namespace dsavoid {

/// Pinhole intrinsics, pixels.
struct CameraIntrinsics {
  int width = 640;
  int height = 480;
  double fx = 525.0;
  double fy = 525.0;
  double cx = 319.5;
  double cy = 239.5;

  /// True if width, height >= 1 and fx, fy, cx, cy finite with fx, fy > 0;
  /// otherwise `why` (if non-null) names the first bad field.
  bool IsValid(std::string* why) const;
};

/// A depth image: row-major, depth_m[row * width + col] in metres along the
/// optical axis, NaN where there is no return.
struct DepthImage {
  int width = 0;
  int height = 0;
  std::vector<float> depth_m;
  /// Optional (empty unless asked for): per pixel, the index of the object
  /// (renderer instance) seen there, -1 for none.
  std::vector<std::int32_t> labels;

  float at(int row, int col) const { return depth_m[row * width + col]; }
  /// Number of pixels with a (finite) depth.
  int ValidCount() const;
};

/// The sensor model applied to exact depth images (the file comment gives
/// the order and the formulas).
struct DepthNoiseOptions {
  /// False: exact depth (steps 1-4 and 6 skipped; the range still applies).
  bool enabled = true;
  /// The axial and lateral model (its focal_length_pixels is ignored here:
  /// the camera's fx is used).
  SensorNoiseOptions sensor;
  double disparity_step = 0.125;          ///< pixels, >= 0 (0: no quantisation)
  double baseline = 0.075;                ///< metres, > 0
  double flying_pixel_probability = 0.0;  ///< in [0, 1]
  double edge_threshold = 0.05;           ///< metres, > 0
  double dropout = 0.0;                   ///< in [0, 1]

  /// True if every value is in its documented range and `sensor` is valid;
  /// otherwise `why` (if non-null) names the first bad field.
  bool IsValid(std::string* why) const;
};

/// A depth camera: intrinsics, pose and sensor model.
struct DepthCamera {
  CameraIntrinsics intrinsics;
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  double range_min = 0.3;  ///< metres, >= 0
  double range_max = 4.0;  ///< metres, > range_min
  DepthNoiseOptions noise;

  /// True if the parts are valid and 0 <= range_min < range_max (finite);
  /// otherwise `why` (if non-null) says what is not.
  bool IsValid(std::string* why) const;
};

/// The camera of a stream scene's `camera` key.
DepthCamera DepthCameraFromSpec(const CameraSpec& spec);

/// (u, v) of p_C, or nothing if p_C is not in front of the camera (z <= 0).
std::optional<Eigen::Vector2d> Project(const CameraIntrinsics& intrinsics,
                                       const Eigen::Vector3d& p_C);

/// The point p_C at depth `depth` (metres) seen at pixel position (u, v).
Eigen::Vector3d Unproject(const CameraIntrinsics& intrinsics, double u,
                          double v, double depth);

/// The organized cloud of `image` (width x height grid; pixels without a
/// depth are left out), its points X_AC p_C: in C with the default
/// identity, in W with X_AC = X_WC. Its viewpoint is the camera's pose in
/// that frame.
/// @throws std::invalid_argument if the image's size does not match the
///   intrinsics or depth_m has not width * height values.
PointCloud DepthImageToCloud(
    const DepthImage& image, const CameraIntrinsics& intrinsics,
    const Eigen::Isometry3d& X_AC = Eigen::Isometry3d::Identity());

/// Applies the sensor model to an exact depth image (in place), with the
/// random draws of `seed`.
/// @throws std::invalid_argument unless camera.IsValid and the image has
///   the camera's size.
void ApplyDepthNoise(const DepthCamera& camera, std::uint64_t seed,
                     DepthImage* image);

}  // namespace dsavoid
