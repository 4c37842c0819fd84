#pragma once
/// @file
/// Multi-obstacle weighting coefficients omega_k (paper Eq. 25, Table 1 a.3).

namespace dsavoid {

/// omega_k = prod_{i != k} (G_i - 1) / ((G_k - 1) + (G_i - 1)), Eq. (25),
/// for obstacle k among `count` obstacles, given the gaps
/// `gap[i]` = max(Gamma_i, 1) - 1 >= 0 (each Gamma clamped to >= 1 first,
/// and to kGammaMax) and their inverses `inverse_gap[i]` = 1 / gap[i]
/// (+inf for a zero gap; see InverseGaps).
///
/// Evaluated as omega_k = 1 / prod_{i != k} (1 + gap_k / gap_i): one
/// division per weight, and an overflow of the product gives the correct
/// limit omega_k = 0. omega = 1 for a single obstacle.
///
/// Policy where Eq. (25) is 0/0 (gap_k = gap_i = 0: the point lies on two
/// boundaries at once): that factor is taken as 1/2, its limit along the
/// bisector. The Modulator never reaches it: it treats such contact points
/// separately (see Modulator).
///
/// Result in [0, 1]; O(count). Allocates nothing.
double Weight(const double* gap, const double* inverse_gap, int count, int k);

/// inverse_gap[i] = 1 / gap[i], +inf where gap[i] = 0.
void InverseGaps(const double* gap, int count, double* inverse_gap);

}  // namespace dsavoid
