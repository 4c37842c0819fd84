#include "dsavoid/sensor/depth_png.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "dsavoid/io/atomic_file.h"
#include "dsavoid/io/input_error.h"
#include "dsavoid/io/text_file.h"

namespace dsavoid {

std::vector<std::uint8_t> EncodeDepthPng(const DepthImage& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.depth_m.size() != static_cast<size_t>(image.width) *
                                  static_cast<size_t>(image.height)) {
    throw std::invalid_argument(
        "EncodeDepthPng: the image must be non-empty with width * height "
        "depths, got " +
        std::to_string(image.width) + "x" + std::to_string(image.height) +
        " with " + std::to_string(image.depth_m.size()));
  }
  cv::Mat millimetres(image.height, image.width, CV_16UC1);
  for (int row = 0; row < image.height; ++row) {
    std::uint16_t* out = millimetres.ptr<std::uint16_t>(row);
    for (int col = 0; col < image.width; ++col) {
      const double mm = 1000.0 * image.at(row, col);
      out[col] = !(mm >= 0.5)    ? 0
                 : mm >= 65535.0 ? 65535
                                 : static_cast<std::uint16_t>(std::lround(mm));
    }
  }
  std::vector<std::uint8_t> bytes;
  if (!cv::imencode(".png", millimetres, bytes,
                    {cv::IMWRITE_PNG_COMPRESSION, 1})) {
    throw std::runtime_error("EncodeDepthPng: OpenCV could not encode it");
  }
  return bytes;
}

void WriteDepthPng(const DepthImage& image, const std::string& path) {
  const std::vector<std::uint8_t> bytes = EncodeDepthPng(image);
  WriteFileAtomically(path, std::string(bytes.begin(), bytes.end()));
}

DepthImage ReadDepthPng(const std::string& path) {
  // Read here, decoded from memory: cv::imread would print on a missing
  // file.
  const std::string bytes = ReadTextFile(path);
  const cv::Mat png =
      cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1,
                           const_cast<char*>(bytes.data())),
                   cv::IMREAD_UNCHANGED);
  if (png.empty()) {
    throw InputError(path, "(file)", "cannot read it as a PNG image");
  }
  if (png.type() != CV_16UC1) {
    throw InputError(path, "(file)",
                     "expected a 16-bit single-channel depth PNG, found " +
                         std::to_string(png.channels()) + " channel(s) of " +
                         std::to_string(8 * png.elemSize1()) + " bits");
  }
  DepthImage image;
  image.width = png.cols;
  image.height = png.rows;
  image.depth_m.resize(static_cast<size_t>(png.cols) * png.rows);
  for (int row = 0; row < png.rows; ++row) {
    const std::uint16_t* in = png.ptr<std::uint16_t>(row);
    for (int col = 0; col < png.cols; ++col) {
      image.depth_m[row * png.cols + col] =
          in[col] == 0 ? std::numeric_limits<float>::quiet_NaN()
                       : static_cast<float>(in[col] * 1e-3);
    }
  }
  return image;
}

}  // namespace dsavoid
