#include "dsavoid/perception/bounding_volumes.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <vector>

// oriented_bounding_box needs CGAL's Eigen linear algebra.
#ifndef CGAL_EIGEN3_ENABLED
#define CGAL_EIGEN3_ENABLED
#endif
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Min_sphere_of_points_d_traits_3.h>
#include <CGAL/Min_sphere_of_spheres_d.h>
#include <CGAL/optimal_bounding_box.h>
#include <Eigen/Dense>

#include "dsavoid/core/check.h"
#include "dsavoid/core/constants.h"
#include "dsavoid/core/finite_points.h"
#include "dsavoid/core/polytope.h"
#include "dsavoid/core/superquadric.h"
#include "dsavoid/perception/convex_hull.h"
#include "dsavoid/perception/superquadric_fit.h"

namespace dsavoid {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

void CheckPoints(const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
                 const char* function) {
  if (points_C.cols() == 0) {
    throw std::invalid_argument(std::string(function) + ": no points");
  }
  CheckFinitePoints(points_C, function);
}

// The box on the axes R_CB (columns, orthonormal) holding every point.
BoundingBox BoxOnAxes(const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
                      const Eigen::Matrix3d& R_CB) {
  const Eigen::Matrix3Xd local = R_CB.transpose() * points_C;
  const Eigen::Vector3d lo = local.rowwise().minCoeff();
  const Eigen::Vector3d hi = local.rowwise().maxCoeff();
  BoundingBox box;
  box.R_CB = R_CB;
  box.half_extents = 0.5 * (hi - lo);
  box.center_C = R_CB * (0.5 * (hi + lo));
  return box;
}

// The nearest rotation to M (SVD), det +1.
Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& M) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(
      M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0
                                                                          : 1.0;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

// The points themselves (up to 64) or their convex hull's vertices.
Eigen::Matrix3Xd Reduced(const Eigen::Ref<const Eigen::Matrix3Xd>& points_C) {
  if (points_C.cols() <= 64) return points_C;
  const ConvexHull hull = ComputeConvexHull(points_C);
  if (!hull.ok()) return points_C;
  return hull.vertices_C;
}

}  // namespace

double BoundingBox::Volume() const { return 8.0 * half_extents.prod(); }

double BoundingEllipsoid::Volume() const {
  return 4.0 / 3.0 * kPi * semi_axes.prod();
}

double BoundingSphere::Volume() const {
  return 4.0 / 3.0 * kPi * radius * radius * radius;
}

BoundingBox AxisAlignedBox(const Eigen::Ref<const Eigen::Matrix3Xd>& points_C) {
  CheckPoints(points_C, "AxisAlignedBox");
  return BoxOnAxes(points_C, Eigen::Matrix3d::Identity());
}

BoundingBox PcaBox(const Eigen::Ref<const Eigen::Matrix3Xd>& points_C) {
  CheckPoints(points_C, "PcaBox");
  return BoxOnAxes(points_C, ComputePrincipalAxes(points_C).axes_C);
}

BoundingBox MinimumVolumeBox(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_C) {
  CheckPoints(points_C, "MinimumVolumeBox");
  if (points_C.cols() < 4) return PcaBox(points_C);
  std::vector<Kernel::Point_3> points;
  points.reserve(points_C.cols());
  for (Eigen::Index i = 0; i < points_C.cols(); ++i) {
    points.emplace_back(points_C(0, i), points_C(1, i), points_C(2, i));
  }
  // The transformation maps C to the box's axis-aligned frame B: its
  // linear part is R_BC = R_CB^T. A fixed seed keeps runs reproducible.
  Kernel::Aff_transformation_3 X_BC;
  CGAL::oriented_bounding_box(
      points, X_BC, CGAL::parameters::use_convex_hull(true).random_seed(12345));
  Eigen::Matrix3d R_BC;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R_BC(r, c) = CGAL::to_double(X_BC.m(r, c));
  }
  if (!R_BC.allFinite()) return PcaBox(points_C);
  return BoxOnAxes(points_C, NearestRotation(R_BC.transpose()));
}

