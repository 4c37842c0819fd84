#include "dsavoid/io/csv.h"

#include <algorithm>
#include <charconv>
#include <cstring>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string_view>

#include <tbb/parallel_for.h>

#include "dsavoid/io/input_error.h"
#include "dsavoid/io/text_file.h"
#include "dsavoid/io/yaml_field.h"
#include "io/cloud_parse_util.h"
#include "io/field_table.h"

namespace dsavoid {
namespace {

std::string_view Trim(std::string_view text) {
  const size_t begin = text.find_first_not_of(" \t");
  if (begin == std::string_view::npos) return {};
  const size_t end = text.find_last_not_of(" \t");
  return text.substr(begin, end - begin + 1);
}

std::vector<std::string> SplitCommas(std::string_view line) {
  std::vector<std::string> cells;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    cells.emplace_back(Trim(line.substr(start, comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return cells;
}

std::string Join(const std::vector<std::string>& cells) {
  std::string joined;
  for (size_t i = 0; i < cells.size(); ++i) {
    joined += (i == 0 ? "" : ",") + cells[i];
  }
  return joined;
}

// `text` quoted for a message (bytes outside printable ASCII as \xNN, cut
// after 40 characters): binary garbage prints as one readable line.
std::string Shown(std::string_view text) { return cloud_io::Quote(text); }

std::string Where(Eigen::Index line) { return "line " + std::to_string(line); }

// The next line of text[*pos, end) without its '\n' (and '\r'); moves *pos
// past it.
std::string_view NextLine(const char* end, const char** pos) {
  const char* begin = *pos;
  const void* newline = std::memchr(begin, '\n', end - begin);
  const char* line_end =
      newline == nullptr ? end : static_cast<const char*>(newline);
  *pos = newline == nullptr ? end : line_end + 1;
  std::string_view line(begin, line_end - begin);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return line;
}

constexpr std::string_view kNulProblem =
    "contains a NUL byte (not a text CSV file)";

// The first bad data line of a chunk: its index in the chunk (0-based) and
// the message without the line number.
struct LineError {
  Eigen::Index line = 0;
  std::string column;  // ", column C" or empty
  std::string problem;
};

// Data lines of a points CSV, parsed independently of the other chunks:
// the text [begin, end) starts at a line start and ends after a '\n' (or at
// the end of the file).
struct PointsChunk {
  const char* begin = nullptr;
  const char* end = nullptr;
  std::vector<double> values;
  Eigen::Index lines = 0;
  std::optional<LineError> error;
};

// Parses the chunk until its end or its first bad line.
void ParseChunk(int dimension, const std::vector<std::string>& expected,
                const std::string& expected_header, PointsChunk* chunk) {
  chunk->values.reserve((chunk->end - chunk->begin) / 8);
  const char* pos = chunk->begin;
  for (Eigen::Index index = 0; pos < chunk->end; ++index) {
    const std::string_view line = NextLine(chunk->end, &pos);
    chunk->lines = index + 1;
    if (Trim(line).empty()) continue;
    if (line.find('\0') != std::string_view::npos) {
      chunk->error = LineError{index, "", std::string(kNulProblem)};
      return;
    }
    const long cells = 1 + std::count(line.begin(), line.end(), ',');
    if (cells != dimension) {
      chunk->error =
          LineError{index, "",
                    "expected " + std::to_string(dimension) + " values (" +
                        expected_header + "), got " + std::to_string(cells)};
      return;
    }
    size_t start = 0;
    for (int c = 0; c < dimension; ++c) {
      const size_t comma = line.find(',', start);
      const std::string_view cell = Trim(line.substr(start, comma - start));
      start = comma + 1;
      double value = 0.0;
      if (!ParseFiniteNumber(cell, &value)) {
        chunk->error = LineError{
            index, ", column " + std::to_string(c + 1),
            expected[c] + " must be a finite number, got " + Shown(cell)};
        return;
      }
      chunk->values.push_back(value);
    }
  }
}

// Bytes of points text per parallel chunk.
constexpr size_t kChunkBytes = size_t{1} << 18;

// Splits [begin, end) into chunks of about kChunkBytes at line starts.
std::vector<PointsChunk> SplitIntoChunks(const char* begin, const char* end) {
  std::vector<PointsChunk> chunks;
  while (begin < end) {
    const char* stop = end;
    if (static_cast<size_t>(end - begin) > kChunkBytes) {
      const void* newline =
          std::memchr(begin + kChunkBytes, '\n', end - begin - kChunkBytes);
      if (newline != nullptr) stop = static_cast<const char*>(newline) + 1;
    }
    PointsChunk chunk;
    chunk.begin = begin;
    chunk.end = stop;
    chunks.push_back(std::move(chunk));
    begin = stop;
  }
  return chunks;
}

// Longest number written by WriteNumber ("-2.2250738585072014e-308").
constexpr int kMaxNumberChars = 32;

// `value` with `precision` significant digits (as %.<precision>g), or the
// shortest digits that read back exactly if precision is 0; -0 as 0.
char* WriteNumber(char* out, double value, int precision) {
  value += 0.0;
  const std::to_chars_result result =
      precision > 0 ? std::to_chars(out, out + kMaxNumberChars, value,
                                    std::chars_format::general, precision)
                    : std::to_chars(out, out + kMaxNumberChars, value);
  return result.ptr;
}

// The header line, then rows r = 0..num_rows-1 of value(r, c),
// c = 0..columns.size()-1, formatted in parallel chunks of rows and handed
// to sink(data, size) in order.
template <typename Value, typename Sink>
void FormatRowsTo(const std::vector<std::string>& columns,
                  Eigen::Index num_rows, int precision, const Value& value,
                  const Sink& sink) {
  constexpr Eigen::Index kRowsPerChunk = 2048;
  const Eigen::Index num_columns = static_cast<Eigen::Index>(columns.size());
  const Eigen::Index num_chunks =
      (num_rows + kRowsPerChunk - 1) / kRowsPerChunk;
  // Uninitialised buffers (no zero fill of the worst-case size).
  std::vector<std::unique_ptr<char[]>> pieces(num_chunks);
  std::vector<size_t> sizes(num_chunks);
  tbb::parallel_for(Eigen::Index{0}, num_chunks, [&](Eigen::Index k) {
    const Eigen::Index first = k * kRowsPerChunk;
    const Eigen::Index last = std::min(num_rows, first + kRowsPerChunk);
    pieces[k].reset(
        new char[(last - first) * num_columns * (kMaxNumberChars + 1)]);
    char* out = pieces[k].get();
    for (Eigen::Index r = first; r < last; ++r) {
      for (Eigen::Index c = 0; c < num_columns; ++c) {
        if (c > 0) *out++ = ',';
        out = WriteNumber(out, value(r, c), precision);
      }
      *out++ = '\n';
    }
    sizes[k] = out - pieces[k].get();
  });
  const std::string header = Join(columns) + "\n";
  sink(header.data(), header.size());
  for (Eigen::Index k = 0; k < num_chunks; ++k) {
    sink(pieces[k].get(), sizes[k]);
  }
}

// FormatRowsTo into one string (appended piece by piece: no zero fill).
template <typename Value>
std::string FormatRows(const std::vector<std::string>& columns,
                       Eigen::Index num_rows, int precision,
                       const Value& value) {
  std::string text;
  FormatRowsTo(columns, num_rows, precision, value,
               [&](const char* data, size_t size) { text.append(data, size); });
  return text;
}

// The columns and values of the `dsavoid field` table.
std::vector<std::string> FieldColumns(Eigen::Index d) {
  std::vector<std::string> columns = NumberedColumns("x", d);
  for (const char* prefix : {"f", "v"}) {
    for (const std::string& name : NumberedColumns(prefix, d)) {
      columns.push_back(name);
    }
  }
  columns.push_back("gamma_min");
  return columns;
}

struct FieldValue {
  const Eigen::MatrixXd& points;
  const Eigen::MatrixXd& nominal;
  const Eigen::MatrixXd& modulated;
  const Eigen::VectorXd& gamma_min;
  double operator()(Eigen::Index r, Eigen::Index c) const {
    const Eigen::Index d = points.rows();
    const Eigen::Index i = c % d;
    switch (c / d) {
      case 0:
        return points(i, r);
      case 1:
        return nominal(i, r);
      case 2:
        return modulated(i, r);
      default:
        return gamma_min[r];
    }
  }
};

}  // namespace

Eigen::MatrixXd ReadPointsCsv(const std::string& path, int dimension) {
  return ParsePointsCsv(ReadTextFile(path), path, dimension);
}

Eigen::MatrixXd ParsePointsCsv(const std::string& text,
                               const std::string& source, int dimension) {
  if (dimension < 1) {
    throw std::invalid_argument("ParsePointsCsv: dimension must be >= 1, got " +
                                std::to_string(dimension));
  }
  const std::vector<std::string> expected = NumberedColumns("x", dimension);
  const std::string expected_header = Join(expected);
  const char* pos = text.data();
  const char* const end = text.data() + text.size();
  if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) pos += 3;  // UTF-8 BOM

  // The header: the first line that is not blank.
  Eigen::Index line_number = 0;
  bool have_header = false;
  while (pos < end && !have_header) {
    const std::string_view line = NextLine(end, &pos);
    ++line_number;
    if (Trim(line).empty()) continue;
    if (line.find('\0') != std::string_view::npos) {
      throw InputError(source, Where(line_number), std::string(kNulProblem));
    }
    if (SplitCommas(line) != expected) {
      throw InputError(
          source, Where(line_number),
          "header must be '" + expected_header + "', got " + Shown(line));
    }
    have_header = true;
  }
  if (!have_header) {
    throw InputError(source, kWholeFile,
                     "empty, expected the header '" + expected_header +
                         "' and one point per line");
  }

  std::vector<PointsChunk> chunks = SplitIntoChunks(pos, end);
  tbb::parallel_for(size_t{0}, chunks.size(), [&](size_t k) {
    ParseChunk(dimension, expected, expected_header, &chunks[k]);
  });
  size_t num_values = 0;
  for (const PointsChunk& chunk : chunks) {
    if (chunk.error) {
      throw InputError(
          source,
          Where(line_number + chunk.error->line + 1) + chunk.error->column,
          chunk.error->problem);
    }
    line_number += chunk.lines;
    num_values += chunk.values.size();
  }
  if (num_values == 0) {
    throw InputError(source, kWholeFile,
                     "no points after the header '" + expected_header + "'");
  }
  Eigen::MatrixXd points(dimension,
                         static_cast<Eigen::Index>(num_values) / dimension);
  double* out = points.data();
  for (const PointsChunk& chunk : chunks) {
    std::copy(chunk.values.begin(), chunk.values.end(), out);
    out += chunk.values.size();
  }
  return points;
}

std::vector<std::string> NumberedColumns(const std::string& prefix, int count) {
  std::vector<std::string> names;
  names.reserve(count);
  for (int i = 1; i <= count; ++i) names.push_back(prefix + std::to_string(i));
  return names;
}

std::string FormatCsv(const std::vector<std::string>& columns,
                      const Eigen::MatrixXd& rows) {
  if (rows.cols() != static_cast<Eigen::Index>(columns.size())) {
    throw std::invalid_argument("FormatCsv: " + std::to_string(rows.cols()) +
                                " values per row for " +
                                std::to_string(columns.size()) + " columns");
  }
  return FormatRows(columns, rows.rows(), 17,
                    [&](Eigen::Index r, Eigen::Index c) { return rows(r, c); });
}

std::string FormatFieldCsv(const Eigen::MatrixXd& points,
                           const Eigen::MatrixXd& nominal,
                           const Eigen::MatrixXd& modulated,
                           const Eigen::VectorXd& gamma_min) {
  CheckFieldTable("FormatFieldCsv", points, nominal, modulated, gamma_min);
  return FormatRows(FieldColumns(points.rows()), points.cols(), 0,
                    FieldValue{points, nominal, modulated, gamma_min});
}

void WriteFieldCsv(AtomicFile& out, const Eigen::MatrixXd& points,
                   const Eigen::MatrixXd& nominal,
                   const Eigen::MatrixXd& modulated,
                   const Eigen::VectorXd& gamma_min) {
  CheckFieldTable("WriteFieldCsv", points, nominal, modulated, gamma_min);
  FormatRowsTo(FieldColumns(points.rows()), points.cols(), 0,
               FieldValue{points, nominal, modulated, gamma_min},
               [&](const char* data, size_t size) { out.Write(data, size); });
}

}  // namespace dsavoid
