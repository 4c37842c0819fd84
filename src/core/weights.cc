#include "dsavoid/core/weights.h"

#include <limits>

namespace dsavoid {

void InverseGaps(const double* gap, int count, double* inverse_gap) {
  for (int i = 0; i < count; ++i) {
    inverse_gap[i] =
        gap[i] > 0.0 ? 1.0 / gap[i] : std::numeric_limits<double>::infinity();
  }
}

double Weight(const double* gap, const double* inverse_gap, int count, int k) {
  const double g_k = gap[k];
  if (g_k == 0.0) {
    // On boundary k: every factor is g_i / g_i = 1, except the 0/0 ones.
    double omega = 1.0;
    for (int i = 0; i < count; ++i) {
      if (i != k && gap[i] == 0.0) omega *= 0.5;
    }
    return omega;
  }
  double denominator = 1.0;
  for (int i = 0; i < count; ++i) {
    if (i != k) denominator *= 1.0 + g_k * inverse_gap[i];
  }
  return 1.0 / denominator;  // +inf -> 0
}

}  // namespace dsavoid
