#include "dsavoid/io/yaml_field.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <set>
#include <system_error>

#include "dsavoid/io/text_file.h"

namespace dsavoid {
namespace {

std::string Quoted(const std::string& text) {
  constexpr size_t kMaxShown = 40;
  if (text.size() <= kMaxShown) return "'" + text + "'";
  return "'" + text.substr(0, kMaxShown) + "...'";
}

const char* KindName(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "nothing";
    case YAML::NodeType::Scalar:
      return "a scalar";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Undefined:
      break;
  }
  return "undefined";
}

// YAML's .nan/.inf spellings, and numbers beyond the range of a double.
bool LooksNonFinite(const std::string& text) {
  std::string lower;
  for (char c : text) {
    lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  if (!lower.empty() && (lower[0] == '+' || lower[0] == '-')) {
    lower.erase(0, 1);
  }
  if (lower == ".nan" || lower == "nan" || lower == ".inf" || lower == "inf" ||
      lower == "infinity") {
    return true;
  }
  double parsed = 0.0;
  const char* end = lower.data() + lower.size();
  const std::from_chars_result result =
      std::from_chars(lower.data(), end, parsed);
  return result.ec == std::errc::result_out_of_range && result.ptr == end;
}

}  // namespace

std::string FormatNumber(double value) {
  char buffer[64];
  const std::to_chars_result result =
      std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

bool ParseFiniteNumber(std::string_view text, double* value) {
  const char* begin = text.data();
  const char* end = begin + text.size();
  if (begin != end && *begin == '+') ++begin;
  // from_chars accepts "nan"/"inf"; only digits or a point may start.
  if (begin == end || !(std::isdigit(static_cast<unsigned char>(*begin)) ||
                        *begin == '.' || *begin == '-')) {
    return false;
  }
  double parsed = 0.0;
  const std::from_chars_result result = std::from_chars(begin, end, parsed);
  if (result.ec != std::errc() || result.ptr != end) return false;
  if (!std::isfinite(parsed)) return false;
  *value = parsed;
  return true;
}

YamlField::YamlField(YAML::Node node, std::string file, std::string path)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {}

std::string YamlField::path() const {
  return path_.empty() ? "(document)" : path_;
}

void YamlField::Fail(const std::string& problem) const {
  throw YamlError(file_, path(), problem);
}

YamlField YamlField::Child(const std::string& key) const {
  if (!node_.IsMap())
    Fail(std::string("must be a mapping, got ") + KindName(node_));
  return YamlField(node_[key], file_, path_.empty() ? key : path_ + "." + key);
}

YamlField YamlField::Required(const std::string& key) const {
  YamlField child = Child(key);
  if (!child.IsDefined()) child.Fail("required key is missing");
  return child;
}

YamlField YamlField::Element(int index) const {
  return YamlField(node_[index], file_,
                   path_ + "[" + std::to_string(index) + "]");
}

void YamlField::ExpectMap(std::initializer_list<const char*> allowed) const {
  if (!node_.IsMap()) {
    Fail(std::string("must be a mapping, got ") + KindName(node_));
  }
  std::set<std::string> seen;
  for (const auto& entry : node_) {
    if (!entry.first.IsScalar()) Fail("keys must be plain names");
    const std::string key = entry.first.Scalar();
    const std::string key_path = path_.empty() ? key : path_ + "." + key;
    bool known = false;
    for (const char* name : allowed) known = known || key == name;
    if (!known) {
      std::string expected;
      for (const char* name : allowed) {
        expected += (expected.empty() ? "" : ", ") + std::string(name);
      }
      throw YamlError(file_, key_path,
                      "unknown key (expected one of: " + expected + ")");
    }
    if (!seen.insert(key).second) {
      throw YamlError(file_, key_path, "key given twice");
    }
  }
}

int YamlField::SequenceSize() const {
  if (!node_.IsSequence()) {
    Fail(std::string("must be a list, got ") + KindName(node_));
  }
  return static_cast<int>(node_.size());
}

double YamlField::Number() const {
  if (!node_.IsScalar()) {
    Fail(std::string("must be a number, got ") + KindName(node_));
  }
  const std::string& text = node_.Scalar();
  // A quoted scalar ("1") is a string in YAML, not a number.
  const bool quoted = node_.Tag() == "!";
  double value = 0.0;
  if (!quoted && ParseFiniteNumber(text, &value)) return value;
  if (!quoted && LooksNonFinite(text)) {
    Fail("must be a finite number, got " + Quoted(text));
  }
  Fail("must be a number, got " + Quoted(text));
}

double YamlField::NumberAbove(double bound) const {
  const double value = Number();
  if (!(value > bound)) {
    Fail("must be > " + FormatNumber(bound) + ", got " + FormatNumber(value));
  }
  return value;
}

double YamlField::NumberAtLeast(double bound) const {
  const double value = Number();
  if (!(value >= bound)) {
    Fail("must be >= " + FormatNumber(bound) + ", got " + FormatNumber(value));
  }
  return value;
}

int YamlField::Integer() const {
  if (!node_.IsScalar()) {
    Fail(std::string("must be an integer, got ") + KindName(node_));
  }
  const std::string& text = node_.Scalar();
  int value = 0;
  const char* begin = text.data();
  const char* end = begin + text.size();
  if (begin != end && *begin == '+') ++begin;
  const std::from_chars_result result = std::from_chars(begin, end, value);
  if (node_.Tag() == "!" || begin == end || result.ec != std::errc() ||
      result.ptr != end) {
    Fail("must be an integer, got " + Quoted(text));
  }
  return value;
}

int YamlField::IntegerIn(int min, int max) const {
  const int value = Integer();
  if (value < min || value > max) {
    Fail("must be between " + std::to_string(min) + " and " +
         std::to_string(max) + ", got " + std::to_string(value));
  }
  return value;
}

bool YamlField::Boolean() const {
  if (node_.IsScalar() && node_.Tag() != "!") {
    const std::string& text = node_.Scalar();
    if (text == "true" || text == "True" || text == "TRUE") return true;
    if (text == "false" || text == "False" || text == "FALSE") return false;
    Fail("must be true or false, got " + Quoted(text));
  }
  Fail(std::string("must be true or false, got ") + KindName(node_));
}

std::string YamlField::String() const {
  if (!node_.IsScalar()) {
    Fail(std::string("must be a string, got ") + KindName(node_));
  }
  return node_.Scalar();
}

Eigen::VectorXd YamlField::Vector(int size) const {
  if (!node_.IsSequence()) {
    Fail(std::string("must be a list of ") +
         (size >= 0 ? std::to_string(size) + " " : "") + "numbers, got " +
         KindName(node_));
  }
  const int n = SequenceSize();
  if (size >= 0 && n != size) {
    Fail("must have " + std::to_string(size) + " numbers, got " +
         std::to_string(n));
  }
  Eigen::VectorXd values(n);
  for (int i = 0; i < n; ++i) values[i] = Element(i).Number();
  return values;
}

Eigen::VectorXd YamlField::ScalarOrVector(int size) const {
  if (node_.IsScalar()) return Eigen::VectorXd::Constant(size, Number());
  if (!node_.IsSequence()) {
    Fail("must be a number or a list of " + std::to_string(size) +
         " numbers, got " + KindName(node_));
  }
  return Vector(size);
}

Eigen::MatrixXd YamlField::Matrix(int rows, int cols) const {
  if (!node_.IsSequence()) {
    Fail(std::string("must be a list of rows, got ") + KindName(node_));
  }
  const int n = SequenceSize();
  if (rows >= 0 && n != rows) {
    Fail("must have " + std::to_string(rows) + " rows, got " +
         std::to_string(n));
  }
  if (n == 0) Fail("must have at least one row");
  const int width = cols >= 0 ? cols : Element(0).SequenceSize();
  Eigen::MatrixXd values(n, width);
  for (int r = 0; r < n; ++r) {
    const YamlField row = Element(r);
    if (!row.IsSequence()) {
      row.Fail("must be a row of " + std::to_string(width) + " numbers, got " +
               KindName(row.node()));
    }
    values.row(r) = row.Vector(width).transpose();
  }
  return values;
}

YAML::Node ParseYamlDocument(const std::string& text, const std::string& file) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw YamlError(file,
                    "line " + std::to_string(e.mark.line + 1) + ", column " +
                        std::to_string(e.mark.column + 1),
                    "YAML syntax error: " + e.msg);
  }
}

}  // namespace dsavoid

namespace dsavoid {

std::string ReadYamlFile(const std::string& path) {
  try {
    return ReadTextFile(path);
  } catch (const InputError& e) {
    throw YamlError(e.file(), e.field(), e.problem());
  }
}

std::string ResolveRelativeTo(const std::string& base_file,
                              const std::string& path) {
  if (!path.empty() && path[0] == '/') return path;
  const size_t slash = base_file.find_last_of('/');
  return slash == std::string::npos ? path
                                    : base_file.substr(0, slash + 1) + path;
}

}  // namespace dsavoid
