#pragma once
/// @file
/// Points drawn uniformly (by area) on the surface of a triangle mesh, with
/// the normal of the triangle each lies on: the model surface of an object
/// library entry made from a mesh (`dsavoid library add --mesh`).

#include <cstdint>

#include <Eigen/Core>

#include "dsavoid/geometry/mesh.h"

namespace dsavoid {

/// Samples on a surface, in the mesh's frame and units.
struct MeshSamples {
  /// Points, one per column (3 x n).
  Eigen::Matrix3Xd points;
  /// Unit normal of each point's triangle (3 x n): (b - a) x (c - a)
  /// normalised for the triangle (a, b, c), i.e. outward for a mesh wound
  /// counter-clockwise seen from outside.
  Eigen::Matrix3Xd normals;
};

/// Draws `count` points on `mesh`: a triangle with probability proportional
/// to its area, then a uniform point in it (p = a + u (b - a) + v (c - a),
/// folded into the triangle when u + v > 1). Zero-area triangles are never
/// drawn. Same mesh, count and seed give the same samples (std::mt19937_64;
/// uniform doubles from the top 53 bits, not the library's distributions).
/// @throws std::invalid_argument if count < 1, a vertex is not finite, a
///   triangle index is out of range, or the total area is zero.
MeshSamples SampleMeshSurface(const Mesh& mesh, int count, std::uint64_t seed);

}  // namespace dsavoid
