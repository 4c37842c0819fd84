#pragma once
/// @file
/// The standard bounding volumes of a point set, the baselines of
/// `dsavoid validate` (issue 11): the axis-aligned box, the PCA box, the
/// minimum-volume oriented box (CGAL's oriented_bounding_box), the
/// minimum-volume enclosing ellipsoid (Khachiyan's algorithm) and the
/// minimum enclosing sphere (CGAL's Min_sphere_of_spheres_d). CGAL stays in
/// the .cc. Every volume here contains every point exactly (after rounding:
/// each is grown to the farthest point once computed), hence, being convex,
/// the convex hull of the points, hence any mesh the points are the
/// vertices of.
///
/// Frames: C is the frame of the points (their units); a box or ellipsoid
/// frame B sits in C by x_C = center_C + R_CB x_B.

#include <string>

#include <Eigen/Core>

#include "dsavoid/core/obstacle.h"

namespace dsavoid {

/// An oriented box: half extents along the columns of R_CB.
struct BoundingBox {
  Eigen::Vector3d center_C = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_CB = Eigen::Matrix3d::Identity();
  Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();
  /// 8 a b c, units^3.
  double Volume() const;
};

/// An ellipsoid (x_B / a)^2 + (y_B / b)^2 + (z_B / c)^2 <= 1.
struct BoundingEllipsoid {
  Eigen::Vector3d center_C = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_CB = Eigen::Matrix3d::Identity();
  Eigen::Vector3d semi_axes = Eigen::Vector3d::Zero();
  /// Khachiyan iterations run.
  int iterations = 0;
  /// 4/3 pi a b c, units^3.
  double Volume() const;
};

/// A ball.
struct BoundingSphere {
  Eigen::Vector3d center_C = Eigen::Vector3d::Zero();
  double radius = 0.0;
  /// 4/3 pi r^3, units^3.
  double Volume() const;
};

/// The axis-aligned box of `points_C` (3 x n, n >= 1, finite).
/// @throws std::invalid_argument if there are no points or one is not
///   finite.
BoundingBox AxisAlignedBox(const Eigen::Ref<const Eigen::Matrix3Xd>& points_C);

/// The box on the principal axes of `points_C` (ComputePrincipalAxes).
/// @throws std::invalid_argument as AxisAlignedBox.
BoundingBox PcaBox(const Eigen::Ref<const Eigen::Matrix3Xd>& points_C);

/// The minimum-volume oriented box of `points_C` (CGAL 5.5
/// oriented_bounding_box on their convex hull: an optimisation, not
/// guaranteed optimal, by CGAL's documentation within a few percent). Its
/// rotation is re-orthonormalised and its extents taken from the points, so
/// it contains them all.
/// @throws std::invalid_argument as AxisAlignedBox.
BoundingBox MinimumVolumeBox(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_C);

/// Options of MinimumVolumeEllipsoid.
struct EllipsoidOptions {
  /// Stop when the largest point weight change of an iteration is below
  /// this (Khachiyan's epsilon: the volume is within about (1 + tol)^(d/2)
  /// of the minimum). > 0.
  double tolerance = 1e-4;
  int max_iterations = 10000;  ///< >= 1.
};

/// The minimum-volume enclosing ellipsoid of `points_C` (Khachiyan's
/// algorithm on the lifted points q_i = (p_i, 1): weights u_i >= 0 summing
/// to 1, raised on the point of largest Mahalanobis value each iteration;
/// the ellipsoid (x - c)^T A (x - c) <= 1 with c = P u and
/// A = (P diag(u) P^T - c c^T)^-1 / 3). It is run on the points' convex
/// hull vertices (the same ellipsoid, fewer points) when there are more than
/// 64 points. Khachiyan's ellipsoid contains the points only in the limit:
/// every point is then checked and A scaled down by the largest value of
/// (p - c)^T A (p - c) above 1, so that all are inside.
/// @throws std::invalid_argument as AxisAlignedBox, for invalid options, or
///   if the points are (nearly) coplanar (no ellipsoid of positive volume).
BoundingEllipsoid MinimumVolumeEllipsoid(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
    const EllipsoidOptions& options = {});

/// The minimum enclosing sphere of `points_C` (CGAL Min_sphere_of_spheres_d
/// with points as spheres of radius 0), its radius then set to the largest
/// distance from its centre to a point.
/// @throws std::invalid_argument as AxisAlignedBox.
BoundingSphere MinimumEnclosingSphere(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_C);

/// The box as an obstacle: a Polytope of its 6 face planes with the
/// smallest smoothing (kMinPolytopeSmoothing: the envelope is within
/// 1e-4 of the box, radially), at the box's pose.
/// @throws std::invalid_argument if a half extent is not > 0.
Obstacle<3> ToObstacle(const BoundingBox& box);

/// The ellipsoid as an obstacle: a Superquadric with e1 = e2 = 1 (exact).
/// @throws std::invalid_argument if a semi-axis is not > 0.
Obstacle<3> ToObstacle(const BoundingEllipsoid& ellipsoid);

/// The sphere as an obstacle (Superquadric with equal axes, e1 = e2 = 1).
/// @throws std::invalid_argument if the radius is not > 0.
Obstacle<3> ToObstacle(const BoundingSphere& sphere);

}  // namespace dsavoid
