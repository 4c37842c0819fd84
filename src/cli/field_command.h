#pragma once
// `dsavoid field`: the nominal and modulated velocity at given points.

#include <CLI/CLI.hpp>

namespace dsavoid {

/// Adds the `field` subcommand to `app`:
///
///   dsavoid field --scene S.yaml --points P.csv [--time T] [--out V.csv]
///                 [--format csv|npy]
///
/// P.csv: header `x1,...,xd`, one point per line. Output CSV: header
/// `x1..xd,f1..fd,v1..vd,gamma_min` (f nominal, v modulated, gamma_min the
/// smallest Gamma over the obstacles, `inf` without obstacles), the
/// shortest digits that read back exactly, to stdout without --out; with
/// `--format npy` both files are .npy (points (N, d), output (N, 3d + 1)).
/// The points are read into the output table itself (FieldTable), the batch
/// writes into it and the writer formats it in parallel chunks
/// (docs/performance.md). Errors throw (main prints them and exits with 2);
/// no output file is created then.
void RegisterFieldCommand(CLI::App& app);

}  // namespace dsavoid
