#pragma once
/// @file
/// The table of `dsavoid field` read from and written to files without
/// intermediate copies: the points are parsed (CSV) or read (.npy) straight
/// into the table, the batch evaluation writes into it, and the writers
/// format (CSV) or write (.npy) it from there.
///
/// The table is (3d + 1) x N doubles, column major: column j is row j of the
/// output, x_j (d), f_j (d), v_j (d), gamma_min_j, i.e. the memory of the
/// C-order (N, 3d + 1) array of `--format npy`. Its memory comes from the
/// OS in 2 MiB-aligned pages with transparent huge pages requested: on a
/// virtual machine a fresh 4 KiB page costs microseconds to fault in, and
/// the tables of millions of points would otherwise spend more time there
/// than in the evaluation (docs/performance.md).

#include <cstddef>
#include <string>

#include <Eigen/Core>

#include "dsavoid/io/atomic_file.h"

namespace dsavoid {

/// The (3d + 1) x N table of `dsavoid field` (see the file comment).
class FieldTable {
 public:
  /// Points of dimension d as a strided view of the table's first d rows.
  using PointsMap = Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<>>;
  using ConstPointsMap =
      Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>>;

  FieldTable() = default;
  /// A table of `dimension` >= 1 and `size` >= 0 points of unspecified
  /// values.
  /// @throws std::invalid_argument on a bad dimension or size;
  ///   std::bad_alloc if the memory cannot be mapped.
  FieldTable(int dimension, Eigen::Index size);
  FieldTable(FieldTable&& other) noexcept;
  FieldTable& operator=(FieldTable&& other) noexcept;
  FieldTable(const FieldTable&) = delete;
  FieldTable& operator=(const FieldTable&) = delete;
  ~FieldTable();

  int dimension() const { return dimension_; }
  /// N, the number of points (columns).
  Eigen::Index size() const { return size_; }
  /// 3d + 1: doubles from one point's column to the next.
  Eigen::Index stride() const { return 3 * Eigen::Index{dimension_} + 1; }
  /// Keeps the first `size` <= size() points.
  /// @throws std::invalid_argument if size is negative or above size().
  void Shrink(Eigen::Index size);

  double* data() { return data_; }
  const double* data() const { return data_; }
  /// x_j as column j of a d x N matrix (rows 0..d-1 of the table).
  PointsMap points() {
    return PointsMap(data_, dimension_, size_, Eigen::OuterStride<>(stride()));
  }
  ConstPointsMap points() const {
    return ConstPointsMap(data_, dimension_, size_,
                          Eigen::OuterStride<>(stride()));
  }
  /// Row r of the table: the start of every point's x (r < d), f
  /// (d <= r < 2d), v (2d <= r < 3d) or gamma_min (r = 3d).
  double* row(Eigen::Index r) { return data_ + r; }

 private:
  void Release();

  int dimension_ = 0;
  Eigen::Index size_ = 0;
  double* data_ = nullptr;
  void* mapping_ = nullptr;
  std::size_t mapping_bytes_ = 0;
};

/// Reads a points CSV (the format of ReadPointsCsv: same checks, same
/// messages) into the points of a table; f, v and gamma_min are left
/// unspecified. The file is read with one read into huge pages and parsed
/// in parallel chunks straight into the table.
/// @throws InputError as ReadPointsCsv.
FieldTable ReadFieldPointsCsv(const std::string& path, int dimension);

/// Reads an (N, d) .npy file (the format of ReadPointsNpy: same checks,
/// same messages) into the points of a table, with one read.
/// @throws InputError as ReadPointsNpy.
FieldTable ReadFieldPointsNpy(const std::string& path, int dimension);

/// The table as FormatFieldCsv's text (same bytes) written to `out`: rows
/// are formatted in parallel chunks into a few reused buffers and written
/// in order while the next chunks are formatted.
/// @throws InputError if a write fails (`out` is then discarded).
void WriteFieldTableCsv(AtomicFile& out, const FieldTable& table);

/// The table as FormatFieldNpy's bytes (same bytes): the header, then the
/// table's memory in one write.
/// @throws InputError if a write fails (`out` is then discarded).
void WriteFieldTableNpy(AtomicFile& out, const FieldTable& table);

}  // namespace dsavoid
