#include "dsavoid/stream/frame_memory.h"

#include <cstdlib>
#include <cstring>
#include <mutex>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace dsavoid {
namespace {

// True if the user chose malloc's thresholds through the environment.
bool EnvironmentChose() {
  if (std::getenv("MALLOC_MMAP_THRESHOLD_") != nullptr ||
      std::getenv("MALLOC_TRIM_THRESHOLD_") != nullptr) {
    return true;
  }
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  return tunables != nullptr && (std::strstr(tunables, "mmap_threshold") ||
                                 std::strstr(tunables, "trim_threshold"));
}

}  // namespace

bool KeepFrameMemory() {
  static std::once_flag once;
  static bool applied = false;
  std::call_once(once, [] {
#if defined(__GLIBC__)
    if (EnvironmentChose()) return;
    applied =
        mallopt(M_MMAP_THRESHOLD, static_cast<int>(kFrameMmapThreshold)) == 1 &&
        mallopt(M_TRIM_THRESHOLD, static_cast<int>(kFrameTrimThreshold)) == 1;
#endif
  });
  return applied;
}

}  // namespace dsavoid
