#pragma once
// `dsavoid render`: depth frames of a stream scene (docs/stream.md).

#include <CLI/CLI.hpp>

namespace dsavoid {

/// Adds the `render` subcommand to `app`:
///
///   dsavoid render SCENE.yaml --out DIR [--time T | --frames N] [--pcd]
///     [--exact] [--mode single|packet4|packet8|packet16|stream]
///     [--threads K]
///
/// Renders the scene's camera with the depth renderer and sensor model
/// (sensor/depth_renderer.h) and writes each frame as a 16-bit PNG in
/// millimetres (DIR/depth_<k>.png, k with 6 digits; with --time the one
/// frame is DIR/depth.png) and, with --pcd, its organized cloud in the
/// world frame (VIEWPOINT = the camera) as DIR/cloud_<k>.pcd (cloud.pcd).
/// Default: frame 0. --exact skips the noise (range clipping only). A JSON
/// summary goes to stdout: scene, size, per frame the time, file and valid
/// pixels, and the render times. DIR is created if missing. Every flag and
/// the scene are checked before anything is written; errors exit with 2.
void RegisterRenderCommand(CLI::App& app);

}  // namespace dsavoid
