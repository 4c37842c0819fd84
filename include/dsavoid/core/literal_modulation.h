#pragma once
/// @file
/// The modulation matrix of one obstacle exactly as the paper writes it,
/// Eq. (15) with the basis of Eq. (14). Reference for tests and benchmarks.

#include "dsavoid/core/types.h"

namespace dsavoid {

/// The tangent basis of Eq. (14) with pivot index j0 (the paper's j = 1):
/// E = [n e_1 ... e_{d-1}], e_i has -n_i at row j0 and n_j0 at row i, over
/// the indices i != j0.
/// @throws std::invalid_argument if pivot is out of range.
template <int D>
Mat<D> Eq14Basis(const Vec<D>& n, int pivot);

/// M = E D E^-1 (Eq. 15) with D = diag(lambda_1, lambda_t, ..., lambda_t)
/// and E = Eq14Basis(n, pivot), inverted by partial-pivot LU. Returns false
/// (and leaves M untouched) where E is singular to working precision,
/// i.e. where |n_pivot| is tiny (footnote 2).
template <int D>
bool LiteralModulationMatrix(const Vec<D>& n, double lambda_1, double lambda_t,
                             int pivot, Mat<D>* M);

}  // namespace dsavoid
