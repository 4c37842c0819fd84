#include "dsavoid/io/npy.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "dsavoid/io/field_io.h"
#include "dsavoid/io/input_error.h"
#include "dsavoid/io/text_file.h"
#include "io/field_table.h"

namespace dsavoid {
namespace {

constexpr char kMagic[] = "\x93NUMPY";
constexpr size_t kMagicSize = 6;
constexpr size_t kPreambleSize = kMagicSize + 2 + 2;  // magic, version, size

// The header dictionary of a .npy file, e.g.
// {'descr': '<f8', 'fortran_order': False, 'shape': (3, 2), }
struct Header {
  std::string descr;
  bool fortran_order = false;
  std::vector<long long> shape;
};

// A parser of the header's Python literal; `Fail` throws naming `header`.
class HeaderParser {
 public:
  HeaderParser(std::string_view text, const std::string& source)
      : text_(text), source_(source) {}

  Header Parse() {
    Header header;
    bool have_descr = false, have_order = false, have_shape = false;
    Expect('{');
    while (!Accept('}')) {
      const std::string key = String();
      Expect(':');
      if (key == "descr" && !have_descr) {
        header.descr = String();
        have_descr = true;
      } else if (key == "fortran_order" && !have_order) {
        header.fortran_order = Bool();
        have_order = true;
      } else if (key == "shape" && !have_shape) {
        header.shape = Shape();
        have_shape = true;
      } else {
        Fail("unexpected key '" + key + "'");
      }
      if (!Accept(',')) {
        Expect('}');
        break;
      }
    }
    SkipSpace();
    if (pos_ != text_.size()) Fail("text after the dictionary");
    if (!have_descr || !have_order || !have_shape) {
      Fail("needs the keys 'descr', 'fortran_order' and 'shape'");
    }
    return header;
  }

