#pragma once
// `dsavoid library`: the object library (dsavoid/library/object_library.h,
// docs/library.md).

#include <CLI/CLI.hpp>

namespace dsavoid {

/// Adds the `library` subcommand and its three subcommands to `app`:
///
///   dsavoid library add --name N (--cloud C.pcd|C.ply | --mesh M.off|.obj|.ply)
///     [--dir configs/library] [--points K] [--source TEXT] [--force]
///   dsavoid library list [--dir D] [--format text|json]
///   dsavoid library show N [--dir D] [--format yaml|json] [--figure F.png]
///
/// `add` fits a full-view envelope (no plane, no clustering, no single-view
/// completion: the input shows the whole object) and writes `<N>.yaml` and
/// `<N>_points.csv` (K surface samples with normals, frame O) into the
/// folder, which must exist; an existing entry is replaced only with
/// --force. It prints the new entry. `list` prints one line (or JSON
/// object) per entry: name, shape type, size (bounding box of the envelope
/// in O, m), preferences, descriptor source. `show` prints the entry; with
/// --figure it draws the envelope and the model surface samples (PNG).
/// Every error throws (main prints it, exit code 2); no file is written
/// then.
void RegisterLibraryCommand(CLI::App& app);

}  // namespace dsavoid
