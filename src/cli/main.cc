// dsavoid: the command-line tool. Each subcommand lives in its own
// <name>_command.{h,cc} with a Register<Name>Command(CLI::App&); add one
// line below per subcommand.
//
// Exit codes: 0 success (also --help, --version), 2 any error (bad flags,
// bad input files, failed output). Errors print one line on stderr:
// `dsavoid: <file>: <field>: <problem>`.

#include <exception>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "cli/field_command.h"
#include "cli/fit_command.h"
#include "cli/library_command.h"
#include "cli/plot_command.h"
#include "cli/sample_command.h"
#include "cli/simulate_command.h"

namespace {

constexpr int kExitError = 2;
constexpr const char* kUsageHint = "\nRun 'dsavoid --help' for usage.\n";

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "dsavoid: realtime obstacle avoidance by dynamical-system modulation "
      "(Khansari-Zadeh & Billard 2012)",
      "dsavoid"};
  app.set_version_flag("--version", std::string("dsavoid ") + DSAVOID_VERSION,
                       "Print the version and exit");
  // At most one subcommand. "At least one" is checked after parsing: as a
  // CLI11 requirement it would hide "unexpected argument" errors.
  app.require_subcommand(0, 1);

  dsavoid::RegisterFieldCommand(app);
  dsavoid::RegisterFitCommand(app);
  dsavoid::RegisterLibraryCommand(app);
  dsavoid::RegisterSimulateCommand(app);
  dsavoid::RegisterPlotCommand(app);
  dsavoid::RegisterSampleCommand(app);

  try {
    app.parse(argc, argv);
    if (app.get_subcommands().empty()) {
      std::cerr << "dsavoid: command line: a subcommand is required"
                << kUsageHint;
      return kExitError;
    }
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::cerr << "dsavoid: command line: " << e.what() << kUsageHint;
    return kExitError;
  } catch (const std::exception& e) {
    std::cerr << "dsavoid: " << e.what() << "\n";
    return kExitError;
  }
  return 0;
}
