#include "dsavoid/io/shortest_double.h"

#include <charconv>
#include <cstdint>
#include <cstring>

// Header only (fmt::fmt-header-only): Dragonbox inlined, no libfmt.so to
// load at the start of `dsavoid field`.
#include <fmt/format.h>

// Zero, infinities, NaN and fixed-notation integers with e > 0 (whose
// digits past m need the exact value, e.g. 2^70) are left to std::to_chars;
// every other value is laid out here from Dragonbox's m and e. The digits
// go through a 17-digit scratch copy with fixed-size copies (no branch on
// the number of digits), hence the room past the text's end.

namespace dsavoid {
namespace {

constexpr char kDigitPairs[] =
    "0001020304050607080910111213141516171819"
    "2021222324252627282930313233343536373839"
    "4041424344454647484950515253545556575859"
    "6061626364656667686970717273747576777879"
    "8081828384858687888990919293949596979899";

void PutTwoDigits(char* out, std::uint32_t value) {
  std::memcpy(out, kDigitPairs + 2 * value, 2);
}

// The 8 digits of value < 10^8, zero padded.
void PutEightDigits(char* out, std::uint32_t value) {
  const std::uint32_t high = value / 10000;
  const std::uint32_t low = value % 10000;
  PutTwoDigits(out, high / 100);
  PutTwoDigits(out + 2, high % 100);
  PutTwoDigits(out + 4, low / 100);
  PutTwoDigits(out + 6, low % 100);
}

// Decimal digits of n >= 1.
int CountDigits(std::uint64_t n) {
  static constexpr std::uint64_t kPowers[] = {1ull,
                                              10ull,
                                              100ull,
                                              1000ull,
                                              10000ull,
                                              100000ull,
                                              1000000ull,
                                              10000000ull,
                                              100000000ull,
                                              1000000000ull,
                                              10000000000ull,
                                              100000000000ull,
                                              1000000000000ull,
                                              10000000000000ull,
                                              100000000000000ull,
                                              1000000000000000ull,
                                              10000000000000000ull,
                                              100000000000000000ull,
                                              1000000000000000000ull,
                                              10000000000000000000ull};
  // floor(log10(2^(bit width))) is bit width * 1233 / 4096 (exact to 2^64),
  // one less than the digits or equal to them.
  const int bits = 64 - __builtin_clzll(n);
  const int guess = (bits * 1233) >> 12;
  return guess + (n >= kPowers[guess] ? 1 : 0);
}

}  // namespace

char* WriteShortestDouble(char* out, double value) {
  // Dragonbox's significand is below 10^17 (17 digits round-trip any
  // double).
  std::uint64_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  constexpr std::uint64_t kSignBit = std::uint64_t{1} << 63;
  constexpr std::uint64_t kExponentBits = std::uint64_t{0x7ff} << 52;
  constexpr std::uint64_t kFractionBits = (std::uint64_t{1} << 52) - 1;
  const std::uint64_t magnitude = bits & ~kSignBit;
  if (magnitude == 0 || magnitude >= kExponentBits) {
    return std::to_chars(out, out + kShortestDoubleRoom, value).ptr;
  }
  const fmt::detail::dragonbox::decimal_fp<double> decimal =
      fmt::detail::dragonbox::to_decimal(value);
  std::uint64_t m = decimal.significand;
  int e = decimal.exponent;
  // Dragonbox strips trailing zeros except on one path for powers of two
  // (the shorter interval's round-up).
  if ((magnitude & kFractionBits) == 0) {
    while (m % 10 == 0) {
      m /= 10;
      ++e;
    }
  }
  const int length = CountDigits(m);
  const int lower = length == 1 ? -(length + 2) : -(length + 3);
  const int upper = length == 1 ? 4 : 5;
  const bool fixed = e >= lower && e <= upper;
  if (fixed && e > 0) {
    return std::to_chars(out, out + kShortestDoubleRoom, value).ptr;
  }
  // The 17 digits of m, zero padded; the significant ones start at
  // `first`. The copies below read up to 17 bytes from `first`: the bytes
  // past digits[16] are scratch, written past the text's end.
  char digits[40];
  const std::uint64_t high = m / 100000000;
  PutEightDigits(digits + 9, static_cast<std::uint32_t>(m - high * 100000000));
  const auto high32 = static_cast<std::uint32_t>(high);
  digits[0] = static_cast<char>('0' + high32 / 100000000);
  PutEightDigits(digits + 1, high32 % 100000000);
  const char* const first = digits + 17 - length;

  *out = '-';
  out += bits >> 63;
  if (fixed) {
    if (length <= -e) {
      // 0.000ddd: at most 3 zeros after the point (e >= -(length + 3)).
      const int zeros = -e - length;
      std::memcpy(out, "0.000", 5);
      std::memcpy(out + 2 + zeros, first, 17);
      return out + 2 + zeros + length;
    }
    // ddd.ddd, or ddd for e = 0 (the point written past the end).
    const int whole = length + e;
    std::memcpy(out, first, 17);
    out[whole] = '.';
    std::memcpy(out + whole + 1, first + whole, 17);
    return out + length + (e < 0 ? 1 : 0);
  }
  // d.ddde+XX (d e+XX for one digit).
  out[0] = first[0];
  out[1] = '.';
  std::memcpy(out + 2, first + 1, 16);
  char* p = out + length + (length > 1 ? 1 : 0);
  int exponent = e + length - 1;
  p[0] = 'e';
  p[1] = exponent < 0 ? '-' : '+';
  if (exponent < 0) exponent = -exponent;
  if (exponent >= 100) {
    p[2] = static_cast<char>('0' + exponent / 100);
    PutTwoDigits(p + 3, static_cast<std::uint32_t>(exponent % 100));
    return p + 5;
  }
  PutTwoDigits(p + 2, static_cast<std::uint32_t>(exponent));
  return p + 4;
}

}  // namespace dsavoid
