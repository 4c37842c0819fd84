#include "dsavoid/plot/depth_video.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <system_error>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "dsavoid/core/check.h"
#include "dsavoid/geometry/envelope_mesh.h"
#include "dsavoid/io/yaml_field.h"
#include "dsavoid/plot/fit_figure.h"
#include "plot/silhouette.h"

namespace dsavoid {
namespace plot {
namespace {

// Envelope surfaces are meshed this finely for the outline (a chord of
// 1/24 turn strays 0.9 % of the radius from a sphere).
constexpr int kRings = 12;
constexpr int kSegments = 24;
// Triangles are clipped to z >= kNearClip (m) before projection.
constexpr double kNearClip = 1e-3;
constexpr int kShift = 4;

[[noreturn]] void Bad(const std::string& problem) {
  throw std::invalid_argument("RenderDepthOverlay: " + problem);
}

// The part of the triangle (a, b, c) with z >= kNearClip (Sutherland-
// Hodgman against one plane): 0, 3 or 4 points.
std::vector<Eigen::Vector3d> ClipNear(const Eigen::Vector3d& a,
                                      const Eigen::Vector3d& b,
                                      const Eigen::Vector3d& c) {
  const Eigen::Vector3d in[3] = {a, b, c};
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d& p = in[i];
    const Eigen::Vector3d& q = in[(i + 1) % 3];
    const bool p_in = p.z() >= kNearClip;
    const bool q_in = q.z() >= kNearClip;
    if (p_in) out.push_back(p);
    if (p_in != q_in) {
      const double t = (kNearClip - p.z()) / (q.z() - p.z());
      out.push_back(p + t * (q - p));
    }
  }
  return out;
}

}  // namespace

Rgb DepthColour(float depth_m, double near_m, double far_m) {
  DSAVOID_THROW_UNLESS(
      std::isfinite(near_m) && std::isfinite(far_m) && near_m < far_m, near_m,
      far_m);
  if (!(std::isfinite(depth_m) && depth_m > 0.0f)) return kNoDepthColour;
  // One entry of the Turbo map: near (1) red, far (0) blue.
  const double s = std::clamp((far_m - depth_m) / (far_m - near_m), 0.0, 1.0);
  cv::Mat level(1, 1, CV_8UC1,
                cv::Scalar(static_cast<int>(std::lround(255.0 * s))));
  cv::Mat bgr;
  cv::applyColorMap(level, bgr, cv::COLORMAP_TURBO);
  const cv::Vec3b v = bgr.at<cv::Vec3b>(0, 0);
  return {v[2], v[1], v[0]};
}

Rgb EnvelopeOutlineColour(int k) { return ObjectColour(k); }

Image RenderDepthOverlay(const DepthOverlayFrame& frame) {
  if (frame.depth_m == nullptr) Bad("no depth buffer");
  if (frame.width < 1 || frame.width > 16384 || frame.height < 1 ||
      frame.height > 16384) {
    Bad("image size must be within 1..16384 pixels, got " +
        std::to_string(frame.width) + " x " + std::to_string(frame.height));
  }
  if (!(std::isfinite(frame.near_m) && std::isfinite(frame.far_m) &&
        frame.near_m >= 0.0 && frame.near_m < frame.far_m)) {
    Bad("colour scale needs finite 0 <= near_m < far_m, got " +
        FormatNumber(frame.near_m) + ", " + FormatNumber(frame.far_m));
  }
  const Eigen::Matrix3d& K = frame.K;
  if (!K.allFinite() || !(K(0, 0) > 0.0) || !(K(1, 1) > 0.0)) {
    Bad("intrinsics need finite entries and fx, fy > 0, got fx = " +
        FormatNumber(K(0, 0)) + ", fy = " + FormatNumber(K(1, 1)));
  }
  if (!frame.X_WC.matrix().allFinite()) Bad("camera pose X_WC is not finite");
  if (!std::isfinite(frame.time_s)) {
    Bad("time_s is not finite: " + FormatNumber(frame.time_s));
  }
  for (std::size_t k = 0; k < frame.envelopes_W.size(); ++k) {
    if (frame.envelopes_W[k].dimension() != 3) {
      Bad("envelope " + std::to_string(k) + " is not 3-D");
    }
  }

  // Depth -> 8-bit level (255 near, 0 far) -> Turbo; no return black.
  const int w = frame.width;
  const int h = frame.height;
  cv::Mat level(h, w, CV_8UC1);
  cv::Mat valid(h, w, CV_8UC1);
  const double scale = 255.0 / (frame.far_m - frame.near_m);
  for (int r = 0; r < h; ++r) {
    const float* depth = frame.depth_m + static_cast<std::size_t>(r) * w;
    std::uint8_t* l = level.ptr<std::uint8_t>(r);
    std::uint8_t* v = valid.ptr<std::uint8_t>(r);
    for (int c = 0; c < w; ++c) {
      const float d = depth[c];
      const bool ok = std::isfinite(d) && d > 0.0f;
      v[c] = ok ? 255 : 0;
      const double s =
          ok ? std::clamp((frame.far_m - d) * scale, 0.0, 255.0) : 0.0;
      l[c] = static_cast<std::uint8_t>(std::lround(s));
    }
  }
  cv::Mat bgr;
  cv::applyColorMap(level, bgr, cv::COLORMAP_TURBO);
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  rgb.setTo(cv::Scalar(kNoDepthColour.r, kNoDepthColour.g, kNoDepthColour.b),
            valid == 0);

  // Envelope outlines: the inflated surface in C, clipped to z > 0,
  // projected, rasterised; the outer contour of what it covers.
  const Eigen::Isometry3d X_CW = frame.X_WC.inverse();
  const double fx = K(0, 0), fy = K(1, 1), cx = K(0, 2), cy = K(1, 2);
  const auto project = [&](const Eigen::Vector3d& p_C) {
    return Eigen::Vector2d(fx * p_C.x() / p_C.z() + cx,
                           fy * p_C.y() / p_C.z() + cy);
  };
  for (std::size_t k = 0; k < frame.envelopes_W.size(); ++k) {
    const Obstacle<3>& envelope = frame.envelopes_W[k];
    const Mesh mesh = InflatedSurfaceMesh(
        envelope, ShapeSurfaceMesh(envelope.shape(), kRings, kSegments));
    Eigen::Matrix3Xd vertices_C(3, mesh.vertices.cols());
    for (Eigen::Index i = 0; i < mesh.vertices.cols(); ++i) {
      vertices_C.col(i) = X_CW * mesh.vertices.col(i);
    }
    Silhouette silhouette(cv::Size(w, h));
    std::vector<Eigen::Vector2d> polygon;
    for (Eigen::Index t = 0; t < mesh.triangles.cols(); ++t) {
      const Eigen::Vector3d a = vertices_C.col(mesh.triangles(0, t));
      const Eigen::Vector3d b = vertices_C.col(mesh.triangles(1, t));
      const Eigen::Vector3d c = vertices_C.col(mesh.triangles(2, t));
      // The camera is at the origin of C.
      if (!FacesViewer(a, b, c, -a)) continue;
      polygon.clear();
      if (a.z() >= kNearClip && b.z() >= kNearClip && c.z() >= kNearClip) {
        polygon = {project(a), project(b), project(c)};
      } else {
        for (const Eigen::Vector3d& p : ClipNear(a, b, c)) {
          polygon.push_back(project(p));
        }
      }
      silhouette.AddConvex(polygon);
    }
    if (!silhouette.Rasterise()) continue;
    const Rgb colour = EnvelopeOutlineColour(static_cast<int>(k));
    cv::polylines(rgb, silhouette.Outlines(), true,
                  cv::Scalar(colour.r, colour.g, colour.b), 2, cv::LINE_AA);
  }

  // Time stamp on a dark box, top left.
  char text[64];
  std::snprintf(text, sizeof(text), "t = %.3f s", frame.time_s);
  const double font = std::clamp(h / 960.0, 0.35, 2.0);
  const int thickness = std::max(1, static_cast<int>(std::lround(2 * font)));
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, font,
                                        thickness, &baseline);
  const int pad = std::max(2, size.height / 3);
  cv::rectangle(
      rgb,
      cv::Rect(0, 0, size.width + 2 * pad, size.height + baseline + 2 * pad),
      cv::Scalar(0, 0, 0), cv::FILLED);
  cv::putText(rgb, text, cv::Point(pad, pad + size.height),
              cv::FONT_HERSHEY_SIMPLEX, font, cv::Scalar(255, 255, 255),
              thickness, cv::LINE_AA);

