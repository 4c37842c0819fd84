#include "dsavoid/geometry/envelope_mesh.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "dsavoid/core/constants.h"

namespace dsavoid {
namespace {

// ShapeSurfaceMesh, with `function` naming the caller in messages.
Mesh LatitudeLongitudeMesh(const Shape& shape, int rings, int segments,
                           const char* function) {
  if (shape.dimension() != 3) {
    throw std::invalid_argument(std::string(function) +
                                ": needs a 3-D shape, got " +
                                std::to_string(shape.dimension()) + "-D");
  }
  if (rings < 2 || segments < 3) {
    throw std::invalid_argument(
        std::string(function) +
        ": needs rings >= 2 and segments >= 3, got rings = " +
        std::to_string(rings) + ", segments = " + std::to_string(segments));
  }
  const int inner = rings - 1;  // latitude circles
  Mesh mesh;
  mesh.vertices.resize(3, inner * segments + 2);
  // Vertex 0: north pole (+z), 1 .. inner * segments: rings from north to
  // south, last: south pole.
  mesh.vertices.col(0) = shape.SurfacePoint(Eigen::Vector3d::UnitZ());
  for (int k = 0; k < inner; ++k) {
    const double theta = kPi * (k + 1) / rings;
    for (int j = 0; j < segments; ++j) {
      const double phi = 2.0 * kPi * j / segments;
      const Eigen::Vector3d u(std::sin(theta) * std::cos(phi),
                              std::sin(theta) * std::sin(phi), std::cos(theta));
      mesh.vertices.col(1 + k * segments + j) = shape.SurfacePoint(u);
    }
  }
  const int south = inner * segments + 1;
  mesh.vertices.col(south) = shape.SurfacePoint(-Eigen::Vector3d::UnitZ());

  mesh.triangles.resize(3, 2 * inner * segments);
  int t = 0;
  const auto at = [&](int k, int j) { return 1 + k * segments + j % segments; };
  // Seen from outside, phi grows counter-clockwise around +z; going south
  // along a meridian and then east is counter-clockwise on the surface.
  for (int j = 0; j < segments; ++j) {
    mesh.triangles.col(t++) = Eigen::Vector3i(0, at(0, j), at(0, j + 1));
  }
  for (int k = 0; k + 1 < inner; ++k) {
    for (int j = 0; j < segments; ++j) {
      mesh.triangles.col(t++) =
          Eigen::Vector3i(at(k, j), at(k + 1, j), at(k + 1, j + 1));
      mesh.triangles.col(t++) =
          Eigen::Vector3i(at(k, j), at(k + 1, j + 1), at(k, j + 1));
    }
  }
  for (int j = 0; j < segments; ++j) {
    mesh.triangles.col(t++) =
        Eigen::Vector3i(south, at(inner - 1, j + 1), at(inner - 1, j));
  }
  return mesh;
}

}  // namespace

Mesh ShapeSurfaceMesh(const Shape& shape, int rings, int segments) {
  return LatitudeLongitudeMesh(shape, rings, segments, "ShapeSurfaceMesh");
}

Mesh SurfaceMesh(const Obstacle<Eigen::Dynamic>& obstacle, int rings,
                 int segments) {
  if (obstacle.dimension() != 3) {
    throw std::invalid_argument("SurfaceMesh: needs a 3-D obstacle, got " +
                                std::to_string(obstacle.dimension()) + "-D");
  }
  Mesh mesh =
      LatitudeLongitudeMesh(obstacle.shape(), rings, segments, "SurfaceMesh");
  const Eigen::Vector3d c = obstacle.center();
  const Eigen::Matrix3d R = obstacle.rotation();
  for (Eigen::Index i = 0; i < mesh.vertices.cols(); ++i) {
    const Eigen::Vector3d p_O = mesh.vertices.col(i);
    mesh.vertices.col(i) = c + R * p_O;
  }
  return mesh;
}

}  // namespace dsavoid
