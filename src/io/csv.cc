#include "dsavoid/io/csv.h"

#include <cstdio>
#include <stdexcept>

#include "dsavoid/io/input_error.h"
#include "dsavoid/io/text_file.h"
#include "dsavoid/io/yaml_field.h"

namespace dsavoid {
namespace {

std::string Trim(const std::string& text) {
  const size_t begin = text.find_first_not_of(" \t");
  if (begin == std::string::npos) return "";
  const size_t end = text.find_last_not_of(" \t");
  return text.substr(begin, end - begin + 1);
}

std::vector<std::string> SplitCommas(const std::string& line) {
  std::vector<std::string> cells;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    cells.push_back(Trim(line.substr(start, comma - start)));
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

std::string Shown(const std::string& text) {
  constexpr size_t kMaxShown = 40;
  return "'" +
         (text.size() <= kMaxShown ? text : text.substr(0, kMaxShown) + "...") +
         "'";
}

std::string Where(int line) { return "line " + std::to_string(line); }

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
  size_t pos = 0;
  if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) pos = 3;  // UTF-8 BOM

  std::vector<double> values;
  bool have_header = false;
  int line_number = 0;
  while (pos < text.size()) {
    const size_t newline = text.find('\n', pos);
    std::string line = text.substr(
        pos, newline == std::string::npos ? std::string::npos : newline - pos);
    pos = newline == std::string::npos ? text.size() : newline + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (Trim(line).empty()) continue;
    if (line.find('\0') != std::string::npos) {
      throw InputError(source, Where(line_number),
                       "contains a NUL byte (not a text CSV file)");
    }
    const std::vector<std::string> cells = SplitCommas(line);
    if (!have_header) {
      if (cells != expected) {
        throw InputError(
            source, Where(line_number),
            "header must be '" + expected_header + "', got " + Shown(line));
      }
      have_header = true;
      continue;
    }
    if (static_cast<int>(cells.size()) != dimension) {
      throw InputError(source, Where(line_number),
                       "expected " + std::to_string(dimension) + " values (" +
                           expected_header + "), got " +
                           std::to_string(cells.size()));
    }
    for (int c = 0; c < dimension; ++c) {
      double value = 0.0;
      if (!ParseFiniteNumber(cells[c], &value)) {
        throw InputError(
            source, Where(line_number) + ", column " + std::to_string(c + 1),
            expected[c] + " must be a finite number, got " + Shown(cells[c]));
      }
      values.push_back(value);
    }
  }
  if (!have_header) {
    throw InputError(source, kWholeFile,
                     "empty, expected the header '" + expected_header +
                         "' and one point per line");
  }
  if (values.empty()) {
    throw InputError(source, kWholeFile,
                     "no points after the header '" + expected_header + "'");
  }
  const Eigen::Index count =
      static_cast<Eigen::Index>(values.size()) / dimension;
  return Eigen::Map<const Eigen::MatrixXd>(values.data(), dimension, count);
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
  std::string out = Join(columns) + "\n";
  char buffer[32];
  for (Eigen::Index r = 0; r < rows.rows(); ++r) {
    for (Eigen::Index c = 0; c < rows.cols(); ++c) {
      // + 0.0 writes -0 as 0.
      std::snprintf(buffer, sizeof(buffer), "%.17g", rows(r, c) + 0.0);
      if (c > 0) out += ',';
      out += buffer;
    }
    out += '\n';
  }
  return out;
}

std::string FormatFieldCsv(const Eigen::MatrixXd& points,
                           const Eigen::MatrixXd& nominal,
                           const Eigen::MatrixXd& modulated,
                           const Eigen::VectorXd& gamma_min) {
  const Eigen::Index d = points.rows();
  const Eigen::Index n = points.cols();
  if (nominal.rows() != d || nominal.cols() != n || modulated.rows() != d ||
      modulated.cols() != n || gamma_min.size() != n) {
    throw std::invalid_argument(
        "FormatFieldCsv: points, nominal, modulated must be d x N and "
        "gamma_min N");
  }
  std::vector<std::string> columns = NumberedColumns("x", d);
  for (const char* prefix : {"f", "v"}) {
    for (const std::string& name : NumberedColumns(prefix, d)) {
      columns.push_back(name);
    }
  }
  columns.push_back("gamma_min");
  Eigen::MatrixXd rows(n, 3 * d + 1);
  rows.leftCols(d) = points.transpose();
  rows.middleCols(d, d) = nominal.transpose();
  rows.middleCols(2 * d, d) = modulated.transpose();
  rows.col(3 * d) = gamma_min;
  return FormatCsv(columns, rows);
}

}  // namespace dsavoid
