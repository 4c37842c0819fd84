#pragma once
/// @file
/// Multi-obstacle weighting coefficients omega_k (paper Eq. 25, Table 1 a.3).

namespace dsavoid {

/// omega_k = prod_{i != k} (G_i - 1) / ((G_k - 1) + (G_i - 1)), Eq. (25),
/// for obstacle k among `count` obstacles, given `gamma_minus_one[i]` =
/// max(Gamma_i, 1) - 1 >= 0 (each Gamma clamped to >= 1 first, and to
/// kGammaMax, so every sum stays finite). omega = 1 for a single obstacle.
///
/// Policies where Eq. (25) is 0/0 (both Gamma_k = Gamma_i = 1, i.e. the point
/// lies on two boundaries at once): that factor is taken as 1/2, its limit
/// along the bisector. The Modulator never reaches it: it treats such
/// contact points separately (see Modulator).
///
/// Result in [0, 1]; O(count). Allocates nothing.
double Weight(const double* gamma_minus_one, int count, int k);

/// All weights omega_0..omega_{count-1}; O(count^2).
void ComputeWeights(const double* gamma_minus_one, int count, double* omega);

}  // namespace dsavoid
