#include "dsavoid/io/pcd_reader.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <unordered_set>
#include <utility>
#include <vector>

#include "dsavoid/io/lzf.h"
#include "io/cloud_parse_util.h"

namespace dsavoid {
namespace {

using cloud_io::CheckedAdd;
using cloud_io::CheckedMul;
using cloud_io::LineCursor;
using cloud_io::ParseReal;
using cloud_io::ParseUnsigned;
using cloud_io::Quote;
using cloud_io::ScalarType;

constexpr std::size_t kMaxFields = 65536;
constexpr std::uint64_t kMaxCount = std::uint64_t{1} << 24;
constexpr std::uint64_t kMaxPointSize = std::uint64_t{1} << 24;
constexpr double kQuaternionNormTolerance = 1e-3;

// PCD binary data is little-endian; the loaders below read it in place.
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "the PCD reader assumes a little-endian host");

enum class DataKind { kAscii, kBinary, kBinaryCompressed };

using Loader = double (*)(const std::uint8_t*);

template <typename T>
double Load(const std::uint8_t* p) {
  T value;
  std::memcpy(&value, p, sizeof value);
  return static_cast<double>(value);
}

Loader LoaderFor(ScalarType type) {
  switch (type) {
    case ScalarType::kInt8:
      return &Load<std::int8_t>;
    case ScalarType::kUint8:
      return &Load<std::uint8_t>;
    case ScalarType::kInt16:
      return &Load<std::int16_t>;
    case ScalarType::kUint16:
      return &Load<std::uint16_t>;
    case ScalarType::kInt32:
      return &Load<std::int32_t>;
    case ScalarType::kUint32:
      return &Load<std::uint32_t>;
    case ScalarType::kInt64:
      return &Load<std::int64_t>;
    case ScalarType::kUint64:
      return &Load<std::uint64_t>;
    case ScalarType::kFloat32:
      return &Load<float>;
    case ScalarType::kFloat64:
      return &Load<double>;
  }
  return &Load<float>;
}

struct Field {
  std::string name;
  char type_letter = 'F';
  int size = 4;
  ScalarType type = ScalarType::kFloat32;
  std::uint64_t count = 1;
  std::uint64_t offset = 0;  // Bytes before this field within one point.
};

// One header line: its number and the tokens after the keyword.
struct KeywordLine {
  std::int64_t line = 0;
  std::vector<std::string_view> values;
  bool present() const { return line > 0; }
};

constexpr std::array<const char*, 10> kKeywords = {
    "VERSION", "FIELDS", "SIZE",      "TYPE",   "COUNT",
    "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};

enum Key {
  kVersion,
  kFields,
  kSize,
  kType,
  kCount,
  kWidth,
  kHeight,
  kViewpoint,
  kPoints,
  kData
};

bool TypeFor(char letter, int size, ScalarType* type) {
  switch (letter) {
    case 'F':
      if (size == 4)
        *type = ScalarType::kFloat32;
      else if (size == 8)
        *type = ScalarType::kFloat64;
      else
        return false;
      return true;
    case 'I':
    case 'U': {
      const bool u = letter == 'U';
      switch (size) {
        case 1:
          *type = u ? ScalarType::kUint8 : ScalarType::kInt8;
          return true;
        case 2:
          *type = u ? ScalarType::kUint16 : ScalarType::kInt16;
          return true;
        case 4:
          *type = u ? ScalarType::kUint32 : ScalarType::kInt32;
          return true;
        case 8:
          *type = u ? ScalarType::kUint64 : ScalarType::kInt64;
          return true;
        default:
          return false;
      }
    }
    default:
      return false;
  }
}

class PcdParser {
 public:
  PcdParser(std::string_view bytes, const std::string& name,
            const CloudReadOptions& options)
      : bytes_(bytes), name_(name), options_(options) {}

  PointCloud Parse() {
    ReadHeaderLines();
    ValidateHeader();
    switch (data_kind_) {
      case DataKind::kAscii:
        ParseAscii();
        break;
      case DataKind::kBinary:
        ParseBinary();
        break;
      case DataKind::kBinaryCompressed:
        ParseBinaryCompressed();
        break;
    }
    return std::move(cloud_);
  }

 private:
  [[noreturn]] void Fail(const std::string& where, const std::string& expected,
                         const std::string& found) const {
    throw CloudError(name_, where, expected, found);
  }

  std::string At(Key key) const {
    return "line " + std::to_string(lines_[key].line) + " (" + kKeywords[key] +
           ")";
  }

  std::string AtField(Key key, std::size_t f) const {
    return "line " + std::to_string(lines_[key].line) + " (" + kKeywords[key] +
           ", field " + Quote(fields_[f].name) + ")";
  }

  static std::string Byte(std::size_t offset, const char* what) {
    return "byte " + std::to_string(offset) + " (" + what + ")";
  }

  // Collects the header lines up to and including DATA.
  void ReadHeaderLines() {
    LineCursor cursor(bytes_, 0, 1);
    std::string_view line;
    std::vector<std::string_view> tokens;
    while (true) {
      if (!cursor.Next(&line)) {
        if (bytes_.empty()) {
          Fail(kWholeFile, "a PCD header", "an empty file");
        }
        Fail("line " + std::to_string(cursor.line() + 1),
             "a PCD header ending with a DATA line", "the end of the file");
      }
      cloud_io::Tokenize(line, &tokens);
      if (tokens.empty() || tokens[0][0] == '#') continue;
      int key = -1;
      for (std::size_t k = 0; k < kKeywords.size(); ++k) {
        if (tokens[0] == kKeywords[k]) key = static_cast<int>(k);
      }
      const std::string where = "line " + std::to_string(cursor.line());
      if (key < 0) {
        Fail(where,
             "a PCD header keyword (VERSION, FIELDS, SIZE, TYPE, COUNT, "
             "WIDTH, HEIGHT, VIEWPOINT, POINTS or DATA)",
             Quote(tokens[0]));
      }
      KeywordLine& entry = lines_[key];
      if (entry.present()) {
        Fail(where + " (" + kKeywords[key] + ")",
             std::string("one ") + kKeywords[key] + " line",
             "a second one (the first is on line " +
                 std::to_string(entry.line) + ")");
      }
      entry.line = cursor.line();
      entry.values.assign(tokens.begin() + 1, tokens.end());
      if (key == kData) break;
    }
    data_offset_ = cursor.pos();
    data_line_ = cursor.line();
  }

  // The values of `key`, whose line must be present.
  const std::vector<std::string_view>& Require(Key key) const {
    if (!lines_[key].present()) {
      Fail(At(kData), std::string("a ") + kKeywords[key] + " line before DATA",
           "none");
    }
    return lines_[key].values;
  }

  std::string_view Single(Key key, const char* expected) const {
    const auto& values = Require(key);
    if (values.size() != 1) {
      Fail(At(key), expected,
           values.empty() ? std::string("nothing")
                          : std::to_string(values.size()) + " values");
    }
    return values[0];
  }

  std::uint64_t Unsigned(Key key) const {
    const std::string_view value = Single(key, "one non-negative integer");
    std::uint64_t parsed;
    if (!ParseUnsigned(value, &parsed)) {
      Fail(At(key), "a non-negative integer", Quote(value));
    }
    return parsed;
  }

  void ValidateHeader() {
    // DATA first: it is the line the header stopped at.
    const std::string_view data =
        Single(kData, "one of ascii, binary or binary_compressed");
    if (data == "ascii") {
      data_kind_ = DataKind::kAscii;
    } else if (data == "binary") {
      data_kind_ = DataKind::kBinary;
    } else if (data == "binary_compressed") {
      data_kind_ = DataKind::kBinaryCompressed;
    } else {
      Fail(At(kData), "ascii, binary or binary_compressed", Quote(data));
    }

    if (lines_[kVersion].present()) {
      const std::string_view v = Single(kVersion, "one version number");
      if (v != "0.7" && v != ".7" && v != "0.6" && v != ".6") {
        Fail(At(kVersion), "0.6 or 0.7", Quote(v));
      }
    }

    ValidateFields();

    const std::uint64_t width = Unsigned(kWidth);
    const std::uint64_t height = Unsigned(kHeight);
    const std::uint64_t points = Unsigned(kPoints);
    std::uint64_t grid;
    if (!CheckedMul(width, height, &grid)) {
      Fail(At(kHeight), "WIDTH x HEIGHT within 64 bits",
           std::to_string(width) + " x " + std::to_string(height));
    }
    if (grid != points) {
      Fail(At(kPoints),
           "WIDTH x HEIGHT = " + std::to_string(width) + " x " +
               std::to_string(height) + " = " + std::to_string(grid),
           std::to_string(points));
    }
    const auto max_points = static_cast<std::uint64_t>(options_.max_points);
    if (points > max_points) {
      Fail(At(kPoints), "at most " + std::to_string(max_points) + " points",
           std::to_string(points));
    }
    points_ = points;
    cloud_.width = static_cast<std::int64_t>(width);
    cloud_.height = static_cast<std::int64_t>(height);
    cloud_.organized = height > 1;
    cloud_.stats.points_declared = static_cast<std::int64_t>(points);

    if (lines_[kViewpoint].present()) ValidateViewpoint();
  }

  void ValidateFields() {
    const auto& names = Require(kFields);
    if (names.empty()) Fail(At(kFields), "at least one field name", "none");
    if (names.size() > kMaxFields) {
      Fail(At(kFields), "at most " + std::to_string(kMaxFields) + " fields",
           std::to_string(names.size()));
    }
    const auto& sizes = Require(kSize);
    const auto& types = Require(kType);
    const bool has_count = lines_[kCount].present();
    const auto& counts = lines_[kCount].values;
    const auto check_length = [&](Key key, std::size_t n) {
      if (n != names.size()) {
        Fail(At(key),
             std::to_string(names.size()) + " values (one per field in FIELDS)",
             std::to_string(n));
      }
    };
    check_length(kSize, sizes.size());
    check_length(kType, types.size());
    if (has_count) check_length(kCount, counts.size());

    fields_.resize(names.size());
    std::uint64_t offset = 0;
    // A set, not a pairwise check: FIELDS may list 65536 names.
    std::unordered_set<std::string_view> seen;
    for (std::size_t f = 0; f < names.size(); ++f) {
      Field& field = fields_[f];
      field.name = std::string(names[f]);
      if (names[f] != "_" && !seen.insert(names[f]).second) {
        Fail(AtField(kFields, f), "distinct field names",
             Quote(field.name) + " twice");
      }
      std::uint64_t size;
      if (!ParseUnsigned(sizes[f], &size)) {
        Fail(AtField(kSize, f), "a positive integer", Quote(sizes[f]));
      }
      if (types[f].size() != 1 ||
          (types[f][0] != 'F' && types[f][0] != 'I' && types[f][0] != 'U')) {
        Fail(AtField(kType, f), "F, I or U", Quote(types[f]));
      }
      field.type_letter = types[f][0];
      if (size > 8 ||
          !TypeFor(field.type_letter, static_cast<int>(size), &field.type)) {
        Fail(AtField(kSize, f),
             field.type_letter == 'F'
                 ? std::string("4 or 8 for TYPE F")
                 : std::string("1, 2, 4 or 8 for TYPE ") + field.type_letter,
             Quote(sizes[f]));
      }
      field.size = static_cast<int>(size);
      if (has_count) {
        std::uint64_t count;
        if (!ParseUnsigned(counts[f], &count) || count == 0) {
          Fail(AtField(kCount, f), "a positive integer", Quote(counts[f]));
        }
        if (count > kMaxCount) {
          Fail(AtField(kCount, f), "at most " + std::to_string(kMaxCount),
               std::to_string(count));
        }
        field.count = count;
      }
      field.offset = offset;
      offset += field.count * static_cast<std::uint64_t>(field.size);
      if (offset > kMaxPointSize) {
        Fail(AtField(has_count ? kCount : kSize, f),
             "a point size of at most " + std::to_string(kMaxPointSize) +
                 " bytes",
             "more");
      }
    }
    point_size_ = offset;

    const char* const kAxes[3] = {"x", "y", "z"};
    for (int axis = 0; axis < 3; ++axis) {
      int found = -1;
      for (std::size_t f = 0; f < fields_.size(); ++f) {
        if (fields_[f].name == kAxes[axis]) found = static_cast<int>(f);
      }
      if (found < 0) {
        Fail(At(kFields), std::string("a field named ") + kAxes[axis],
             "none (fields: " + JoinedFieldNames() + ")");
      }
      if (fields_[found].count != 1) {
        Fail(AtField(kCount, found), "COUNT 1",
             std::to_string(fields_[found].count));
      }
      xyz_[axis] = found;
    }
    for (std::size_t f = 0; f < fields_.size() && rgb_ < 0; ++f) {
      if ((fields_[f].name == "rgb" || fields_[f].name == "rgba") &&
          fields_[f].size == 4 && fields_[f].count == 1) {
        rgb_ = static_cast<int>(f);
      }
    }
  }

  std::string JoinedFieldNames() const {
    std::string joined;
    for (std::size_t f = 0; f < fields_.size() && f < 8; ++f) {
      if (f > 0) joined += " ";
      joined += Quote(fields_[f].name);
    }
    if (fields_.size() > 8) joined += " ...";
    return joined;
  }

  void ValidateViewpoint() {
    const auto& values = lines_[kViewpoint].values;
    if (values.size() != 7) {
      Fail(At(kViewpoint), "7 values (tx ty tz qw qx qy qz)",
           std::to_string(values.size()));
    }
    double v[7];
    for (int i = 0; i < 7; ++i) {
      if (!ParseReal(values[i], &v[i]) || !std::isfinite(v[i])) {
        Fail(At(kViewpoint), "7 finite numbers (tx ty tz qw qx qy qz)",
             Quote(values[i]));
      }
    }
    Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
    const double norm = q.norm();
    if (!(std::abs(norm - 1.0) <= kQuaternionNormTolerance)) {
      Fail(At(kViewpoint), "a unit quaternion qw qx qy qz",
           "norm " + std::to_string(norm));
    }
    q.normalize();
    cloud_.viewpoint_origin = Eigen::Vector3d(v[0], v[1], v[2]);
    cloud_.viewpoint_orientation = q;
  }

  // Sizes the outputs for the declared point count (already checked against
  // the data present).
  void Allocate(std::uint64_t count) {
    const auto n = static_cast<Eigen::Index>(count);
    cloud_.points.resize(3, n);
    if (cloud_.organized) cloud_.pixels.resize(2, n);
    if (rgb_ >= 0) cloud_.rgb.resize(3, n);
  }

  // Stores point `index` of the file if it is finite.
  void Add(std::uint64_t index, double x, double y, double z,
           std::uint32_t rgb) {
    if (!(std::isfinite(x) && std::isfinite(y) && std::isfinite(z))) {
      ++cloud_.stats.points_dropped_nonfinite;
      return;
    }
    const Eigen::Index k = kept_++;
    cloud_.points.col(k) << x, y, z;
    if (cloud_.organized) {
      const auto width = static_cast<std::uint64_t>(cloud_.width);
      cloud_.pixels(0, k) = static_cast<int>(index / width);
      cloud_.pixels(1, k) = static_cast<int>(index % width);
    }
    if (rgb_ >= 0) {
      cloud_.rgb(0, k) = static_cast<std::uint8_t>((rgb >> 16) & 0xff);
      cloud_.rgb(1, k) = static_cast<std::uint8_t>((rgb >> 8) & 0xff);
      cloud_.rgb(2, k) = static_cast<std::uint8_t>(rgb & 0xff);
    }
  }

  void Finish() {
    if (kept_ != cloud_.points.cols()) {
      cloud_.points.conservativeResize(3, kept_);
      if (cloud_.organized) cloud_.pixels.conservativeResize(2, kept_);
      if (rgb_ >= 0) cloud_.rgb.conservativeResize(3, kept_);
    }
    cloud_.stats.points_valid = kept_;
  }

  std::size_t Available() const { return bytes_.size() - data_offset_; }

  void ParseAscii() {
    const std::size_t values_per_point = [&] {
      std::uint64_t n = 0;
      for (const Field& f : fields_) n += f.count;
      return static_cast<std::size_t>(n);
    }();
    // Every value takes at least one character and one separator, so the
    // data must hold at least 2 x values - 1 bytes per point.
    std::uint64_t minimum;
    if (points_ > 0 && (!CheckedMul(points_, 2 * values_per_point, &minimum) ||
                        minimum - 1 > Available())) {
      Fail(Byte(data_offset_, "DATA ascii"),
           "at least " + std::to_string(points_) + " lines of " +
               std::to_string(values_per_point) + " values",
           std::to_string(Available()) + " bytes of data");
    }
    Allocate(points_);
    LineCursor cursor(bytes_, data_offset_, data_line_ + 1);
    std::string_view line;
    std::vector<std::string_view> tokens;
    tokens.reserve(values_per_point);
    for (std::uint64_t i = 0; i < points_; ++i) {
      do {
        if (!cursor.Next(&line)) {
          Fail("line " + std::to_string(cursor.line() + 1),
               std::to_string(points_) + " points",
               std::to_string(i) + " (end of file)");
        }
        cloud_io::Tokenize(line, &tokens);
      } while (tokens.empty());
      if (tokens.size() != values_per_point) {
        Fail("line " + std::to_string(cursor.line()),
             std::to_string(values_per_point) + " values (" +
                 JoinedFieldNames() + ")",
             std::to_string(tokens.size()));
      }
      double xyz[3] = {0, 0, 0};
      std::uint32_t rgb = 0;
      std::size_t t = 0;
      for (std::size_t f = 0; f < fields_.size(); ++f) {
        const Field& field = fields_[f];
        for (std::uint64_t c = 0; c < field.count; ++c, ++t) {
          double value;
          if (static_cast<int>(f) == rgb_) {
            rgb = AsciiColour(field, tokens[t], cursor.line());
            continue;
          }
          if (!cloud_io::ParseScalarToken(field.type, tokens[t], &value)) {
            Fail(AsciiWhere(cursor.line(), field, c),
                 std::string("a number of TYPE ") + field.type_letter +
                     " SIZE " + std::to_string(field.size),
                 Quote(tokens[t]));
          }
          // A TYPE F SIZE 4 value is a float, whatever digits the text has:
          // the same cloud then reads the same in every encoding.
          if (field.type == ScalarType::kFloat32) {
            value = static_cast<float>(value);
          }
          for (int axis = 0; axis < 3; ++axis) {
            if (static_cast<int>(f) == xyz_[axis]) xyz[axis] = value;
          }
        }
      }
      Add(i, xyz[0], xyz[1], xyz[2], rgb);
    }
    while (cursor.Next(&line)) {
      cloud_io::Tokenize(line, &tokens);
      if (!tokens.empty()) {
        Fail("line " + std::to_string(cursor.line()),
             "the end of the data after " + std::to_string(points_) +
                 " points (POINTS)",
             Quote(line));
      }
    }
    Finish();
  }

  std::string AsciiWhere(std::int64_t line, const Field& field,
                         std::uint64_t element) const {
    std::string where =
        "line " + std::to_string(line) + " (field " + Quote(field.name);
    if (field.count > 1) where += "[" + std::to_string(element) + "]";
    return where + ")";
  }

  // Packed colour in ascii: an unsigned integer (modern PCL) or, for TYPE F,
  // a float whose bits are the colour (older PCL).
  std::uint32_t AsciiColour(const Field& field, std::string_view token,
                            std::int64_t line) const {
    std::uint64_t bits;
    // Digits only: the integer form, for every TYPE. A float colour written
    // by older PCL always has a '.' or an exponent, except 0, which means
    // black either way.
    if (ParseUnsigned(token, &bits) && bits <= 0xffffffffu) {
      return static_cast<std::uint32_t>(bits);
    }
    double value;
    if (field.type_letter == 'F' && ParseReal(token, &value)) {
      const auto f = static_cast<float>(value);
      std::uint32_t out;
      std::memcpy(&out, &f, sizeof out);
      return out;
    }
    if (field.type_letter == 'I') {
      std::int64_t v;
      if (cloud_io::ParseSigned(token, &v) && v >= INT32_MIN &&
          v <= INT32_MAX) {
        return static_cast<std::uint32_t>(static_cast<std::int32_t>(v));
      }
    }
    Fail(
        AsciiWhere(line, field, 0),
        std::string("a packed colour of TYPE ") + field.type_letter + " SIZE 4",
        Quote(token));
  }

  // Decodes points from `data`: row-major (point after point) or field-major
  // (one block per field).
  void DecodePoints(const std::uint8_t* data, bool field_major) {
    Loader load[3];
    const std::uint8_t* first[3];
    std::uint64_t stride[3];
    for (int axis = 0; axis < 3; ++axis) {
      const Field& f = fields_[xyz_[axis]];
      load[axis] = LoaderFor(f.type);
      stride[axis] =
          field_major ? static_cast<std::uint64_t>(f.size) : point_size_;
      first[axis] = data + (field_major ? points_ * f.offset : f.offset);
    }
    const auto point = [&](std::uint64_t i, int axis) {
      return load[axis](first[axis] + i * stride[axis]);
    };
    // Pass 1 counts the finite points so that pass 2 fills buffers of the
    // exact size (no shrinking copy of a large cloud).
    std::uint64_t finite = 0;
    for (std::uint64_t i = 0; i < points_; ++i) {
      finite += std::isfinite(point(i, 0)) && std::isfinite(point(i, 1)) &&
                std::isfinite(point(i, 2));
    }
    Allocate(finite);
    const std::uint8_t* rgb_first = nullptr;
    std::uint64_t rgb_stride = 0;
    if (rgb_ >= 0) {
      rgb_stride = field_major ? 4 : point_size_;
      rgb_first = data + (field_major ? points_ * fields_[rgb_].offset
                                      : fields_[rgb_].offset);
    }
    for (std::uint64_t i = 0; i < points_; ++i) {
      std::uint32_t rgb = 0;
      if (rgb_first != nullptr) {
        std::memcpy(&rgb, rgb_first + i * rgb_stride, sizeof rgb);
      }
      Add(i, point(i, 0), point(i, 1), point(i, 2), rgb);
    }
    Finish();
  }

  void ParseBinary() {
    const std::uint64_t need = points_ * point_size_;  // < 2^31 x 2^24.
    if (need > Available()) {
      Fail(Byte(data_offset_, "DATA binary"),
           std::to_string(need) + " bytes (" + std::to_string(points_) +
               " points x " + std::to_string(point_size_) + " bytes)",
           std::to_string(Available()) + " (file truncated)");
    }
    // Padding after the data is fine; more data means POINTS is too small.
    const std::string_view rest = bytes_.substr(data_offset_ + need);
    const std::size_t extra = cloud_io::FirstNonPadding(rest);
    if (extra < rest.size()) {
      Fail(Byte(data_offset_ + need + extra, "DATA binary"),
           "the end of the data after " + std::to_string(points_) +
               " points (POINTS) or padding",
           std::to_string(rest.size() - extra) +
               " more bytes of data (POINTS smaller than the data)");
    }
    DecodePoints(
        reinterpret_cast<const std::uint8_t*>(bytes_.data()) + data_offset_,
        false);
  }

  void ParseBinaryCompressed() {
    const auto* base =
        reinterpret_cast<const std::uint8_t*>(bytes_.data()) + data_offset_;
    if (Available() < 8) {
      Fail(Byte(data_offset_, "DATA binary_compressed"),
           "8 bytes of sizes (compressed, uncompressed)",
           std::to_string(Available()) + " bytes");
    }
    const std::uint64_t compressed = cloud_io::LoadBits(base, 4, false);
    const std::uint64_t uncompressed = cloud_io::LoadBits(base + 4, 4, false);
    const std::uint64_t need = points_ * point_size_;
    if (uncompressed != need) {
      Fail(Byte(data_offset_ + 4, "uncompressed size"),
           std::to_string(need) + " bytes (" + std::to_string(points_) +
               " points x " + std::to_string(point_size_) + " bytes)",
           std::to_string(uncompressed));
    }
    const std::size_t available = Available() - 8;
    if (compressed > available) {
      Fail(Byte(data_offset_, "compressed size"),
           "at most the " + std::to_string(available) +
               " bytes left in the file",
           std::to_string(compressed) + " (file truncated)");
    }
    std::uint64_t reachable;
    if (CheckedMul(compressed, kLzfMaxExpansion, &reachable) &&
        uncompressed > reachable) {
      Fail(Byte(data_offset_ + 4, "uncompressed size"),
           "at most " + std::to_string(reachable) + " bytes (" +
               std::to_string(kLzfMaxExpansion) + " x " +
               std::to_string(compressed) + " bytes of LZF data)",
           std::to_string(uncompressed));
    }
    // Not zero-filled: a successful LzfDecompress writes every byte.
    const auto size = static_cast<std::size_t>(uncompressed);
    const std::unique_ptr<std::uint8_t[]> buffer(new std::uint8_t[size]);
    const LzfResult result = LzfDecompress(
        base + 8, static_cast<std::size_t>(compressed), buffer.get(), size);
    if (!result.ok()) {
      std::string expected, found;
      result.Describe(size, &expected, &found);
      Fail(Byte(data_offset_ + 8 + result.input_offset, "LZF data"), expected,
           found);
    }
    DecodePoints(buffer.get(), true);
  }

  std::string_view bytes_;
  const std::string& name_;
  CloudReadOptions options_;

  std::array<KeywordLine, kKeywords.size()> lines_;
  std::size_t data_offset_ = 0;
  std::int64_t data_line_ = 0;
  DataKind data_kind_ = DataKind::kAscii;
  std::vector<Field> fields_;
  std::uint64_t point_size_ = 0;
  std::uint64_t points_ = 0;
  int xyz_[3] = {-1, -1, -1};
  int rgb_ = -1;

  PointCloud cloud_;
  Eigen::Index kept_ = 0;
};

}  // namespace

PointCloud ParsePcd(std::string_view bytes, const std::string& name,
                    const CloudReadOptions& options) {
  cloud_io::CheckReadOptions(options, "ParsePcd");
  return PcdParser(bytes, name, options).Parse();
}

PointCloud ReadPcd(const std::string& path, const CloudReadOptions& options) {
  cloud_io::CheckReadOptions(options, "ReadPcd");
  const std::string bytes = cloud_io::ReadFileBytes(path);
  return ParsePcd(bytes, path, options);
}

}  // namespace dsavoid