  Image image;
  image.width = w;
  image.height = h;
  image.rgb.resize(static_cast<std::size_t>(w) * h * 3);
  for (int r = 0; r < h; ++r) {
    std::memcpy(image.rgb.data() + static_cast<std::size_t>(r) * w * 3,
                rgb.ptr(r), static_cast<std::size_t>(w) * 3);
  }
  return image;
}

struct DepthVideoWriter::Impl {
  std::string path;
  std::string temp_path;
  int width = 0;
  int height = 0;
  int frames = 0;
  bool closed = false;
  cv::VideoWriter writer;
  cv::Mat bgr;
};

namespace {

// <folder>/.<name>.tmp.<pid>.<n>.avi: next to `path` (same file system,
// so the rename is atomic), unique per process and writer.
std::string TemporaryPath(const std::string& path) {
  static std::atomic<int> counter{0};
  const std::filesystem::path p(path);
  const std::string name = "." + p.filename().string() + ".tmp." +
                           std::to_string(::getpid()) + "." +
                           std::to_string(counter++) + ".avi";
  return (p.parent_path() / name).string();
}

}  // namespace

DepthVideoWriter::DepthVideoWriter(const std::string& path, int width,
                                   int height, double fps)
    : impl_(std::make_unique<Impl>()) {
  DSAVOID_THROW_UNLESS(
      width >= 1 && width <= 16384 && height >= 1 && height <= 16384, path,
      width, height);
  DSAVOID_THROW_UNLESS(std::isfinite(fps) && fps > 0.0, path, fps);
  const std::filesystem::path p(path);
  if (p.filename().empty() || p.filename() == "." || p.filename() == "..") {
    throw std::runtime_error(path +
                             ": cannot create the video: not a file name");
  }
  std::error_code error;
  if (std::filesystem::is_directory(p, error)) {
    throw std::runtime_error(path +
                             ": cannot create the video: is a directory");
  }
  impl_->path = path;
  impl_->temp_path = TemporaryPath(path);
  impl_->width = width;
  impl_->height = height;
  // OpenCV's own AVI muxer and MJPEG encoder (no ffmpeg backend needed).
  const bool opened =
      impl_->writer.open(impl_->temp_path, cv::CAP_OPENCV_MJPEG,
                         cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps,
                         cv::Size(width, height), true);
  if (!opened || !impl_->writer.isOpened()) {
    std::filesystem::remove(impl_->temp_path, error);
    throw std::runtime_error(path + ": cannot create the video (folder " +
                             (p.parent_path().empty()
                                  ? std::string(".")
                                  : p.parent_path().string()) +
                             " missing or not writable?)");
  }
}

