#pragma once
/// @file
/// A hardened reader of PCD files (Point Cloud Library format, v0.6/v0.7),
/// written without PCL: PCL 1.13 trusts the header (heap overflow on a short
/// LZF block, aborts on `DATA` without a token or `POINTS -1`, huge
/// allocations on `POINTS 4e12`, 32-bit overflow of WIDTH x HEIGHT). Here
/// every declared size is checked against the bytes actually present before
/// anything is allocated, every loop is bounded by checked sizes, and every
/// problem is one CloudError.
///
/// Accepted input:
///   - Header lines (blank lines and `#` comments skipped), each at most
///     once, ending with DATA: VERSION (optional: 0.6, .6, 0.7, .7), FIELDS,
///     SIZE, TYPE, COUNT (optional, default 1 each), WIDTH, HEIGHT,
///     VIEWPOINT (optional: tx ty tz qw qx qy qz, default identity), POINTS,
///     DATA (ascii | binary | binary_compressed).
///   - Any field set containing x, y and z (COUNT 1 each). Types F (SIZE 4
///     or 8), I and U (SIZE 1, 2, 4 or 8); COUNT >= 1 (e.g. `fpfh` with
///     COUNT 33). Other fields are skipped (ascii values still have to be
///     numbers of their type). A field `rgb` or `rgba` of SIZE 4, COUNT 1 is
///     read as packed colour 0x??RRGGBB.
///   - POINTS == WIDTH x HEIGHT (64-bit arithmetic), at most
///     CloudReadOptions::max_points.
///   - ascii: one point per line, exactly sum(COUNT) values (F 4 values
///     are rounded to float, as in binary); blank lines
///     skipped; nothing but blanks after the last point. PCL's ascii `rgb`
///     written as an unsigned integer or as the float with the same bits
///     are both read.
///   - binary: little-endian, row-major (point after point), POINTS x
///     point size bytes right after the DATA line.
///   - binary_compressed: uint32 compressed size C, uint32 uncompressed size
///     U (little-endian), then C bytes of LZF (lzf.h). U must equal
///     POINTS x point size; the decompressed buffer is field-major (for each
///     field, its COUNT x SIZE bytes for all points, one block per field).
///   - binary data may be followed by padding (PCL pads files): NUL and
///     ASCII whitespace bytes, which are ignored; any other byte after
///     POINTS points of DATA binary is an error (POINTS smaller than the
///     data).
///
/// Output: finite points only (NaN/Inf points dropped and counted in
/// stats), organized clouds keep WIDTH x HEIGHT and a pixel map.

#include <string>
#include <string_view>

#include "dsavoid/io/point_cloud.h"

namespace dsavoid {

/// Reads the PCD file at `path`.
/// @throws CloudError `<path>: <where>: expected <..>, found <..>` for a
///   missing path, a directory or other non-regular file, an empty or
///   truncated file, and any malformed header or data (where: `line N
///   (KEYWORD)`, `line N (field 'x')`, `byte N (...)`).
/// @throws std::invalid_argument `ReadPcd: options: <why>` unless
///   options.IsValid.
PointCloud ReadPcd(const std::string& path,
                   const CloudReadOptions& options = {});

/// Parses PCD file contents already in memory (tests, fuzzing). `name`
/// stands for the file in error messages.
/// @throws CloudError as ReadPcd; std::invalid_argument
///   `ParsePcd: options: <why>` unless options.IsValid.
PointCloud ParsePcd(std::string_view bytes, const std::string& name,
                    const CloudReadOptions& options = {});

}  // namespace dsavoid
