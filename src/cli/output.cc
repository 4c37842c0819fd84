#include "cli/output.h"

#include "dsavoid/io/atomic_file.h"

namespace dsavoid {

void WriteOutput(const std::string& path, const std::string& text) {
  WriteFileAtomically(path.empty() ? "-" : path, text);
}

}  // namespace dsavoid
