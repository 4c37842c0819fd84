#include "cli/output.h"

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "dsavoid/io/atomic_file.h"
#include "dsavoid/io/input_error.h"

namespace dsavoid {

void WriteOutput(const std::string& path, const std::string& text) {
  if (!path.empty()) {
    WriteFileAtomically(path, text);
    return;
  }
  if (std::fwrite(text.data(), 1, text.size(), stdout) != text.size() ||
      std::fflush(stdout) != 0) {
    throw InputError("(stdout)", kWholeFile,
                     std::string("cannot write: ") + std::strerror(errno));
  }
}

}  // namespace dsavoid
