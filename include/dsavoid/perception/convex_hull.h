#pragma once
/// @file
/// 3-D convex hull of a point cluster (CGAL, confined to convex_hull.cc) as
/// planes n . x <= b, and the smooth Polytope envelope built from it: the
/// fallback of the superquadric fit (issue 4, pipeline step 7).

#include <string>

#include <Eigen/Core>

#include "dsavoid/core/polytope.h"

namespace dsavoid {

/// Options of ComputeConvexHull, with their defaults.
struct ConvexHullOptions {
  /// Hull facets whose normals differ by less than this angle (degrees) are
  /// merged into one plane, with the area-weighted mean normal, moved out
  /// to support the whole hull (b = max over the hull vertices of n . v), so
  /// the merged polytope still contains the hull; this removes the
  /// triangulation of flat faces and the facets of sensor noise. 0 merges
  /// only coplanar facets (to 1e-6 rad). In [0, 30].
  double merge_angle_deg = 5.0;
  /// If merging at merge_angle_deg leaves more planes than this, the angle
  /// is widened (by 25 % steps, up to 45 degrees) until it does not: each
  /// plane costs a dot product in every Gamma evaluation of the envelope.
  /// Wider merging only moves planes out (the polytope still contains the
  /// hull). 0: no limit; otherwise >= 4.
  int max_planes = 100;

  /// True if the options are usable; otherwise `why` (if non-null) says
  /// which field is wrong.
  bool IsValid(std::string* why) const;
};

/// Outcome of ComputeConvexHull.
enum class ConvexHullStatus {
  kOk,          ///< A 3-D hull with positive volume.
  kDegenerate,  ///< Fewer than 4 points, or all (nearly) coplanar.
};

/// A convex hull in the frame C of its points (their units, metres).
struct ConvexHull {
  ConvexHullStatus status = ConvexHullStatus::kDegenerate;
  /// Why the hull is degenerate (empty when ok).
  std::string message;
  bool ok() const { return status == ConvexHullStatus::kOk; }

  /// Hull vertices: its corners (input points; a point inside a flat face
  /// or on an edge is not one), sorted lexicographically, one per column.
  Eigen::Matrix3Xd vertices_C;
  /// Triangles as vertex indices, counter-clockwise seen from outside:
  /// each flat face fanned from its smallest corner, sorted. Unique for
  /// the point set (CGAL's own triangulation of coplanar points follows
  /// memory addresses), so every sum below is the same from run to run.
  Eigen::Matrix3Xi triangles;
  /// The (merged) facet planes n_j . x <= b_j: unit normals per column.
  Eigen::Matrix3Xd normals_C;
  Eigen::VectorXd offsets_C;
  /// The mean of the vertices, strictly inside a non-degenerate hull.
  Eigen::Vector3d interior_point_C = Eigen::Vector3d::Zero();
  double volume = 0.0;  ///< Volume of the triangulated hull, units^3.
  double area = 0.0;    ///< Its surface area, units^2.
  /// The merge angle used (degrees): merge_angle_deg, or wider to respect
  /// max_planes.
  double merge_angle_deg = 0.0;
};

/// The convex hull of `points_C` (3 x n, finite). Degenerate inputs (fewer
/// than 4 points, collinear or coplanar points, volume below 1e-12 times
/// the cube of the bounding-box diagonal) give status kDegenerate with a
/// message; thicken them first (see FitEnvelope).
/// @throws std::invalid_argument if the options are invalid or a point is
///   not finite.
ConvexHull ComputeConvexHull(const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
                             const ConvexHullOptions& options = {});

/// The Polytope envelope of `hull`, in the frame E with origin at
/// hull.interior_point_C and the axes of C (x_C = interior_point_C + x_E):
/// the planes moved out by `margin` (units of C, >= 0), smoothed with
/// `smoothing` (see Polytope: the envelope contains the moved planes'
/// polytope, hence every point of the hull, and lies within 1 + smoothing
/// of it in the gauge). The offsets get a relative 1e-12 of the hull size
/// on top, so points on the hull stay inside despite rounding.
/// @throws std::invalid_argument if the hull is not ok, margin < 0 or not
///   finite, or smoothing is out of Polytope's range.
Polytope HullPolytope(const ConvexHull& hull, double margin,
                      double smoothing = kDefaultPolytopeSmoothing);

}  // namespace dsavoid
