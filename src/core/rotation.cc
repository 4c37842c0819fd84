#include "dsavoid/core/rotation.h"

#include <cmath>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "dsavoid/core/check.h"

namespace dsavoid {

Eigen::Matrix2d Rotation2D(double angle) {
  DSAVOID_THROW_UNLESS(std::isfinite(angle), angle);
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  Eigen::Matrix2d R;
  R << c, -s, s, c;
  return R;
}

Eigen::Matrix3d RotationFromQuaternion(double w, double x, double y, double z) {
  DSAVOID_THROW_UNLESS(std::isfinite(w) && std::isfinite(x) &&
                           std::isfinite(y) && std::isfinite(z),
                       w, x, y, z);
  const Eigen::Quaterniond q(w, x, y, z);
  const double norm = q.norm();
  DSAVOID_THROW_UNLESS(std::abs(norm - 1.0) <= 1e-3, norm);
  return q.normalized().toRotationMatrix();
}

void ValidateRotation(const Eigen::Ref<const Eigen::MatrixXd>& R) {
  DSAVOID_THROW_UNLESS(R.rows() == R.cols(), R.rows(), R.cols());
  DSAVOID_THROW_UNLESS(R.allFinite());
  const double orthogonality_error =
      (R.transpose() * R - Eigen::MatrixXd::Identity(R.rows(), R.cols()))
          .cwiseAbs()
          .maxCoeff();
  DSAVOID_THROW_UNLESS(orthogonality_error <= kRotationTolerance,
                       orthogonality_error);
  const double determinant = R.determinant();
  DSAVOID_THROW_UNLESS(determinant > 0, determinant);
}

}  // namespace dsavoid
