#pragma once
// `dsavoid simulate`: integrates the scene's modulated DS from each start.

#include <CLI/CLI.hpp>

namespace dsavoid {

/// Adds the `simulate` subcommand to `app`:
///
///   dsavoid simulate --scene S.yaml [--out traj.csv] [--summary sum.json]
///     [--plot fig.png]
///
/// Runs the scene's `simulation` (dt, duration, integrator, starts,
/// tolerance, escape) with boundary-safe stepping and Algorithm 1 (see
/// dsavoid/sim/simulator.h). --out: trajectories CSV
/// `traj,t,x1..xd,v1..vd,gamma_min`; --summary: summary JSON (to stdout
/// without --summary); --plot: the figure of `dsavoid plot` (defaults).
/// Exit 0 when every trajectory ran, whatever it did
/// (the summary says: reached, stalled, ...). Bad scenes or paths throw
/// (main prints them and exits with 2); no output file is created then.
/// Progress goes to stderr, only when stderr is a terminal.
void RegisterSimulateCommand(CLI::App& app);

}  // namespace dsavoid
