#pragma once
/// @file
/// The Gamma = 1 surface of a shape or an obstacle as a closed triangle
/// mesh (for PLY files, figures, rendering and validation).

#include <Eigen/Core>

#include "dsavoid/core/obstacle.h"
#include "dsavoid/core/shape.h"
#include "dsavoid/geometry/mesh.h"

namespace dsavoid {

/// The Gamma = 1 surface of a 3-D shape as a closed triangle mesh in its
/// shape frame S, on a latitude-longitude grid of directions:
///
///   u(theta, phi) = (sin theta cos phi, sin theta sin phi, cos theta),
///   theta = pi k / rings (k = 1 .. rings - 1), phi = 2 pi j / segments,
///
/// plus the two poles (vertex 0 = +z, last = -z); vertex = SurfacePoint(u).
/// Every shape is star-shaped about its centre (Gamma grows along rays), so
/// the mesh is a closed, non-self-intersecting surface. Triangles are
/// oriented counter-clockwise seen from outside. (rings - 1) segments + 2
/// vertices, 2 (rings - 1) segments triangles.
/// @throws std::invalid_argument if the shape is not 3-D, rings < 2 or
///   segments < 3.
Mesh ShapeSurfaceMesh(const Shape& shape, int rings = 24, int segments = 48);

/// The Gamma = 1 surface of a 3-D obstacle (its body, without the safety
/// factor) in W: ShapeSurfaceMesh of its shape, each vertex moved to
/// c + R p_O (same vertices and triangles).
/// @throws std::invalid_argument if the obstacle is not 3-D, rings < 2 or
///   segments < 3.
Mesh SurfaceMesh(const Obstacle<Eigen::Dynamic>& obstacle, int rings = 24,
                 int segments = 48);

}  // namespace dsavoid
