#pragma once
/// @file
/// Construction and validation of obstacle orientations R_WO (the rotation
/// taking obstacle-frame vectors to the world frame).

#include <Eigen/Core>

namespace dsavoid {

/// Orthonormality tolerance accepted for user-given rotation matrices.
inline constexpr double kRotationTolerance = 1e-6;

/// The planar rotation by `angle` radians (counter-clockwise).
/// @throws std::invalid_argument if angle is not finite.
Eigen::Matrix2d Rotation2D(double angle);

/// The rotation of the unit quaternion q = w + x i + y j + z k.
/// A quaternion whose norm is within 1e-3 of 1 is normalised first (values
/// typed with few digits); any other norm is rejected.
/// @throws std::invalid_argument if a value is not finite or |q| is not ~1.
Eigen::Matrix3d RotationFromQuaternion(double w, double x, double y, double z);

/// Checks that `R` is a proper rotation: square, finite, R^T R = I within
/// kRotationTolerance, det R = +1.
/// @throws std::invalid_argument naming the first property that fails.
void ValidateRotation(const Eigen::Ref<const Eigen::MatrixXd>& R);

}  // namespace dsavoid
