// Every input the fuzzers once broke a reader with (tests/fuzz/regressions/
// <target>/), replayed through the same target code (tests/fuzz/
// fuzz_targets.h) in the normal build: each must now end in an InputError
// or a result, never another exception. The seeds of scripts/fuzz_corpus.py
// run too when python3 is there. Lives in tests/library because the targets
// include the library's entry reader (the highest stage they touch).

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "common/temp_dir.h"
#include "fuzz/fuzz_targets.h"

namespace dsavoid {
namespace {

namespace fs = std::filesystem;

std::string ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

// Replays every file under folder/<target>/; returns how many.
int Replay(const fs::path& folder) {
  int count = 0;
  for (const std::string& target : fuzz::TargetNames()) {
    const fs::path dir = folder / target;
    if (!fs::is_directory(dir)) continue;
    for (const fs::directory_entry& file : fs::directory_iterator(dir)) {
      if (!file.is_regular_file()) continue;
      SCOPED_TRACE(file.path().string());
      EXPECT_NO_THROW(fuzz::RunTarget(target, ReadBytes(file.path())));
      ++count;
    }
  }
  return count;
}

TEST(FuzzRegressionTest, EverySavedInputIsHandled) {
  const fs::path folder =
      fs::path(DSAVOID_SOURCE_DIR) / "tests/fuzz/regressions";
  ASSERT_TRUE(fs::is_directory(folder)) << folder;
  // Every folder is a known target.
  for (const fs::directory_entry& dir : fs::directory_iterator(folder)) {
    if (!dir.is_directory()) continue;
    const std::string name = dir.path().filename().string();
    bool known = false;
    for (const std::string& t : fuzz::TargetNames()) known |= t == name;
    EXPECT_TRUE(known) << "no fuzz target " << name;
  }
  // Empty until a fuzzer finds something (docs/reliability.md).
  Replay(folder);
}

TEST(FuzzRegressionTest, SeedCorpusIsHandled) {
  if (std::system("python3 -c '' >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "python3 not found";
  }
  testing::TempDir dir;
  const std::string command = std::string("python3 ") + DSAVOID_SOURCE_DIR +
                              "/scripts/fuzz_corpus.py " + dir.path() +
                              " >/dev/null";
  ASSERT_EQ(std::system(command.c_str()), 0);
  EXPECT_GT(Replay(dir.path()), 30);
}

TEST(FuzzRegressionTest, UnknownTargetIsReported) {
  EXPECT_FALSE(fuzz::RunTarget("no-such-target", "x"));
  EXPECT_TRUE(fuzz::RunTarget("pcd", ""));
}

}  // namespace
}  // namespace dsavoid
