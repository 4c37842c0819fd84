#include "dsavoid/library/assignment.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "dsavoid/core/check.h"

namespace dsavoid {
namespace {

// Complete assignment of every row of the n x m matrix `c` (n <= m, all
// entries finite) to distinct columns, minimising the sum. Returns
// row_to_col. Rows are added one at a time; each addition is a Dijkstra
// search over columns on reduced costs c(i, j) - u(i) - v(j) >= 0, ending
// at a free column, followed by augmentation along the path found.
std::vector<int> CompleteAssignment(const Eigen::MatrixXd& c) {
  const int n = static_cast<int>(c.rows());
  const int m = static_cast<int>(c.cols());
  const double kInf = std::numeric_limits<double>::infinity();
  // Index 0 of the column arrays is a virtual column holding the row being
  // inserted; rows are numbered from 1 in `row_of`.
  std::vector<double> u(n + 1, 0.0), v(m + 1, 0.0), min_slack(m + 1);
  std::vector<int> row_of(m + 1, 0), previous(m + 1, 0);
  std::vector<char> visited(m + 1);
  for (int row = 1; row <= n; ++row) {
    row_of[0] = row;
    int column = 0;
    std::fill(min_slack.begin(), min_slack.end(), kInf);
    std::fill(visited.begin(), visited.end(), 0);
    do {
      visited[column] = 1;
      const int i = row_of[column];
      double delta = kInf;
      int next = 0;
      for (int j = 1; j <= m; ++j) {
        if (visited[j]) continue;
        const double reduced = c(i - 1, j - 1) - u[i] - v[j];
        if (reduced < min_slack[j]) {
          min_slack[j] = reduced;
          previous[j] = column;
        }
        if (min_slack[j] < delta) {
          delta = min_slack[j];
          next = j;
        }
      }
      for (int j = 0; j <= m; ++j) {
        if (visited[j]) {
          u[row_of[j]] += delta;
          v[j] -= delta;
        } else {
          min_slack[j] -= delta;
        }
      }
      column = next;
    } while (row_of[column] != 0);
    // Augment: shift the rows back along the path to the virtual column.
    while (column != 0) {
      const int before = previous[column];
      row_of[column] = row_of[before];
      column = before;
    }
  }
  std::vector<int> row_to_col(n, -1);
  for (int j = 1; j <= m; ++j) {
    if (row_of[j] != 0) row_to_col[row_of[j] - 1] = j - 1;
  }
  return row_to_col;
}

}  // namespace

Assignment SolveAssignment(const Eigen::Ref<const Eigen::MatrixXd>& cost) {
  const int n = static_cast<int>(cost.rows());
  const int m = static_cast<int>(cost.cols());
  Assignment result;
  result.row_to_col.assign(n, -1);
  result.col_to_row.assign(m, -1);
  if (n == 0 || m == 0) return result;

  const double kInf = std::numeric_limits<double>::infinity();
  double c_min = kInf;
  double c_max = -kInf;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < m; ++j) {
      const double value = cost(i, j);
      DSAVOID_THROW_UNLESS(std::isfinite(value) || value == kInf, i, j, value);
      if (std::isfinite(value)) {
        c_min = std::min(c_min, value);
        c_max = std::max(c_max, value);
      }
    }
  }
  if (!std::isfinite(c_min)) return result;  // every pair forbidden

  // Shifted to >= 0; the shift is the same for every assignment of equal
  // size, and the big cost makes size matter first.
  const bool transpose = n > m;
  const int rows = transpose ? m : n;
  const double big = (rows + 1) * (c_max - c_min) + 1.0;
  Eigen::MatrixXd c(rows, transpose ? n : m);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < m; ++j) {
      const double value = cost(i, j);
      const double shifted = std::isfinite(value) ? value - c_min : big;
      if (transpose) {
        c(j, i) = shifted;
      } else {
        c(i, j) = shifted;
      }
    }
  }
  const std::vector<int> matched = CompleteAssignment(c);
  for (int r = 0; r < rows; ++r) {
    const int i = transpose ? matched[r] : r;
    const int j = transpose ? r : matched[r];
    if (i < 0 || j < 0 || !std::isfinite(cost(i, j))) continue;
    result.row_to_col[i] = j;
    result.col_to_row[j] = i;
    ++result.num_assigned;
    result.total_cost += cost(i, j);
  }
  return result;
}

}  // namespace dsavoid
