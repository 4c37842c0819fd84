#include "dsavoid/io/lzf.h"

#include <algorithm>
#include <cstring>

namespace dsavoid {
namespace {

constexpr std::size_t kMaxLiteralRun = 32;
constexpr std::size_t kMaxDistance = 8192;
constexpr std::size_t kMinMatch = 3;
constexpr std::size_t kMaxMatch = 264;  // 7 + 255 + 2.
constexpr int kHashBits = 14;

std::uint32_t Hash3(const std::uint8_t* p) {
  const std::uint32_t v = (std::uint32_t{p[0]} << 16) |
                          (std::uint32_t{p[1]} << 8) | std::uint32_t{p[2]};
  // Multiplicative hashing: the top bits of v * (odd constant).
  return (v * 2654435761u) >> (32 - kHashBits);
}

void EmitLiterals(const std::uint8_t* begin, std::size_t count,
                  std::vector<std::uint8_t>* out) {
  while (count > 0) {
    const std::size_t run = std::min(count, kMaxLiteralRun);
    out->push_back(static_cast<std::uint8_t>(run - 1));
    out->insert(out->end(), begin, begin + run);
    begin += run;
    count -= run;
  }
}

void EmitReference(std::size_t distance, std::size_t length,
                   std::vector<std::uint8_t>* out) {
  const std::size_t d = distance - 1;  // 0..8191
  const std::size_t l = length - 2;    // 1..262
  const auto high = static_cast<std::uint8_t>(d >> 8);
  if (l < 7) {
    out->push_back(static_cast<std::uint8_t>((l << 5) | high));
  } else {
    out->push_back(static_cast<std::uint8_t>((7u << 5) | high));
    out->push_back(static_cast<std::uint8_t>(l - 7));
  }
  out->push_back(static_cast<std::uint8_t>(d & 0xff));
}

}  // namespace

void LzfResult::Describe(std::size_t output_size, std::string* expected,
                         std::string* found) const {
  const std::string want = std::to_string(output_size);
  const std::string have = std::to_string(output_written);
  switch (status) {
    case LzfStatus::kOk:
      *expected = "a valid LZF stream";
      *found = "one";
      return;
    case LzfStatus::kTruncatedInput:
      *expected = "a complete LZF instruction";
      *found = "the end of the LZF data after " + have + " of " + want +
               " decompressed bytes";
      return;
    case LzfStatus::kOutputOverflow:
      *expected = "LZF data decompressing to " + want + " bytes";
      *found = "an instruction writing " + std::to_string(detail) +
               " bytes after " + have + " (data longer than declared)";
      return;
    case LzfStatus::kBadBackReference:
      *expected =
          "a back-reference within the " + have + " bytes decompressed so far";
      *found = "distance " + std::to_string(detail);
      return;
    case LzfStatus::kOutputShort:
      *expected = "LZF data decompressing to " + want + " bytes";
      *found = have + " (data shorter than declared)";
      return;
  }
  *expected = "a valid LZF stream";
  *found = "an unknown status";
}

LzfResult LzfDecompress(const std::uint8_t* input, std::size_t input_size,
                        std::uint8_t* output, std::size_t output_size) {
  LzfResult result;
  std::size_t in = 0;
  std::size_t out = 0;
  const auto fail = [&](LzfStatus status, std::size_t at, std::size_t detail) {
    result.status = status;
    result.input_offset = at;
    result.output_written = out;
    result.detail = detail;
    return result;
  };
  while (in < input_size) {
    const std::size_t start = in;
    const std::size_t control = input[in++];
    if (control < kMaxLiteralRun) {
      const std::size_t run = control + 1;
      if (run > input_size - in) {
        return fail(LzfStatus::kTruncatedInput, start, 0);
      }
      if (run > output_size - out) {
        return fail(LzfStatus::kOutputOverflow, start, run);
      }
      std::memcpy(output + out, input + in, run);
      in += run;
      out += run;
      continue;
    }
    std::size_t length = control >> 5;
    if (length == 7) {
      if (in >= input_size) return fail(LzfStatus::kTruncatedInput, start, 0);
      length += input[in++];
    }
    length += 2;
    if (in >= input_size) return fail(LzfStatus::kTruncatedInput, start, 0);
    const std::size_t distance = ((control & 0x1f) << 8) + input[in++] + 1;
    if (distance > out) {
      return fail(LzfStatus::kBadBackReference, start, distance);
    }
    if (length > output_size - out) {
      return fail(LzfStatus::kOutputOverflow, start, length);
    }
    const std::uint8_t* from = output + (out - distance);
    std::uint8_t* to = output + out;
    if (distance >= length) {
      std::memcpy(to, from, length);
    } else {
      // Overlapping: the copy reads bytes it has just written.
      for (std::size_t i = 0; i < length; ++i) to[i] = from[i];
    }
    out += length;
  }
  if (out < output_size) {
    return fail(LzfStatus::kOutputShort, input_size, 0);
  }
  result.input_offset = input_size;
  result.output_written = out;
  return result;
}

std::vector<std::uint8_t> LzfCompress(const std::uint8_t* input,
                                      std::size_t size) {
  std::vector<std::uint8_t> out;
  out.reserve(size + size / kMaxLiteralRun + 16);
  // Last position + 1 at which each 3-byte hash was seen (0: never).
  std::vector<std::size_t> last_seen(std::size_t{1} << kHashBits, 0);
  std::size_t literal_start = 0;
  std::size_t i = 0;
  while (i + kMinMatch <= size) {
    const std::uint32_t h = Hash3(input + i);
    const std::size_t seen = last_seen[h];
    last_seen[h] = i + 1;
    if (seen != 0) {
      const std::size_t candidate = seen - 1;
      const std::size_t distance = i - candidate;
      if (distance <= kMaxDistance &&
          std::memcmp(input + candidate, input + i, kMinMatch) == 0) {
        const std::size_t limit = std::min(kMaxMatch, size - i);
        std::size_t length = kMinMatch;
        while (length < limit &&
               input[candidate + length] == input[i + length]) {
          ++length;
        }
        EmitLiterals(input + literal_start, i - literal_start, &out);
        EmitReference(distance, length, &out);
        // Index a few positions inside the match so that long runs keep
        // finding close references.
        const std::size_t end = i + length;
        for (std::size_t j = i + 1;
             j + kMinMatch <= size && j < end && j < i + 4; ++j) {
          last_seen[Hash3(input + j)] = j + 1;
        }
        i = end;
        literal_start = i;
        continue;
      }
    }
    ++i;
  }
  EmitLiterals(input + literal_start, size - literal_start, &out);
  return out;
}

}  // namespace dsavoid
