#pragma once
// The lexicographic order of fixed-size Eigen vectors (private to the
// perception stage): the canonical vertex and triangle order of
// convex_hull.cc and the canonical face order of convex_decomposition.cc,
// which make CGAL's address-dependent output deterministic.

#include <algorithm>

#include <Eigen/Core>

namespace dsavoid {

// a < b comparing the coefficients in turn (x, then y, then z). A strict
// weak order for integers and for finite doubles.
struct LexicographicLess {
  template <typename Scalar, int N>
  bool operator()(const Eigen::Matrix<Scalar, N, 1>& a,
                  const Eigen::Matrix<Scalar, N, 1>& b) const {
    static_assert(N > 0, "LexicographicLess: fixed-size vectors only");
    return std::lexicographical_compare(a.data(), a.data() + N, b.data(),
                                        b.data() + N);
  }
};

}  // namespace dsavoid
