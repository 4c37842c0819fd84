#include "dsavoid/io/ply_reader.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "io/cloud_parse_util.h"

namespace dsavoid {
namespace {

using cloud_io::CheckedAdd;
using cloud_io::CheckedMul;
using cloud_io::LineCursor;
using cloud_io::ParseUnsigned;
using cloud_io::Quote;
using cloud_io::ScalarType;

constexpr std::int64_t kMaxIndexCount = std::numeric_limits<int>::max();

enum class Format { kAscii, kLittleEndian, kBigEndian };

bool ParseType(std::string_view name, ScalarType* type) {
  struct Entry {
    const char* name;
    ScalarType type;
  };
  static const Entry kTypes[] = {
      {"char", ScalarType::kInt8},      {"int8", ScalarType::kInt8},
      {"uchar", ScalarType::kUint8},    {"uint8", ScalarType::kUint8},
      {"short", ScalarType::kInt16},    {"int16", ScalarType::kInt16},
      {"ushort", ScalarType::kUint16},  {"uint16", ScalarType::kUint16},
      {"int", ScalarType::kInt32},      {"int32", ScalarType::kInt32},
      {"uint", ScalarType::kUint32},    {"uint32", ScalarType::kUint32},
      {"float", ScalarType::kFloat32},  {"float32", ScalarType::kFloat32},
      {"double", ScalarType::kFloat64}, {"float64", ScalarType::kFloat64},
  };
  for (const Entry& e : kTypes) {
    if (name == e.name) {
      *type = e.type;
      return true;
    }
  }
  return false;
}

struct Property {
  std::string name;
  bool is_list = false;
  ScalarType type = ScalarType::kFloat32;      // Item type for lists.
  ScalarType count_type = ScalarType::kUint8;  // Lists only.
  std::int64_t line = 0;
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> properties;
  std::int64_t line = 0;

  // Index of the property named `property`, or -1. A map, not a scan: a
  // header may declare any number of properties.
  int Find(const std::string& property) const {
    const auto it = index.find(property);
    return it == index.end() ? -1 : it->second;
  }
  void Add(Property property) {
    index.emplace(property.name, static_cast<int>(properties.size()));
    properties.push_back(std::move(property));
  }

  std::unordered_map<std::string, int> index;
};

// Where a value sits, formatted only when a message needs it.
struct Location {
  const Element* element;
  std::uint64_t instance;
  const Property* property;
};

class PlyParser {
 public:
  PlyParser(std::string_view bytes, const std::string& name,
            const CloudReadOptions& options)
      : bytes_(bytes), name_(name), options_(options) {}

  PlyData Parse() {
    ReadHeader();
    ValidateElements();
    CheckSizes();
    pos_ = data_offset_;
    if (format_ == Format::kAscii) {
      ascii_ = LineCursor(bytes_, data_offset_, data_line_ + 1);
    }
    for (const Element& element : elements_) ReadElement(element);
    if (format_ == Format::kAscii) {
      std::string_view token;
      if (NextToken(&token)) {
        Fail("line " + std::to_string(ascii_.line()),
             "the end of the file after the last element", Quote(token));
      }
    } else {
      // Padding after the data is fine; more data means a count is too
      // small.
      const std::string_view rest = bytes_.substr(pos_);
      const std::size_t extra = cloud_io::FirstNonPadding(rest);
      if (extra < rest.size()) {
        Fail("byte " + std::to_string(pos_ + extra) + " (data)",
             "the end of the file after the last element or padding",
             std::to_string(rest.size() - extra) +
                 " more bytes of data (element counts smaller than the "
                 "data)");
      }
    }
    return std::move(data_);
  }

 private:
  [[noreturn]] void Fail(const std::string& where, const std::string& expected,
                         const std::string& found) const {
    throw CloudError(name_, where, expected, found);
  }

  static std::string Line(std::int64_t line) {
    return "line " + std::to_string(line);
  }