DepthVideoWriter::~DepthVideoWriter() {
  if (impl_ == nullptr || impl_->closed) return;
  try {
    impl_->writer.release();
  } catch (...) {
    // The destructor must not throw; the file is removed anyway.
  }
  std::error_code ignored;
  std::filesystem::remove(impl_->temp_path, ignored);
}

int DepthVideoWriter::frames() const { return impl_->frames; }

void DepthVideoWriter::Write(const Image& frame) {
  if (impl_->closed) {
    throw std::logic_error("DepthVideoWriter::Write: " + impl_->path +
                           " is closed");
  }
  DSAVOID_THROW_UNLESS(
      frame.width == impl_->width && frame.height == impl_->height, impl_->path,
      frame.width, frame.height, impl_->width, impl_->height);
  DSAVOID_THROW_UNLESS(
      frame.rgb.size() ==
          static_cast<std::size_t>(frame.width) * frame.height * 3,
      impl_->path, frame.rgb.size());
  const cv::Mat rgb(frame.height, frame.width, CV_8UC3,
                    const_cast<std::uint8_t*>(frame.rgb.data()));
  cv::cvtColor(rgb, impl_->bgr, cv::COLOR_RGB2BGR);
  impl_->writer.write(impl_->bgr);
  ++impl_->frames;
}

void DepthVideoWriter::Close() {
  if (impl_->closed) {
    throw std::logic_error("DepthVideoWriter::Close: " + impl_->path +
                           " is already closed");
  }
  impl_->closed = true;
  impl_->writer.release();
  std::error_code error;
  const auto size = std::filesystem::file_size(impl_->temp_path, error);
  if (error || size == 0) {
    std::error_code ignored;
    std::filesystem::remove(impl_->temp_path, ignored);
    throw std::runtime_error(impl_->path + ": cannot finish the video: " +
                             (error ? error.message() : "empty file"));
  }
  std::filesystem::rename(impl_->temp_path, impl_->path, error);
  if (error) {
    std::error_code ignored;
    std::filesystem::remove(impl_->temp_path, ignored);
    throw std::runtime_error(impl_->path +
                             ": cannot finish the video: " + error.message());
  }
}

}  // namespace plot
}  // namespace dsavoid
