#pragma once
/// @file
/// Area-uniform random samples, with outward unit normals, on the surface of
/// a shape (its Gamma = 1 level set) or of a triangle mesh: the model
/// surfaces of object recognition and the surfaces a sensor sees.

#include <cstdint>

#include <Eigen/Core>

#include "dsavoid/core/shape.h"
#include "dsavoid/geometry/mesh.h"

namespace dsavoid {

/// Points on a surface, one per column, and their unit outward normals (same
/// count, same order), in the frame of the surface they were drawn from.
struct SurfaceSamples {
  Eigen::Matrix3Xd points;
  Eigen::Matrix3Xd normals;
};

/// The radial projection p = Shape::SurfacePoint(u) of a uniform direction u
/// has density proportional to (u . n) / r^2 per unit area (r = |p|, n the
/// unit outward normal at p). This returns the weight r^2 / (u . n) that
/// undoes it by rejection, with u . n clamped to >= 1e-6, and writes the unit
/// normal (the normalised gradient of Gamma) to `normal_S`.
/// @pre `shape` is 3-D and `p_S` a point on its surface, not the origin.
double SurfaceAreaWeight(const Shape& shape, const Eigen::Vector3d& p_S,
                         Eigen::Vector3d* normal_S);

/// `num_points` points drawn area-uniformly on the Gamma = 1 surface of the
/// 3-D `shape`, in its frame S: uniform directions projected onto the
/// surface, accepted with probability SurfaceAreaWeight / w_max, where w_max
/// is 1.5 x the largest weight of 518 pilot directions (the 6 axes and 512
/// random ones). Normals are the normalised gradient of Gamma. Same inputs
/// give the same samples (std::mt19937_64 seeded with `seed`).
/// @throws std::invalid_argument if the shape is not 3-D or num_points < 0.
SurfaceSamples SampleShapeSurface(const Shape& shape, int num_points,
                                  std::uint64_t seed);

/// `num_points` points drawn area-uniformly on the triangles of `mesh` (a
/// triangle is chosen with probability proportional to its area, then a
/// uniform point in it), in the mesh's frame. The normal of a point is its
/// triangle's unit normal, (b - a) x (c - a) normalised, which points
/// outward when the triangles are counter-clockwise seen from outside.
/// Degenerate (zero-area) triangles are never chosen. Same inputs give the
/// same samples.
/// @throws std::invalid_argument if num_points < 0, the mesh has a
///   non-finite vertex, a triangle index out of range, or no triangle of
///   positive area.
SurfaceSamples SampleMeshSurface(const Mesh& mesh, int num_points,
                                 std::uint64_t seed);

}  // namespace dsavoid