 private:
  [[noreturn]] void Fail(const std::string& problem) const {
    throw InputError(source_, "header", problem);
  }
  void SkipSpace() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\n'))
      ++pos_;
  }
  bool Accept(char c) {
    SkipSpace();
    if (pos_ < text_.size() && text_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  void Expect(char c) {
    if (!Accept(c)) Fail(std::string("expected '") + c + "'");
  }
  std::string String() {
    SkipSpace();
    if (pos_ >= text_.size() || (text_[pos_] != '\'' && text_[pos_] != '"')) {
      Fail("expected a quoted string");
    }
    const char quote = text_[pos_++];
    const size_t end = text_.find(quote, pos_);
    if (end == std::string_view::npos) Fail("unterminated string");
    std::string value(text_.substr(pos_, end - pos_));
    pos_ = end + 1;
    return value;
  }
  bool Bool() {
    SkipSpace();
    for (const auto& [word, value] :
         {std::pair<std::string_view, bool>{"True", true}, {"False", false}}) {
      if (text_.substr(pos_, word.size()) == word) {
        pos_ += word.size();
        return value;
      }
    }
    Fail("fortran_order must be True or False");
  }
  std::vector<long long> Shape() {
    Expect('(');
    std::vector<long long> shape;
    while (!Accept(')')) {
      SkipSpace();
      long long n = 0;
      size_t digits = 0;
      while (pos_ < text_.size() &&
             std::isdigit(static_cast<unsigned char>(text_[pos_]))) {
        if (n > (1LL << 50)) Fail("shape entry too large");
        n = n * 10 + (text_[pos_++] - '0');
        ++digits;
      }
      if (digits == 0) Fail("shape must be a tuple of integers");
      shape.push_back(n);
      if (!Accept(',')) {
        Expect(')');
        break;
      }
    }
    return shape;
  }

  std::string_view text_;
  const std::string& source_;
  size_t pos_ = 0;
};

std::string ShapeText(const std::vector<long long>& shape) {
  std::string text = "(";
  for (size_t i = 0; i < shape.size(); ++i) {
    text += (i == 0 ? "" : ", ") + std::to_string(shape[i]);
  }
  return text + (shape.size() == 1 ? ",)" : ")");
}

// Where the data of an (N, d) float64 file start, and N; checks the
// preamble and header in `head` (the file's first bytes, at least the
// preamble and header if the file has them) against a file of `file_size`
// bytes.
struct Layout {
  Eigen::Index rows = 0;
  size_t data_offset = 0;
};

Layout CheckLayout(std::string_view head, size_t file_size,
                   const std::string& source, int dimension) {
  if (dimension < 1) {
    throw std::invalid_argument("ParsePointsNpy: dimension must be >= 1, got " +
                                std::to_string(dimension));
  }
  if (head.size() < kPreambleSize ||
      head.compare(0, kMagicSize, std::string_view(kMagic, kMagicSize)) != 0) {
    throw InputError(source, kWholeFile,
                     "not a NumPy .npy file (no \\x93NUMPY magic)");
  }
  const int major = static_cast<unsigned char>(head[6]);
  const int minor = static_cast<unsigned char>(head[7]);
  if (major != 1 || minor != 0) {
    throw InputError(source, kWholeFile,
                     "unsupported .npy version " + std::to_string(major) + "." +
                         std::to_string(minor) + " (1.0 only)");
  }
  const size_t header_size =
      static_cast<unsigned char>(head[8]) |
      static_cast<size_t>(static_cast<unsigned char>(head[9])) << 8;
  if (head.size() < kPreambleSize + header_size) {
    throw InputError(source, kWholeFile, "truncated header");
  }
  const Header header =
      HeaderParser(head.substr(kPreambleSize, header_size), source).Parse();
  if (header.descr != "<f8") {
    throw InputError(source, "header",
                     "dtype must be '<f8' (little-endian float64), got '" +
                         header.descr + "'");
  }
  if (header.fortran_order) {
    throw InputError(source, "header", "fortran_order must be False (C order)");
  }
  if (header.shape.size() != 2 || header.shape[1] != dimension ||
      header.shape[0] < 1) {
    throw InputError(source, "header",
                     "shape must be (N, " + std::to_string(dimension) +
                         ") with N >= 1, got " + ShapeText(header.shape));
  }
  const size_t count = static_cast<size_t>(header.shape[0]) * dimension;
  const size_t data_size = file_size - kPreambleSize - header_size;
  if (data_size != count * sizeof(double)) {
    throw InputError(
        source, kWholeFile,
        std::string(data_size < count * sizeof(double) ? "truncated"
                                                       : "trailing bytes") +
            ": shape " + ShapeText(header.shape) + " needs " +
            std::to_string(count * sizeof(double)) + " data bytes, got " +
            std::to_string(data_size));
  }
  static_assert(sizeof(double) == 8, "float64");
  return {static_cast<Eigen::Index>(header.shape[0]),
          kPreambleSize + header_size};
}

// Checks the d x n points at `points` (column major, packed).
void CheckFinitePoints(const double* points, Eigen::Index d, Eigen::Index n,
                       const std::string& source) {
  const Eigen::Map<const Eigen::MatrixXd> map(points, d, n);
  if (map.allFinite()) return;
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = 0; i < d; ++i) {
      if (!std::isfinite(map(i, j))) {
        throw InputError(
            source,
            "row " + std::to_string(j + 1) + ", column " +
                std::to_string(i + 1),
            "x" + std::to_string(i + 1) + " must be a finite number, got " +
                (std::isnan(map(i, j))
                     ? std::string("nan")
                     : std::string(map(i, j) < 0 ? "-inf" : "inf")));
      }
    }
  }
}

void CheckFinitePoints(const Eigen::MatrixXd& points,
                       const std::string& source) {
  CheckFinitePoints(points.data(), points.rows(), points.cols(), source);
}

// Largest preamble + header of a version 1.0 file.
constexpr size_t kMaxHead = kPreambleSize + 0xffff;

}  // namespace

namespace {

// Reads the (N, d) float64 file `path` into the memory allocate(N) returns
// (room for N points, d doubles each, packed), with one read of the data.
template <typename Allocate>
void ReadNpyPoints(const std::string& path, int dimension,
                   const Allocate& allocate) {
  const size_t file_size = static_cast<size_t>(RegularFileSize(path));
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(
      std::fopen(path.c_str(), "rb"), &std::fclose);
  if (file == nullptr) {
    throw InputError(path, kWholeFile,
                     std::string("cannot read: ") + std::strerror(errno));
  }
  std::string head(std::min(file_size, kMaxHead), '\0');
  head.resize(std::fread(head.data(), 1, head.size(), file.get()));
  const Layout layout = CheckLayout(head, file_size, path, dimension);
  char* data = reinterpret_cast<char*>(allocate(layout.rows));
  const size_t data_size =
      static_cast<size_t>(layout.rows) * dimension * sizeof(double);
  // The part of the data already read with the head, then the rest.
  const size_t have = std::min(data_size, head.size() - layout.data_offset);
  std::memcpy(data, head.data() + layout.data_offset, have);
  if (std::fread(data + have, 1, data_size - have, file.get()) !=
      data_size - have) {
    throw InputError(path, kWholeFile,
                     "cannot read: file changed or I/O error while reading");
  }
  CheckFinitePoints(reinterpret_cast<const double*>(data), dimension,
                    layout.rows, path);
}

}  // namespace

