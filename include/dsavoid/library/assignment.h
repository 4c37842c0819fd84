#pragma once
/// @file
/// Minimum-cost assignment of rows to columns of a rectangular cost matrix
/// (the linear assignment problem), with forbidden pairs: the association
/// step of the tracker.

#include <vector>

#include <Eigen/Core>

namespace dsavoid {

/// The result of SolveAssignment.
struct Assignment {
  /// row_to_col[i]: the column assigned to row i, or -1.
  std::vector<int> row_to_col;
  /// col_to_row[j]: the row assigned to column j, or -1.
  std::vector<int> col_to_row;
  /// Number of assigned pairs (each of finite cost).
  int num_assigned = 0;
  /// Sum of the costs of the assigned pairs.
  double total_cost = 0.0;
};

/// Solves the rectangular linear assignment problem for the n x m matrix
/// `cost`: an entry of +infinity forbids that pair (gating). Among the
/// assignments that use allowed pairs only, returns one with
///   1. the largest number of assigned pairs, min(n, m) if the allowed
///      pairs permit, and, among those,
///   2. the smallest total cost sum_i cost(i, row_to_col[i]).
///
/// Method: the shortest-augmenting-path Hungarian algorithm with row and
/// column potentials (Kuhn-Munkres in the Jonker-Volgenant form), O(n^2 m)
/// for n <= m (the matrix is transposed otherwise). Forbidden entries are
/// replaced by a big cost M = (min(n, m) + 1) (c_max - c_min) + 1 that
/// makes one more allowed pair always worth more than any cost difference,
/// then dropped from the result.
///
/// Costs may be negative. Allocates O(n + m) (not for a hot path).
/// @throws std::invalid_argument on NaN or -infinity entries.
Assignment SolveAssignment(const Eigen::Ref<const Eigen::MatrixXd>& cost);

}  // namespace dsavoid
