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

// Outputs over 8 MiB are flushed in the background while written; the
// file is still complete at Commit and absent without it.
TEST(AtomicFileTest, LargeOutputsFlushedWhileWritten) {
  testing::TempDir dir;
  const std::string path = dir.Write("big.bin", "old\n");
  std::string block(size_t{1} << 20, '\0');
  for (size_t i = 0; i < block.size(); ++i) {
    block[i] = static_cast<char>('a' + i % 26);
  }
  constexpr int kBlocks = 20;  // two background flushes
  {
    AtomicFile file(path);
    for (int i = 0; i < kBlocks; ++i) file.Write(block);
    // Abandoned: the old file stays, the temporary goes.
  }
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"big.bin"});
  EXPECT_EQ(testing::ReadAll(path), "old\n");
  {
    AtomicFile file(path);
    for (int i = 0; i < kBlocks; ++i) file.Write(block);
    file.Write("end");
    file.Commit();
  }
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"big.bin"});
  const std::string written = testing::ReadAll(path);
  ASSERT_EQ(written.size(), kBlocks * block.size() + 3);
  for (int i = 0; i < kBlocks; ++i) {
    ASSERT_EQ(written.compare(i * block.size(), block.size(), block), 0) << i;
  }
  EXPECT_EQ(written.substr(kBlocks * block.size()), "end");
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

TEST(AtomicFileTest, StandardStreams) {
  for (const char* path : {"-", "/dev/stdout", "/dev/stderr"}) {
    EXPECT_TRUE(IsStandardStream(path)) << path;
  }
  for (const char* path : {"", "--", "out.txt", "/dev/null", "/dev/stdin",
                           "./-", "/dev/stdout/x"}) {
    EXPECT_FALSE(IsStandardStream(path)) << path;
  }
  // Written at Commit, all at once; nothing without Commit.
  for (const char* path : {"-", "/dev/stdout"}) {
    ::testing::internal::CaptureStdout();
    {
      AtomicFile abandoned(path);
      abandoned.Write("lost\n");
    }
    AtomicFile file(path);
    file.Write("one ");
    file.Write("two\n");
    EXPECT_EQ(::testing::internal::GetCapturedStdout(), "") << path;
    ::testing::internal::CaptureStdout();
    file.Commit();
    EXPECT_EQ(::testing::internal::GetCapturedStdout(), "one two\n") << path;
    EXPECT_THROW(file.Write("more"), InputError);
    EXPECT_THROW(file.Commit(), InputError);
  }
  ::testing::internal::CaptureStderr();
  WriteFileAtomically("/dev/stderr", "to stderr\n");
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "to stderr\n");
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
