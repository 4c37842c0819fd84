#pragma once
// Shared helpers of the sim tests.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dsavoid/core/obstacle.h"
#include "dsavoid/core/superellipsoid.h"

namespace dsavoid {
namespace testing {

// The what() of the exception `fn` throws as E, or "(no exception)".
template <typename E>
std::string ErrorOf(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const E& e) {
    return e.what();
  }
  return "(no exception)";
}

inline Eigen::VectorXd V(std::initializer_list<double> values) {
  Eigen::VectorXd v(values.size());
  int i = 0;
  for (double value : values) v[i++] = value;
  return v;
}

// The asymmetric obstacle of paper Fig. 4: (x1/1)^2 + (x2/2)^2 for x1 > 0,
// (x1/3)^4 + (x2/2)^2 elsewhere.
inline Obstacle<2> Fig4Obstacle() {
  return Obstacle<2>(std::make_unique<Superellipsoid>(
      std::vector<double>{1, 2}, std::vector<double>{1, 1},
      std::vector<double>{3, 2}, std::vector<double>{2, 1}));
}

// The Fig. 4 obstacle alone, as a list.
inline std::vector<Obstacle<2>> Fig4Obstacles() {
  std::vector<Obstacle<2>> obstacles;
  obstacles.push_back(Fig4Obstacle());
  return obstacles;
}

}  // namespace testing
}  // namespace dsavoid
