#pragma once
/// @file
/// A point cloud as the io stage hands it to perception: finite points only,
/// one per column, with the sensor viewpoint and what the loader dropped.
/// Filled by the hardened readers (pcd_reader.h, ply_reader.h); no PCL type
/// appears here.

#include <cstdint>
#include <string>
#include <utility>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dsavoid/io/input_error.h"

namespace dsavoid {

/// A malformed or unreadable point cloud or mesh file (PCD, PLY, OFF, OBJ).
/// `field()` locates the problem (`line 9 (POINTS)`, `byte 191 (LZF data)`,
/// `(file)`), `problem()` always reads `expected <..>, found <..>`, so the
/// whole message is `<file>: <where>: expected <..>, found <..>`.
class CloudError : public InputError {
 public:
  CloudError(std::string file, std::string where, const std::string& expected,
             const std::string& found)
      : InputError(std::move(file), std::move(where),
                   "expected " + expected + ", found " + found) {}
};

/// What a loader saw versus what it kept.
struct CloudLoadStats {
  /// Points the file declares (PCD POINTS, PLY vertex count).
  std::int64_t points_declared = 0;
  /// Points kept: all three coordinates finite.
  std::int64_t points_valid = 0;
  /// Points dropped because a coordinate was NaN or +-Inf (for organized
  /// clouds: the empty pixels). points_valid + points_dropped_nonfinite ==
  /// points_declared.
  std::int64_t points_dropped_nonfinite = 0;
};

/// Limits a reader enforces before allocating anything.
struct CloudReadOptions {
  /// Largest accepted point count (PCD POINTS, PLY vertex count). Files must
  /// also hold the bytes their header declares, so memory stays
  /// proportional to the file size whatever this is.
  std::int64_t max_points = (std::int64_t{1} << 31) - 1;

  /// True if max_points >= 0; otherwise `why` (if non-null) says what is
  /// wrong (`max_points must be >= 0, got -1`).
  bool IsValid(std::string* why) const;
};

/// A point cloud in the cloud (sensor) frame C.
///
/// Only valid (finite) points are stored. An organized cloud (an image-like
/// grid, `height > 1`) keeps its grid size in width x height, and `pixels`
/// maps each stored point back to its grid cell, so image-space neighbours
/// can still be found after the empty pixels are dropped.
struct PointCloud {
  /// Finite points p_C, metres, one per column (3 x points_valid).
  Eigen::Matrix3Xd points;
  /// Grid size of the file: width x height == stats.points_declared.
  /// Unorganized clouds have height 1.
  std::int64_t width = 0;
  std::int64_t height = 0;
  /// True for image-like clouds (height > 1).
  bool organized = false;
  /// Position of the sensor in C (PCD VIEWPOINT tx ty tz), metres.
  Eigen::Vector3d viewpoint_origin = Eigen::Vector3d::Zero();
  /// Orientation of the sensor in C (PCD VIEWPOINT qw qx qy qz), unit.
  Eigen::Quaterniond viewpoint_orientation = Eigen::Quaterniond::Identity();
  /// Colour of each stored point (rows r, g, b in 0..255), or 0 columns if
  /// the file has no colour (PCD `rgb`/`rgba`, PLY `red green blue`).
  Eigen::Matrix<std::uint8_t, 3, Eigen::Dynamic> rgb;
  /// Organized clouds only: (row, col) of each stored point in the grid
  /// (row < height, col < width; the file's point index is
  /// row * width + col). 0 columns for unorganized clouds.
  Eigen::Matrix2Xi pixels;
  /// What the loader declared, kept and dropped.
  CloudLoadStats stats;

  /// Number of stored (valid) points.
  Eigen::Index size() const { return points.cols(); }
  bool has_rgb() const { return rgb.cols() > 0; }
};

/// Reads a point cloud, choosing the format from the file extension
/// (case-insensitive): `.pcd` (pcd_reader.h) or `.ply` (ply_reader.h).
/// @throws CloudError for an unknown extension and as the chosen reader;
///   std::invalid_argument unless options.IsValid.
PointCloud ReadPointCloud(const std::string& path,
                          const CloudReadOptions& options = {});

}  // namespace dsavoid
