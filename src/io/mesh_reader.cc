#include "dsavoid/io/mesh_reader.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "dsavoid/io/ply_reader.h"
#include "io/cloud_parse_util.h"

namespace dsavoid {
namespace {

using cloud_io::LineCursor;
using cloud_io::ParseReal;
using cloud_io::ParseSigned;
using cloud_io::ParseUnsigned;
using cloud_io::Quote;

constexpr std::uint64_t kMaxVertices = std::numeric_limits<int>::max();
constexpr std::size_t kMaxFaceColourValues = 4;

std::string Line(std::int64_t line) { return "line " + std::to_string(line); }

std::string_view StripComment(std::string_view line) {
  return line.substr(0, line.find('#'));
}

// Appends the fan triangulation of polygon `indices` to `triangles`.
void AddFan(const int* indices, std::size_t n, std::vector<int>* triangles) {
  for (std::size_t j = 1; j + 1 < n; ++j) {
    triangles->push_back(indices[0]);
    triangles->push_back(indices[j]);
    triangles->push_back(indices[j + 1]);
  }
}

Eigen::Matrix3Xi ToMatrix(const std::vector<int>& triangles) {
  const auto n = static_cast<Eigen::Index>(triangles.size() / 3);
  Eigen::Matrix3Xi out(3, n);
  if (n > 0) out = Eigen::Map<const Eigen::Matrix3Xi>(triangles.data(), 3, n);
  return out;
}

// Reads three finite coordinates from tokens[first..first+2]; the rest of
// the line (from `first + 3`) must be numbers.
void ReadVertex(const std::string& name, std::int64_t line,
                const std::vector<std::string_view>& tokens, std::size_t first,
                double* xyz) {
  if (tokens.size() < first + 3) {
    throw CloudError(name, Line(line), "a vertex 'x y z'",
                     std::to_string(tokens.size() - first) + " values");
  }
  for (std::size_t i = first; i < tokens.size(); ++i) {
    double value;
    if (!ParseReal(tokens[i], &value) ||
        (i < first + 3 && !std::isfinite(value))) {
      throw CloudError(
          name, Line(line),
          i < first + 3 ? "a finite vertex coordinate" : "a number",
          Quote(tokens[i]));
    }
    if (i < first + 3) xyz[i - first] = value;
  }
}

// The OFF keyword line: [ST][C][N]OFF (4 and n prefixes are not 3-D).
bool IsOffKeyword(std::string_view token) {
  if (token.size() < 3 || token.substr(token.size() - 3) != "OFF") {
    return false;
  }
  std::string_view prefix = token.substr(0, token.size() - 3);
  if (prefix.substr(0, 2) == "ST") prefix.remove_prefix(2);
  for (char c : prefix) {
    if (c != 'C' && c != 'N') return false;
  }
  return prefix.size() <= 2;
}

class OffParser {
 public:
  OffParser(std::string_view bytes, const std::string& name)
      : bytes_(bytes), name_(name), cursor_(bytes, 0, 1) {}

