#include "perception/lexicographic_less.h"

#include <algorithm>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/Core>

namespace dsavoid {
namespace {

TEST(LexicographicLessTest, ComparesXThenYThenZ) {
  const LexicographicLess less;
  EXPECT_TRUE(less(Eigen::Vector3d(0, 9, 9), Eigen::Vector3d(1, 0, 0)));
  EXPECT_TRUE(less(Eigen::Vector3d(1, 0, 9), Eigen::Vector3d(1, 1, 0)));
  EXPECT_TRUE(less(Eigen::Vector3d(1, 1, 0), Eigen::Vector3d(1, 1, 0.5)));
  EXPECT_FALSE(less(Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(1, 1, 1)));
  EXPECT_FALSE(less(Eigen::Vector3d(2, 0, 0), Eigen::Vector3d(1, 5, 5)));
  EXPECT_TRUE(less(Eigen::Vector3i(0, 2, 5), Eigen::Vector3i(0, 3, 1)));
  EXPECT_FALSE(less(Eigen::Vector3i(0, 3, 1), Eigen::Vector3i(0, 2, 5)));
}

TEST(LexicographicLessTest, SortsTriangles) {
  std::vector<Eigen::Vector3i> triangles = {
      {2, 0, 1}, {0, 2, 3}, {0, 1, 2}, {1, 0, 0}, {0, 1, 1}};
  std::sort(triangles.begin(), triangles.end(), LexicographicLess());
  const std::vector<Eigen::Vector3i> sorted = {
      {0, 1, 1}, {0, 1, 2}, {0, 2, 3}, {1, 0, 0}, {2, 0, 1}};
  EXPECT_EQ(triangles, sorted);
}

}  // namespace
}  // namespace dsavoid
