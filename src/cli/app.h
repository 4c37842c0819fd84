#pragma once
// The command line shared by the two executables of the tool (see
// launcher.cc): the top-level App's settings and the one place that turns
// parse errors and exceptions into a message on stderr and exit code 2.

#include <stdexcept>

#include <CLI/CLI.hpp>

namespace dsavoid {

/// Exit code of every error (bad flags, bad input files, failed output).
inline constexpr int kExitError = 2;

/// Exit code of a command that ran to the end and found what it checks
/// broken (e.g. `soak` with a failed trajectory); its output is written.
inline constexpr int kExitFailed = 1;

/// Thrown by a command whose checks failed after it wrote its output:
/// RunApp prints `dsavoid: <what>` and returns kExitFailed.
class CommandFailed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Sets the description, the --version flag and "at most one subcommand"
/// on `app`.
void ConfigureApp(CLI::App& app);

/// Parses `argv` with `app` (which runs the chosen subcommand) and returns
/// the exit code: 0 on success, --help and --version; 2 after printing one
/// line `dsavoid: <problem>` on stderr for a parse error, a missing
/// subcommand or any exception a subcommand throws; 1 after a
/// CommandFailed.
int RunApp(CLI::App& app, int argc, char** argv);

}  // namespace dsavoid
