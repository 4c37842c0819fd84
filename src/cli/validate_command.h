#pragma once
// `dsavoid validate`: envelope tightness on benchmark meshes (issue 11,
// docs/validation.md).

#include <CLI/CLI.hpp>

namespace dsavoid {

/// Adds the `validate` subcommand to `app`:
///
///   dsavoid validate --meshes DIR [--classes FILE] [--views full|N]
///       [--points P] [--out DIR] [--jobs J] [--shard I/N] [--size S]
///       [--seed K] [--outliers]
///   dsavoid validate --merge DIR... [--out DIR]
///
/// Reads every .off, .obj and .ply mesh under DIR (a flat folder or the
/// Princeton Shape Benchmark's db/<n>/m<id>/m<id>.off; sorted by path;
/// --shard I/N keeps those at positions k with k mod N == I) and runs
/// ValidateMesh (library/validation.h) on each, J meshes at a time, with
/// the methods ours, aabb, pca_box, min_obb, mvee, sphere and hull.
/// Classes: --classes FILE, a CSV with columns model,class (a header line
/// first) or a benchmark .cla file; without it DIR/classes.csv if present.
/// A mesh that cannot be read or measured is skipped with its reason. Ours
/// runs FitSingleObject without its outlier stage (the clouds are exact
/// mesh samples) unless --outliers.
///
/// Outputs in --out (default `validation`, created): results.csv (a row
/// per mesh x view x method), summary.json (meshes, skipped, per method
/// median_volume_ratio, p90_volume_ratio, min_coverage, median_hausdorff,
/// median_fit_ms, median_volume_ratio_mesh; `run`: the options, shard and
/// times), report.md (tables, per-class medians, the worst five meshes with
/// a picture each, worst_<k>.png) and report.png. Every output is written
/// at the end (atomically). A progress bar goes to stderr when it is a
/// terminal.
///
/// --merge reads the results.csv and summary.json of each shard's folder
/// (same options, distinct shards, all N present) and writes the outputs of
/// the whole run: the same rows, the same summary (but `run` and fit
/// times). Errors (flags, folders, classes, shard files) exit with 2 before
/// anything is written.
void RegisterValidateCommand(CLI::App& app);

}  // namespace dsavoid
