#pragma once
// `dsavoid plot`: a phase-plot figure of a scene (PNG), and the same figure
// for `dsavoid simulate --plot`.

#include <string>

#include <CLI/CLI.hpp>

#include "dsavoid/io/scene.h"
#include "dsavoid/sim/scene_simulation.h"

namespace dsavoid {

/// The figure flags of `dsavoid plot`, as typed (parsed by WriteScenePlot).
struct PlotFlags {
  std::string size = "800,600";  ///< W,H in pixels
  std::string range;             ///< xmin,xmax,ymin,ymax; empty: fitted
  std::string axes = "1,2";      ///< i,j (1-based); panels: "i,j;k,l;..."
  std::string slice;             ///< v1,..,vd; empty: the DS target
  double time = 0.0;             ///< t of the streamline field (s)
  bool streamlines = true;
  bool trajectories = true;   ///< simulate the scene's starts
  bool nominal = false;       ///< also the runs without obstacles
  bool target = true;         ///< mark the DS target (if an attractor)
  std::string escape;         ///< "", "on" or "off" (Algorithm 1)
  std::string series;         ///< "" (phase plot) or "gamma" (vs time)
  std::string symbol = "xi";  ///< axis names: xi, theta or text
  std::string unit;           ///< appended to the axis names
  std::string title;
  int density = 28;  ///< streamlines per 800 pixels
  /// Mark the boundary equilibria (saddles, local minima; 2-D scenes).
  bool equilibria = false;
};

/// Adds the `plot` subcommand to `app`:
///
///   dsavoid plot --scene S.yaml --out fig.png [--size W,H]
///     [--range xmin,xmax,ymin,ymax] [--axes i,j[;k,l...]]
///     [--slice v1,..,vd] [--time T] [--no-streamlines] [--no-trajectories]
///     [--no-target] [--nominal] [--series gamma]
///     [--escape on|off] [--symbol xi|theta|TEXT] [--unit TEXT]
///     [--title TEXT] [--density N] [--equilibria]
///
/// Draws the obstacles (filled) and their safety margins (dashed) in the
/// plane of axes i, j through the slice point, the streamlines of the
/// modulated field there, the trajectories of `simulation.starts`
/// (projected onto the plane; stalled runs dashed, Algorithm 1 parts thick
/// red), the nominal runs with --nominal (red dashed) and the target
/// (star). Several --axes pairs give one panel each, tiled in a grid
/// (`--size` is the whole image). `--series gamma` plots instead min_k
/// Gamma_k over time for every run (the boundary Gamma = 1 dashed; with
/// --nominal also for the unmodulated runs; --range is then
/// tmin,tmax,ymin,ymax), paper Fig. 20b. Errors throw (main prints them, exit
/// 2); the PNG is written atomically, never partially.
void RegisterPlotCommand(CLI::App& app);

/// Renders `scene` as `flags` say and writes the PNG to `out_path`
/// atomically. Also the implementation of `dsavoid simulate --plot`
/// (called with default flags and the simulation it ran): `simulated`, if
/// non-null, is the scene's own simulation (SimulateScene(scene)) and is
/// drawn as is instead of being run again, unless --escape overrides the
/// scene's setting. A trajectory is drawn stalled when its status is.
/// @throws InputError naming the flag or file on bad input;
///   std::invalid_argument on values the renderer rejects.
void WriteScenePlot(const Scene& scene, const PlotFlags& flags,
                    const std::string& out_path,
                    const SceneSimulation* simulated = nullptr);

}  // namespace dsavoid
