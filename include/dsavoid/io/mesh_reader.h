#pragma once
/// @file
/// Hardened readers of triangle meshes: OFF, OBJ and PLY (ply_reader.h).
/// Polygons are fan-triangulated: (v0, v1, ..., vk-1) becomes (v0, vj,
/// vj+1) for j = 1 .. k-2, keeping the file's orientation. Vertices must be
/// finite (a mesh cannot drop a vertex without renumbering its faces), and
/// every index must name an existing vertex. Every problem is one
/// CloudError.
///
/// OFF (ascii, Geomview): an `OFF` line (also COFF, NOFF, CNOFF, STOFF...:
/// extra per-vertex values are skipped; 4OFF, nOFF and `OFF BINARY` are
/// refused), the counts `nv nf [ne]` (on the same line or the next), nv
/// vertex lines `x y z ...`, nf face lines `k i0 .. ik-1 [colour]` (k >= 3,
/// up to 4 colour values). `#` starts a comment; blank lines are skipped;
/// nothing may follow the last face.
///
/// OBJ (Wavefront): `v x y z [w | r g b]` lines and `f a b c ...` lines
/// whose references are `i`, `i/t`, `i//n` or `i/t/n` (1-based; negative
/// counts back from the latest vertex). Other statements (vt, vn, g, o, s,
/// usemtl, mtllib, l, p, ...) are ignored. At least one `v` line is
/// required.

#include <string>
#include <string_view>

#include <Eigen/Core>

#include "dsavoid/geometry/mesh.h"
#include "dsavoid/io/point_cloud.h"

namespace dsavoid {

/// Reads a mesh, choosing the format from the extension (case-insensitive):
/// `.off`, `.obj` or `.ply`.
/// @throws CloudError for a missing path, a directory, an unknown
///   extension, and as the parser of the format.
Mesh ReadMesh(const std::string& path);

/// Parses OFF contents; `name` stands for the file in messages.
/// @throws CloudError `<name>: line N: expected <..>, found <..>`.
Mesh ParseOff(std::string_view bytes, const std::string& name);

/// Parses OBJ contents; `name` stands for the file in messages.
/// @throws CloudError `<name>: line N: expected <..>, found <..>`.
Mesh ParseObj(std::string_view bytes, const std::string& name);

/// Parses PLY contents (vertex and face elements) as a mesh.
/// @throws CloudError as ParsePlyData, and for a non-finite vertex.
Mesh ParsePlyMesh(std::string_view bytes, const std::string& name);

}  // namespace dsavoid
