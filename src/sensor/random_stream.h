#pragma once
// A counter-based random stream: the draws of one pixel (or any item) from
// (seed, item) alone, so parallel loops give the same result for any
// number of threads. SplitMix64 (Steele, Lea, Flood 2014) as generator and
// mixer; normals by Box-Muller.

#include <cmath>
#include <cstdint>

#include "dsavoid/core/constants.h"

namespace dsavoid {

class RandomStream {
 public:
  RandomStream(std::uint64_t seed, std::uint64_t item)
      : state_(Mix(seed ^ Mix(item + 0x9E3779B97F4A7C15ull))) {}

  /// The next 64 random bits.
  std::uint64_t Next() {
    state_ += 0x9E3779B97F4A7C15ull;
    return Mix(state_);
  }
  /// Uniform in [0, 1).
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  /// Standard normal.
  double Normal() {
    const double u1 = 1.0 - Uniform();  // (0, 1]
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  }

  static std::uint64_t Mix(std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }

 private:
  std::uint64_t state_;
};

}  // namespace dsavoid
