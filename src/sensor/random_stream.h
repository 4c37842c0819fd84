#pragma once
// A counter-based random stream: the draws of one pixel (or any item) from
// (seed, item) alone, so parallel loops give the same result for any
// number of threads. SplitMix64 (Steele, Lea, Flood 2014) as generator and
// mixer; normals by inversion of the normal CDF with P. J. Acklam's rational
// approximation (relative error < 1.2e-9): one uniform per normal and no
// transcendental function in the central 95 %, which is what makes the
// per-pixel sensor model cheap.

#include <cmath>
#include <cstdint>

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
  /// Uniform in (0, 1).
  double OpenUniform() {
    return (static_cast<double>(Next() >> 11) + 0.5) * 0x1.0p-53;
  }
  /// Standard normal.
  double Normal() { return InverseNormalCdf(OpenUniform()); }

  /// Phi^-1(p) for p in (0, 1) (Acklam's approximation).
  static double InverseNormalCdf(double p) {
    constexpr double a[6] = {-3.969683028665376e+01, 2.209460984245205e+02,
                             -2.759285104469687e+02, 1.383577518672690e+02,
                             -3.066479806614716e+01, 2.506628277459239e+00};
    constexpr double b[5] = {-5.447609879822406e+01, 1.615858368580409e+02,
                             -1.556989798598866e+02, 6.680131188771972e+01,
                             -1.328068155288572e+01};
    constexpr double c[6] = {-7.784894002430293e-03, -3.223964580411365e-01,
                             -2.400758277161838e+00, -2.549732539343734e+00,
                             4.374664141464968e+00,  2.938163982698783e+00};
    constexpr double d[4] = {7.784695709041462e-03, 3.224671290700398e-01,
                             2.445134137142996e+00, 3.754408661907416e+00};
    constexpr double kLow = 0.02425;
    if (p > kLow && p < 1.0 - kLow) {
      const double q = p - 0.5;
      const double r = q * q;
      return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r +
              a[5]) *
             q /
             (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r +
              1.0);
    }
    const double tail = p <= kLow ? p : 1.0 - p;
    const double q = std::sqrt(-2.0 * std::log(tail));
    const double x =
        (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
    return p <= kLow ? x : -x;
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
