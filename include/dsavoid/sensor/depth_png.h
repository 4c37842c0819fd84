#pragma once
/// @file
/// Depth images as 16-bit PNG files in millimetres (the format of Kinect
/// recordings such as TUM RGB-D): pixel = round(1000 depth_m), 0 where there
/// is no return (NaN) and for depths below 0.5 mm; depths above 65.535 m
/// are clamped to 65535. Reading gives metres back (0 -> NaN), to 0.5 mm.

#include <cstdint>
#include <string>
#include <vector>

#include "dsavoid/sensor/depth_camera.h"

namespace dsavoid {

/// The PNG file contents of `image`.
/// @throws std::invalid_argument for an empty image or one whose depth_m
///   does not have width * height values; std::runtime_error if OpenCV
///   cannot encode it.
std::vector<std::uint8_t> EncodeDepthPng(const DepthImage& image);

/// Writes EncodeDepthPng(image) to `path` atomically (no partial file).
/// @throws as EncodeDepthPng; InputError if the file cannot be written.
void WriteDepthPng(const DepthImage& image, const std::string& path);

/// Reads a 16-bit single-channel PNG as depth in metres.
/// @throws InputError `<path>: (file): <problem>` for a missing or
///   unreadable file or one that is not 16-bit single-channel.
DepthImage ReadDepthPng(const std::string& path);

}  // namespace dsavoid
