#pragma once
/// @file
/// An 8-bit RGB raster and its PNG file form (encoded with OpenCV, which
/// stays out of this header).

#include <cstdint>
#include <string>
#include <vector>

namespace dsavoid {
namespace plot {

/// One 8-bit RGB colour.
struct Rgb {
  std::uint8_t r = 0;
  std::uint8_t g = 0;
  std::uint8_t b = 0;
  bool operator==(const Rgb& o) const {
    return r == o.r && g == o.g && b == o.b;
  }
  bool operator!=(const Rgb& o) const { return !(*this == o); }
};

/// A width x height image, row-major from the top-left, 3 bytes (R, G, B)
/// per pixel.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;

  /// The pixel in column x, row y (row 0 at the top).
  /// @throws std::invalid_argument if (x, y) is outside the image.
  Rgb At(int x, int y) const;
};

/// The PNG encoding of `image` (8-bit RGB, maximum zlib compression).
/// @throws std::invalid_argument if the image is empty or its buffer does
///   not hold width x height x 3 bytes.
std::vector<std::uint8_t> EncodePng(const Image& image);

/// Decodes PNG bytes into an RGB image.
/// @throws std::runtime_error if the bytes are not a decodable image.
Image DecodePng(const std::vector<std::uint8_t>& bytes);

/// Writes `image` as a PNG file at `path` atomically: the bytes go to a
/// temporary file in the same folder, which is renamed onto `path` only
/// once complete, so `path` is never left partial.
/// @throws std::invalid_argument as EncodePng.
/// @throws InputError (`<path>: (file): ...`) if the file cannot be
///   written (missing folder, no permission, disk full).
void WritePng(const Image& image, const std::string& path);

/// Reads a PNG (or any image OpenCV decodes) file as RGB.
/// @throws std::runtime_error naming the path if it cannot be read.
Image ReadPng(const std::string& path);

}  // namespace plot
}  // namespace dsavoid
