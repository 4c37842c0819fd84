#include "cli/plot_command.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "cli/flag_parse.h"
#include "dsavoid/core/modulator.h"
#include "dsavoid/io/input_error.h"
#include "dsavoid/io/scene.h"
#include "dsavoid/plot/figure.h"
#include "dsavoid/plot/image.h"
#include "dsavoid/sim/boundary_equilibria.h"
#include "dsavoid/sim/dynamics.h"
#include "dsavoid/sim/scene_simulation.h"
#include "dsavoid/sim/simulator.h"

namespace dsavoid {
namespace {

// A comma-separated list of numbers; `count` > 0 requires that many.
std::vector<double> ParseNumbers(const std::string& text,
                                 const std::string& flag, int count,
                                 const std::string& form) {
  std::vector<double> values;
  std::stringstream in(text);
  std::string item;
  const auto bad = [&]() {
    BadFlag(flag, "expected " + form + ", got '" + text + "'");
  };
  if (text.empty()) bad();
  while (std::getline(in, item, ',')) {
    const char* begin = item.c_str();
    char* end = nullptr;
    const double value = std::strtod(begin, &end);
    while (end != nullptr && *end == ' ') ++end;
    if (item.empty() || end == begin || *end != '\0') bad();
    if (!std::isfinite(value)) {
      BadFlag(flag, "values must be finite numbers, got '" + text + "'");
    }
    values.push_back(value);
  }
  if (!text.empty() && text.back() == ',') bad();
  if (count > 0 && static_cast<int>(values.size()) != count) bad();
  return values;
}

int ParseIndex(double value, const std::string& flag, const std::string& text) {
  if (value != std::floor(value)) {
    BadFlag(flag, "expected whole numbers, got '" + text + "'");
  }
  return static_cast<int>(value);
}

// Whether the DS has an attractor worth marking (a limit cycle's centre, or
// the default origin of a formula, is not one).
bool HasAttractor(const DsSpec& ds) {
  switch (ds.type) {
    case DsType::kLinear:
    case DsType::kGmr:
      return true;
    case DsType::kExpression:
      return ds.target_given;
    case DsType::kLimitCycle:
      return false;
  }
  return false;
}

// The figure trajectories of a simulation: stalled runs as the simulator
// says, each state flagged when the step that produced it was an Algorithm 1
// step; `nominal` for the runs without obstacles.
std::vector<plot::FigureTrajectory> FigureTrajectories(
    const SceneSimulation& simulation, int d, bool nominal) {
  std::vector<plot::FigureTrajectory> runs;
  for (size_t j = 0; j < simulation.trajectories.size(); ++j) {
    const std::vector<TrajectorySample>& samples = simulation.trajectories[j];
    plot::FigureTrajectory run;
    run.states.resize(d, static_cast<Eigen::Index>(samples.size()));
    std::vector<bool> escaping(samples.size(), false);
    for (size_t i = 0; i < samples.size(); ++i) {
      run.states.col(static_cast<Eigen::Index>(i)) = samples[i].x;
      if (i > 0) escaping[i] = samples[i - 1].escaping;
    }
    if (nominal) {
      run.kind = plot::TrajectoryKind::kNominal;
    } else {
      run.kind = simulation.summaries[j].stalled
                     ? plot::TrajectoryKind::kStalled
                     : plot::TrajectoryKind::kModulated;
      run.escaping = std::move(escaping);
    }
    runs.push_back(std::move(run));
  }
  return runs;
}

// Runs every start of the scene; with_obstacles = false gives the nominal
// (unmodulated) runs. `simulated`: the scene's own simulation, reused for
// the modulated runs unless --escape overrides the scene's setting.
std::vector<plot::FigureTrajectory> Simulate(const Scene& scene,
                                             bool with_obstacles,
                                             std::optional<bool> escape,
                                             const SceneSimulation* simulated) {
  if (!scene.simulation || scene.simulation->starts.empty()) return {};
  if (with_obstacles && simulated != nullptr && !escape) {
    return FigureTrajectories(*simulated, scene.dimension, false);
  }
  SimulationSpec spec = *scene.simulation;
  if (escape) spec.options.escape.enabled = *escape;
  if (with_obstacles) {
    return FigureTrajectories(SimulateScene(scene, spec), scene.dimension,
                              false);
  }
  Scene free = scene;
  free.obstacles.clear();
  return FigureTrajectories(SimulateScene(free, spec), scene.dimension, true);
}

// The options of one panel with axes `pair` ("i,j"), size w x h.
plot::FigureOptions ParseFigureOptions(const Scene& scene,
                                       const PlotFlags& flags,
                                       const std::string& pair, int w, int h,
                                       const Eigen::VectorXd& default_slice) {
  const int d = scene.dimension;
  plot::FigureOptions options;
  options.width = w;
  options.height = h;
  if (!flags.range.empty()) {
    const std::vector<double> r = ParseNumbers(
        flags.range, "--range", 4, "xmin,xmax,ymin,ymax (four numbers)");
    options.range = plot::PlotRange{r[0], r[1], r[2], r[3]};
    std::string why;
    if (!options.range->IsValid(&why)) BadFlag("--range", why);
  }
  const std::vector<double> axes = ParseNumbers(
      pair, "--axes", 2, "i,j (two axis numbers; panels separated by ;)");
  const int i = ParseIndex(axes[0], "--axes", pair);
  const int j = ParseIndex(axes[1], "--axes", pair);
  if (i < 1 || i > d || j < 1 || j > d) {
    BadFlag("--axes", "axis numbers must be within 1.." + std::to_string(d) +
                          " (the scene's dimension), got '" + pair + "'");
  }
  if (i == j) {
    BadFlag("--axes", "the two axes must differ, got '" + pair + "'");
  }
  options.view.axis_x = i - 1;
  options.view.axis_y = j - 1;
  if (flags.slice.empty()) {
    options.view.point = default_slice;
  } else {
    const std::vector<double> v =
        ParseNumbers(flags.slice, "--slice", d,
                     std::to_string(d) + " numbers (the scene's dimension)");
    options.view.point = Eigen::Map<const Eigen::VectorXd>(v.data(), d);
  }
  if (!std::isfinite(flags.time)) {
    BadFlag("--time", "must be a finite number");
  }
  if (flags.density < 4 || flags.density > 200) {
    BadFlag("--density", "must be within 4..200 streamlines, got " +
                             std::to_string(flags.density));
  }
  options.streamlines = flags.streamlines;
  // --density counts streamlines across 800 pixels: panels of a grid keep
  // the spacing of a single figure.
  options.streamline_options.spacing =
      std::min(1.0, 800.0 / flags.density / std::max(w, h));
  options.axis_symbol = flags.symbol;
  options.axis_unit = flags.unit;
  options.title = flags.title;
  std::string why;
  if (!options.IsValid(&why)) BadFlag("figure", why);
  return options;
}

std::optional<bool> ParseEscape(const std::string& text) {
  if (text.empty()) return std::nullopt;
  if (text == "on") return true;
  if (text == "off") return false;
  BadFlag("--escape", "expected on or off, got '" + text + "'");
}

// `--series gamma`: min_k Gamma_k (inflated obstacles) of every run over
// time, with the boundary Gamma = 1 dashed.
void WriteGammaSeries(const Scene& scene, const PlotFlags& flags, int width,
                      int height, std::optional<bool> escape,
                      const SceneSimulation* simulated,
                      const std::string& out_path) {
  plot::SeriesOptions options;
  options.width = width;
  options.height = height;
  options.title = flags.title;
  if (!flags.range.empty()) {
    const std::vector<double> r = ParseNumbers(
        flags.range, "--range", 4, "tmin,tmax,ymin,ymax (four numbers)");
    options.range = plot::PlotRange{r[0], r[1], r[2], r[3]};
  }
  std::string why;
  if (!options.IsValid(&why)) BadFlag("--range", why);
  if (!scene.simulation || scene.simulation->starts.empty()) {
    throw YamlError(scene.source_path, "simulation.starts",
                    "--series needs trajectories to plot");
  }
  const double dt = scene.simulation->options.dt;
  const Modulator<Eigen::Dynamic> obstacles(scene.obstacles, scene.modulation);
  plot::SeriesFigure figure;
  figure.level = 1.0;
  std::vector<plot::FigureTrajectory> runs;
  if (flags.nominal) runs = Simulate(scene, false, escape, nullptr);
  for (plot::FigureTrajectory& run : Simulate(scene, true, escape, simulated)) {
    runs.push_back(std::move(run));
  }
  for (const plot::FigureTrajectory& run : runs) {
    plot::TimeSeries series;
    series.kind = run.kind == plot::TrajectoryKind::kNominal
                      ? plot::TrajectoryKind::kNominal
                      : plot::TrajectoryKind::kModulated;
    for (Eigen::Index i = 0; i < run.states.cols(); ++i) {
      const Vec<Eigen::Dynamic> x = run.states.col(i);
      const double gamma = obstacles.MinGamma(x);
      if (!std::isfinite(gamma)) continue;  // no obstacles
      series.t.push_back(static_cast<double>(i) * dt);
      series.value.push_back(gamma);
    }
    figure.series.push_back(std::move(series));
  }
  plot::WritePng(plot::RenderSeries(figure, options).image, out_path);
}

}  // namespace

void WriteScenePlot(const Scene& scene, const PlotFlags& flags,
                    const std::string& out_path,
                    const SceneSimulation* simulated) {
  if (out_path.empty()) BadFlag("--out", "must name the PNG file to write");
  const std::optional<bool> escape = ParseEscape(flags.escape);
  if (!flags.series.empty() && flags.series != "gamma") {
    BadFlag("--series", "expected gamma, got '" + flags.series + "'");
  }
  std::unique_ptr<Dynamics> dynamics = MakeSceneDynamics(scene);
  const Eigen::VectorXd target = dynamics->target();
  const std::vector<double> size =
      ParseNumbers(flags.size, "--size", 2, "W,H (two whole numbers)");
  const int width = ParseIndex(size[0], "--size", flags.size);
  const int height = ParseIndex(size[1], "--size", flags.size);
  if (width < 200 || width > 4000 || height < 200 || height > 4000) {
    BadFlag("--size", "each side must be within 200..4000 pixels, got '" +
                          flags.size + "'");
  }
  if (flags.series == "gamma") {
    WriteGammaSeries(scene, flags, width, height, escape, simulated, out_path);
    return;
  }
  // Panels: "i,j;k,l;..." in a grid, 1 row for up to 3 panels, else about
  // square with more rows than columns (the paper's Figs. 19a and 20a).
  std::vector<std::string> pairs;
  {
    std::stringstream in(flags.axes);
    for (std::string pair; std::getline(in, pair, ';');) pairs.push_back(pair);
    if (pairs.empty() || flags.axes.back() == ';') pairs.push_back("");
  }
  if (pairs.size() > 16) {
    BadFlag("--axes", "at most 16 panels, got " + std::to_string(pairs.size()));
  }
  const int n = static_cast<int>(pairs.size());
  const int rows =
      n <= 3 ? 1
             : static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  const int columns = (n + rows - 1) / rows;
  const int panel_w = width / columns;
  const int panel_h = height / rows;
  if (panel_w < 200 || panel_h < 200) {
    BadFlag("--size", "too small for " + std::to_string(n) +
                          " panels: each needs at least 200x200 pixels, got " +
                          std::to_string(panel_w) + "x" +
                          std::to_string(panel_h));
  }
  std::vector<plot::FigureOptions> panels;
  for (const std::string& pair : pairs) {
    panels.push_back(
        ParseFigureOptions(scene, flags, pair, panel_w, panel_h, target));
  }
  const plot::FigureOptions& options = panels.front();

  plot::Figure figure;
  figure.obstacles = scene.obstacles;
  if (flags.target && HasAttractor(scene.ds)) figure.target = target;
  if (flags.trajectories) {
    if (flags.nominal) {
      figure.trajectories = Simulate(scene, false, escape, nullptr);
    }
    for (plot::FigureTrajectory& run :
         Simulate(scene, true, escape, simulated)) {
      figure.trajectories.push_back(std::move(run));
    }
  }
  if (flags.equilibria) {
    if (scene.dimension != 2) {
      BadFlag("--equilibria", "needs a 2-D scene, got dimension " +
                                  std::to_string(scene.dimension));
    }
    BoundaryEquilibriaOptions equilibria_options;
    equilibria_options.time = flags.time;
    for (const BoundaryEquilibrium& e :
         FindBoundaryEquilibria(*dynamics, ConvertObstacles<2>(scene.obstacles),
                                equilibria_options)) {
      plot::FigureMarker marker;
      marker.x = e.x_W;
      marker.kind = e.kind == BoundaryEquilibriumKind::kMinimum
                        ? plot::MarkerKind::kMinimum
                    : e.kind == BoundaryEquilibriumKind::kSaddle
                        ? plot::MarkerKind::kSaddle
                        : plot::MarkerKind::kSource;
      figure.markers.push_back(marker);
    }
  }
  if (options.streamlines) {
    auto modulator = std::make_shared<Modulator<Eigen::Dynamic>>(
        scene.obstacles, scene.modulation);
    std::shared_ptr<Dynamics> ds(std::move(dynamics));
    const double t = flags.time;
    const int d = scene.dimension;
    figure.field = [modulator, ds, t, d](const Eigen::VectorXd& x,
                                         Eigen::VectorXd* xdot) {
      Vec<Eigen::Dynamic> f(d);
      ds->Evaluate(t, x, f);
      if (!f.allFinite()) return false;
      const Modulated<Eigen::Dynamic> m = modulator->Modulate(x, f);
      if (m.status != PointStatus::kFree) return false;
      *xdot = m.velocity;
      return true;
    };
  }
  plot::WritePng(plot::RenderPanels(figure, panels, columns), out_path);
}

void RegisterPlotCommand(CLI::App& app) {
  auto flags = std::make_shared<PlotFlags>();
  // --no-* switches, folded into `flags` when the command runs.
  struct Negations {
    bool no_streamlines = false;
    bool no_trajectories = false;
    bool no_target = false;
  };
  auto negations = std::make_shared<Negations>();
  auto scene_path = std::make_shared<std::string>();
  auto out_path = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "plot",
      "Draw a scene as a paper figure (PNG): obstacles, safety margins, "
      "streamlines of the modulated field, trajectories, target");
  cmd->add_option("--scene", *scene_path, "Scene file (YAML)")->required();
  cmd->add_option("--out", *out_path, "PNG file to write")->required();
  cmd->add_option("--size", flags->size, "Image size W,H in pixels")
      ->capture_default_str();
  cmd->add_option("--range", flags->range,
                  "Plotted window xmin,xmax,ymin,ymax (default: fitted to "
                  "the trajectories and obstacles, equal scales)");
  cmd->add_option("--axes", flags->axes,
                  "State coordinates i,j drawn across and up (1-based); "
                  "several panels: i,j;k,l;...")
      ->capture_default_str();
  cmd->add_option("--slice", flags->slice,
                  "Point v1,..,vd the plotted plane passes through (3-D and "
                  "N-D scenes; default: the DS target)");
  cmd->add_option("--time", flags->time,
                  "Time t (s) of the streamline field (non-autonomous DS)")
      ->capture_default_str();
  cmd->add_flag("--no-streamlines", negations->no_streamlines,
                "Do not draw streamlines");
  cmd->add_flag("--no-trajectories", negations->no_trajectories,
                "Do not simulate and draw the scene's starts");
  cmd->add_flag("--no-target", negations->no_target,
                "Do not mark the DS target");
  cmd->add_flag("--nominal", flags->nominal,
                "Also draw the runs of the DS without obstacles (dashed)");
  cmd->add_option("--escape", flags->escape,
                  "Algorithm 1 on or off (default: the scene's setting)");
  cmd->add_option("--series", flags->series,
                  "Instead of the phase plot: 'gamma' plots min Gamma of "
                  "each run over time (--range tmin,tmax,ymin,ymax)");
  cmd->add_option("--symbol", flags->symbol,
                  "Axis names: xi (xi_1, xi_2), theta, or any text")
      ->capture_default_str();
  cmd->add_option("--unit", flags->unit, "Unit shown after the axis names");
  cmd->add_option("--title", flags->title, "Title above the plot");
  cmd->add_option("--density", flags->density,
                  "Streamlines per 800 pixels of the image")
      ->capture_default_str();
  cmd->add_flag("--equilibria", flags->equilibria,
                "Mark the equilibria the modulation creates on the obstacle "
                "boundaries (2-D): saddles (circles), local minima "
                "(diamonds), unstable points (triangles), as paper Fig. 4");
  cmd->callback([flags, negations, scene_path, out_path]() {
    flags->streamlines = !negations->no_streamlines;
    flags->trajectories = !negations->no_trajectories;
    flags->target = !negations->no_target;
    const Scene scene = LoadScene(*scene_path);
    WriteScenePlot(scene, *flags, *out_path);
  });
}

}  // namespace dsavoid
