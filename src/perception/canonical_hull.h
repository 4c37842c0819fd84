#pragma once
// Private to the perception stage: the convex hull of a point set as unique
// vertices and triangles, whatever CGAL's memory layout (ComputeConvexHull
// and the convex decomposition's hull measures).

#include <vector>

#include <Eigen/Core>

namespace dsavoid {
namespace internal {

/// The convex hull of `points` (finite): its corners (input points; a point
/// inside a flat face or on an edge is not one) sorted lexicographically in
/// `vertices`, and `triangles` (indices into them) counter-clockwise seen
/// from outside, each flat face fanned from its smallest corner, sorted.
/// CGAL's quickhull orders its output, and for coplanar points chooses the
/// diagonals of a flat face, by memory addresses; these are unique for the
/// point set, so every sum over them is the same from run to run. False
/// (outputs empty) if the points are collinear or coplanar.
bool CanonicalHull(const std::vector<Eigen::Vector3d>& points,
                   std::vector<Eigen::Vector3d>* vertices,
                   std::vector<Eigen::Vector3i>* triangles);

}  // namespace internal
}  // namespace dsavoid
