#pragma once
/// @file
/// A DS given by formulas (scene `ds: {type: expression}`): one muParser
/// expression per component, e.g. the flows of Table 2 and Figs. 1 and 3.

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dsavoid/sim/dynamics.h"

namespace dsavoid {

/// f_i(t, x) = expressions[i], i = 1..d, in the variables `x1`..`xd` (the
/// state), `t` (time in s: a formula using it is non-autonomous) and
/// `target1`..`targetd` (the target, so that SetTarget can move a formula's
/// attractor; for formulas that do not use them the target only sets where
/// the simulator's `reached` test looks).
///
/// Syntax is muParser's (https://beltoforion.de/en/muparser/): + - * / ^,
/// unary minus binding weaker than ^ (-x1^2 = -(x1^2)), comparisons and
/// `c ? a : b`, functions sin cos tan asin acos atan sinh cosh tanh exp
/// log (natural) ln log2 log10 sqrt abs sign rint min max sum avg, constants
/// _pi and _e. Assignments (`x1 = 2`, `+=`, ...) and comma-separated lists
/// are rejected: a formula must be a pure function of its variables.
///
/// Each formula is parsed once, in the constructor, into muParser bytecode
/// whose variables are bound to doubles owned by this object; Evaluate only
/// copies t and x into them and runs the bytecode, with no allocation
/// (muParser 2.3 keeps its evaluation stack preallocated). A muParser
/// parser is not safe to run from two threads at once; Clone re-parses the
/// formulas into an independent object.
class ExpressionDynamics final : public Dynamics {
 public:
  /// @param expressions d formulas (2 <= d <= 16), non-empty.
  /// @param target xi*, size d, finite.
  /// @throws DynamicsError naming `expressions`, `expressions[i]` (with
  ///   muParser's message and the position, e.g. `expressions[1]: muParser:
  ///   Unexpected operator "+" found at position 3`) or `target`.
  ExpressionDynamics(std::vector<std::string> expressions,
                     const Eigen::VectorXd& target);
  ~ExpressionDynamics() override;

  ExpressionDynamics(const ExpressionDynamics&) = delete;
  ExpressionDynamics& operator=(const ExpressionDynamics&) = delete;

  const std::vector<std::string>& expressions() const { return expressions_; }
  /// True if some formula uses `t`.
  bool is_time_dependent() const { return time_dependent_; }

  std::string type_name() const override { return "expression"; }
  void Evaluate(double t, const Eigen::Ref<const Eigen::VectorXd>& x_W,
                Eigen::Ref<Eigen::VectorXd> f_W) const override;
  std::unique_ptr<Dynamics> Clone() const override;

 private:
  void OnTargetChanged() override;

  struct Impl;  // muParser objects stay out of this header
  std::vector<std::string> expressions_;
  std::unique_ptr<Impl> impl_;
  bool time_dependent_ = false;
};

}  // namespace dsavoid
