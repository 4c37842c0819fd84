#pragma once
/// @file
/// Writes point clouds as PCD v0.7 (ascii, binary or binary_compressed),
/// readable by pcd_reader.h and by PCL.
///
/// Fields: `x y z` (TYPE F, SIZE 4 or, with double_precision, 8) and, if
/// the cloud has colour, `rgb` (TYPE F SIZE 4 holding the packed bits
/// 0x00RRGGBB, as PCL's PointXYZRGB; in ascii written as that unsigned
/// integer, as PCL does). VIEWPOINT comes from the cloud. An organized
/// cloud is written as its full WIDTH x HEIGHT grid, the pixels without a
/// stored point as NaN (colour 0), so reading it back gives the same cloud.
/// ascii values use the shortest decimal form that reads back to the same
/// float or double.

#include <string>

#include "dsavoid/io/point_cloud.h"

namespace dsavoid {

/// The PCD DATA encoding.
enum class PcdFormat { kAscii, kBinary, kBinaryCompressed };

/// How WritePcd / FormatPcd encode a cloud.
struct PcdWriteOptions {
  PcdFormat format = PcdFormat::kBinary;
  /// Store coordinates as F 8 (exact) instead of F 4 (rounded to float).
  bool double_precision = false;

  /// True if `format` is one of the PcdFormat values; otherwise `why` (if
  /// non-null) says what is wrong.
  bool IsValid(std::string* why) const;
};

/// The PCD file contents for `cloud`.
/// @throws std::invalid_argument `FormatPcd: options: <why>` unless
///   options.IsValid, or if the cloud is inconsistent: a viewpoint
///   that is not finite or not a unit quaternion (within 1e-3), rgb with a
///   column count other than 0 or size(); organized without one pixel per
///   point, with a pixel outside width x height, or two points on one
///   pixel; more than 2^31 - 1 points; binary_compressed data over 4 GiB.
std::string FormatPcd(const PointCloud& cloud,
                      const PcdWriteOptions& options = {});

/// Writes FormatPcd(cloud, options) to `path` atomically (a temporary file
/// in the same folder renamed at the end; no partial file on failure).
/// @throws std::invalid_argument as FormatPcd.
/// @throws InputError if the file cannot be created or written.
void WritePcd(const PointCloud& cloud, const std::string& path,
              const PcdWriteOptions& options = {});

}  // namespace dsavoid
