#pragma once
/// @file
/// The shortest decimal text of a double that reads back exactly, the text
/// of `std::to_chars(first, last, value)` byte for byte (C++17's plain
/// format: the shorter of fixed and scientific notation, fixed on a tie),
/// written about 1.5x faster than libstdc++ writes it (docs/performance.md,
/// "`dsavoid field` end to end"). `dsavoid field` writes its CSV with it.
///
/// The digits are Dragonbox's (Jeon 2020, "Dragonbox: A New Floating-Point
/// Binary-to-Decimal Conversion Algorithm"; fmt's implementation): the
/// shortest decimal significand m and exponent e with m 10^e inside the
/// value's rounding interval, the closest to the value when several are as
/// short, as Ryu's in libstdc++. The layout is libstdc++'s: with L the
/// number of digits of m, fixed notation if -(L + 3) <= e <= 5 (-3 <= e <= 4
/// when L = 1, where scientific notation has no decimal point), d.ddde+XX
/// otherwise.

namespace dsavoid {

/// Bytes WriteShortestDouble may write at its `out`, past the text's end
/// included; the text itself is at most 24 characters
/// ("-2.2250738585072014e-308").
inline constexpr int kShortestDoubleRoom = 48;

/// Writes the text of `std::to_chars(out, out + kShortestDoubleRoom, value)`
/// at `out`, which must have room for kShortestDoubleRoom bytes, and returns
/// the text's end. Any double: -0 is "-0", infinities and NaN "inf",
/// "-inf", "nan" as std::to_chars writes them.
char* WriteShortestDouble(char* out, double value);

}  // namespace dsavoid
