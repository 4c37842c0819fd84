#include "cli/simulate_command.h"

#include <unistd.h>

#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "cli/output.h"
#include "cli/plot_command.h"
#include "dsavoid/io/atomic_file.h"
#include "dsavoid/io/input_error.h"
#include "dsavoid/io/scene.h"
#include "dsavoid/sim/scene_simulation.h"
#include "dsavoid/sim/simulator.h"
#include "dsavoid/sim/trajectory_io.h"

namespace dsavoid {
namespace {

struct SimulateOptions {
  std::string scene_path;
  std::string out_path;
  std::string summary_path;
  std::string plot_path;
};

// The file or stream an output path names ("-" is stdout).
std::string OutputTarget(const std::string& path) {
  return path == "-" ? "/dev/stdout" : path;
}

// --out and the summary (stdout without --summary) must not be one file or
// one stream: the CSV and the JSON would be mixed.
void CheckDistinct(const SimulateOptions& options) {
  if (options.out_path.empty()) return;
  const std::string out = OutputTarget(options.out_path);
  if (options.summary_path.empty()) {
    if (out == "/dev/stdout") {
      throw InputError("command line", "--out",
                       "'" + options.out_path +
                           "' is stdout, where the summary goes without "
                           "--summary: give --summary a file");
    }
    return;
  }
  if (options.out_path == options.summary_path) {
    throw InputError(
        "command line", "--summary",
        "must differ from --out, both are '" + options.out_path + "'");
  }
  if (out == OutputTarget(options.summary_path)) {
    throw InputError("command line", "--summary",
                     "must differ from --out: '" + options.summary_path +
                         "' and '" + options.out_path + "' are both stdout");
  }
}

// "simulate: 3/10 trajectories" on one terminal line, rewritten in place.
void ShowProgress(int done, int total) {
  std::fprintf(stderr, "\rsimulate: %d/%d trajectories", done, total);
  if (done == total) std::fputc('\n', stderr);
  std::fflush(stderr);
}

void RunSimulate(const SimulateOptions& options) {
  CheckDistinct(options);
  const Scene scene = LoadScene(options.scene_path);
  // Both outputs are opened before the run, so a bad path fails before the
  // work and neither file appears unless both can be written.
  std::optional<AtomicFile> out;
  std::optional<AtomicFile> summary;
  if (!options.out_path.empty()) out.emplace(options.out_path);
  if (!options.summary_path.empty()) summary.emplace(options.summary_path);
  // --plot: a bad path fails before the work too (the probe is discarded).
  if (!options.plot_path.empty()) {
    AtomicFile probe(options.plot_path);
  }

  SimulationProgress progress;
  if (::isatty(STDERR_FILENO) == 1) progress = ShowProgress;
  const SceneSimulation result = SimulateScene(scene, progress);

  const std::string json = FormatSummaryJson(result.summaries);
  if (out.has_value()) out->Write(FormatTrajectoriesCsv(result));
  if (summary.has_value()) summary->Write(json);
  // The figure (`dsavoid plot` with its defaults) before the commits: if it
  // fails, no output appears.
  if (!options.plot_path.empty()) {
    WriteScenePlot(scene, PlotFlags{}, options.plot_path, &result);
  }
  if (out.has_value()) out->Commit();
  if (summary.has_value()) {
    summary->Commit();
  } else {
    WriteOutput("", json);
  }
}

}  // namespace

void RegisterSimulateCommand(CLI::App& app) {
  auto options = std::make_shared<SimulateOptions>();
  CLI::App* simulate = app.add_subcommand(
      "simulate",
      "Integrate the modulated DS of a scene from each simulation start "
      "(boundary-safe steps, Algorithm 1 escapes)");
  simulate->add_option("--scene", options->scene_path, "Scene file (YAML)")
      ->required()
      ->type_name("S.yaml");
  simulate
      ->add_option("--out", options->out_path,
                   "Trajectories CSV traj,t,x1..xd,v1..vd,gamma_min")
      ->type_name("traj.csv");
  simulate
      ->add_option("--summary", options->summary_path,
                   "Summary JSON, one entry per start (default: stdout)")
      ->type_name("sum.json");
  simulate
      ->add_option("--plot", options->plot_path,
                   "Figure PNG of the scene and the trajectories just "
                   "simulated (as 'dsavoid plot' with its defaults)")
      ->type_name("fig.png");
  simulate->callback([options] { RunSimulate(*options); });
}

}  // namespace dsavoid
