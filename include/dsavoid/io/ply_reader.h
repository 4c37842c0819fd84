#pragma once
/// @file
/// A hardened reader of PLY files (Stanford polygon format): `format ascii
/// 1.0`, `binary_little_endian 1.0` and `binary_big_endian 1.0`.
///
/// Accepted input: the `ply` line, one `format` line, `comment` and
/// `obj_info` lines, `element <name> <count>` with `property <type> <name>`
/// or `property list <count type> <item type> <name>` lines, `end_header`.
/// Types: char uchar short ushort int uint float double and their sized
/// aliases (int8 uint8 int16 uint16 int32 uint32 float32 float64).
///   - `vertex` (required) must have scalar x, y, z of any numeric type;
///     optional scalar `red green blue` give the colour (integer types
///     clamped to 0..255, float types read as 0..1).
///   - `face` (optional) must have an integer list `vertex_indices` (or
///     `vertex_index`) of at least 3 indices, each < the vertex count.
///   - Every other element and property is skipped, lists included.
/// Declared counts are checked against the bytes present before anything
/// is allocated (each element instance takes at least its scalar sizes and
/// list counts in binary, one value and one separator per property in
/// ascii). ascii: values are whitespace separated, nothing but blanks may
/// follow the last element. binary: padding (NUL and ASCII whitespace
/// bytes) after the last element is ignored, any other byte is an error
/// (element counts smaller than the data).

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "dsavoid/io/point_cloud.h"

namespace dsavoid {

/// Everything the PLY reader extracts, as stored (nothing dropped).
struct PlyData {
  /// All vertices in file order (may contain NaN or Inf).
  Eigen::Matrix3Xd vertices;
  /// Colour of each vertex (r, g, b rows), or 0 columns if none.
  Eigen::Matrix<std::uint8_t, 3, Eigen::Dynamic> rgb;
  /// Polygon k has the vertex indices face_indices[face_offsets[k] ..
  /// face_offsets[k + 1]); face_offsets has one entry more than there are
  /// faces (it is {0} when the file has none).
  std::vector<std::int64_t> face_offsets{0};
  std::vector<int> face_indices;

  std::int64_t face_count() const {
    return static_cast<std::int64_t>(face_offsets.size()) - 1;
  }
};

/// Parses PLY file contents already in memory (tests, fuzzing). `name`
/// stands for the file in error messages; options.max_points caps the
/// vertex count.
/// @throws CloudError `<name>: <where>: expected <..>, found <..>` on any
///   malformed header or data (where: `line N`, `byte N (element 'vertex'
///   12, property 'x')`, ...).
/// @throws std::invalid_argument `ParsePlyData: options: <why>` unless
///   options.IsValid.
PlyData ParsePlyData(std::string_view bytes, const std::string& name,
                     const CloudReadOptions& options = {});

/// Reads the vertices of the PLY file at `path` as a point cloud
/// (unorganized: width = vertex count, height = 1; non-finite vertices
/// dropped and counted; faces validated and ignored).
/// @throws CloudError for a missing path, a directory, an empty or
///   truncated file and as ParsePlyData; std::invalid_argument
///   `ReadPly: options: <why>` unless options.IsValid.
PointCloud ReadPly(const std::string& path,
                   const CloudReadOptions& options = {});

/// ReadPly on file contents already in memory.
/// @throws CloudError and std::invalid_argument as ParsePlyData.
PointCloud ParsePly(std::string_view bytes, const std::string& name,
                    const CloudReadOptions& options = {});

}  // namespace dsavoid
