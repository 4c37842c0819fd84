#include "dsavoid/core/weights.h"

namespace dsavoid {

double Weight(const double* gamma_minus_one, int count, int k) {
  const double g_k = gamma_minus_one[k];
  double omega = 1.0;
  for (int i = 0; i < count && omega > 0.0; ++i) {
    if (i == k) continue;
    const double g_i = gamma_minus_one[i];
    const double denominator = g_k + g_i;
    omega *= denominator > 0.0 ? g_i / denominator : 0.5;
  }
  return omega;
}

void ComputeWeights(const double* gamma_minus_one, int count, double* omega) {
  for (int k = 0; k < count; ++k) {
    omega[k] = Weight(gamma_minus_one, count, k);
  }
}

}  // namespace dsavoid
