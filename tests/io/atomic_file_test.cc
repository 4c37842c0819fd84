#include "dsavoid/io/atomic_file.h"

#include <sys/stat.h>

#include <string>

#include <gtest/gtest.h>

#include "common/temp_dir.h"
#include "dsavoid/io/input_error.h"

namespace dsavoid {
namespace {

TEST(AtomicFileTest, AppearsOnlyOnCommit) {
  testing::TempDir dir;
  const std::string path = dir.File("out.csv");
  {
    AtomicFile file(path);
    file.Write("a,b\n");
    file.Write("1,2\n");
    // Before the commit only the temporary file exists, in the same folder.
    const std::vector<std::string> entries = dir.Entries();
    ASSERT_EQ(entries.size(), 1u);
    EXPECT_EQ(entries[0].rfind(".out.csv.tmp.", 0), 0u) << entries[0];
    file.Commit();
  }
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"out.csv"});
  EXPECT_EQ(testing::ReadAll(path), "a,b\n1,2\n");
}

TEST(AtomicFileTest, AbandonedFileLeavesTheOldOneUntouched) {
  testing::TempDir dir;
  const std::string path = dir.Write("out.csv", "old\n");
  {
    AtomicFile file(path);
    file.Write("new, partial");
  }
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"out.csv"});
  EXPECT_EQ(testing::ReadAll(path), "old\n");
  WriteFileAtomically(path, "new\n");
  EXPECT_EQ(testing::ReadAll(path), "new\n");
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"out.csv"});
}

TEST(AtomicFileTest, UsesNormalPermissions) {
  testing::TempDir dir;
  const std::string path = dir.File("p.txt");
  const mode_t mask = ::umask(022);
  WriteFileAtomically(path, "x");
  ::umask(mask);
  struct stat info;
  ASSERT_EQ(::stat(path.c_str(), &info), 0);
  EXPECT_EQ(info.st_mode & 0777, 0644u);
}

TEST(AtomicFileTest, Errors) {
  testing::TempDir dir;
  const auto error_of = [](const std::string& path) -> std::string {
    try {
      AtomicFile file(path);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  const std::string missing = dir.File("no/such/dir/out.csv");
  EXPECT_EQ(error_of(missing),
            missing + ": (file): cannot create: No such file or directory");
  EXPECT_EQ(error_of(dir.path()),
            dir.path() + ": (file): cannot create: is a directory");
  EXPECT_EQ(error_of(dir.path() + "/"),
            dir.path() + "/: (file): cannot create: not a file name");
  EXPECT_EQ(error_of("/dev/null"),
            "/dev/null: (file): cannot create: exists and is not a regular "
            "file");
  AtomicFile file(dir.File("twice.txt"));
  file.Commit();
  try {
    file.Commit();
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(
        std::string(e.what()),
        dir.File("twice.txt") + ": (file): cannot write: file already closed");
  }
}

}  // namespace
}  // namespace dsavoid
