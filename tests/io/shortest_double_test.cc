#include "dsavoid/io/shortest_double.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include <gtest/gtest.h>

namespace dsavoid {
namespace {

double FromBits(std::uint64_t bits) {
  double value;
  std::memcpy(&value, &bits, sizeof value);
  return value;
}

std::uint64_t Bits(double value) {
  std::uint64_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  return bits;
}

std::string Ours(double value) {
  char buffer[kShortestDoubleRoom];
  const char* end = WriteShortestDouble(buffer, value);
  return std::string(buffer, static_cast<std::size_t>(end - buffer));
}

std::string Standard(double value) {
  char buffer[64];
  const std::to_chars_result result =
      std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

// Counts the values whose text differs from std::to_chars's or does not
// read back to the same bits (every value but NaN); records the first.
struct Checker {
  long checked = 0;
  long wrong = 0;
  std::string first_wrong;

  void Check(double value) {
    ++checked;
    const std::string ours = Ours(value);
    bool ok = ours == Standard(value) && ours.size() <= 24;
    if (ok && !std::isnan(value)) {
      double back = 0.0;
      const std::from_chars_result parsed =
          std::from_chars(ours.data(), ours.data() + ours.size(), back);
      ok = parsed.ec == std::errc() &&
           parsed.ptr == ours.data() + ours.size() && Bits(back) == Bits(value);
    }
    if (!ok && wrong++ == 0) {
      first_wrong = "bits " + std::to_string(Bits(value)) + ": ours '" + ours +
                    "', std::to_chars '" + Standard(value) + "'";
    }
  }
};

TEST(ShortestDoubleTest, SpecialValuesAsToChars) {
  EXPECT_EQ(Ours(0.0), "0");
  EXPECT_EQ(Ours(-0.0), "-0");
  EXPECT_EQ(Ours(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(Ours(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_EQ(Ours(std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(Ours(0.1), "0.1");
  EXPECT_EQ(Ours(1.0 / 3.0), "0.3333333333333333");
  EXPECT_EQ(Ours(-2.5), "-2.5");
  EXPECT_EQ(Ours(1.0), "1");
  EXPECT_EQ(Ours(100000.0), "1e+05");  // shorter than 100000
  EXPECT_EQ(Ours(123456.0), "123456");
  EXPECT_EQ(Ours(0.001), "0.001");  // as long as 1e-03: fixed
  EXPECT_EQ(Ours(0.0001), "1e-04");
  EXPECT_EQ(Ours(0.00012), "0.00012");
  EXPECT_EQ(Ours(1e100), "1e+100");
  EXPECT_EQ(Ours(std::numeric_limits<double>::max()),
            "1.7976931348623157e+308");
  EXPECT_EQ(Ours(-std::numeric_limits<double>::min()),
            "-2.2250738585072014e-308");
  EXPECT_EQ(Ours(std::numeric_limits<double>::denorm_min()), "5e-324");
}

TEST(ShortestDoubleTest, RandomBitPatternsMatchToCharsAndReadBack) {
  std::mt19937_64 rng(12);
  Checker checker;
  for (int i = 0; i < 2000000; ++i) checker.Check(FromBits(rng()));
  EXPECT_EQ(checker.wrong, 0) << checker.first_wrong;
}

TEST(ShortestDoubleTest, EveryBinaryExponentMatchesToChars) {
  // Every exponent (subnormals and powers of two, Dragonbox's shorter
  // interval, included) with the smallest, largest and random fractions.
  std::mt19937_64 rng(13);
  Checker checker;
  const std::uint64_t fraction_mask = (std::uint64_t{1} << 52) - 1;
  for (std::uint64_t exponent = 0; exponent < 2047; ++exponent) {
    for (const std::uint64_t fraction :
         {std::uint64_t{0}, std::uint64_t{1}, std::uint64_t{2}, fraction_mask,
          fraction_mask - 1, rng() & fraction_mask, rng() & fraction_mask}) {
      const double value = FromBits(exponent << 52 | fraction);
      checker.Check(value);
      checker.Check(-value);
    }
  }
  EXPECT_EQ(checker.wrong, 0) << checker.first_wrong;
  EXPECT_EQ(checker.checked, 2047 * 7 * 2);
}

TEST(ShortestDoubleTest, DecimalValuesAndNotationBoundariesMatchToChars) {
  // Short decimals k 10^p on both sides of every switch between fixed and
  // scientific notation, integers (the e > 0 fixed case std::to_chars
  // keeps), and the values of `dsavoid field` (coordinates in [-6, 6],
  // velocities, Gamma).
  Checker checker;
  for (int p = -30; p <= 30; ++p) {
    for (int k = -1000; k <= 1000; ++k) {
      const double value = k * std::pow(10.0, p);
      checker.Check(value);
      checker.Check(std::nextafter(value, 0.0));
      checker.Check(std::nextafter(value, 1e300));
    }
  }
  std::mt19937_64 rng(14);
  std::uniform_real_distribution<double> uniform(-6.0, 6.0);
  for (int i = 0; i < 300000; ++i) {
    const double x = uniform(rng);
    checker.Check(x);
    checker.Check(x * 1e-4);
    checker.Check(x * 1e5);
    checker.Check(std::round(x * 1e6) / 1e6);
    checker.Check(std::round(x * 1e4));
    checker.Check(static_cast<double>(rng() >> (rng() % 64)));
  }
  EXPECT_EQ(checker.wrong, 0) << checker.first_wrong;
}

TEST(ShortestDoubleTest, WritesOnlyWithinItsRoom) {
  // Guard bytes after the room stay untouched, whatever the value.
  std::mt19937_64 rng(15);
  std::uniform_real_distribution<double> uniform(-6.0, 6.0);
  char buffer[kShortestDoubleRoom + 16];
  for (int i = 0; i < 100000; ++i) {
    std::memset(buffer, '#', sizeof buffer);
    const double value = i % 2 == 0 ? FromBits(rng()) : uniform(rng);
    const char* end = WriteShortestDouble(buffer, value);
    ASSERT_LE(end - buffer, 24);
    for (int j = kShortestDoubleRoom; j < kShortestDoubleRoom + 16; ++j) {
      ASSERT_EQ(buffer[j], '#') << value;
    }
  }
}

}  // namespace
}  // namespace dsavoid
