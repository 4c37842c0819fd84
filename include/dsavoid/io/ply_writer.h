#pragma once
/// @file
/// Envelope meshes and their PLY file: triangle meshes (the Gamma = 1
/// surface of each obstacle, geometry/envelope_mesh.h), coloured per
/// object, together with a point cloud, viewable in MeshLab or CloudCompare
/// (`dsavoid fit --mesh`).

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dsavoid/geometry/mesh.h"

namespace dsavoid {

/// One mesh of a PLY scene, drawn in one colour.
struct ColouredMesh {
  Mesh mesh;
  std::uint8_t rgb[3] = {200, 200, 200};
};

/// Points of a PLY scene, with a colour each (3 x n) or none (0 columns:
/// written grey).
struct ColouredPoints {
  Eigen::Matrix3Xd points;
  Eigen::Matrix<std::uint8_t, 3, Eigen::Dynamic> rgb;
};

/// The PLY encoding.
enum class PlyFormat { kAscii, kBinaryLittleEndian };

/// The PLY file contents: element `vertex` (float x y z, uchar red green
/// blue): the vertices of every mesh in order, then the points; element
/// `face` (uchar count, int vertex_indices) with the triangles of every
/// mesh. ascii values use the shortest form that reads back to the same
/// float.
/// @throws std::invalid_argument if a vertex or point is not finite, a
///   triangle index is out of range, rgb has a column count other than 0
///   or the point count, or there are more than 2^31 - 1 vertices.
std::string FormatPly(const std::vector<ColouredMesh>& meshes,
                      const ColouredPoints& points,
                      PlyFormat format = PlyFormat::kBinaryLittleEndian);

/// Writes FormatPly(...) to `path` atomically (atomic_file.h).
/// @throws std::invalid_argument as FormatPly.
/// @throws InputError if the file cannot be written.
void WritePly(const std::string& path, const std::vector<ColouredMesh>& meshes,
              const ColouredPoints& points,
              PlyFormat format = PlyFormat::kBinaryLittleEndian);

}  // namespace dsavoid