  std::string Describe(const Location& at) const {
    std::string where;
    if (format_ == Format::kAscii) {
      where = Line(ascii_.line());
    } else {
      where = "byte " + std::to_string(property_start_);
    }
    return where + " (element " + Quote(at.element->name) + " " +
           std::to_string(at.instance) + ", property " +
           Quote(at.property->name) + ")";
  }

  void ReadHeader() {
    if (bytes_.empty()) Fail(kWholeFile, "a PLY header", "an empty file");
    LineCursor cursor(bytes_, 0, 1);
    std::string_view line;
    std::vector<std::string_view> tokens;
    cursor.Next(&line);
    if (line != "ply") Fail(Line(1), "'ply' (the PLY magic line)", Quote(line));
    bool have_format = false;
    while (true) {
      if (!cursor.Next(&line)) {
        Fail(Line(cursor.line() + 1), "a PLY header ending with end_header",
             "the end of the file");
      }
      const std::string where = Line(cursor.line());
      cloud_io::Tokenize(line, &tokens);
      if (tokens.empty()) continue;
      const std::string_view key = tokens[0];
      if (key == "comment" || key == "obj_info") continue;
      if (key == "end_header") {
        if (tokens.size() != 1) {
          Fail(where, "end_header alone on its line", Quote(line));
        }
        break;
      }
      if (key == "format") {
        if (have_format) Fail(where, "one format line", "a second one");
        have_format = true;
        if (tokens.size() != 3 || tokens[2] != "1.0") {
          Fail(where,
               "format <ascii|binary_little_endian|binary_big_endian> 1.0",
               Quote(line));
        }
        if (tokens[1] == "ascii") {
          format_ = Format::kAscii;
        } else if (tokens[1] == "binary_little_endian") {
          format_ = Format::kLittleEndian;
        } else if (tokens[1] == "binary_big_endian") {
          format_ = Format::kBigEndian;
        } else {
          Fail(where, "ascii, binary_little_endian or binary_big_endian",
               Quote(tokens[1]));
        }
        continue;
      }
      if (!have_format) Fail(where, "the format line", Quote(key));
      if (key == "element") {
        if (tokens.size() != 3) {
          Fail(where, "element <name> <count>", Quote(line));
        }
        Element element;
        element.name = std::string(tokens[1]);
        element.line = cursor.line();
        const auto first = element_lines_.emplace(element.name, element.line);
        if (!first.second) {
          Fail(where, "distinct element names",
               Quote(element.name) + " again (first on line " +
                   std::to_string(first.first->second) + ")");
        }
        if (!ParseUnsigned(tokens[2], &element.count)) {
          Fail(where + " (element " + Quote(element.name) + ")",
               "a non-negative integer count", Quote(tokens[2]));
        }
        elements_.push_back(std::move(element));
        continue;
      }
      if (key == "property") {
        if (elements_.empty()) {
          Fail(where, "an element line before the first property",
               "a property");
        }
        Element& element = elements_.back();
        Property property;
        property.line = cursor.line();
        if (tokens.size() == 5 && tokens[1] == "list") {
          property.is_list = true;
          if (!ParseType(tokens[2], &property.count_type) ||
              cloud_io::IsFloatType(property.count_type)) {
            Fail(where, "an integer list count type (uchar, int, ...)",
                 Quote(tokens[2]));
          }
          if (!ParseType(tokens[3], &property.type)) {
            Fail(where, "a PLY type (char, uchar, ..., float, double)",
                 Quote(tokens[3]));
          }
          property.name = std::string(tokens[4]);
        } else if (tokens.size() == 3 && tokens[1] != "list") {
          if (!ParseType(tokens[1], &property.type)) {
            Fail(where, "a PLY type (char, uchar, ..., float, double)",
                 Quote(tokens[1]));
          }
          property.name = std::string(tokens[2]);
        } else {
          Fail(where,
               "property <type> <name> or property list <count type> "
               "<item type> <name>",
               Quote(line));
        }
        if (element.Find(property.name) >= 0) {
          Fail(where,
               "distinct property names in element " + Quote(element.name),
               Quote(property.name) + " twice");
        }
        element.Add(std::move(property));
        continue;
      }
      Fail(where,
           "a PLY header line (comment, obj_info, element, property, "
           "end_header)",
           Quote(key));
    }
    if (!have_format) Fail(Line(cursor.line()), "a format line", "none");
    data_offset_ = cursor.pos();
    data_line_ = cursor.line();
  }

