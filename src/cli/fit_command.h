#pragma once
// `dsavoid fit`: point clouds to obstacle envelopes (issue 4).

#include <CLI/CLI.hpp>

namespace dsavoid {

/// Adds the `fit` subcommand to `app`:
///
///   dsavoid fit --cloud IN... [--config C.yaml] [--out obstacles.yaml]
///       [--mesh envelopes.ply] [--report report.json] [--plot fit.png]
///       [--jobs J] [--shard I/N] [--summary S.json] [--mesh-ascii]
///       [--single [--view auto|single|full] [--keep-outliers]]
///
/// --single: each cloud is one object (FitSingleObject, single_object.h):
/// no filters, no plane, no clustering; its outliers are left out (unless
/// --keep-outliers) and the view mode is decided from the cloud (unless
/// --view forces it). The outputs are those of a scene with one object
/// `object0`; the report adds `mode: single` and a `single` section (view
/// decision, outliers with their indices, timing).
///
/// One input (a single .pcd or .ply file): the outputs are the files named
/// by the flags; without --out the obstacles YAML goes to stdout. A failure
/// throws (main prints it, exit code 2) and creates no output file.
///
/// Batch (several inputs, or a folder: its *.pcd and *.ply files): the
/// inputs are sorted by path, --shard I/N keeps those whose position k in
/// that list has k mod N == I, and each one gets its own outputs named
/// after it, <stem>.yaml, <stem>.ply, <stem>.json and <stem>.png, in the
/// folders that --out, --mesh, --report and --plot then name (created if
/// missing). --jobs J processes J inputs at a time. A failing input is
/// reported on stderr and in the batch summary (JSON, to --summary or
/// stdout) and the batch goes on; the command then exits with code 2.
/// A progress bar is drawn on stderr when it is a terminal.
void RegisterFitCommand(CLI::App& app);

}  // namespace dsavoid