Eigen::MatrixXd ReadPointsNpy(const std::string& path, int dimension) {
  // The data go straight from the file into the matrix (one read, no
  // copy): C order (N, d) is the column-major memory of d x N.
  Eigen::MatrixXd points;
  ReadNpyPoints(path, dimension, [&](Eigen::Index rows) {
    points.resize(dimension, rows);
    return points.data();
  });
  return points;
}

FieldTable ReadFieldPointsNpy(const std::string& path, int dimension) {
  FieldTable table;
  ReadNpyPoints(path, dimension, [&](Eigen::Index rows) {
    table = FieldTable(dimension, rows);
    return table.data();
  });
  // The points were read packed into the table's first d N doubles; spread
  // them to their columns from the last one down: column j's place starts
  // at j (3d + 1) >= j d, above every packed point i < j still to move.
  const Eigen::Index d = dimension;
  const Eigen::Index stride = table.stride();
  double* const data = table.data();
  for (Eigen::Index j = table.size() - 1; j > 0; --j) {
    std::memmove(data + j * stride, data + j * d, d * sizeof(double));
  }
  return table;
}

Eigen::MatrixXd ParsePointsNpy(const std::string& bytes,
                               const std::string& source, int dimension) {
  const Layout layout = CheckLayout(bytes, bytes.size(), source, dimension);
  Eigen::MatrixXd points(dimension, layout.rows);
  std::memcpy(points.data(), bytes.data() + layout.data_offset,
              static_cast<size_t>(points.size()) * sizeof(double));
  CheckFinitePoints(points, source);
  return points;
}

std::string NpyHeader(Eigen::Index rows, Eigen::Index cols) {
  if (rows < 0 || cols < 0) {
    throw std::invalid_argument("NpyHeader: negative shape (" +
                                std::to_string(rows) + ", " +
                                std::to_string(cols) + ")");
  }
  std::string header = "{'descr': '<f8', 'fortran_order': False, 'shape': (" +
                       std::to_string(rows) + ", " + std::to_string(cols) +
                       "), }";
  // Data aligned to 64 bytes; the header ends with '\n'.
  const size_t padded = (kPreambleSize + header.size() + 1 + 63) / 64 * 64;
  header.append(padded - kPreambleSize - header.size() - 1, ' ');
  header += '\n';
  std::string bytes(kMagic, kMagicSize);
  bytes += '\x01';
  bytes += '\x00';
  bytes += static_cast<char>(header.size() & 0xff);
  bytes += static_cast<char>(header.size() >> 8);
  return bytes + header;
}

std::string FormatNpy(const Eigen::MatrixXd& rows) {
  std::string bytes = NpyHeader(rows.rows(), rows.cols());
  // C order: the transpose's column-major memory.
  const Eigen::MatrixXd c_order = rows.transpose();
  const size_t offset = bytes.size();
  bytes.resize(offset + c_order.size() * sizeof(double));
  std::memcpy(&bytes[offset], c_order.data(), c_order.size() * sizeof(double));
  return bytes;
}

void WriteFieldTableNpy(AtomicFile& out, const FieldTable& table) {
  out.Write(NpyHeader(table.size(), table.stride()));
  out.Write(
      reinterpret_cast<const char*>(table.data()),
      static_cast<size_t>(table.size() * table.stride()) * sizeof(double));
}

std::string FormatFieldNpy(const Eigen::MatrixXd& points,
                           const Eigen::MatrixXd& nominal,
                           const Eigen::MatrixXd& modulated,
                           const Eigen::VectorXd& gamma_min) {
  const Eigen::Index d = points.rows();
  const Eigen::Index n = points.cols();
  CheckFieldTable("FormatFieldNpy", points, nominal, modulated, gamma_min);
  Eigen::MatrixXd rows(n, 3 * d + 1);
  rows.leftCols(d) = points.transpose();
  rows.middleCols(d, d) = nominal.transpose();
  rows.middleCols(2 * d, d) = modulated.transpose();
  rows.col(3 * d) = gamma_min;
  return FormatNpy(rows);
}

}  // namespace dsavoid
