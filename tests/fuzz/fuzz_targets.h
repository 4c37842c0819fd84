#pragma once
// The fuzz targets of the project: one parser per target, fed the bytes of
// one input. Shared by the libFuzzer programs (tests/fuzz/*_fuzz.cc, built
// by scripts/fuzz.sh with clang) and by the regression test that replays
// every saved input (tests/library/fuzz_regression_test.cc), so that a crash
// found once stays fixed.
//
// The contract under test: malformed input throws dsavoid::InputError (or a
// subclass: CloudError, YamlError) with a message; anything else (another
// exception, a sanitizer report, a crash, a hang, running out of memory) is
// a bug.
//
// The perception config target links perception_config.cc and the option
// checks (src/perception/perception_options.cc) only: no PCL, CGAL or
// Ceres.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "dsavoid/io/classification.h"
#include "dsavoid/io/csv.h"
#include "dsavoid/io/input_error.h"
#include "dsavoid/io/mesh_reader.h"
#include "dsavoid/io/npy.h"
#include "dsavoid/io/pcd_reader.h"
#include "dsavoid/io/ply_reader.h"
#include "dsavoid/io/scene.h"
#include "dsavoid/io/stream_scene.h"
#include "dsavoid/library/object_library.h"
#include "dsavoid/perception/perception_config.h"

namespace dsavoid {
namespace fuzz {

/// The names of the targets, in the order of scripts/fuzz.sh.
inline const std::vector<std::string>& TargetNames() {
  static const std::vector<std::string> names = {"pcd",
                                                 "ply",
                                                 "off",
                                                 "obj",
                                                 "scene",
                                                 "stream",
                                                 "library_entry",
                                                 "field_csv",
                                                 "field_npy",
                                                 "classes",
                                                 "perception_config"};
  return names;
}

/// Runs target `name` on `bytes`. Returns false for an unknown name; lets
/// any exception but InputError escape.
inline bool RunTarget(const std::string& name, std::string_view bytes) {
  const std::string source = "fuzz-input";
  const std::string text(bytes);
  try {
    if (name == "pcd") {
      ParsePcd(bytes, source);
    } else if (name == "ply") {
      // The first byte picks the cloud or the mesh reader.
      if (bytes.empty()) return true;
      if (bytes[0] & 1) {
        ParsePly(bytes.substr(1), source);
      } else {
        ParsePlyMesh(bytes.substr(1), source);
      }
    } else if (name == "off") {
      ParseOff(bytes, source);
    } else if (name == "obj") {
      ParseObj(bytes, source);
    } else if (name == "scene") {
      ParseScene(text, source);
    } else if (name == "stream") {
      ParseStreamScene(text, source);
    } else if (name == "library_entry") {
      ParseLibraryEntry(text, source, "/nonexistent-fuzz-folder");
    } else if (name == "field_csv") {
      // The first byte picks the dimension (2-7), as `field --dimension`.
      if (bytes.empty()) return true;
      ParsePointsCsv(text.substr(1), source,
                     2 + static_cast<unsigned char>(bytes[0]) % 6);
    } else if (name == "field_npy") {
      if (bytes.empty()) return true;
      ParsePointsNpy(text.substr(1), source,
                     2 + static_cast<unsigned char>(bytes[0]) % 6);
    } else if (name == "classes") {
      // The first byte picks the format: odd .cla, even classes.csv.
      if (bytes.empty()) return true;
      ParseClassification(text.substr(1), source,
                          (bytes[0] & 1) ? ClassificationFormat::kCla
                                         : ClassificationFormat::kCsv);
    } else if (name == "perception_config") {
      ParsePerceptionConfig(text, source);
    } else {
      return false;
    }
  } catch (const InputError&) {
    // The expected outcome for malformed input.
  }
  return true;
}

}  // namespace fuzz
}  // namespace dsavoid
