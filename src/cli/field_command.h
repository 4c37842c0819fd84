#pragma once
// `dsavoid field`: the nominal and modulated velocity at given points.

#include <CLI/CLI.hpp>

namespace dsavoid {

/// Adds the `field` subcommand to `app`:
///
///   dsavoid field --scene S.yaml --points P.csv [--time T] [--out V.csv]
///
/// P.csv: header `x1,...,xd`, one point per line. Output CSV: header
/// `x1..xd,f1..fd,v1..vd,gamma_min` (f nominal, v modulated, gamma_min the
/// smallest Gamma over the obstacles, `inf` without obstacles), 17
/// significant digits, to stdout without --out. Errors throw (main prints
/// them and exits with 2); no output file is created then.
void RegisterFieldCommand(CLI::App& app);

}  // namespace dsavoid
