#pragma once
/// @file
/// The input check of every function that takes a point set: all points
/// finite, and the message names the first offending point and its values.

#include <Eigen/Core>

namespace dsavoid {

/// Throws unless every column of `points` (3 x n) is finite.
/// @throws std::invalid_argument
///   `<function>: point <i> is not finite (<x>, <y>, <z>)` for the first
///   non-finite column i.
void CheckFinitePoints(const Eigen::Ref<const Eigen::Matrix3Xd>& points,
                       const char* function);

}  // namespace dsavoid
