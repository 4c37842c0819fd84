#pragma once
// Private helpers of the point cloud and mesh readers (pcd_reader.cc,
// ply_reader.cc, mesh_reader.cc): whole-file reading, strict number parsing,
// tokenizing, binary scalar decoding. Everything here reports failure by
// return value; the readers turn it into a CloudError that names the place.

#include <sys/stat.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "dsavoid/io/point_cloud.h"

namespace dsavoid {
namespace cloud_io {

/// Throws std::invalid_argument `<caller>: options: <why>` unless
/// options.IsValid.
inline void CheckReadOptions(const CloudReadOptions& options,
                             const char* caller) {
  std::string why;
  if (!options.IsValid(&why)) {
    throw std::invalid_argument(std::string(caller) + ": options: " + why);
  }
}

/// Reads the whole regular file at `path`. Refuses anything that is not a
/// regular file (a directory, a FIFO or a device could block or never end).
/// @throws CloudError `<path>: (file): expected ..., found ...`.
inline std::string ReadFileBytes(const std::string& path) {
  struct stat info;
  if (::stat(path.c_str(), &info) != 0) {
    throw CloudError(path, kWholeFile, "an existing regular file",
                     std::strerror(errno));
  }
  if (S_ISDIR(info.st_mode)) {
    throw CloudError(path, kWholeFile, "a regular file", "a directory");
  }
  if (!S_ISREG(info.st_mode)) {
    throw CloudError(path, kWholeFile, "a regular file",
                     "a device, pipe or socket");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw CloudError(path, kWholeFile, "a readable file", std::strerror(errno));
  }
  std::string bytes;
  bytes.resize(static_cast<std::size_t>(info.st_size));
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  // A file that shrank since stat(): keep what is there; the parser then
  // reports it as truncated.
  bytes.resize(static_cast<std::size_t>(in.gcount()));
  if (in.bad()) {
    throw CloudError(path, kWholeFile, "a readable file", "a read error");
  }
  return bytes;
}

/// `text` quoted for an error message: printable ASCII as is, other bytes as
/// \xNN, cut after 40 characters.
inline std::string Quote(std::string_view text) {
  constexpr std::size_t kMax = 40;
  std::string out = "'";
  for (std::size_t i = 0; i < text.size() && i < kMax; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      static const char kHex[] = "0123456789abcdef";
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  if (text.size() > kMax) out += "...";
  out += "'";
  return out;
}

/// What an unsupported `path` with extension `ext` is, for an error
/// message: `a directory`, `no extension` or the quoted extension.
inline std::string DescribeExtension(const std::string& path,
                                     const std::string& ext) {
  struct stat info;
  if (::stat(path.c_str(), &info) == 0 && S_ISDIR(info.st_mode)) {
    return "a directory";
  }
  return ext.empty() ? std::string("no extension") : Quote(ext);
}

inline bool IsSpace(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

/// Offset of the first byte of `bytes` that is not padding (NUL or ASCII
/// whitespace, as writers pad binary data), or `bytes.size()` if all are.
inline std::size_t FirstNonPadding(std::string_view bytes) {
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    const char c = bytes[i];
    if (c != '\0' && c != '\n' && !IsSpace(c)) return i;
  }
  return bytes.size();
}

/// Splits `line` (no '\n' inside) at runs of blanks.
inline void Tokenize(std::string_view line,
                     std::vector<std::string_view>* tokens) {
  tokens->clear();
  std::size_t i = 0;
  const std::size_t n = line.size();
  while (i < n) {
    while (i < n && IsSpace(line[i])) ++i;
    const std::size_t start = i;
    while (i < n && !IsSpace(line[i])) ++i;
    if (i > start) tokens->push_back(line.substr(start, i - start));
  }
}

/// Iterates over the lines of a buffer from `pos`, counting them from
/// `line_number` (1-based, the number of the next line).
class LineCursor {
 public:
  LineCursor(std::string_view bytes, std::size_t pos, std::int64_t line_number)
      : bytes_(bytes), pos_(pos), next_line_(line_number) {}

  /// The next line without its '\n' (and '\r'); false at end of buffer.
  bool Next(std::string_view* line) {
    if (pos_ >= bytes_.size()) return false;
    const std::size_t end = bytes_.find('\n', pos_);
    const std::size_t stop =
        end == std::string_view::npos ? bytes_.size() : end;
    *line = bytes_.substr(pos_, stop - pos_);
    if (!line->empty() && line->back() == '\r') line->remove_suffix(1);
    pos_ = end == std::string_view::npos ? bytes_.size() : end + 1;
    line_ = next_line_++;
    return true;
  }
  /// Number of the line last returned by Next.
  std::int64_t line() const { return line_; }
  /// Offset of the byte after the last line returned (its '\n' included).
  std::size_t pos() const { return pos_; }

 private:
  std::string_view bytes_;
  std::size_t pos_;
  std::int64_t next_line_;
  std::int64_t line_ = 0;
};

/// A plain non-negative decimal integer (digits only, no sign, no
/// exponent) that fits in 64 bits.
inline bool ParseUnsigned(std::string_view token, std::uint64_t* value) {
  if (token.empty() || token.size() > 20) return false;
  const char* end = token.data() + token.size();
  if (token[0] < '0' || token[0] > '9') return false;
  const auto [ptr, ec] = std::from_chars(token.data(), end, *value);
  return ec == std::errc() && ptr == end;
}

/// A plain decimal integer with an optional '-' or '+' sign.
inline bool ParseSigned(std::string_view token, std::int64_t* value) {
  if (!token.empty() && token[0] == '+') token.remove_prefix(1);
  if (token.empty() || token.size() > 20) return false;
  if (token[0] == '+' || token[0] == '-') {
    if (token.size() < 2 || token[1] < '0' || token[1] > '9') return false;
  }
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, *value);
  return ec == std::errc() && ptr == end;
}

/// A decimal or scientific real, or nan / inf / infinity (any case, with
/// an optional sign). Numbers beyond the double range are rejected; values
/// below it read as 0 or a denormal.
inline bool ParseReal(std::string_view token, double* value) {
  if (!token.empty() && token[0] == '+') token.remove_prefix(1);
  if (token.empty() || token[0] == '+') return false;
  const char* end = token.data() + token.size();
  const auto [ptr, ec] =
      std::from_chars(token.data(), end, *value, std::chars_format::general);
  if (ptr != end) return false;
  if (ec == std::errc()) return true;
  // from_chars reports underflow as out of range too: a negative exponent
  // means the value is below the smallest double, so it reads as zero.
  if (ec == std::errc::result_out_of_range) {
    const std::size_t e = token.find_first_of("eE");
    if (e != std::string_view::npos && e + 1 < token.size() &&
        token[e + 1] == '-') {
      *value = token[0] == '-' ? -0.0 : 0.0;
      return true;
    }
  }
  return false;
}

/// Scalar types of PCD (TYPE x SIZE) and PLY (property types).
enum class ScalarType {
  kInt8,
  kUint8,
  kInt16,
  kUint16,
  kInt32,
  kUint32,
  kInt64,
  kUint64,
  kFloat32,
  kFloat64,
};

inline int ScalarSize(ScalarType type) {
  switch (type) {
    case ScalarType::kInt8:
    case ScalarType::kUint8:
      return 1;
    case ScalarType::kInt16:
    case ScalarType::kUint16:
      return 2;
    case ScalarType::kInt32:
    case ScalarType::kUint32:
    case ScalarType::kFloat32:
      return 4;
    case ScalarType::kInt64:
    case ScalarType::kUint64:
    case ScalarType::kFloat64:
      return 8;
  }
  return 1;
}

inline bool IsFloatType(ScalarType type) {
  return type == ScalarType::kFloat32 || type == ScalarType::kFloat64;
}

/// Reads an n-byte unsigned integer stored little- or big-endian.
inline std::uint64_t LoadBits(const unsigned char* p, int n, bool big_endian) {
  std::uint64_t bits = 0;
  if (big_endian) {
    for (int i = 0; i < n; ++i) bits = (bits << 8) | p[i];
  } else {
    for (int i = n - 1; i >= 0; --i) bits = (bits << 8) | p[i];
  }
  return bits;
}

/// The value of one stored scalar as a double (64-bit integers may round).
inline double DecodeReal(ScalarType type, const unsigned char* p,
                         bool big_endian) {
  const std::uint64_t bits = LoadBits(p, ScalarSize(type), big_endian);
  switch (type) {
    case ScalarType::kInt8:
      return static_cast<std::int8_t>(bits);
    case ScalarType::kUint8:
      return static_cast<std::uint8_t>(bits);
    case ScalarType::kInt16:
      return static_cast<std::int16_t>(bits);
    case ScalarType::kUint16:
      return static_cast<std::uint16_t>(bits);
    case ScalarType::kInt32:
      return static_cast<std::int32_t>(bits);
    case ScalarType::kUint32:
      return static_cast<std::uint32_t>(bits);
    case ScalarType::kInt64:
      return static_cast<double>(static_cast<std::int64_t>(bits));
    case ScalarType::kUint64:
      return static_cast<double>(bits);
    case ScalarType::kFloat32: {
      const auto narrow = static_cast<std::uint32_t>(bits);
      float f;
      std::memcpy(&f, &narrow, sizeof f);
      return f;
    }
    case ScalarType::kFloat64: {
      double d;
      std::memcpy(&d, &bits, sizeof d);
      return d;
    }
  }
  return 0.0;
}

/// The value of one stored integer scalar; false for float types and for
/// unsigned 64-bit values above INT64_MAX.
inline bool DecodeInteger(ScalarType type, const unsigned char* p,
                          bool big_endian, std::int64_t* value) {
  if (IsFloatType(type)) return false;
  const std::uint64_t bits = LoadBits(p, ScalarSize(type), big_endian);
  switch (type) {
    case ScalarType::kInt8:
      *value = static_cast<std::int8_t>(bits);
      return true;
    case ScalarType::kInt16:
      *value = static_cast<std::int16_t>(bits);
      return true;
    case ScalarType::kInt32:
      *value = static_cast<std::int32_t>(bits);
      return true;
    case ScalarType::kInt64:
      *value = static_cast<std::int64_t>(bits);
      return true;
    case ScalarType::kUint64:
      if (bits > static_cast<std::uint64_t>(
                     std::numeric_limits<std::int64_t>::max())) {
        return false;
      }
      *value = static_cast<std::int64_t>(bits);
      return true;
    default:  // Unsigned types up to 32 bits.
      *value = static_cast<std::int64_t>(bits);
      return true;
  }
}

/// Range of an integer type, as int64 (uint64 is capped at INT64_MAX).
inline void IntegerRange(ScalarType type, std::int64_t* lo, std::int64_t* hi) {
  const int bits = 8 * ScalarSize(type);
  const bool is_signed =
      type == ScalarType::kInt8 || type == ScalarType::kInt16 ||
      type == ScalarType::kInt32 || type == ScalarType::kInt64;
  if (bits == 64) {
    *lo = is_signed ? std::numeric_limits<std::int64_t>::min() : 0;
    *hi = std::numeric_limits<std::int64_t>::max();
  } else if (is_signed) {
    *lo = -(std::int64_t{1} << (bits - 1));
    *hi = (std::int64_t{1} << (bits - 1)) - 1;
  } else {
    *lo = 0;
    *hi = (std::int64_t{1} << bits) - 1;
  }
}

/// An ascii value of the given type: any real (nan and inf included) for
/// float types, an in-range integer for integer types.
inline bool ParseScalarToken(ScalarType type, std::string_view token,
                             double* value) {
  if (IsFloatType(type)) return ParseReal(token, value);
  std::int64_t lo, hi;
  IntegerRange(type, &lo, &hi);
  std::int64_t v;
  if (type == ScalarType::kUint64) {
    std::uint64_t u;
    if (!token.empty() && token[0] == '+') token.remove_prefix(1);
    if (!ParseUnsigned(token, &u)) return false;
    *value = static_cast<double>(u);
    return true;
  }
  if (!ParseSigned(token, &v) || v < lo || v > hi) return false;
  *value = static_cast<double>(v);
  return true;
}

/// a * b, false on 64-bit overflow.
inline bool CheckedMul(std::uint64_t a, std::uint64_t b, std::uint64_t* r) {
  return !__builtin_mul_overflow(a, b, r);
}

/// a + b, false on 64-bit overflow.
inline bool CheckedAdd(std::uint64_t a, std::uint64_t b, std::uint64_t* r) {
  return !__builtin_add_overflow(a, b, r);
}

/// The lower-case extension of `path` including the dot ("" if none).
inline std::string LowerExtension(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  const std::size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) {
    return "";
  }
  std::string ext = path.substr(dot);
  for (char& c : ext) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return ext;
}

}  // namespace cloud_io
}  // namespace dsavoid
