#pragma once
// The real data next to the repository (../shared/data: PCL scans, PSB and
// YCB meshes; ../shared/regressions: scenes that once misbehaved). It may be
// absent on a developer's machine: tests that use it skip then. CI has it
// and sets DSAVOID_REQUIRE_DATA=1 (.ci/run), under which a missing file
// fails the test instead, so a moved file cannot turn a test into a skip.

#include <cstdlib>
#include <cstring>
#include <filesystem>

#include <gtest/gtest.h>

namespace dsavoid {
namespace testing_data {

/// ../shared next to the source tree (may not exist).
inline std::filesystem::path SharedDir() {
  return std::filesystem::path(DSAVOID_SOURCE_DIR) / ".." / "shared";
}

/// ../shared/data/<relative>.
inline std::filesystem::path SharedData(const std::string& relative = "") {
  return SharedDir() / "data" / relative;
}

/// ../shared/regressions/<relative>.
inline std::filesystem::path Regression(const std::string& relative = "") {
  return SharedDir() / "regressions" / relative;
}

/// True if DSAVOID_REQUIRE_DATA=1: missing shared data is a failure.
inline bool DataRequired() {
  const char* value = std::getenv("DSAVOID_REQUIRE_DATA");
  return value != nullptr && std::strcmp(value, "1") == 0;
}

}  // namespace testing_data
}  // namespace dsavoid

/// Skips the test (fails it under DSAVOID_REQUIRE_DATA=1) when `path` does
/// not exist. Use at the top of a test body.
#define DSAVOID_REQUIRE_SHARED(required)                           \
  do {                                                             \
    const std::filesystem::path dsavoid_required_path_(required);  \
    if (!std::filesystem::exists(dsavoid_required_path_)) {        \
      if (::dsavoid::testing_data::DataRequired()) {               \
        FAIL() << "shared data missing (DSAVOID_REQUIRE_DATA=1): " \
               << dsavoid_required_path_.string();                 \
      }                                                            \
      GTEST_SKIP() << "shared data not found: "                    \
                   << dsavoid_required_path_.string();             \
    }                                                              \
  } while (false)
