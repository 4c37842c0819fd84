#include "dsavoid/io/text_file.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "dsavoid/io/input_error.h"

namespace dsavoid {
namespace {

// Input files are small; a larger one is a mistake (or a device) and is
// refused instead of read into memory.
constexpr off_t kMaxTextFileBytes = off_t{256} << 20;

}  // namespace

std::uint64_t RegularFileSize(const std::string& path) {
  struct stat info;
  if (::stat(path.c_str(), &info) != 0) {
    throw InputError(path, kWholeFile,
                     std::string("cannot read: ") + std::strerror(errno));
  }
  if (S_ISDIR(info.st_mode)) {
    throw InputError(path, kWholeFile, "cannot read: is a directory");
  }
  if (!S_ISREG(info.st_mode)) {
    throw InputError(path, kWholeFile, "cannot read: not a regular file");
  }
  return static_cast<std::uint64_t>(info.st_size);
}

std::string ReadTextFile(const std::string& path) {
  const off_t size = static_cast<off_t>(RegularFileSize(path));
  if (size > kMaxTextFileBytes) {
    throw InputError(path, kWholeFile,
                     "cannot read: larger than " +
                         std::to_string(kMaxTextFileBytes >> 20) + " MiB");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(path, kWholeFile,
                     std::string("cannot read: ") + std::strerror(errno));
  }
  // One read of the size stat gave, then whatever the file grew by since.
  std::string text(static_cast<size_t>(size), '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<size_t>(in.gcount()));
  if (!in.bad() && in.gcount() == size) {
    std::ostringstream rest;
    rest << in.rdbuf();
    text += rest.str();
  }
  if (in.bad()) throw InputError(path, kWholeFile, "cannot read: I/O error");
  return text;
}

}  // namespace dsavoid
