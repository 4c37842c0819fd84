#pragma once
/// @file
/// Topology of triangle meshes: closedness, connected components and the
/// enclosed volume, which tell whether "inside" means anything for a mesh
/// (ground truth of stream scenes, primitive_mesh.h).

#include <vector>

#include "dsavoid/geometry/mesh.h"

namespace dsavoid {

/// True if `mesh` has triangles and is closed and consistently oriented:
/// every undirected edge is used by exactly two triangles, once in each
/// direction. Such a mesh bounds a solid (possibly several).
bool IsClosed(const Mesh& mesh);

/// The connected components of `mesh` (triangles linked through shared
/// vertices), each a Mesh of its own vertices (renumbered, unused vertices
/// dropped), in the order of their first triangle.
std::vector<Mesh> SplitComponents(const Mesh& mesh);

/// Signed volume sum_t a . (b x c) / 6 over the triangles (a, b, c): the
/// enclosed volume of a closed mesh, positive when the triangles are
/// counter-clockwise seen from outside (units^3).
double SignedVolume(const Mesh& mesh);

/// Reverses the order of every triangle (flips all normals).
void FlipTriangles(Mesh* mesh);

}  // namespace dsavoid
