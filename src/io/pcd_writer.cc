#include "dsavoid/io/pcd_writer.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "dsavoid/core/check.h"
#include "dsavoid/io/atomic_file.h"
#include "dsavoid/io/lzf.h"

namespace dsavoid {
namespace {

constexpr std::int64_t kMaxPoints = std::numeric_limits<int>::max();

// One row of the file: a grid cell or a stored point.
struct Row {
  double xyz[3];
  std::uint32_t rgb;
};

template <typename T>
void AppendShortest(T value, std::string* out) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out->append(buffer, result.ptr);
}

template <typename T>
void AppendBytes(T value, std::string* out) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));  // Little-endian hosts only.
  out->append(bytes, sizeof(T));
}

std::uint32_t PackedColour(const PointCloud& cloud, Eigen::Index i) {
  return (std::uint32_t{cloud.rgb(0, i)} << 16) |
         (std::uint32_t{cloud.rgb(1, i)} << 8) | std::uint32_t{cloud.rgb(2, i)};
}

// The rows in file order: the stored points, or the organized grid with
// NaN in the empty cells.
std::vector<Row> Rows(const PointCloud& cloud, std::int64_t* width,
                      std::int64_t* height) {
  const Eigen::Index n = cloud.points.cols();
  const bool colour = cloud.has_rgb();
  std::vector<Row> rows;
  if (!cloud.organized) {
    *width = n;
    *height = 1;
    rows.resize(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i) {
      Row& row = rows[static_cast<std::size_t>(i)];
      for (int a = 0; a < 3; ++a) row.xyz[a] = cloud.points(a, i);
      row.rgb = colour ? PackedColour(cloud, i) : 0;
    }
    return rows;
  }
  const std::int64_t w = cloud.width;
  const std::int64_t h = cloud.height;
  DSAVOID_THROW_UNLESS(w > 0 && h > 0 && w <= kMaxPoints / h, w, h);
  DSAVOID_THROW_UNLESS(cloud.pixels.cols() == n, cloud.pixels.cols(), n);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  rows.assign(static_cast<std::size_t>(w * h), Row{{nan, nan, nan}, 0});
  std::vector<bool> used(rows.size(), false);
  for (Eigen::Index i = 0; i < n; ++i) {
    const int row = cloud.pixels(0, i);
    const int col = cloud.pixels(1, i);
    DSAVOID_THROW_UNLESS(row >= 0 && row < h && col >= 0 && col < w, i, row,
                         col, w, h);
    const auto cell = static_cast<std::size_t>(row * w + col);
    DSAVOID_THROW_UNLESS(!used[cell], i, row, col);
    used[cell] = true;
    for (int a = 0; a < 3; ++a) rows[cell].xyz[a] = cloud.points(a, i);
    rows[cell].rgb = colour ? PackedColour(cloud, i) : 0;
  }
  *width = w;
  *height = h;
  return rows;
}

}  // namespace

bool PcdWriteOptions::IsValid(std::string* why) const {
  switch (format) {
    case PcdFormat::kAscii:
    case PcdFormat::kBinary:
    case PcdFormat::kBinaryCompressed:
      return true;
  }
  if (why != nullptr) {
    *why = "format must be ascii, binary or binary_compressed, got " +
           std::to_string(static_cast<int>(format));
  }
  return false;
}

