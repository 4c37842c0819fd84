#include "dsavoid/core/weights.h"

#include <random>
#include <vector>

#include <limits>

#include <gtest/gtest.h>

namespace dsavoid {
namespace {

// Every weight of Eq. (25) for the gaps g.
std::vector<double> Weights(const std::vector<double>& g) {
  std::vector<double> inverse(g.size()), omega(g.size());
  InverseGaps(g.data(), static_cast<int>(g.size()), inverse.data());
  for (size_t k = 0; k < g.size(); ++k) {
    omega[k] = Weight(g.data(), inverse.data(), static_cast<int>(g.size()),
                      static_cast<int>(k));
  }
  return omega;
}

TEST(WeightsTest, SingleObstacleHasWeightOne) {
  EXPECT_EQ(Weights({3.5})[0], 1.0);
  EXPECT_EQ(Weights({0.0})[0], 1.0);
}

TEST(WeightsTest, OneOnOwnBoundaryZeroForOthers) {
  // Eq. (25): on obstacle k's boundary omega_k = 1, omega_i = 0.
  const std::vector<double> g = {0.7, 0.0, 2.0, 1e300};
  const std::vector<double> omega = Weights(g);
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
    const std::vector<double> omega_all = Weights(g);
    for (int k = 0; k < 5; ++k) {
      double expected = 1.0;
      for (int i = 0; i < 5; ++i) {
        if (i != k) expected *= g[i] / (g[k] + g[i]);
      }
      const double omega = omega_all[k];
      EXPECT_NEAR(omega, expected, 1e-14);
      EXPECT_GE(omega, 0.0);
      EXPECT_LE(omega, 1.0);
    }
  }
}

TEST(WeightsTest, TwoBoundariesAtOnceGiveTheBisectorLimit) {
  const std::vector<double> omega = Weights({0.0, 0.0, 1.0});
  EXPECT_EQ(omega[0], 0.5);
  EXPECT_EQ(omega[2], 0.0);
}

TEST(WeightsTest, HugeValuesStayFinite) {
  EXPECT_EQ(Weights({1e300, 1e300})[0], 0.5);
  // gap_k / gap_i overflows: the correct limit 0, not NaN.
  const std::vector<double> omega = Weights({1e300, 1e-300});
  EXPECT_EQ(omega[0], 0.0);
  EXPECT_EQ(omega[1], 1.0);
}

}  // namespace
}  // namespace dsavoid
