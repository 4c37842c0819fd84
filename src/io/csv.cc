#include "dsavoid/io/csv.h"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <utility>

#include <tbb/parallel_for.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include "dsavoid/io/field_io.h"
#include "dsavoid/io/input_error.h"
#include "dsavoid/io/shortest_double.h"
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

// The largest points CSV read, as ReadTextFile's limit for text files.
constexpr std::uint64_t kMaxCsvBytes = std::uint64_t{256} << 20;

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
  Eigen::Index lines = 0;   // lines of text: each holds at most one point
  Eigen::Index first = 0;   // where its points go: lines of earlier chunks
  Eigen::Index points = 0;  // points parsed
  std::optional<LineError> error;
};

// Counts the chunk's lines (a last line without '\n' included).
void CountLines(PointsChunk* chunk) {
  chunk->lines = std::count(chunk->begin, chunk->end, '\n');
  if (chunk->end > chunk->begin && chunk->end[-1] != '\n') ++chunk->lines;
}

// Parses the chunk until its end or its first bad line; point p of the
// chunk goes to out[(chunk->first + p) * stride + c], c < dimension.
void ParseChunk(int dimension, const std::vector<std::string>& expected,
                const std::string& expected_header, double* out,
                Eigen::Index stride, PointsChunk* chunk) {
  double* column = out + chunk->first * stride;
  const char* pos = chunk->begin;
  for (Eigen::Index index = 0; pos < chunk->end; ++index) {
    const std::string_view line = NextLine(chunk->end, &pos);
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
      if (!ParseFiniteNumber(cell, &column[c])) {
        chunk->error = LineError{
            index, ", column " + std::to_string(c + 1),
            expected[c] + " must be a finite number, got " + Shown(cell)};
        return;
      }
    }
    column += stride;
    ++chunk->points;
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

// Parses the points CSV `text` into the memory `allocate(capacity)` returns
// (a pair: the first point's pointer and the doubles from one point to the
// next; room for `capacity` points, an upper bound: one per line) and
// returns the number of points N, stored in its first N columns. Chunks of
// lines are counted, then parsed, in parallel; errors name the first bad
// line of the file.
template <typename Allocate>
Eigen::Index ParsePointsText(std::string_view text, const std::string& source,
                             int dimension, const Allocate& allocate) {
  const std::vector<std::string> expected = NumberedColumns("x", dimension);
  const std::string expected_header = Join(expected);
  const char* pos = text.data();
  const char* const end = text.data() + text.size();
  if (text.substr(0, 3) == "\xEF\xBB\xBF") pos += 3;  // UTF-8 BOM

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
  tbb::parallel_for(size_t{0}, chunks.size(),
                    [&](size_t k) { CountLines(&chunks[k]); });
  Eigen::Index capacity = 0;
  for (PointsChunk& chunk : chunks) {
    chunk.first = capacity;
    capacity += chunk.lines;
  }
  const std::pair<double*, Eigen::Index> out = allocate(capacity);
  tbb::parallel_for(size_t{0}, chunks.size(), [&](size_t k) {
    ParseChunk(dimension, expected, expected_header, out.first, out.second,
               &chunks[k]);
  });
  Eigen::Index num_points = 0;
  for (const PointsChunk& chunk : chunks) {
    if (chunk.error) {
      throw InputError(
          source,
          Where(line_number + chunk.error->line + 1) + chunk.error->column,
          chunk.error->problem);
    }
    line_number += chunk.lines;
    // Blank lines leave gaps: close them (in order, so blocks only move
    // down).
    if (chunk.points > 0 && chunk.first != num_points) {
      std::memmove(
          out.first + num_points * out.second,
          out.first + chunk.first * out.second,
          static_cast<size_t>(chunk.points * out.second) * sizeof(double));
    }
    num_points += chunk.points;
  }
  if (num_points == 0) {
    throw InputError(source, kWholeFile,
                     "no points after the header '" + expected_header + "'");
  }
  return num_points;
}

// Longest number written by WriteNumber ("-2.2250738585072014e-308").
constexpr int kMaxNumberChars = 24;

// `value` with `precision` significant digits (as %.<precision>g), or the
// shortest digits that read back exactly if precision is 0 (the text of
// std::to_chars); -0 as 0. Writes up to kShortestDoubleRoom bytes at `out`.
char* WriteNumber(char* out, double value, int precision) {
  value += 0.0;
  if (precision == 0) return WriteShortestDouble(out, value);
  return std::to_chars(out, out + kShortestDoubleRoom, value,
                       std::chars_format::general, precision)
      .ptr;
}

// The header line, then rows r = 0..num_rows-1 of value(r, c),
// c = 0..columns.size()-1, handed to sink(data, size) in order. Chunks of
// rows are formatted in parallel into a ring of a few buffers, reused (no
// fresh memory per chunk), and handed to the sink in order while later
// chunks are formatted: a TBB pipeline whose last stage is serial in order.
template <typename Value, typename Sink>
void FormatRowsTo(const std::vector<std::string>& columns,
                  Eigen::Index num_rows, int precision, const Value& value,
                  const Sink& sink) {
  const std::string header = Join(columns) + "\n";
  sink(header.data(), header.size());
  if (num_rows == 0) return;
  constexpr Eigen::Index kRowsPerChunk = 1024;
  const Eigen::Index num_columns = static_cast<Eigen::Index>(columns.size());
  const Eigen::Index num_chunks =
      (num_rows + kRowsPerChunk - 1) / kRowsPerChunk;
  // Room for the longest numbers and the scratch bytes WriteNumber may
  // write past the last one.
  const size_t chunk_bytes = static_cast<size_t>(
      std::min(num_rows, kRowsPerChunk) * num_columns * (kMaxNumberChars + 1) +
      kShortestDoubleRoom);
  // At most `slots` chunks are in flight, and chunk k + slots is started
  // only after chunk k went to the sink: chunk k uses slot k % slots.
  const Eigen::Index slots = std::min<Eigen::Index>(
      num_chunks, 2 * tbb::this_task_arena::max_concurrency() + 2);
  LargeBuffer buffers(static_cast<size_t>(slots) * chunk_bytes);
  struct Piece {
    const char* data = nullptr;
    size_t size = 0;
  };
  Eigen::Index next = 0;
  tbb::parallel_pipeline(
      static_cast<size_t>(slots),
      tbb::make_filter<void, Eigen::Index>(
          tbb::filter_mode::serial_in_order,
          [&](tbb::flow_control& control) -> Eigen::Index {
            if (next == num_chunks) {
              control.stop();
              return 0;
            }
            return next++;
          }) &
          tbb::make_filter<Eigen::Index, Piece>(
              tbb::filter_mode::parallel,
              [&](Eigen::Index k) {
                const Eigen::Index first = k * kRowsPerChunk;
                const Eigen::Index last =
                    std::min(num_rows, first + kRowsPerChunk);
                char* const begin = buffers.data() + (k % slots) * chunk_bytes;
                char* out = begin;
                for (Eigen::Index r = first; r < last; ++r) {
                  for (Eigen::Index c = 0; c < num_columns; ++c) {
                    if (c > 0) *out++ = ',';
                    out = WriteNumber(out, value(r, c), precision);
                  }
                  *out++ = '\n';
                }
                return Piece{begin, static_cast<size_t>(out - begin)};
              }) &
          tbb::make_filter<Piece, void>(
              tbb::filter_mode::serial_in_order,
              [&](const Piece& piece) { sink(piece.data, piece.size); }));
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
  Eigen::MatrixXd points;
  const Eigen::Index n =
      ParsePointsText(text, source, dimension, [&](Eigen::Index capacity) {
        points.resize(dimension, capacity);
        return std::pair<double*, Eigen::Index>(points.data(), dimension);
      });
  if (n < points.cols()) points.conservativeResize(dimension, n);
  return points;
}

FieldTable ReadFieldPointsCsv(const std::string& path, int dimension) {
  if (dimension < 1) {
    throw std::invalid_argument(
        "ReadFieldPointsCsv: dimension must be >= 1, got " +
        std::to_string(dimension));
  }
  const LargeBuffer text = ReadFileIntoLargeBuffer(path, kMaxCsvBytes);
  FieldTable table;
  const Eigen::Index n = ParsePointsText(
      std::string_view(text.data(), text.size()), path, dimension,
      [&](Eigen::Index capacity) {
        table = FieldTable(dimension, capacity);
        return std::pair<double*, Eigen::Index>(table.data(), table.stride());
      });
  table.Shrink(n);
  return table;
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

void WriteFieldTableCsv(AtomicFile& out, const FieldTable& table) {
  const double* const values = table.data();
  const Eigen::Index stride = table.stride();
  FormatRowsTo(
      FieldColumns(table.dimension()), table.size(), 0,
      [&](Eigen::Index r, Eigen::Index c) { return values[r * stride + c]; },
      [&](const char* data, size_t size) { out.Write(data, size); });
}

}  // namespace dsavoid
