#include "dsavoid/core/check.h"

#include <cstdio>
#include <cstdlib>

namespace dsavoid {
namespace internal {

void AbortDemand(const char* condition, const char* file, int line) {
  std::fprintf(stderr, "dsavoid: internal error: %s failed at %s:%d\n",
               condition, file, line);
  std::abort();
}

}  // namespace internal
}  // namespace dsavoid
