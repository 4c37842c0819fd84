#pragma once
// The radical inverse of Halton sequences (private to the perception
// stage): the quasi-Monte-Carlo volumes of envelope_fit.cc and
// convex_decomposition.cc.

namespace dsavoid {
namespace internal {

// The digits of i in `base` mirrored about the radix point, in [0, 1).
inline double RadicalInverse(int i, int base) {
  double inv = 1.0 / base, f = inv, r = 0.0;
  while (i > 0) {
    r += f * (i % base);
    i /= base;
    f *= inv;
  }
  return r;
}

}  // namespace internal
}  // namespace dsavoid