std::string FormatPcd(const PointCloud& cloud, const PcdWriteOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) {
    throw std::invalid_argument("FormatPcd: options: " + why);
  }
  const Eigen::Index n = cloud.points.cols();
  DSAVOID_THROW_UNLESS(n <= kMaxPoints, n);
  DSAVOID_THROW_UNLESS(cloud.rgb.cols() == 0 || cloud.rgb.cols() == n,
                       cloud.rgb.cols(), n);
  std::int64_t width = 0, height = 0;
  const std::vector<Row> rows = Rows(cloud, &width, &height);
  const bool colour = cloud.has_rgb();
  const bool wide = options.double_precision;
  const char* size = wide ? "8" : "4";

  std::string out = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n";
  out += colour ? "FIELDS x y z rgb\n" : "FIELDS x y z\n";
  out += std::string("SIZE ") + size + " " + size + " " + size +
         (colour ? " 4\n" : "\n");
  out += colour ? "TYPE F F F F\nCOUNT 1 1 1 1\n" : "TYPE F F F\nCOUNT 1 1 1\n";
  out += "WIDTH " + std::to_string(width) + "\nHEIGHT " +
         std::to_string(height) + "\nVIEWPOINT";
  const Eigen::Quaterniond& q = cloud.viewpoint_orientation;
  const double q_norm = q.norm();
  DSAVOID_THROW_UNLESS(std::abs(q_norm - 1.0) <= 1e-3, q_norm);
  DSAVOID_THROW_UNLESS(cloud.viewpoint_origin.allFinite(),
                       cloud.viewpoint_origin.transpose());
  const double viewpoint[7] = {cloud.viewpoint_origin.x(),
                               cloud.viewpoint_origin.y(),
                               cloud.viewpoint_origin.z(),
                               q.w(),
                               q.x(),
                               q.y(),
                               q.z()};
  for (double v : viewpoint) {
    out += ' ';
    AppendShortest(v, &out);
  }
  out += "\nPOINTS " + std::to_string(rows.size()) + "\nDATA ";

  switch (options.format) {
    case PcdFormat::kAscii: {
      out += "ascii\n";
      for (const Row& row : rows) {
        for (int a = 0; a < 3; ++a) {
          if (a > 0) out += ' ';
          if (wide) {
            AppendShortest(row.xyz[a], &out);
          } else {
            AppendShortest(static_cast<float>(row.xyz[a]), &out);
          }
        }
        if (colour) {
          out += ' ';
          out += std::to_string(row.rgb);
        }
        out += '\n';
      }
      return out;
    }
    case PcdFormat::kBinary: {
      out += "binary\n";
      for (const Row& row : rows) {
        for (int a = 0; a < 3; ++a) {
          if (wide) {
            AppendBytes(row.xyz[a], &out);
          } else {
            AppendBytes(static_cast<float>(row.xyz[a]), &out);
          }
        }
        if (colour) AppendBytes(row.rgb, &out);
      }
      return out;
    }
    case PcdFormat::kBinaryCompressed: {
      out += "binary_compressed\n";
      // Field-major: all x, then all y, all z, all rgb.
      std::string raw;
      const std::size_t coordinate = wide ? 8 : 4;
      raw.reserve(rows.size() * (3 * coordinate + (colour ? 4 : 0)));
      for (int a = 0; a < 3; ++a) {
        for (const Row& row : rows) {
          if (wide) {
            AppendBytes(row.xyz[a], &raw);
          } else {
            AppendBytes(static_cast<float>(row.xyz[a]), &raw);
          }
        }
      }
      if (colour) {
        for (const Row& row : rows) AppendBytes(row.rgb, &raw);
      }
      const std::uint64_t raw_size = raw.size();
      DSAVOID_THROW_UNLESS(
          raw_size <= std::numeric_limits<std::uint32_t>::max(), raw_size);
      const std::vector<std::uint8_t> packed = LzfCompress(
          reinterpret_cast<const std::uint8_t*>(raw.data()), raw.size());
      const std::uint64_t packed_size = packed.size();
      DSAVOID_THROW_UNLESS(
          packed_size <= std::numeric_limits<std::uint32_t>::max(),
          packed_size);
      AppendBytes(static_cast<std::uint32_t>(packed_size), &out);
      AppendBytes(static_cast<std::uint32_t>(raw_size), &out);
      out.append(reinterpret_cast<const char*>(packed.data()), packed.size());
      return out;
    }
  }
  return out;
}

void WritePcd(const PointCloud& cloud, const std::string& path,
              const PcdWriteOptions& options) {
  WriteFileAtomically(path, FormatPcd(cloud, options));
}

}  // namespace dsavoid
