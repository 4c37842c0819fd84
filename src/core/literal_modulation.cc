#include "dsavoid/core/literal_modulation.h"

#include <Eigen/LU>

#include "dsavoid/core/check.h"

namespace dsavoid {

template <int D>
Mat<D> Eq14Basis(const Vec<D>& n, int pivot) {
  const int d = static_cast<int>(n.size());
  DSAVOID_THROW_UNLESS(pivot >= 0 && pivot < d, pivot, d);
  Mat<D> E = Mat<D>::Zero(d, d);
  E.col(0) = n;
  int column = 1;
  for (int i = 0; i < d; ++i) {
    if (i == pivot) continue;
    E(pivot, column) = -n[i];
    E(i, column) = n[pivot];
    ++column;
  }
  return E;
}

template <int D>
bool LiteralModulationMatrix(const Vec<D>& n, double lambda_1, double lambda_t,
                             int pivot, Mat<D>* M) {
  const int d = static_cast<int>(n.size());
  const Mat<D> E = Eq14Basis<D>(n, pivot);
  const Eigen::PartialPivLU<Mat<D>> lu(E);
  if (!(lu.rcond() > 1e-12)) return false;
  Vec<D> eigenvalues = Vec<D>::Constant(d, lambda_t);
  eigenvalues[0] = lambda_1;
  *M = E * eigenvalues.asDiagonal() * lu.inverse();
  return true;
}

#define DSAVOID_INSTANTIATE(D)                                                 \
  template Mat<D> Eq14Basis<D>(const Vec<D>&, int);                            \
  template bool LiteralModulationMatrix<D>(const Vec<D>&, double, double, int, \
                                           Mat<D>*);
DSAVOID_INSTANTIATE(2)
DSAVOID_INSTANTIATE(3)
DSAVOID_INSTANTIATE(Eigen::Dynamic)
#undef DSAVOID_INSTANTIATE

}  // namespace dsavoid