BoundingEllipsoid MinimumVolumeEllipsoid(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
    const EllipsoidOptions& options) {
  CheckPoints(points_C, "MinimumVolumeEllipsoid");
  DSAVOID_THROW_UNLESS(options.tolerance > 0.0, options.tolerance);
  DSAVOID_THROW_UNLESS(options.max_iterations >= 1, options.max_iterations);
  const Eigen::Matrix3Xd P = Reduced(points_C);
  const Eigen::Index n = P.cols();
  // Centre and scale first: Khachiyan's lifted matrix is then well
  // conditioned whatever the units.
  const Eigen::Vector3d mean = P.rowwise().mean();
  const double scale =
      std::max((P.colwise() - mean).colwise().norm().maxCoeff(), 1e-300);
  Eigen::Matrix4Xd Q(4, n);
  Q.topRows<3>() = (P.colwise() - mean) / scale;
  Q.row(3).setOnes();
  Eigen::VectorXd u = Eigen::VectorXd::Constant(n, 1.0 / n);
  BoundingEllipsoid result;
  for (int it = 0; it < options.max_iterations; ++it) {
    const Eigen::Matrix4d X = Q * u.asDiagonal() * Q.transpose();
    const Eigen::LDLT<Eigen::Matrix4d> ldlt(X);
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().array() > 0).all()) {
      throw std::invalid_argument(
          "MinimumVolumeEllipsoid: the points are (nearly) coplanar");
    }
    const Eigen::VectorXd M =
        (Q.array() * ldlt.solve(Q).array()).colwise().sum().transpose();
    Eigen::Index j = 0;
    const double m = M.maxCoeff(&j);
    const double step = (m - 4.0) / (4.0 * (m - 1.0));
    result.iterations = it + 1;
    if (!(step > options.tolerance)) break;
    u *= 1.0 - step;
    u(j) += step;
  }
  const Eigen::Matrix3Xd Y = Q.topRows<3>();
  const Eigen::Vector3d c = Y * u;
  const Eigen::Matrix3d S =
      Y * u.asDiagonal() * Y.transpose() - c * c.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(S);
  if (eig.info() != Eigen::Success ||
      !(eig.eigenvalues().array() > 1e-12).all()) {
    throw std::invalid_argument(
        "MinimumVolumeEllipsoid: the points are (nearly) coplanar");
  }
  // A = S^-1 / 3: semi-axes sqrt(3 lambda_k) along the eigenvectors.
  Eigen::Vector3d axes = (3.0 * eig.eigenvalues().array()).sqrt();
  Eigen::Matrix3d R = eig.eigenvectors();
  if (R.determinant() < 0) R.col(2) = -R.col(2);
  // Containment of every input point (not only the reduced ones).
  const Eigen::Matrix3Xd local =
      (R.transpose() * ((points_C.colwise() - mean) / scale -
                        c * Eigen::RowVectorXd::Ones(points_C.cols())))
          .array()
          .colwise() /
      axes.array();
  const double worst = local.colwise().squaredNorm().maxCoeff();
  if (worst > 1.0) axes *= std::sqrt(worst) * (1.0 + 1e-12);
  result.center_C = mean + scale * c;
  result.R_CB = R;
  result.semi_axes = scale * axes;
  return result;
}

BoundingSphere MinimumEnclosingSphere(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_C) {
  CheckPoints(points_C, "MinimumEnclosingSphere");
  using Traits = CGAL::Min_sphere_of_points_d_traits_3<Kernel, double>;
  using MinSphere = CGAL::Min_sphere_of_spheres_d<Traits>;
  std::vector<Traits::Sphere> points;
  points.reserve(points_C.cols());
  for (Eigen::Index i = 0; i < points_C.cols(); ++i) {
    points.emplace_back(points_C(0, i), points_C(1, i), points_C(2, i));
  }
  MinSphere ms(points.begin(), points.end());
  BoundingSphere sphere;
  auto it = ms.center_cartesian_begin();
  for (int k = 0; k < 3; ++k, ++it) sphere.center_C(k) = CGAL::to_double(*it);
  sphere.radius = std::sqrt((points_C.colwise() - sphere.center_C)
                                .colwise()
                                .squaredNorm()
                                .maxCoeff());
  return sphere;
}

Obstacle<3> ToObstacle(const BoundingBox& box) {
  DSAVOID_THROW_UNLESS((box.half_extents.array() > 0).all(),
                       box.half_extents.transpose());
  Eigen::MatrixXd normals(3, 6);
  Eigen::VectorXd offsets(6);
  for (int k = 0; k < 3; ++k) {
    normals.col(2 * k) = Eigen::Vector3d::Unit(k);
    normals.col(2 * k + 1) = -Eigen::Vector3d::Unit(k);
    offsets(2 * k) = offsets(2 * k + 1) = box.half_extents(k);
  }
  Obstacle<3> obstacle(
      std::make_unique<Polytope>(normals, offsets, kMinPolytopeSmoothing));
  obstacle.SetPose(box.center_C, box.R_CB);
  return obstacle;
}

Obstacle<3> ToObstacle(const BoundingEllipsoid& ellipsoid) {
  DSAVOID_THROW_UNLESS((ellipsoid.semi_axes.array() > 0).all(),
                       ellipsoid.semi_axes.transpose());
  Obstacle<3> obstacle(
      std::make_unique<Superquadric>(ellipsoid.semi_axes, 1.0, 1.0));
  obstacle.SetPose(ellipsoid.center_C, ellipsoid.R_CB);
  return obstacle;
}

Obstacle<3> ToObstacle(const BoundingSphere& sphere) {
  DSAVOID_THROW_UNLESS(sphere.radius > 0.0, sphere.radius);
  Obstacle<3> obstacle(std::make_unique<Superquadric>(
      Eigen::Vector3d::Constant(sphere.radius), 1.0, 1.0));
  obstacle.SetPose(sphere.center_C, Eigen::Matrix3d::Identity());
  return obstacle;
}

}  // namespace dsavoid
