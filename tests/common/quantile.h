#pragma once
// The q-quantile of a sample (nearest rank), for the tables tests print.

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace dsavoid {
namespace testing {

// The element of rank round(q (n - 1)) of the sorted sample; NaN if empty.
inline double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t k = std::min(
      v.size() - 1,
      static_cast<std::size_t>(std::floor(q * double(v.size() - 1) + 0.5)));
  return v[k];
}

}  // namespace testing
}  // namespace dsavoid