  Mesh Parse() {
    if (bytes_.empty()) {
      throw CloudError(name_, kWholeFile, "an OFF header", "an empty file");
    }
    if (!NextContent()) Fail("an OFF header line", "only comments");
    if (!IsOffKeyword(tokens_[0])) {
      Fail("'OFF' (or COFF, NOFF, CNOFF, STOFF)", Quote(tokens_[0]));
    }
    std::vector<std::string_view> counts(tokens_.begin() + 1, tokens_.end());
    if (!counts.empty() && counts[0] == "BINARY") {
      Fail("an ASCII OFF file", "OFF BINARY");
    }
    if (counts.empty()) {
      if (!NextContent()) Fail("the counts 'nv nf ne'", "the end of the file");
      counts = tokens_;
    }
    if (counts.size() < 2 || counts.size() > 3) {
      Fail("the counts 'nv nf ne'", std::to_string(counts.size()) + " values");
    }
    std::uint64_t n[3] = {0, 0, 0};
    for (std::size_t i = 0; i < counts.size(); ++i) {
      if (!ParseUnsigned(counts[i], &n[i])) {
        Fail("a non-negative integer count", Quote(counts[i]));
      }
    }
    if (n[0] > kMaxVertices || n[1] > kMaxVertices) {
      Fail("at most " + std::to_string(kMaxVertices) + " vertices and faces",
           std::to_string(n[0]) + " and " + std::to_string(n[1]));
    }
    // A vertex line takes at least "0 0 0\n", a face line "3 0 0 0\n".
    std::uint64_t need = n[0] * 6 + n[1] * 8;
    const std::uint64_t available = bytes_.size() - cursor_.pos();
    if (need > available + 1) {
      Fail("at least " + std::to_string(need - 1) + " bytes for " +
               std::to_string(n[0]) + " vertices and " + std::to_string(n[1]) +
               " faces",
           std::to_string(available) + " bytes");
    }
    Mesh mesh;
    mesh.vertices.resize(3, static_cast<Eigen::Index>(n[0]));
    for (std::uint64_t v = 0; v < n[0]; ++v) {
      if (!NextContent()) {
        Fail(std::to_string(n[0]) + " vertex lines",
             std::to_string(v) + " (end of file)");
      }
      double xyz[3];
      ReadVertex(name_, cursor_.line(), tokens_, 0, xyz);
      mesh.vertices.col(static_cast<Eigen::Index>(v)) << xyz[0], xyz[1], xyz[2];
    }
    std::vector<int> triangles;
    std::vector<int> polygon;
    for (std::uint64_t f = 0; f < n[1]; ++f) {
      if (!NextContent()) {
        Fail(std::to_string(n[1]) + " face lines",
             std::to_string(f) + " (end of file)");
      }
      std::uint64_t k;
      if (!ParseUnsigned(tokens_[0], &k) || k < 3) {
        Fail("a face 'k i0 .. ik-1' with k >= 3", Quote(tokens_[0]));
      }
      if (tokens_.size() < k + 1 ||
          tokens_.size() > k + 1 + kMaxFaceColourValues) {
        Fail(std::to_string(k) + " vertex indices (and up to " +
                 std::to_string(kMaxFaceColourValues) + " colour values)",
             std::to_string(tokens_.size() - 1) + " values");
      }
      polygon.clear();
      for (std::size_t i = 1; i <= k; ++i) {
        std::uint64_t index;
        if (!ParseUnsigned(tokens_[i], &index) || index >= n[0]) {
          Fail("a vertex index in [0, " + std::to_string(n[0]) + ")",
               Quote(tokens_[i]));
        }
        polygon.push_back(static_cast<int>(index));
      }
      for (std::size_t i = k + 1; i < tokens_.size(); ++i) {
        double colour;
        if (!ParseReal(tokens_[i], &colour)) {
          Fail("a colour value", Quote(tokens_[i]));
        }
      }
      AddFan(polygon.data(), polygon.size(), &triangles);
    }
    if (NextContent()) {
      Fail("the end of the file after " + std::to_string(n[1]) + " faces",
           Quote(tokens_[0]));
    }
    mesh.triangles = ToMatrix(triangles);
    return mesh;
  }

 private:
  [[noreturn]] void Fail(const std::string& expected,
                         const std::string& found) const {
    throw CloudError(name_, Line(cursor_.line()), expected, found);
  }

  // Next line with tokens (comments removed); false at end of file.
  bool NextContent() {
    std::string_view line;
    while (cursor_.Next(&line)) {
      cloud_io::Tokenize(StripComment(line), &tokens_);
      if (!tokens_.empty()) return true;
    }
    return false;
  }

