#pragma once
// The command line shared by the two executables of the tool (see
// launcher.cc): the top-level App's settings and the one place that turns
// parse errors and exceptions into a message on stderr and exit code 2.

#include <CLI/CLI.hpp>

namespace dsavoid {

/// Exit code of every error (bad flags, bad input files, failed output).
inline constexpr int kExitError = 2;

/// Sets the description, the --version flag and "at most one subcommand"
/// on `app`.
void ConfigureApp(CLI::App& app);

/// Parses `argv` with `app` (which runs the chosen subcommand) and returns
/// the exit code: 0 on success, --help and --version; 2 after printing one
/// line `dsavoid: <problem>` on stderr for a parse error, a missing
/// subcommand or any exception a subcommand throws.
int RunApp(CLI::App& app, int argc, char** argv);

}  // namespace dsavoid
