#pragma once
// `dsavoid stream` and `dsavoid demo`: the closed loop (docs/stream.md).

#include <CLI/CLI.hpp>

namespace dsavoid {

/// Adds the `stream` subcommand to `app`:
///
///   dsavoid stream SCENE.yaml [--out DIR] [--realtime] [--frames N]
///     [--library DIR] [--no-depth]
///
/// Runs the closed loop (stream/stream_loop.h) on the scene (which needs a
/// `robot`) and writes DIR/summary.json, DIR/trajectory.csv and, unless
/// --no-depth, DIR/depth/depth_<k>.png (16-bit, mm). DIR defaults to
/// `out/stream` and is created. --frames N runs the first N camera frames
/// (N / rate seconds); --realtime paces the run to the wall clock;
/// --library DIR recognises the library's objects. On a terminal, a
/// progress line (frame, fps, clearance) goes to stderr. Flags, the scene
/// and the library are checked before anything is written; errors print
/// one line and exit with 2.
void RegisterStreamCommand(CLI::App& app);

/// Adds the `demo` subcommand: `dsavoid demo [--out DIR]` is `dsavoid
/// stream configs/streams/default.yaml --out DIR` (default `out/demo`), the
/// Fig. 18 desk, with the default outputs; the scene is found next to the
/// executable's source tree (DSAVOID_SCENES or the build's source folder).
void RegisterDemoCommand(CLI::App& app);

}  // namespace dsavoid
