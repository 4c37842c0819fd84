#pragma once
/// @file
/// LZF, the byte-oriented LZ77 variant of PCD `binary_compressed` data,
/// written from the format description with every read and write bounded.
///
/// A stream is a sequence of instructions, each starting with a control
/// byte c:
///   - c < 32: a literal run; the next c + 1 input bytes are copied out.
///   - c >= 32: a back-reference of length L = (c >> 5) + 2, or, if
///     c >> 5 == 7, L = 9 + (next byte); then the distance
///     D = ((c & 31) << 8) + (next byte) + 1 (1..8192). The L bytes that
///     start D bytes before the current output end are copied, one at a
///     time, so a reference may overlap the bytes it produces (D < L).
/// Each input byte yields at most 88 output bytes (264 from 3 bytes), the
/// bound readers use to reject impossible declared sizes before
/// allocating.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace dsavoid {

/// Largest number of output bytes one LZF input byte can produce.
inline constexpr std::size_t kLzfMaxExpansion = 88;

/// Outcome of LzfDecompress.
enum class LzfStatus {
  kOk,                ///< Exactly output_size bytes from exactly input_size.
  kTruncatedInput,    ///< An instruction runs past the end of the input.
  kOutputOverflow,    ///< The stream decodes to more than output_size bytes.
  kBadBackReference,  ///< A back-reference reaches before the output start.
  kOutputShort,       ///< The input ends before output_size bytes are made.
};

/// Result of LzfDecompress: a status and where decoding stopped.
struct LzfResult {
  LzfStatus status = LzfStatus::kOk;
  /// Offset in the input of the instruction that failed (input_size if the
  /// input ended early or everything was consumed).
  std::size_t input_offset = 0;
  /// Bytes written to the output so far.
  std::size_t output_written = 0;
  /// For kBadBackReference: the distance D of the reference; for
  /// kOutputOverflow: the bytes the failing instruction wanted to write.
  std::size_t detail = 0;

  bool ok() const { return status == LzfStatus::kOk; }
  /// The two halves of an `expected <..>, found <..>` error message;
  /// `output_size` is the size that was requested.
  void Describe(std::size_t output_size, std::string* expected,
                std::string* found) const;
};

/// Decodes the LZF stream input[0, input_size) into output[0, output_size).
/// Succeeds only if the stream is valid and decodes to exactly output_size
/// bytes; never reads or writes outside the two buffers, and runs in
/// O(input_size + output_size) whatever the input.
/// @pre input and output are valid for input_size and output_size bytes
///   (either may be null when its size is 0).
LzfResult LzfDecompress(const std::uint8_t* input, std::size_t input_size,
                        std::uint8_t* output, std::size_t output_size);

/// Encodes `size` bytes as an LZF stream that LzfDecompress (and the
/// reference liblzf decoder) restores exactly. Greedy matching with a hash
/// of the next 3 bytes; incompressible data grows by at most 1/32 (one
/// control byte per 32-byte literal run).
std::vector<std::uint8_t> LzfCompress(const std::uint8_t* input,
                                      std::size_t size);

}  // namespace dsavoid
