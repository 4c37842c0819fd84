// libFuzzer entry point for the point cloud and mesh parsers. Not built by
// CMake (only tests/<stage>/*_test.cc are); build and run it by hand:
//
//   clang++ -std=c++17 -g -O1 -fsanitize=fuzzer,address,undefined \
//     -Iinclude -Isrc -I/usr/include/eigen3 tests/io/fuzz/cloud_fuzz.cc \
//     src/io/pcd_reader.cc src/io/ply_reader.cc src/io/mesh_reader.cc \
//     src/io/lzf.cc -o /tmp/cloud_fuzz
//   /tmp/cloud_fuzz -max_total_time=300 -rss_limit_mb=2048 CORPUS_DIR
//
// The first input byte picks the parser (PCD, PLY cloud, OFF, OBJ, PLY
// mesh); the rest is the file. Any exception other than CloudError, any
// sanitizer report, crash, hang or out-of-memory is a bug.

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "dsavoid/io/mesh_reader.h"
#include "dsavoid/io/pcd_reader.h"
#include "dsavoid/io/ply_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data,
                                      std::size_t size) {
  if (size == 0) return 0;
  const std::string_view bytes(reinterpret_cast<const char*>(data) + 1,
                               size - 1);
  const std::string name = "fuzz";
  try {
    switch (data[0] % 5) {
      case 0:
        dsavoid::ParsePcd(bytes, name);
        break;
      case 1:
        dsavoid::ParsePly(bytes, name);
        break;
      case 2:
        dsavoid::ParseOff(bytes, name);
        break;
      case 3:
        dsavoid::ParseObj(bytes, name);
        break;
      default:
        dsavoid::ParsePlyMesh(bytes, name);
        break;
    }
  } catch (const dsavoid::CloudError&) {
    // The expected outcome for malformed input.
  }
  return 0;
}
