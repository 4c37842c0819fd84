#pragma once
/// @file
/// The linear DS f(x) = -A (x - xi*) (scene `ds: {type: linear}`).

#include <memory>
#include <string>

#include <Eigen/Core>

#include "dsavoid/sim/dynamics.h"

namespace dsavoid {

/// f(t, x) = -A (x - xi*), autonomous, with a d x d matrix A given in full
/// (`matrix`) or as a diagonal gain (`gain`, A = diag(gain)). With A
/// positive definite (e.g. all gains > 0) the target xi* is globally
/// asymptotically stable, the assumption of the paper's Sec. 4; any finite A
/// is accepted (an unstable DS is a valid paper example too). SetTarget
/// moves the attractor.
class LinearDynamics final : public Dynamics {
 public:
  /// @param A the d x d matrix, finite.
  /// @param target xi*, size d, finite.
  /// @throws DynamicsError (field `matrix` or `target`) on a non-square or
  ///   non-finite A or a target of the wrong size.
  LinearDynamics(const Eigen::MatrixXd& A, const Eigen::VectorXd& target);

  /// A = diag(gain).
  /// @throws DynamicsError (field `gain` or `target`) on wrong sizes or
  ///   non-finite values.
  static std::unique_ptr<LinearDynamics> FromGain(
      const Eigen::VectorXd& gain, const Eigen::VectorXd& target);

  const Eigen::MatrixXd& matrix() const { return A_; }

  std::string type_name() const override { return "linear"; }
  void Evaluate(double t, const Eigen::Ref<const Eigen::VectorXd>& x_W,
                Eigen::Ref<Eigen::VectorXd> f_W) const override;
  std::unique_ptr<Dynamics> Clone() const override;

 private:
  Eigen::MatrixXd A_;
  bool diagonal_;
  Eigen::VectorXd gain_;       // diagonal of A (used when diagonal_)
  mutable Eigen::VectorXd e_;  // scratch: x - xi*
};

}  // namespace dsavoid
