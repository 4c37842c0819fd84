#include "dsavoid/sim/linear_dynamics.h"

#include <sstream>

namespace dsavoid {
namespace {

int CheckedDimension(const Eigen::MatrixXd& A, const char* field) {
  if (A.rows() != A.cols() || A.rows() == 0) {
    std::ostringstream problem;
    problem << "must be a square d x d matrix, got " << A.rows() << " x "
            << A.cols();
    throw DynamicsError(field, problem.str());
  }
  if (!A.allFinite()) throw DynamicsError(field, "must be finite");
  return static_cast<int>(A.rows());
}

}  // namespace

LinearDynamics::LinearDynamics(const Eigen::MatrixXd& A,
                               const Eigen::VectorXd& target)
    : Dynamics(CheckedDimension(A, "matrix"), target),
      A_(A),
      diagonal_(A.isDiagonal(0.0)),
      gain_(A.diagonal()),
      e_(Eigen::VectorXd::Zero(A.rows())) {}

std::unique_ptr<LinearDynamics> LinearDynamics::FromGain(
    const Eigen::VectorXd& gain, const Eigen::VectorXd& target) {
  if (gain.size() != target.size()) {
    std::ostringstream problem;
    problem << "needs " << target.size() << " numbers, got " << gain.size();
    throw DynamicsError("gain", problem.str());
  }
  if (!gain.allFinite()) throw DynamicsError("gain", "must be finite");
  const Eigen::MatrixXd A = gain.asDiagonal();
  return std::make_unique<LinearDynamics>(A, target);
}

void LinearDynamics::Evaluate(double /*t*/,
                              const Eigen::Ref<const Eigen::VectorXd>& x_W,
                              Eigen::Ref<Eigen::VectorXd> f_W) const {
  CheckSizes(x_W, f_W);
  if (diagonal_) {
    f_W = gain_.cwiseProduct(target() - x_W);
    return;
  }
  e_ = target() - x_W;
  f_W.noalias() = A_ * e_;
}

std::unique_ptr<Dynamics> LinearDynamics::Clone() const {
  return std::make_unique<LinearDynamics>(*this);
}

}  // namespace dsavoid
