#pragma once
// Parsing of the subcommands' numeric flags, with the one error message
// every subcommand gives: `dsavoid: command line: <flag>: <problem>`.

#include <cstdint>
#include <string>

namespace dsavoid {

/// The `where` of every InputError about a flag.
inline constexpr const char* kCommandLine = "command line";

/// Throws InputError `command line: <flag>: <problem>`.
[[noreturn]] void BadFlag(const std::string& flag, const std::string& problem);

/// `text` as a whole number in [min, max] (decimal, no sign '+', no blanks).
/// @throws InputError `command line: <flag>: expected a whole number in
///   [min, max], got '<text>'` otherwise.
std::int64_t ParseWholeFlag(const std::string& text, const std::string& flag,
                            std::int64_t min, std::int64_t max);

/// `text` as a finite number in (0, max].
/// @param what  what the number is, for the message ("a number", "a frame
///   rate"); `unit` follows the bound, e.g. " Hz".
/// @throws InputError `command line: <flag>: expected <what> in (0, <max>]
///   <unit>, got '<text>'` otherwise.
double ParsePositiveFlag(const std::string& text, const std::string& flag,
                         double max, const std::string& what = "a number",
                         const std::string& unit = "");

}  // namespace dsavoid
