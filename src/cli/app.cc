#include "cli/app.h"

#include <exception>
#include <iostream>
#include <string>

namespace dsavoid {
namespace {

constexpr const char* kUsageHint = "\nRun 'dsavoid --help' for usage.\n";

}  // namespace

void ConfigureApp(CLI::App& app) {
  app.description(
      "dsavoid: realtime obstacle avoidance by dynamical-system modulation "
      "(Khansari-Zadeh & Billard 2012)");
  app.name("dsavoid");
  app.set_version_flag("--version", std::string("dsavoid ") + DSAVOID_VERSION,
                       "Print the version and exit");
  // At most one subcommand. "At least one" is checked after parsing: as a
  // CLI11 requirement it would hide "unexpected argument" errors.
  app.require_subcommand(0, 1);
}

int RunApp(CLI::App& app, int argc, char** argv) {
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
  } catch (const CommandFailed& e) {
    std::cerr << "dsavoid: " << e.what() << "\n";
    return kExitFailed;
  } catch (const std::exception& e) {
    std::cerr << "dsavoid: " << e.what() << "\n";
    return kExitError;
  }
  return 0;
}

}  // namespace dsavoid
