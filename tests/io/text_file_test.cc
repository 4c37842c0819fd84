#include "dsavoid/io/text_file.h"

#include <string>

#include <gtest/gtest.h>

#include "common/temp_dir.h"
#include "dsavoid/io/input_error.h"

namespace dsavoid {
namespace {

std::string ErrorOf(const std::string& path) {
  try {
    ReadTextFile(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(TextFileTest, ReadsWholeFile) {
  testing::TempDir dir;
  const std::string text("a\nb\0c", 5);
  EXPECT_EQ(ReadTextFile(dir.Write("f", text)), text);
}

TEST(TextFileTest, Errors) {
  testing::TempDir dir;
  EXPECT_EQ(
      ErrorOf(dir.File("none")),
      dir.File("none") + ": (file): cannot read: No such file or directory");
  EXPECT_EQ(ErrorOf(dir.path()),
            dir.path() + ": (file): cannot read: is a directory");
  EXPECT_EQ(ErrorOf("/dev/zero"),
            "/dev/zero: (file): cannot read: not a regular file");
}

}  // namespace
}  // namespace dsavoid
