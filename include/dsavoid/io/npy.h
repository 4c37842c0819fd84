#pragma once
/// @file
/// NumPy .npy files (format version 1.0) of float64 tables: points in,
/// `dsavoid field` tables out, for users who move millions of points.
///
/// Only one layout is read or written: little-endian float64 (`'<f8'`), C
/// order (`fortran_order: False`), a 2-D shape (N, columns). The reader is
/// strict: a bad magic string, another version, dtype, Fortran order, a
/// shape that is not (N, d) with N >= 1, missing or extra data bytes and
/// non-finite values are errors naming the file.

#include <string>

#include <Eigen/Core>

namespace dsavoid {

/// Reads an (N, d) .npy file of points, d = `dimension`.
/// @return d x N, one point per column (row j of the file is column j).
/// @throws InputError `<path>: <where>: <problem>`, `<where>` being
///   `(file)`, `header` or `row R, column C` (1-based) for a non-finite
///   value.
Eigen::MatrixXd ReadPointsNpy(const std::string& path, int dimension);

/// ReadPointsNpy on bytes already in memory; `source` names them in errors.
/// @throws InputError as ReadPointsNpy.
Eigen::MatrixXd ParsePointsNpy(const std::string& bytes,
                               const std::string& source, int dimension);

/// The preamble and header of a .npy file of shape (rows, cols), padded so
/// that the data start at a multiple of 64 bytes: write this, then
/// rows x cols doubles in C order (for a column-major Eigen matrix M of
/// cols x rows, its memory M.data()).
/// @throws std::invalid_argument on a negative size.
std::string NpyHeader(Eigen::Index rows, Eigen::Index cols);

/// A .npy file of shape (rows.rows(), rows.cols()), values in C order.
std::string FormatNpy(const Eigen::MatrixXd& rows);

/// The `dsavoid field` table as .npy (`dsavoid field` itself writes
/// NpyHeader and its table's memory, without this copy): shape (N, 3d + 1),
/// columns as the CSV (x1..xd, f1..fd, v1..vd, gamma_min). Arguments as
/// FormatFieldCsv.
/// @throws std::invalid_argument on inconsistent sizes.
std::string FormatFieldNpy(const Eigen::MatrixXd& points,
                           const Eigen::MatrixXd& nominal,
                           const Eigen::MatrixXd& modulated,
                           const Eigen::VectorXd& gamma_min);

}  // namespace dsavoid