  void ValidateElements() {
    const std::string end = Line(data_line_) + " (end_header)";
    for (std::size_t e = 0; e < elements_.size(); ++e) {
      const Element& element = elements_[e];
      const std::string where =
          Line(element.line) + " (element " + Quote(element.name) + ")";
      if (element.properties.empty()) {
        Fail(where, "at least one property", "none");
      }
      if (element.name == "vertex") {
        vertex_ = static_cast<int>(e);
        const char* const kAxes[3] = {"x", "y", "z"};
        for (int axis = 0; axis < 3; ++axis) {
          const int p = element.Find(kAxes[axis]);
          if (p < 0 || element.properties[p].is_list) {
            Fail(where, std::string("a scalar property ") + kAxes[axis],
                 p < 0 ? "none" : "a list");
          }
          xyz_[axis] = p;
        }
        const char* const kColours[3] = {"red", "green", "blue"};
        int colour[3];
        for (int c = 0; c < 3; ++c) {
          colour[c] = element.Find(kColours[c]);
          if (colour[c] >= 0 && element.properties[colour[c]].is_list) {
            colour[c] = -1;
          }
        }
        if (colour[0] >= 0 && colour[1] >= 0 && colour[2] >= 0) {
          for (int c = 0; c < 3; ++c) rgb_[c] = colour[c];
        }
        const auto max_points = static_cast<std::uint64_t>(
            std::clamp<std::int64_t>(options_.max_points, 0, kMaxIndexCount));
        if (element.count > max_points) {
          Fail(where, "at most " + std::to_string(max_points) + " vertices",
               std::to_string(element.count));
        }
      } else if (element.name == "face") {
        face_ = static_cast<int>(e);
        int p = element.Find("vertex_indices");
        if (p < 0) p = element.Find("vertex_index");
        if (p < 0 || !element.properties[p].is_list ||
            cloud_io::IsFloatType(element.properties[p].type)) {
          Fail(where, "an integer list property vertex_indices",
               p < 0 ? "none" : "another kind");
        }
        face_list_ = p;
        if (element.count > static_cast<std::uint64_t>(kMaxIndexCount)) {
          Fail(where, "at most " + std::to_string(kMaxIndexCount) + " faces",
               std::to_string(element.count));
        }
      }
    }
    if (vertex_ < 0) Fail(end, "a vertex element", "none");
  }

  // Every instance takes at least a known number of bytes; reject counts the
  // file cannot hold before allocating for them.
  void CheckSizes() {
    const std::uint64_t available = bytes_.size() - data_offset_;
    std::uint64_t total = 0;
    bool overflow = false;
    for (const Element& element : elements_) {
      std::uint64_t per_instance = 0;
      for (const Property& p : element.properties) {
        per_instance += format_ == Format::kAscii
                            ? 2
                            : static_cast<std::uint64_t>(cloud_io::ScalarSize(
                                  p.is_list ? p.count_type : p.type));
      }
      std::uint64_t bytes;
      overflow = overflow || !CheckedMul(element.count, per_instance, &bytes) ||
                 !CheckedAdd(total, bytes, &total);
    }
    // In ascii the last value needs no separator.
    const std::uint64_t slack = format_ == Format::kAscii ? 1 : 0;
    if (overflow || total > available + slack) {
      Fail("byte " + std::to_string(data_offset_) + " (data)",
           overflow ? std::string("element counts the file can hold")
                    : "at least " + std::to_string(total - slack) +
                          " bytes for the declared elements",
           std::to_string(available) + " bytes");
    }
    const auto n = static_cast<Eigen::Index>(elements_[vertex_].count);
    data_.vertices.resize(3, n);
    if (rgb_[0] >= 0) data_.rgb.resize(3, n);
  }

