#pragma once
/// @file
/// A triangle mesh: the common currency of the mesh readers (io), the
/// envelope mesher (envelope_mesh.h), the PLY writer and, later, the depth
/// renderer, the validator and the object library.

#include <Eigen/Core>

namespace dsavoid {

/// A triangle mesh in the units and frame of whoever made it (a file's,
/// or W for SurfaceMesh).
struct Mesh {
  /// Vertex positions, one per column.
  Eigen::Matrix3Xd vertices;
  /// Vertex indices of each triangle (one per column, each in
  /// [0, vertices.cols())), counter-clockwise seen from outside where the
  /// maker knows an outside, else in the order the file gives them.
  Eigen::Matrix3Xi triangles;
};

}  // namespace dsavoid
