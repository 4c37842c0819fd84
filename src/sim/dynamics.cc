#include "dsavoid/sim/dynamics.h"

#include <sstream>

#include "dsavoid/core/check.h"
#include "dsavoid/core/types.h"

namespace dsavoid {

Dynamics::Dynamics(int dimension, const Eigen::VectorXd& target)
    : dimension_(dimension), target_(target) {
  if (dimension < 2 || dimension > kMaxDynamicDimension) {
    throw DynamicsError("dimension",
                        "must be in 2..16, got " + std::to_string(dimension));
  }
  if (target.size() != dimension) {
    std::ostringstream problem;
    problem << "needs " << dimension << " numbers, got " << target.size();
    throw DynamicsError("target", problem.str());
  }
  if (!target.allFinite()) {
    throw DynamicsError("target", "must be finite");
  }
}

void Dynamics::SetTarget(const Eigen::Ref<const Eigen::VectorXd>& target_W) {
  DSAVOID_THROW_UNLESS(target_W.size() == dimension_, target_W.size(),
                       dimension_);
  DSAVOID_THROW_UNLESS(target_W.allFinite());
  target_ = target_W;
  OnTargetChanged();
}

void Dynamics::CheckSizes(const Eigen::Ref<const Eigen::VectorXd>& x_W,
                          const Eigen::Ref<Eigen::VectorXd>& f_W) const {
  DSAVOID_THROW_UNLESS(x_W.size() == dimension_, x_W.size(), dimension_);
  DSAVOID_THROW_UNLESS(f_W.size() == dimension_, f_W.size(), dimension_);
}

}  // namespace dsavoid
