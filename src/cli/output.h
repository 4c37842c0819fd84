#pragma once
// Writing a command's text output: to a file (atomically: complete or not
// at all) or to a standard stream.

#include <string>

namespace dsavoid {

/// Writes `text` to `path` through an AtomicFile (a file, or a standard
/// stream: `-`, `/dev/stdout`, `/dev/stderr`), or to stdout if `path` is
/// empty.
/// @throws InputError if the file cannot be written or stdout fails.
void WriteOutput(const std::string& path, const std::string& text);

}  // namespace dsavoid
