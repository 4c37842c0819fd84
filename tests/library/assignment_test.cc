// The assignment solver against brute force.

#include "dsavoid/library/assignment.h"

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace dsavoid {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Best {
  int count = -1;
  double cost = 0.0;
};

// Every partial injective map of rows to allowed columns: the largest
// count, then the smallest cost.
void BruteForce(const Eigen::MatrixXd& c, int row, std::vector<char>* used,
                int count, double cost, Best* best) {
  if (row == c.rows()) {
    if (count > best->count || (count == best->count && cost < best->cost)) {
      best->count = count;
      best->cost = cost;
    }
    return;
  }
  BruteForce(c, row + 1, used, count, cost, best);  // row left unassigned
  for (int j = 0; j < c.cols(); ++j) {
    if ((*used)[j] || !std::isfinite(c(row, j))) continue;
    (*used)[j] = 1;
    BruteForce(c, row + 1, used, count + 1, cost + c(row, j), best);
    (*used)[j] = 0;
  }
}

void ExpectConsistent(const Eigen::MatrixXd& c, const Assignment& a) {
  ASSERT_EQ(a.row_to_col.size(), static_cast<size_t>(c.rows()));
  ASSERT_EQ(a.col_to_row.size(), static_cast<size_t>(c.cols()));
  int count = 0;
  double total = 0.0;
  for (int i = 0; i < c.rows(); ++i) {
    const int j = a.row_to_col[i];
    if (j < 0) continue;
    ASSERT_LT(j, c.cols());
    EXPECT_EQ(a.col_to_row[j], i);
    EXPECT_TRUE(std::isfinite(c(i, j)));
    ++count;
    total += c(i, j);
  }
  EXPECT_EQ(count, a.num_assigned);
  EXPECT_NEAR(total, a.total_cost, 1e-9);
}

TEST(AssignmentTest, SquareTextbookCase) {
  Eigen::MatrixXd c(3, 3);
  c << 4, 1, 3,  //
      2, 0, 5,   //
      3, 2, 2;
  const Assignment a = SolveAssignment(c);
  EXPECT_THAT(a.row_to_col, ::testing::ElementsAre(1, 0, 2));
  EXPECT_EQ(a.num_assigned, 3);
  EXPECT_DOUBLE_EQ(a.total_cost, 5.0);
}

TEST(AssignmentTest, EmptyAndAllForbidden) {
  EXPECT_EQ(SolveAssignment(Eigen::MatrixXd(0, 4)).num_assigned, 0);
  const Assignment a = SolveAssignment(Eigen::MatrixXd::Constant(2, 3, kInf));
  EXPECT_EQ(a.num_assigned, 0);
  EXPECT_THAT(a.row_to_col, ::testing::ElementsAre(-1, -1));
  EXPECT_THAT(a.col_to_row, ::testing::ElementsAre(-1, -1, -1));
}

// One more allowed pair beats a much cheaper assignment of fewer pairs.
TEST(AssignmentTest, CardinalityBeforeCost) {
  Eigen::MatrixXd c(2, 2);
  c << 0, 1000,  //
      0, kInf;
  const Assignment a = SolveAssignment(c);
  EXPECT_EQ(a.num_assigned, 2);
  EXPECT_THAT(a.row_to_col, ::testing::ElementsAre(1, 0));
  EXPECT_DOUBLE_EQ(a.total_cost, 1000.0);
}

TEST(AssignmentTest, MatchesBruteForceOnRandomRectangularMatrices) {
  std::mt19937 rng(20261216);
  std::uniform_int_distribution<int> size(1, 6);
  std::uniform_real_distribution<double> value(-5.0, 20.0);
  std::bernoulli_distribution forbidden(0.3);
  for (int trial = 0; trial < 400; ++trial) {
    const int n = size(rng);
    const int m = size(rng);
    Eigen::MatrixXd c(n, m);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < m; ++j) {
        c(i, j) = forbidden(rng) ? kInf : value(rng);
      }
    }
    const Assignment a = SolveAssignment(c);
    ExpectConsistent(c, a);
    std::vector<char> used(m, 0);
    Best best;
    BruteForce(c, 0, &used, 0, 0.0, &best);
    ASSERT_EQ(a.num_assigned, best.count) << "trial " << trial << "\n" << c;
    ASSERT_NEAR(a.total_cost, best.cost, 1e-9) << "trial " << trial << "\n"
                                               << c;
  }
}

TEST(AssignmentTest, RejectsNanAndMinusInfinity) {
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(2, 2);
  c(1, 0) = std::nan("");
  EXPECT_THAT([&] { SolveAssignment(c); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("i, j, value = 1, 0, nan")));
  c(1, 0) = -kInf;
  EXPECT_THROW(SolveAssignment(c), std::invalid_argument);
}

}  // namespace
}  // namespace dsavoid
