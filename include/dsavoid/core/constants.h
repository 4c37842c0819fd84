#pragma once
/// @file
/// Mathematical constants shared by every stage (one definition instead of
/// a copy per file; `M_PI` is not standard C++).

namespace dsavoid {

/// pi, to double precision.
inline constexpr double kPi = 3.14159265358979323846;

}  // namespace dsavoid