  bool NextToken(std::string_view* token) {
    while (token_index_ >= tokens_.size()) {
      std::string_view line;
      if (!ascii_.Next(&line)) return false;
      cloud_io::Tokenize(line, &tokens_);
      token_index_ = 0;
    }
    *token = tokens_[token_index_++];
    return true;
  }

  std::string TypeText(ScalarType type) const {
    static const char* const kNames[] = {"char",  "uchar", "short", "ushort",
                                         "int",   "uint",  "int64", "uint64",
                                         "float", "double"};
    return kNames[static_cast<int>(type)];
  }

  double Real(ScalarType type, const Location& at) {
    if (format_ == Format::kAscii) {
      std::string_view token;
      if (!NextToken(&token)) {
        Fail(Describe(at), "a value", "the end of the file");
      }
      double value;
      if (!cloud_io::ParseScalarToken(type, token, &value)) {
        Fail(Describe(at), "a number of type " + TypeText(type), Quote(token));
      }
      return value;
    }
    const int size = cloud_io::ScalarSize(type);
    if (static_cast<std::size_t>(size) > bytes_.size() - pos_) {
      Fail(Describe(at), std::to_string(size) + " bytes",
           "the end of the file");
    }
    const double value = cloud_io::DecodeReal(
        type, reinterpret_cast<const unsigned char*>(bytes_.data()) + pos_,
        format_ == Format::kBigEndian);
    pos_ += static_cast<std::size_t>(size);
    return value;
  }

  std::int64_t Integer(ScalarType type, const Location& at) {
    if (format_ == Format::kAscii) {
      std::string_view token;
      if (!NextToken(&token)) {
        Fail(Describe(at), "an integer", "the end of the file");
      }
      std::int64_t value, lo, hi;
      cloud_io::IntegerRange(type, &lo, &hi);
      if (!cloud_io::ParseSigned(token, &value) || value < lo || value > hi) {
        Fail(Describe(at), "an integer of type " + TypeText(type),
             Quote(token));
      }
      return value;
    }
    const int size = cloud_io::ScalarSize(type);
    if (static_cast<std::size_t>(size) > bytes_.size() - pos_) {
      Fail(Describe(at), std::to_string(size) + " bytes",
           "the end of the file");
    }
    std::int64_t value = 0;
    cloud_io::DecodeInteger(
        type, reinterpret_cast<const unsigned char*>(bytes_.data()) + pos_,
        format_ == Format::kBigEndian, &value);
    pos_ += static_cast<std::size_t>(size);
    return value;
  }

  void ReadElement(const Element& element) {
    const bool is_vertex = &element == &elements_[vertex_];
    const bool is_face = face_ >= 0 && &element == &elements_[face_];
    const std::int64_t vertex_count =
        static_cast<std::int64_t>(elements_[vertex_].count);
    for (std::uint64_t i = 0; i < element.count; ++i) {
      for (std::size_t p = 0; p < element.properties.size(); ++p) {
        const Property& property = element.properties[p];
        const Location at{&element, i, &property};
        property_start_ = pos_;
        if (!property.is_list) {
          const double value = Real(property.type, at);
          if (is_vertex)
            StoreVertexValue(static_cast<int>(p), i, value, property.type);
          continue;
        }
        const std::int64_t n = Integer(property.count_type, at);
        if (n < 0)
          Fail(Describe(at), "a non-negative list length", std::to_string(n));
        const bool polygon = is_face && static_cast<int>(p) == face_list_;
        if (polygon && n < 3) {
          Fail(Describe(at), "a polygon of at least 3 vertices",
               std::to_string(n));
        }
        if (format_ != Format::kAscii) {
          const std::uint64_t item = cloud_io::ScalarSize(property.type);
          if (static_cast<std::uint64_t>(n) > (bytes_.size() - pos_) / item) {
            Fail(Describe(at),
                 std::to_string(n) + " list items (" +
                     std::to_string(n * item) + " bytes)",
                 "the end of the file");
          }
        }
        for (std::int64_t k = 0; k < n; ++k) {
          if (!polygon) {
            Real(property.type, at);
            continue;
          }
          const std::int64_t index = Integer(property.type, at);
          if (index < 0 || index >= vertex_count) {
            Fail(Describe(at),
                 "a vertex index in [0, " + std::to_string(vertex_count) + ")",
                 std::to_string(index));
          }
          data_.face_indices.push_back(static_cast<int>(index));
        }
        if (polygon) {
          data_.face_offsets.push_back(
              static_cast<std::int64_t>(data_.face_indices.size()));
        }
      }
    }
  }

