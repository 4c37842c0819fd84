#pragma once
/// @file
/// Vector and matrix aliases of the avoidance core.
///
/// `D` is the state dimension d of the paper (Sec. 3): 2 or 3 for Cartesian
/// motion, `Eigen::Dynamic` for joint space. Dynamic-size vectors keep their
/// storage inline (at most kMaxDynamicDimension entries), so the hot path
/// never touches the heap in any dimension.

#include <Eigen/Core>

namespace dsavoid {

/// Largest state dimension supported with `D = Eigen::Dynamic`.
inline constexpr int kMaxDynamicDimension = 16;

namespace internal {
constexpr int MaxDim(int d) {
  return d == Eigen::Dynamic ? kMaxDynamicDimension : d;
}
}  // namespace internal

/// A d-vector (point, velocity, gradient) with inline storage.
template <int D>
using Vec =
    Eigen::Matrix<double, D, 1, Eigen::ColMajor, internal::MaxDim(D), 1>;

/// A d x d matrix (rotation, modulation matrix) with inline storage.
template <int D>
using Mat = Eigen::Matrix<double, D, D, Eigen::ColMajor, internal::MaxDim(D),
                          internal::MaxDim(D)>;

/// Dimension of a vector of compile-time size D, checked at run time for
/// D = Eigen::Dynamic.
template <int D>
constexpr bool IsSupportedDimension(int d) {
  return D == Eigen::Dynamic ? (d >= 2 && d <= kMaxDynamicDimension) : d == D;
}

}  // namespace dsavoid
