#include "cli/flag_parse.h"

#include <array>
#include <charconv>
#include <cmath>
#include <system_error>

#include "dsavoid/io/input_error.h"

namespace dsavoid {

void BadFlag(const std::string& flag, const std::string& problem) {
  throw InputError(kCommandLine, flag, problem);
}

std::int64_t ParseWholeFlag(const std::string& text, const std::string& flag,
                            std::int64_t min, std::int64_t max) {
  std::int64_t value = 0;
  const char* end = text.data() + text.size();
  const std::from_chars_result r = std::from_chars(text.data(), end, value);
  if (text.empty() || r.ec != std::errc() || r.ptr != end || value < min ||
      value > max) {
    BadFlag(flag, "expected a whole number in [" + std::to_string(min) + ", " +
                      std::to_string(max) + "], got '" + text + "'");
  }
  return value;
}

double ParsePositiveFlag(const std::string& text, const std::string& flag,
                         double max, const std::string& what,
                         const std::string& unit) {
  double value = 0.0;
  const char* end = text.data() + text.size();
  const std::from_chars_result r = std::from_chars(text.data(), end, value);
  if (text.empty() || r.ec != std::errc() || r.ptr != end ||
      !std::isfinite(value) || value <= 0.0 || value > max) {
    std::array<char, 32> bound{};
    const std::to_chars_result b =
        std::to_chars(bound.data(), bound.data() + bound.size(), max);
    BadFlag(flag, "expected " + what + " in (0, " +
                      std::string(bound.data(), b.ptr) + "]" + unit +
                      ", got '" + text + "'");
  }
  return value;
}

}  // namespace dsavoid
