#include "dsavoid/io/lzf.h"

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace dsavoid {
namespace {

using Bytes = std::vector<std::uint8_t>;
using ::testing::HasSubstr;

LzfResult Decode(const Bytes& in, Bytes* out) {
  return LzfDecompress(in.data(), in.size(), out->data(), out->size());
}

std::string Message(const LzfResult& r, std::size_t size) {
  std::string expected, found;
  r.Describe(size, &expected, &found);
  return "expected " + expected + ", found " + found;
}

TEST(LzfTest, LiteralRuns) {
  // "abc" as one run, then "de" as a second.
  const Bytes in = {2, 'a', 'b', 'c', 1, 'd', 'e'};
  Bytes out(5);
  const LzfResult r = Decode(in, &out);
  ASSERT_TRUE(r.ok()) << Message(r, out.size());
  EXPECT_EQ(std::string(out.begin(), out.end()), "abcde");
  EXPECT_EQ(r.input_offset, in.size());
  EXPECT_EQ(r.output_written, 5u);
}

TEST(LzfTest, OverlappingBackReferenceRepeats) {
  // 'x', then a reference of length 3 + 2 = 5 at distance 1: "xxxxxx".
  const Bytes in = {0, 'x', 3 << 5, 0};
  Bytes out(6);
  ASSERT_TRUE(Decode(in, &out).ok());
  EXPECT_EQ(std::string(out.begin(), out.end()), "xxxxxx");
}

TEST(LzfTest, LongBackReferenceAndFarDistance) {
  // 8192 literal bytes, then a reference of the longest length (264) to the
  // farthest distance (8192).
  Bytes in, expected;
  for (int run = 0; run < 256; ++run) {
    in.push_back(31);
    for (int i = 0; i < 32; ++i) {
      const auto b = static_cast<std::uint8_t>((run * 32 + i) * 7);
      in.push_back(b);
      expected.push_back(b);
    }
  }
  in.push_back(static_cast<std::uint8_t>((7 << 5) | 0x1f));  // distance hi.
  in.push_back(255);                                         // length 264.
  in.push_back(0xff);                                        // distance lo.
  for (int i = 0; i < 264; ++i) expected.push_back(expected[i]);
  Bytes out(expected.size());
  const LzfResult r = Decode(in, &out);
  ASSERT_TRUE(r.ok()) << Message(r, out.size());
  EXPECT_EQ(out, expected);
}

TEST(LzfTest, EmptyStreams) {
  Bytes none;
  EXPECT_TRUE(LzfDecompress(nullptr, 0, nullptr, 0).ok());
  Bytes out(4);
  const LzfResult r = Decode(none, &out);
  EXPECT_EQ(r.status, LzfStatus::kOutputShort);
  EXPECT_EQ(Message(r, 4),
            "expected LZF data decompressing to 4 bytes, found 0 (data "
            "shorter than declared)");
}

TEST(LzfTest, TruncatedLiteral) {
  const Bytes in = {4, 'a', 'b'};
  Bytes out(5);
  const LzfResult r = Decode(in, &out);
  EXPECT_EQ(r.status, LzfStatus::kTruncatedInput);
  EXPECT_EQ(r.input_offset, 0u);
  EXPECT_THAT(Message(r, 5), HasSubstr("expected a complete LZF instruction"));
}

TEST(LzfTest, TruncatedBackReference) {
  Bytes out(8);
  // Missing distance byte.
  EXPECT_EQ(Decode({0, 'a', 1 << 5}, &out).status, LzfStatus::kTruncatedInput);
  // Long form: missing length byte, then missing distance byte.
  EXPECT_EQ(Decode({0, 'a', 7 << 5}, &out).status, LzfStatus::kTruncatedInput);
  const LzfResult r = Decode({0, 'a', 7 << 5, 0}, &out);
  EXPECT_EQ(r.status, LzfStatus::kTruncatedInput);
  EXPECT_EQ(r.input_offset, 2u);
}

TEST(LzfTest, BackReferenceBeforeStart) {
  // Distance 2 with only one byte decoded.
  const Bytes in = {0, 'a', 1 << 5, 1};
  Bytes out(4);
  const LzfResult r = Decode(in, &out);
  EXPECT_EQ(r.status, LzfStatus::kBadBackReference);
  EXPECT_EQ(r.input_offset, 2u);
  EXPECT_EQ(Message(r, 4),
            "expected a back-reference within the 1 bytes decompressed so "
            "far, found distance 2");
  // A reference as the very first instruction.
  Bytes out2(3);
  EXPECT_EQ(Decode({1 << 5, 0}, &out2).status, LzfStatus::kBadBackReference);
}

TEST(LzfTest, OutputOverflow) {
  Bytes out(2);
  const LzfResult literal = Decode({2, 'a', 'b', 'c'}, &out);
  EXPECT_EQ(literal.status, LzfStatus::kOutputOverflow);
  EXPECT_THAT(Message(literal, 2), HasSubstr("data longer than declared"));
  Bytes out3(3);
  const LzfResult reference = Decode({0, 'a', 1 << 5, 0}, &out3);
  EXPECT_EQ(reference.status, LzfStatus::kOutputOverflow);
  EXPECT_EQ(reference.detail, 3u);
  // Output full, input left over: the next instruction overflows.
  Bytes out1(1);
  EXPECT_EQ(Decode({0, 'a', 0, 'b'}, &out1).status, LzfStatus::kOutputOverflow);
}

TEST(LzfTest, MaximumExpansionIsTheDocumentedBound) {
  // One literal byte then 3-byte references of length 264 at distance 1.
  Bytes in = {0, 'z'};
  const int references = 100;
  for (int i = 0; i < references; ++i) {
    in.push_back(7 << 5);
    in.push_back(255);
    in.push_back(0);
  }
  Bytes out(1 + references * 264);
  ASSERT_TRUE(Decode(in, &out).ok());
  EXPECT_LE(out.size(), kLzfMaxExpansion * in.size());
  EXPECT_EQ(264 / 3, static_cast<int>(kLzfMaxExpansion));
}

void ExpectRoundTrip(const Bytes& data) {
  const Bytes packed = LzfCompress(data.data(), data.size());
  EXPECT_LE(packed.size(), data.size() + (data.size() + 31) / 32);
  Bytes out(data.size());
  const LzfResult r = Decode(packed, &out);
  ASSERT_TRUE(r.ok()) << Message(r, out.size());
  EXPECT_EQ(out, data);
}

TEST(LzfTest, CompressRoundTripsSmallSizes) {
  for (std::size_t n = 0; n <= 70; ++n) {
    Bytes data(n);
    for (std::size_t i = 0; i < n; ++i)
      data[i] = static_cast<std::uint8_t>(i % 3);
    ExpectRoundTrip(data);
  }
}

TEST(LzfTest, CompressRoundTripsRandomAndStructuredData) {
  std::mt19937 rng(42);
  std::uniform_int_distribution<int> byte(0, 255);
  Bytes noise(100000);
  for (auto& b : noise) b = static_cast<std::uint8_t>(byte(rng));
  ExpectRoundTrip(noise);

  // Float-like data with repeats at many distances (beyond 8192 too).
  Bytes structured;
  for (int i = 0; i < 200000; ++i) {
    structured.push_back(static_cast<std::uint8_t>((i / 4) % 97));
    if (i % 5000 == 0)
      structured.push_back(static_cast<std::uint8_t>(byte(rng)));
  }
  ExpectRoundTrip(structured);
  const Bytes packed = LzfCompress(structured.data(), structured.size());
  EXPECT_LT(packed.size(), structured.size() / 10);

  Bytes zeros(1 << 20, 0);
  ExpectRoundTrip(zeros);
  EXPECT_LT(LzfCompress(zeros.data(), zeros.size()).size(), zeros.size() / 80);
}

TEST(LzfTest, RandomStreamsNeverEscapeTheirBuffers) {
  // Garbage input: any status is fine, reading or writing out of bounds is
  // not (run under the sanitizer build to check).
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> length(0, 64);
  for (int trial = 0; trial < 2000; ++trial) {
    Bytes in(static_cast<std::size_t>(length(rng)));
    for (auto& b : in) b = static_cast<std::uint8_t>(byte(rng));
    Bytes out(static_cast<std::size_t>(length(rng) * 4));
    const LzfResult r = Decode(in, &out);
    EXPECT_LE(r.output_written, out.size());
    EXPECT_LE(r.input_offset, in.size());
  }
}

}  // namespace
}  // namespace dsavoid
