// The libFuzzer program of one target of tests/fuzz/fuzz_targets.h, chosen
// at compile time (DSAVOID_FUZZ_TARGET, a string: tests/fuzz/CMakeLists.txt
// builds one program per target). Run one with scripts/fuzz.sh TARGET
// SECONDS.

#include "fuzz_targets.h"

#ifndef DSAVOID_FUZZ_TARGET
#error "DSAVOID_FUZZ_TARGET must name the target"
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data,
                                      std::size_t size) {
  dsavoid::fuzz::RunTarget(
      DSAVOID_FUZZ_TARGET,
      std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
