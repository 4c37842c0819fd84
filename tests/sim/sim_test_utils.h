#pragma once
// Shared helpers of the sim tests.

#include <functional>
#include <string>

#include <Eigen/Core>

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

}  // namespace testing
}  // namespace dsavoid
