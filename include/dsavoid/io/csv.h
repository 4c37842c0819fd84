#pragma once
/// @file
/// CSV files of points (input) and of numeric tables (output, e.g. the
/// modulated field of `dsavoid field`).
///
/// Points CSV: a header line that is exactly `x1,x2,...,xd` (d = the scene
/// dimension), then one point per line with exactly d finite numbers.
/// Spaces around values, CRLF line ends, a UTF-8 byte-order mark and empty
/// lines are tolerated; quotes, missing or extra columns, words, `nan` and
/// `inf` are errors, as is a file with no points.
///
/// Parsing and formatting run on TBB threads in chunks of lines; results and
/// error messages (the first bad line of the file) do not depend on it.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "dsavoid/io/atomic_file.h"

namespace dsavoid {

/// Reads a points CSV of dimension `dimension`.
/// @return d x N, one point per column (in file order).
/// @throws InputError `<path>: <where>: <problem>` where `<where>` is
///   `(file)`, `line L` or `line L, column C`.
Eigen::MatrixXd ReadPointsCsv(const std::string& path, int dimension);

/// ReadPointsCsv on text already in memory; `source` names it in errors.
/// @throws InputError as ReadPointsCsv.
Eigen::MatrixXd ParsePointsCsv(const std::string& text,
                               const std::string& source, int dimension);

/// `prefix1,prefix2,...,prefix<count>` names, e.g. ("x", 3) -> x1, x2, x3.
std::vector<std::string> NumberedColumns(const std::string& prefix, int count);

/// A CSV table: the header line, then one line per row of `rows`
/// (N x columns.size()), every number with 17 significant digits (%.17g;
/// -0 as 0, non-finite values as `inf`, `-inf`, `nan`).
/// @throws std::invalid_argument if rows.cols() != columns.size().
std::string FormatCsv(const std::vector<std::string>& columns,
                      const Eigen::MatrixXd& rows);

/// The output of `dsavoid field`: header `x1..xd,f1..fd,v1..vd,gamma_min`,
/// one row per point. `points`, `nominal`, `modulated` are d x N (one point
/// per column); `gamma_min` has N entries. Every number with the shortest
/// digits that read back exactly (std::to_chars: 0.1 as `0.1`, 1/3 as
/// `0.3333333333333333`, 1e-7 as `1e-07`; -0 as 0, `inf`, `-inf`, `nan`).
/// @throws std::invalid_argument on inconsistent sizes.
std::string FormatFieldCsv(const Eigen::MatrixXd& points,
                           const Eigen::MatrixXd& nominal,
                           const Eigen::MatrixXd& modulated,
                           const Eigen::VectorXd& gamma_min);

/// FormatFieldCsv's text written to `out` piece by piece (parallel chunks
/// of rows, in order), without building the whole text in memory.
/// @throws std::invalid_argument on inconsistent sizes; InputError if a
///   write fails (`out` is then discarded).
void WriteFieldCsv(AtomicFile& out, const Eigen::MatrixXd& points,
                   const Eigen::MatrixXd& nominal,
                   const Eigen::MatrixXd& modulated,
                   const Eigen::VectorXd& gamma_min);

}  // namespace dsavoid
