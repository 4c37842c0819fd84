// The dsavoid binary's top level: help, version, subcommand dispatch.

#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli_test_util.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;
using ::testing::MatchesRegex;
using testing::RunDsavoid;
using testing::RunResult;
using testing::TempDir;

TEST(MainTest, Version) {
  TempDir dir;
  const RunResult r = RunDsavoid(dir, "--version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.out, MatchesRegex("dsavoid [0-9]+\\.[0-9]+\\.[0-9]+\n"));
  EXPECT_EQ(r.err, "");
}

TEST(MainTest, HelpListsSubcommands) {
  TempDir dir;
  for (const char* flag : {"--help", "-h"}) {
    const RunResult r = RunDsavoid(dir, flag);
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_THAT(r.out, HasSubstr("Usage: dsavoid"));
    EXPECT_THAT(r.out, HasSubstr("field"));
    EXPECT_EQ(r.err, "");
  }
}

TEST(MainTest, SubcommandHelp) {
  TempDir dir;
  const RunResult r = RunDsavoid(dir, "field --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.out, HasSubstr("--scene"));
  EXPECT_THAT(r.out, HasSubstr("--points"));
  EXPECT_THAT(r.out, HasSubstr("--time"));
  EXPECT_THAT(r.out, HasSubstr("--out"));
}

// `dsavoid` runs `field` itself and execs dsavoid-full for the rest; without
// dsavoid-full next to it, the rest fails with one clear line.
TEST(MainTest, LauncherNeedsTheFullToolBesideIt) {
  TempDir dir;
  const std::string copy = dir.File("dsavoid");
  ASSERT_EQ(
      std::system(
          ("cp '" + testing::DsavoidBinary() + "' '" + copy + "'").c_str()),
      0);
  TempDir cwd;
  const RunResult field =
      testing::RunCommand(cwd, "'" + copy + "' field --help");
  EXPECT_EQ(field.exit_code, 0);
  EXPECT_THAT(field.out, HasSubstr("--scene"));
  const RunResult fit = testing::RunCommand(cwd, "'" + copy + "' fit --help");
  EXPECT_EQ(fit.exit_code, 2);
  EXPECT_EQ(fit.err, "dsavoid: cannot run " + dir.File("dsavoid-full") +
                         ": No such file or directory (dsavoid-full must sit "
                         "next to dsavoid)\n");
}

TEST(MainTest, BadCommandLines) {
  TempDir dir;
  const RunResult none = RunDsavoid(dir, "");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_EQ(none.err,
            "dsavoid: command line: a subcommand is required\n"
            "Run 'dsavoid --help' for usage.\n");
  const RunResult unknown = RunDsavoid(dir, "fly");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_EQ(unknown.err,
            "dsavoid: command line: The following argument was not "
            "expected: fly\nRun 'dsavoid --help' for usage.\n");
  const RunResult flag = RunDsavoid(dir, "--colour");
  EXPECT_EQ(flag.exit_code, 2);
  EXPECT_THAT(flag.err, HasSubstr("--colour"));
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{});
}

}  // namespace
}  // namespace dsavoid
