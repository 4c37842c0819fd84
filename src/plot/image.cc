#include "dsavoid/plot/image.h"

#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "dsavoid/core/check.h"
#include "dsavoid/io/atomic_file.h"
#include "plot/cv_image.h"

namespace dsavoid {
namespace plot {

Rgb Image::At(int x, int y) const {
  DSAVOID_THROW_UNLESS(x >= 0 && x < width && y >= 0 && y < height, x, y, width,
                       height);
  const size_t i = (static_cast<size_t>(y) * width + x) * 3;
  return {rgb[i], rgb[i + 1], rgb[i + 2]};
}

std::vector<std::uint8_t> EncodePng(const Image& image) {
  DSAVOID_THROW_UNLESS(image.width > 0 && image.height > 0, image.width,
                       image.height);
  const size_t expected = static_cast<size_t>(image.width) * image.height * 3;
  DSAVOID_THROW_UNLESS(image.rgb.size() == expected, image.rgb.size(),
                       expected);
  const cv::Mat rgb(image.height, image.width, CV_8UC3,
                    const_cast<std::uint8_t*>(image.rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  std::vector<std::uint8_t> bytes;
  if (!cv::imencode(".png", bgr, bytes, {cv::IMWRITE_PNG_COMPRESSION, 9})) {
    throw std::runtime_error("EncodePng: OpenCV could not encode the image");
  }
  return bytes;
}

Image ImageFromBgr(const cv::Mat& bgr) {
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  Image image;
  image.width = rgb.cols;
  image.height = rgb.rows;
  image.rgb.resize(static_cast<size_t>(rgb.cols) * rgb.rows * 3);
  for (int r = 0; r < rgb.rows; ++r) {
    std::memcpy(image.rgb.data() + static_cast<size_t>(r) * rgb.cols * 3,
                rgb.ptr(r), static_cast<size_t>(rgb.cols) * 3);
  }
  return image;
}

Image DecodePng(const std::vector<std::uint8_t>& bytes) {
  if (bytes.empty()) throw std::runtime_error("DecodePng: no bytes");
  const cv::Mat bgr = cv::imdecode(bytes, cv::IMREAD_COLOR);
  if (bgr.empty()) throw std::runtime_error("DecodePng: not a decodable image");
  return ImageFromBgr(bgr);
}

void WritePng(const Image& image, const std::string& path) {
  const std::vector<std::uint8_t> bytes = EncodePng(image);
  AtomicFile file(path);
  file.Write(std::string(bytes.begin(), bytes.end()));
  file.Commit();
}

Image ReadPng(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  try {
    return DecodePng(bytes);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
}

}  // namespace plot
}  // namespace dsavoid
