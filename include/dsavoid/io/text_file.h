#pragma once
/// @file
/// Reading whole input files with a clear error.

#include <string>

namespace dsavoid {

/// The contents of the regular file `path` (at most 256 MiB).
/// @throws InputError `<path>: (file): cannot read: <reason>` (missing,
///   a directory or device, too large, unreadable).
std::string ReadTextFile(const std::string& path);

}  // namespace dsavoid
