// dsavoid-full: the command-line tool with every subcommand (the launcher
// `dsavoid`, launcher.cc, runs `field` itself and hands everything else to
// this executable). Each subcommand lives in its own <name>_command.{h,cc}
// with a Register<Name>Command(CLI::App&); add one line below per
// subcommand.
//
// Exit codes: 0 success (also --help, --version), 1 a check failed
// (`soak`), 2 any error (bad flags,
// bad input files, failed output). Errors print one line on stderr:
// `dsavoid: <file>: <field>: <problem>`.

#include <CLI/CLI.hpp>

#include "cli/app.h"
#include "cli/field_command.h"
#include "cli/fit_command.h"
#include "cli/library_command.h"
#include "cli/plot_command.h"
#include "cli/render_command.h"
#include "cli/sample_command.h"
#include "cli/simulate_command.h"
#include "cli/soak_command.h"
#include "cli/stream_command.h"
#include "cli/validate_command.h"

int main(int argc, char** argv) {
  CLI::App app;
  dsavoid::ConfigureApp(app);
  dsavoid::RegisterFieldCommand(app);
  dsavoid::RegisterFitCommand(app);
  dsavoid::RegisterLibraryCommand(app);
  dsavoid::RegisterSimulateCommand(app);
  dsavoid::RegisterPlotCommand(app);
  dsavoid::RegisterSampleCommand(app);
  dsavoid::RegisterRenderCommand(app);
  dsavoid::RegisterValidateCommand(app);
  dsavoid::RegisterStreamCommand(app);
  dsavoid::RegisterDemoCommand(app);
  dsavoid::RegisterSoakCommand(app);
  return dsavoid::RunApp(app, argc, argv);
}