  void StoreVertexValue(int p, std::uint64_t i, double value, ScalarType type) {
    const auto col = static_cast<Eigen::Index>(i);
    for (int axis = 0; axis < 3; ++axis) {
      if (p == xyz_[axis]) data_.vertices(axis, col) = value;
    }
    for (int c = 0; c < 3; ++c) {
      if (p != rgb_[c]) continue;
      double v = cloud_io::IsFloatType(type) ? value * 255.0 : value;
      if (!(v >= 0.0)) v = 0.0;  // NaN and negatives.
      if (v > 255.0) v = 255.0;
      data_.rgb(c, col) = static_cast<std::uint8_t>(std::lround(v));
    }
  }

  std::string_view bytes_;
  const std::string& name_;
  CloudReadOptions options_;

  Format format_ = Format::kAscii;
  std::vector<Element> elements_;
  std::unordered_map<std::string, std::int64_t> element_lines_;
  std::size_t data_offset_ = 0;
  std::int64_t data_line_ = 0;
  int vertex_ = -1;
  int face_ = -1;
  int face_list_ = -1;
  int xyz_[3] = {-1, -1, -1};
  int rgb_[3] = {-1, -1, -1};

  std::size_t pos_ = 0;             // Binary read position.
  std::size_t property_start_ = 0;  // Where the property being read starts.
  LineCursor ascii_{std::string_view(), 0, 1};
  std::vector<std::string_view> tokens_;
  std::size_t token_index_ = 0;

  PlyData data_;
};

}  // namespace

PlyData ParsePlyData(std::string_view bytes, const std::string& name,
                     const CloudReadOptions& options) {
  cloud_io::CheckReadOptions(options, "ParsePlyData");
  return PlyParser(bytes, name, options).Parse();
}

PointCloud ParsePly(std::string_view bytes, const std::string& name,
                    const CloudReadOptions& options) {
  const PlyData data = ParsePlyData(bytes, name, options);
  PointCloud cloud;
  const Eigen::Index n = data.vertices.cols();
  cloud.width = n;
  cloud.height = 1;
  cloud.stats.points_declared = n;
  cloud.points.resize(3, n);
  if (data.rgb.cols() > 0) cloud.rgb.resize(3, n);
  Eigen::Index kept = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!data.vertices.col(i).allFinite()) continue;
    cloud.points.col(kept) = data.vertices.col(i);
    if (data.rgb.cols() > 0) cloud.rgb.col(kept) = data.rgb.col(i);
    ++kept;
  }
  cloud.points.conservativeResize(3, kept);
  if (data.rgb.cols() > 0) cloud.rgb.conservativeResize(3, kept);
  cloud.stats.points_valid = kept;
  cloud.stats.points_dropped_nonfinite = n - kept;
  return cloud;
}

PointCloud ReadPly(const std::string& path, const CloudReadOptions& options) {
  cloud_io::CheckReadOptions(options, "ReadPly");
  const std::string bytes = cloud_io::ReadFileBytes(path);
  return ParsePly(bytes, path, options);
}

}  // namespace dsavoid
