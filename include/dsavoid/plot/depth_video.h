#pragma once
/// @file
/// The depth video of a stream run (`dsavoid stream --video`): each depth
/// frame colourised, the outline of every envelope the controller used
/// drawn over it, and a time stamp; written as a Motion-JPEG AVI with
/// OpenCV's built-in encoder (no ffmpeg needed), which stays out of this
/// header.

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dsavoid/core/obstacle.h"
#include "dsavoid/plot/image.h"

namespace dsavoid {
namespace plot {

/// Colour of pixels without a depth return in RenderDepthOverlay.
inline constexpr Rgb kNoDepthColour{0, 0, 0};

/// One depth frame and the envelopes to outline on it.
struct DepthOverlayFrame {
  /// Row-major width x height depths along the optical axis (m); NaN (or
  /// any value that is not finite and > 0) = no return. Not owned.
  const float* depth_m = nullptr;
  int width = 0;   ///< pixels, in [1, 16384]
  int height = 0;  ///< pixels, in [1, 16384]
  /// The colour scale: near_m (and closer) red through to far_m (and
  /// farther) blue (OpenCV's Turbo map); finite, 0 <= near_m < far_m.
  double near_m = 0.3;
  double far_m = 4.0;
  /// Pinhole intrinsics [fx 0 cx; 0 fy cy; 0 0 1] (pixels, fx, fy > 0):
  /// pixel (col, row) has its centre at (u, v) = (col, row), as in
  /// sensor/depth_camera.h.
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  /// The camera pose in W (X_WC: p_W = X_WC p_C), optical frame C: z
  /// forward, x right, y down in the image.
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  /// Envelopes in W (3-D), each outlined where the silhouette of its
  /// inflated surface (Gamma(x~) = 1, with eta) falls in the image.
  std::vector<Obstacle<3>> envelopes_W;
  /// Printed in the top-left corner as "t = 1.234 s".
  double time_s = 0.0;
};

/// Colour of a depth in RenderDepthOverlay (exposed for tests and legends).
/// @throws std::invalid_argument unless near_m < far_m are finite.
Rgb DepthColour(float depth_m, double near_m, double far_m);

/// Colour of the outline of envelope k (ObjectColour(k) of fit_figure.h).
Rgb EnvelopeOutlineColour(int k);

/// The colourised depth image (width x height) with the silhouette outline
/// (2 px, anti-aliased) of every envelope's inflated surface mesh projected
/// through the camera (the part of each triangle in front of the camera,
/// z > 1 mm, is projected), and the time stamp.
/// @throws std::invalid_argument on a null depth buffer, a size outside
///   [1, 16384], a bad colour scale, non-finite or non-positive intrinsics,
///   a non-finite pose or time.
Image RenderDepthOverlay(const DepthOverlayFrame& frame);

/// A Motion-JPEG AVI being written, frame by frame. The frames go to a
/// temporary file next to `path` (`.<name>.tmp.<pid>.<n>.avi`), renamed
/// onto `path` by Close(), so a video is never left partial under its own
/// name; destroyed without Close(), the writer removes the temporary file.
class DepthVideoWriter {
 public:
  /// A video of `width` x `height` pixels at `fps` frames per second.
  /// @throws std::invalid_argument for width or height outside [1, 16384]
  ///   or fps not finite and > 0.
  /// @throws std::runtime_error naming the file if it cannot be opened
  ///   (missing folder, no permission).
  DepthVideoWriter(const std::string& path, int width, int height, double fps);
  ~DepthVideoWriter();
  DepthVideoWriter(const DepthVideoWriter&) = delete;
  DepthVideoWriter& operator=(const DepthVideoWriter&) = delete;

  /// Appends one frame.
  /// @throws std::invalid_argument if the frame is not width x height or
  ///   its buffer does not hold width x height x 3 bytes.
  /// @throws std::logic_error after Close().
  void Write(const Image& frame);
  /// Frames written so far.
  int frames() const;
  /// Finishes the file and renames it onto `path`.
  /// @throws std::runtime_error naming the file on failure (the temporary
  ///   file is removed).
  /// @throws std::logic_error if called twice.
  void Close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace plot
}  // namespace dsavoid
