#pragma once
// `dsavoid sample`: the point cloud a range sensor would see of a 3-D scene.

#include <CLI/CLI.hpp>

namespace dsavoid {

/// Adds the `sample` subcommand to `app`:
///
///   dsavoid sample --scene S.yaml --out cloud.pcd [--viewpoint x,y,z]
///     [--points N] [--table xmin,ymin,xmax,ymax[,z]] [--table-points M]
///     [--noise s] [--outliers f] [--seed k] [--summary sum.json]
///
/// Samples the visible surfaces of the scene's obstacles (and of the table
/// rectangle) from the viewpoint with dsavoid/sim/scene_cloud.h and writes
/// a binary_compressed PCD (VIEWPOINT = the sensor) atomically. The summary
/// JSON (to --summary, else stdout) gives the points kept per surface and
/// the status; a surface that is (almost) hidden gets fewer points, which is
/// reported on stderr and is not an error. Bad flags or a scene that is not
/// 3-D throw (main prints them, exit code 2); no file is written then.
void RegisterSampleCommand(CLI::App& app);

}  // namespace dsavoid