  std::string_view bytes_;
  const std::string& name_;
  LineCursor cursor_;
  std::vector<std::string_view> tokens_;
};

// A face reference "i", "i/t", "i//n" or "i/t/n": its vertex index part.
bool ParseObjReference(std::string_view token, std::int64_t* index) {
  const std::size_t slash = token.find('/');
  return ParseSigned(token.substr(0, slash), index) && *index != 0;
}

}  // namespace

Mesh ParseOff(std::string_view bytes, const std::string& name) {
  return OffParser(bytes, name).Parse();
}

Mesh ParseObj(std::string_view bytes, const std::string& name) {
  std::string_view line;
  std::vector<std::string_view> tokens;
  // Pass 1: the vertex count, so positive references can be checked at
  // once (they may refer forward).
  std::uint64_t total = 0;
  {
    LineCursor cursor(bytes, 0, 1);
    while (cursor.Next(&line)) {
      cloud_io::Tokenize(StripComment(line), &tokens);
      if (!tokens.empty() && tokens[0] == "v") ++total;
    }
  }
  if (total == 0) {
    throw CloudError(name, kWholeFile, "at least one vertex line 'v x y z'",
                     "none");
  }
  if (total > kMaxVertices) {
    throw CloudError(name, kWholeFile,
                     "at most " + std::to_string(kMaxVertices) + " vertices",
                     std::to_string(total));
  }
  Mesh mesh;
  mesh.vertices.resize(3, static_cast<Eigen::Index>(total));
  std::vector<int> triangles;
  std::vector<int> polygon;
  Eigen::Index seen = 0;
  LineCursor cursor(bytes, 0, 1);
  while (cursor.Next(&line)) {
    cloud_io::Tokenize(StripComment(line), &tokens);
    if (tokens.empty()) continue;
    if (tokens[0] == "v") {
      double xyz[3];
      ReadVertex(name, cursor.line(), tokens, 1, xyz);
      // Pass 1 counted exactly these lines, so seen < total.
      mesh.vertices.col(seen++) << xyz[0], xyz[1], xyz[2];
    } else if (tokens[0] == "f") {
      if (tokens.size() < 4) {
        throw CloudError(name, Line(cursor.line()),
                         "a face 'f a b c ...' with at least 3 vertices",
                         std::to_string(tokens.size() - 1));
      }
      polygon.clear();
      for (std::size_t i = 1; i < tokens.size(); ++i) {
        std::int64_t ref = 0;
        const bool valid = ParseObjReference(tokens[i], &ref);
        const std::int64_t index = ref > 0 ? ref - 1 : seen + ref;
        if (!valid || index < 0 || index >= static_cast<std::int64_t>(total)) {
          throw CloudError(name, Line(cursor.line()),
                           "a vertex reference in 1.." + std::to_string(total) +
                               " or -1..-" + std::to_string(seen) +
                               " (i, i/t, i//n, i/t/n)",
                           Quote(tokens[i]));
        }
        polygon.push_back(static_cast<int>(index));
      }
      AddFan(polygon.data(), polygon.size(), &triangles);
    }
  }
  mesh.triangles = ToMatrix(triangles);
  return mesh;
}

Mesh ParsePlyMesh(std::string_view bytes, const std::string& name) {
  PlyData data = ParsePlyData(bytes, name);
  for (Eigen::Index i = 0; i < data.vertices.cols(); ++i) {
    if (!data.vertices.col(i).allFinite()) {
      throw CloudError(name, "vertex " + std::to_string(i),
                       "finite coordinates",
                       "(" + std::to_string(data.vertices(0, i)) + ", " +
                           std::to_string(data.vertices(1, i)) + ", " +
                           std::to_string(data.vertices(2, i)) + ")");
    }
  }
  std::vector<int> triangles;
  for (std::int64_t f = 0; f < data.face_count(); ++f) {
    const std::int64_t begin = data.face_offsets[f];
    const std::int64_t end = data.face_offsets[f + 1];
    AddFan(data.face_indices.data() + begin,
           static_cast<std::size_t>(end - begin), &triangles);
  }
  Mesh mesh;
  mesh.vertices = std::move(data.vertices);
  mesh.triangles = ToMatrix(triangles);
  return mesh;
}

Mesh ReadMesh(const std::string& path) {
  const std::string ext = cloud_io::LowerExtension(path);
  if (ext != ".off" && ext != ".obj" && ext != ".ply") {
    throw CloudError(path, kWholeFile, "a .off, .obj or .ply mesh file",
                     cloud_io::DescribeExtension(path, ext));
  }
  const std::string bytes = cloud_io::ReadFileBytes(path);
  if (ext == ".off") return ParseOff(bytes, path);
  if (ext == ".obj") return ParseObj(bytes, path);
  return ParsePlyMesh(bytes, path);
}

}  // namespace dsavoid
