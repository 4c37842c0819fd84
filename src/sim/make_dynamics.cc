#include "dsavoid/sim/make_dynamics.h"

#include <string>

#include "dsavoid/sim/expression_dynamics.h"
#include "dsavoid/sim/gmr_dynamics.h"
#include "dsavoid/sim/limit_cycle_dynamics.h"
#include "dsavoid/sim/linear_dynamics.h"

namespace dsavoid {
namespace {

std::unique_ptr<Dynamics> Make(const DsSpec& spec, int dimension) {
  const Eigen::VectorXd target =
      spec.target.size() == 0 ? Eigen::VectorXd::Zero(dimension) : spec.target;
  if (target.size() != dimension) {
    throw DynamicsError("target", "needs " + std::to_string(dimension) +
                                      " numbers, got " +
                                      std::to_string(target.size()));
  }
  switch (spec.type) {
    case DsType::kLinear:
      if (spec.matrix.rows() != dimension || spec.matrix.cols() != dimension) {
        throw DynamicsError("matrix",
                            "must be " + std::to_string(dimension) + " x " +
                                std::to_string(dimension) + ", got " +
                                std::to_string(spec.matrix.rows()) + " x " +
                                std::to_string(spec.matrix.cols()));
      }
      return std::make_unique<LinearDynamics>(spec.matrix, target);
    case DsType::kExpression:
      if (static_cast<int>(spec.expressions.size()) != dimension) {
        throw DynamicsError("expressions",
                            "needs one formula per dimension (" +
                                std::to_string(dimension) + "), got " +
                                std::to_string(spec.expressions.size()));
      }
      return std::make_unique<ExpressionDynamics>(spec.expressions, target);
    case DsType::kLimitCycle:
      return std::make_unique<LimitCycleDynamics>(spec.radius, spec.speed,
                                                  target);
    case DsType::kGmr:
      return std::make_unique<GmrDynamics>(spec.priors, spec.means,
                                           spec.covariances, target);
  }
  throw DynamicsError("type", "unknown DS type");
}

}  // namespace

std::unique_ptr<Dynamics> MakeDynamics(const DsSpec& spec, int dimension) {
  try {
    return Make(spec, dimension);
  } catch (const DynamicsError& error) {
    throw DynamicsError("ds." + error.field(), error.problem());
  }
}

}  // namespace dsavoid
