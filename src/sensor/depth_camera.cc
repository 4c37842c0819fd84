#include "dsavoid/sensor/depth_camera.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "sensor/random_stream.h"

namespace dsavoid {
namespace {

std::string Str(double value) { return std::to_string(value); }

bool Fail(std::string* why, const std::string& text) {
  if (why != nullptr) *why = text;
  return false;
}

void CheckImage(const DepthImage& image, const CameraIntrinsics& intrinsics,
                const char* function) {
  if (image.width != intrinsics.width || image.height != intrinsics.height ||
      image.depth_m.size() != static_cast<size_t>(image.width) *
                                  static_cast<size_t>(image.height)) {
    throw std::invalid_argument(
        std::string(function) + ": the image is " +
        std::to_string(image.width) + "x" + std::to_string(image.height) +
        " with " + std::to_string(image.depth_m.size()) +
        " depths, the camera " + std::to_string(intrinsics.width) + "x" +
        std::to_string(intrinsics.height));
  }
}

// The sensor model at pixel (row, col) of the exact image `clean` (w x h);
// the steps of depth_camera.h in order.
float NoisyDepth(const DepthCamera& camera, const std::vector<float>& clean,
                 int w, int h, int row, int col, std::uint64_t seed) {
  const DepthNoiseOptions& o = camera.noise;
  double z = clean[row * w + col];
  if (o.enabled) {
    RandomStream random(seed, static_cast<std::uint64_t>(row) * w + col);
    // 1. lateral: the depth at a jittered pixel position.
    int src_row = row;
    int src_col = col;
    const double lateral = o.sensor.lateral_pixels;
    if (lateral > 0.0) {
      src_col = std::clamp(
          static_cast<int>(std::lround(col + lateral * random.Normal())), 0,
          w - 1);
      src_row = std::clamp(
          static_cast<int>(std::lround(row + lateral * random.Normal())), 0,
          h - 1);
      z = clean[src_row * w + src_col];
    }
    // 2. flying pixels between the two sides of an edge. Drawn only at
    // edges: each pixel has its own stream, so no other pixel changes.
    if (std::isfinite(z) && o.flying_pixel_probability > 0.0) {
      double far = z;
      double near = z;
      const int dr[4] = {-1, 1, 0, 0};
      const int dc[4] = {0, 0, -1, 1};
      for (int k = 0; k < 4; ++k) {
        const int r = src_row + dr[k];
        const int c = src_col + dc[k];
        if (r < 0 || r >= h || c < 0 || c >= w) continue;
        const double zn = clean[r * w + c];
        if (!std::isfinite(zn)) continue;
        far = std::max(far, zn);
        near = std::min(near, zn);
      }
      if (far - near > o.edge_threshold &&
          random.Uniform() < o.flying_pixel_probability) {
        z = near + random.Uniform() * (far - near);
      }
    }
    if (std::isfinite(z)) {
      // 3. axial noise.
      z += AxialSigma(o.sensor, z) * random.Normal();
      // 4. disparity quantisation.
      if (o.disparity_step > 0.0) {
        const double fb = camera.intrinsics.fx * o.baseline;
        const double d =
            std::round(fb / z / o.disparity_step) * o.disparity_step;
        z = d > 0.0 ? fb / d : std::numeric_limits<double>::quiet_NaN();
      }
      // 6. dropout.
      if (o.dropout > 0.0 && random.Uniform() < o.dropout) {
        z = std::numeric_limits<double>::quiet_NaN();
      }
    }
  }
  // 5. the range (also without noise).
  if (!(z >= camera.range_min && z <= camera.range_max)) {
    return std::numeric_limits<float>::quiet_NaN();
  }
  return static_cast<float>(z);
}

}  // namespace

bool CameraIntrinsics::IsValid(std::string* why) const {
  if (width < 1 || height < 1) {
    return Fail(why, "width and height must be >= 1, got " +
                         std::to_string(width) + "x" + std::to_string(height));
  }
  if (!(std::isfinite(fx) && fx > 0.0)) {
    return Fail(why, "fx must be finite and > 0, got " + Str(fx));
  }
  if (!(std::isfinite(fy) && fy > 0.0)) {
    return Fail(why, "fy must be finite and > 0, got " + Str(fy));
  }
  if (!std::isfinite(cx) || !std::isfinite(cy)) {
    return Fail(why,
                "cx and cy must be finite, got " + Str(cx) + ", " + Str(cy));
  }
  return true;
}

int DepthImage::ValidCount() const {
  int n = 0;
  for (float z : depth_m) n += std::isfinite(z) ? 1 : 0;
  return n;
}

bool DepthNoiseOptions::IsValid(std::string* why) const {
  std::string sensor_why;
  if (!sensor.IsValid(&sensor_why)) return Fail(why, "sensor: " + sensor_why);
  if (!(std::isfinite(disparity_step) && disparity_step >= 0.0)) {
    return Fail(why, "disparity_step must be finite and >= 0, got " +
                         Str(disparity_step));
  }
  if (!(std::isfinite(baseline) && baseline > 0.0)) {
    return Fail(why, "baseline must be finite and > 0, got " + Str(baseline));
  }
  if (!(flying_pixel_probability >= 0.0 && flying_pixel_probability <= 1.0)) {
    return Fail(why, "flying_pixel_probability must be in [0, 1], got " +
                         Str(flying_pixel_probability));
  }
  if (!(std::isfinite(edge_threshold) && edge_threshold > 0.0)) {
    return Fail(why, "edge_threshold must be finite and > 0, got " +
                         Str(edge_threshold));
  }
  if (!(dropout >= 0.0 && dropout <= 1.0)) {
    return Fail(why, "dropout must be in [0, 1], got " + Str(dropout));
  }
  return true;
}

bool DepthCamera::IsValid(std::string* why) const {
  std::string part;
  if (!intrinsics.IsValid(&part)) return Fail(why, "intrinsics: " + part);
  if (!noise.IsValid(&part)) return Fail(why, "noise: " + part);
  if (!X_WC.matrix().allFinite()) return Fail(why, "X_WC must be finite");
  if (!(std::isfinite(range_max) && range_min >= 0.0 &&
        range_min < range_max)) {
    return Fail(why, "range must satisfy 0 <= range_min < range_max, got [" +
                         Str(range_min) + ", " + Str(range_max) + "]");
  }
  return true;
}

DepthCamera DepthCameraFromSpec(const CameraSpec& spec) {
  DepthCamera camera;
  camera.intrinsics = {spec.width, spec.height, spec.fx,
                       spec.fy,    spec.cx,     spec.cy};
  camera.X_WC = spec.X_WC;
  camera.range_min = spec.range_min;
  camera.range_max = spec.range_max;
  const CameraNoiseSpec& n = spec.noise;
  DepthNoiseOptions& noise = camera.noise;
  noise.enabled = n.model != CameraNoiseModel::kNone;
  noise.sensor.model = n.model == CameraNoiseModel::kStereo
                           ? DepthNoiseModel::kQuadratic
                           : DepthNoiseModel::kKinect;
  noise.sensor.quadratic_k = n.stereo_k;
  noise.sensor.lateral_pixels = n.lateral;
  noise.sensor.focal_length_pixels = spec.fx;
  noise.disparity_step = n.quantisation;
  noise.baseline = n.baseline;
  noise.flying_pixel_probability = n.flying_pixels;
  noise.edge_threshold = n.edge_threshold;
  noise.dropout = n.dropout;
  return camera;
}

std::optional<Eigen::Vector2d> Project(const CameraIntrinsics& intrinsics,
                                       const Eigen::Vector3d& p_C) {
  if (!(p_C.z() > 0.0)) return std::nullopt;
  return Eigen::Vector2d(intrinsics.fx * p_C.x() / p_C.z() + intrinsics.cx,
                         intrinsics.fy * p_C.y() / p_C.z() + intrinsics.cy);
}

Eigen::Vector3d Unproject(const CameraIntrinsics& intrinsics, double u,
                          double v, double depth) {
  return Eigen::Vector3d((u - intrinsics.cx) * depth / intrinsics.fx,
                         (v - intrinsics.cy) * depth / intrinsics.fy, depth);
}

PointCloud DepthImageToCloud(const DepthImage& image,
                             const CameraIntrinsics& intrinsics,
                             const Eigen::Isometry3d& X_AC) {
  CheckImage(image, intrinsics, "DepthImageToCloud");
  const int n = image.ValidCount();
  PointCloud cloud;
  cloud.points.resize(3, n);
  cloud.pixels.resize(2, n);
  cloud.width = image.width;
  cloud.height = image.height;
  cloud.organized = image.height > 1;
  cloud.viewpoint_origin = X_AC.translation();
  cloud.viewpoint_orientation = Eigen::Quaterniond(X_AC.linear());
  int k = 0;
  for (int row = 0; row < image.height; ++row) {
    for (int col = 0; col < image.width; ++col) {
      const float z = image.at(row, col);
      if (!std::isfinite(z)) continue;
      cloud.points.col(k) = X_AC * Unproject(intrinsics, col, row, z);
      cloud.pixels.col(k) = Eigen::Vector2i(row, col);
      ++k;
    }
  }
  if (!cloud.organized) cloud.pixels.resize(2, 0);
  cloud.stats.points_declared =
      static_cast<std::int64_t>(image.width) * image.height;
  cloud.stats.points_valid = n;
  cloud.stats.points_dropped_nonfinite = cloud.stats.points_declared - n;
  return cloud;
}

void ApplyDepthNoise(const DepthCamera& camera, std::uint64_t seed,
                     DepthImage* image) {
  std::string why;
  if (!camera.IsValid(&why)) {
    throw std::invalid_argument("ApplyDepthNoise: camera: " + why);
  }
  CheckImage(*image, camera.intrinsics, "ApplyDepthNoise");
  const std::vector<float> clean = image->depth_m;
  tbb::parallel_for(tbb::blocked_range<int>(0, image->height),
                    [&](const tbb::blocked_range<int>& rows) {
                      for (int row = rows.begin(); row < rows.end(); ++row) {
                        for (int col = 0; col < image->width; ++col) {
                          image->depth_m[row * image->width + col] =
                              NoisyDepth(camera, clean, image->width,
                                         image->height, row, col, seed);
                        }
                      }
                    });
}

}  // namespace dsavoid
