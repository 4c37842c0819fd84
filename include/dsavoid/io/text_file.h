#pragma once
/// @file
/// Reading whole input files with a clear error.

#include <cstdint>
#include <string>

namespace dsavoid {

/// The contents of the regular file `path` (at most 256 MiB).
/// @throws InputError `<path>: (file): cannot read: <reason>` (missing,
///   a directory or device, too large, unreadable).
std::string ReadTextFile(const std::string& path);

/// The size in bytes of the regular file `path`.
/// @throws InputError `<path>: (file): cannot read: <reason>` (missing, a
///   directory or device).
std::uint64_t RegularFileSize(const std::string& path);

}  // namespace dsavoid
