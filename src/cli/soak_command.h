#pragma once
// `dsavoid soak`: randomized safety at scale (issue 13, sim/safety_soak.h,
// docs/reliability.md).

#include <CLI/CLI.hpp>

namespace dsavoid {

/// Adds the `soak` subcommand to `app`:
///
///   dsavoid soak [--scenes N] [--starts S] [--seed K] [--shard I/N]
///       [--jobs J] [--duration T] [--scene K] [--out FILE]
///   dsavoid soak --merge FILE... [--out FILE]
///
/// Runs RunSoak (scenes [0, N) of this shard, S trajectories each; the
/// defaults N = 100,000, S = 10 are the million trajectories) and
/// writes the counts as JSON (`options`, `counts`, `failures`, `ok`) to
/// --out (atomically) or stdout. --scene K runs that one scene alone (to
/// look at a failure). --merge adds up the JSON files of the shards of one
/// run (same options, every shard once) into the summary of the whole run.
/// Exit code 0 if every trajectory kept every property, 1 if one did not
/// (the summary is written either way), 2 on bad flags or files.
void RegisterSoakCommand(CLI::App& app);

}  // namespace dsavoid
