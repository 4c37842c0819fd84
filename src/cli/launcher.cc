// dsavoid: the executable users run. `dsavoid field` runs here; every other
// command line (other subcommands, --help, --version, errors) is handed
// unchanged to dsavoid-full in the same directory, with execv.
//
// Why two executables: `field` is the batch-evaluation path (issue 12: end
// to end <= 1 us per point) and needs only the core, io and sim stages. The
// full tool links PCL, OpenCV, VTK, CGAL and Ceres (166 shared libraries);
// their dynamic loading alone cost about 0.4 s of CPU per process, more than
// the whole evaluation of 200,000 points (docs/performance.md). This binary
// links none of them. git dispatches its subcommands the same way.

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <iostream>
#include <string>
#include <string_view>

#include <CLI/CLI.hpp>

#include "cli/app.h"
#include "cli/field_command.h"

namespace {

// Path of dsavoid-full: next to this executable (/proc/self/exe resolves
// symbolic links, so a link to dsavoid elsewhere still finds it).
std::string FullToolPath() {
  std::string self(4096, '\0');
  const ssize_t n = readlink("/proc/self/exe", self.data(), self.size() - 1);
  if (n <= 0) return "dsavoid-full";
  self.resize(static_cast<std::size_t>(n));
  const std::size_t slash = self.rfind('/');
  return self.substr(0, slash + 1) + "dsavoid-full";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && std::string_view(argv[1]) == "field") {
    CLI::App app;
    dsavoid::ConfigureApp(app);
    dsavoid::RegisterFieldCommand(app);
    return dsavoid::RunApp(app, argc, argv);
  }
  const std::string full = FullToolPath();
  execv(full.c_str(), argv);
  // execv returns only on failure.
  std::cerr << "dsavoid: cannot run " << full << ": " << std::strerror(errno)
            << " (dsavoid-full must sit next to dsavoid)\n";
  return dsavoid::kExitError;
}
