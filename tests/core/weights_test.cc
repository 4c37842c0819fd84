#include "dsavoid/core/weights.h"

#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace dsavoid {
namespace {

TEST(WeightsTest, SingleObstacleHasWeightOne) {
  const double g = 3.5;
  EXPECT_EQ(Weight(&g, 1, 0), 1.0);
}

TEST(WeightsTest, OneOnOwnBoundaryZeroForOthers) {
  // Eq. (25): on obstacle k's boundary omega_k = 1, omega_i = 0.
  const std::vector<double> g = {0.7, 0.0, 2.0, 1e300};
  std::vector<double> omega(g.size());
  ComputeWeights(g.data(), 4, omega.data());
  EXPECT_EQ(omega[1], 1.0);
  EXPECT_EQ(omega[0], 0.0);
  EXPECT_EQ(omega[2], 0.0);
  EXPECT_EQ(omega[3], 0.0);
}

TEST(WeightsTest, MatchesEquation25AndStaysInUnitInterval) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 5.0);
  for (int trial = 0; trial < 100; ++trial) {
    std::vector<double> g(5);
    for (double& v : g) v = u(rng);
    for (int k = 0; k < 5; ++k) {
      double expected = 1.0;
      for (int i = 0; i < 5; ++i) {
        if (i != k) expected *= g[i] / (g[k] + g[i]);
      }
      const double omega = Weight(g.data(), 5, k);
      EXPECT_NEAR(omega, expected, 1e-15);
      EXPECT_GE(omega, 0.0);
      EXPECT_LE(omega, 1.0);
    }
  }
}

TEST(WeightsTest, TwoBoundariesAtOnceGiveTheBisectorLimit) {
  const std::vector<double> g = {0.0, 0.0, 1.0};
  EXPECT_EQ(Weight(g.data(), 3, 0), 0.5);
  EXPECT_EQ(Weight(g.data(), 3, 2), 0.0);
}

TEST(WeightsTest, HugeValuesStayFinite) {
  const std::vector<double> g = {1e300, 1e300};
  EXPECT_EQ(Weight(g.data(), 2, 0), 0.5);
}

}  // namespace
}  // namespace dsavoid
