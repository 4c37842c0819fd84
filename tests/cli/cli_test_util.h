#pragma once
// Running the real dsavoid binary from the CLI tests.

#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "common/temp_dir.h"

namespace dsavoid {
namespace testing {

// The binary under test: $DSAVOID_BIN (set by CMake for ctest), else the
// build folder's bin/dsavoid.
inline std::string DsavoidBinary() {
  const char* env = std::getenv("DSAVOID_BIN");
  if (env != nullptr && *env != '\0') return env;
  return std::string(DSAVOID_BINARY_DIR) + "/bin/dsavoid";
}

struct RunResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

// Runs the shell command `command` in `dir`, capturing stdout and stderr in
// files outside `dir` so `dir` holds only what the command writes.
inline RunResult RunCommand(const TempDir& dir, const std::string& command) {
  static TempDir capture;
  const std::string out = capture.File("stdout");
  const std::string err = capture.File("stderr");
  const std::string line = "cd '" + dir.path() + "' && " + command + " > '" +
                           out + "' 2> '" + err + "' < /dev/null";
  const int status = std::system(line.c_str());
  RunResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + status;
  result.out = ReadAll(out);
  result.err = ReadAll(err);
  return result;
}

// Runs `dsavoid <args>` (args as shell words) in `dir`.
inline RunResult RunDsavoid(const TempDir& dir, const std::string& args) {
  return RunCommand(dir, "'" + DsavoidBinary() + "' " + args);
}

// `path` (relative to the source tree) as an absolute path.
inline std::string SourceFile(const std::string& path) {
  return std::string(DSAVOID_SOURCE_DIR) + "/" + path;
}

// The names in a folder, sorted.
inline std::vector<std::string> FolderEntries(const std::string& folder) {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace testing
}  // namespace dsavoid
