#include "dsavoid/sim/expression_dynamics.h"

#include <array>
#include <sstream>
#include <utility>

#include <muParser.h>

#include "dsavoid/core/types.h"

namespace dsavoid {

struct ExpressionDynamics::Impl {
  // Bound to the parsers' variables: their addresses never change because
  // Impl lives on the heap and is never copied.
  std::array<double, kMaxDynamicDimension> x{};
  std::array<double, kMaxDynamicDimension> target{};
  double t = 0.0;
  std::vector<mu::Parser> parsers;
};

namespace {

int CheckedCount(const std::vector<std::string>& expressions) {
  const int d = static_cast<int>(expressions.size());
  if (d < 2 || d > kMaxDynamicDimension) {
    throw DynamicsError("expressions",
                        "needs one formula per dimension "
                        "(2..16), got " +
                            std::to_string(d));
  }
  return d;
}

std::string Field(int i) { return "expressions[" + std::to_string(i) + "]"; }

// An assignment operator (=, +=, -=, *=, /=) would write to the bound
// variables; comparisons (==, !=, <=, >=) are fine.
bool HasAssignment(const std::string& s) {
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '=') continue;
    const char before = i > 0 ? s[i - 1] : ' ';
    const char after = i + 1 < s.size() ? s[i + 1] : ' ';
    if (after == '=') {
      ++i;  // "==": skip both characters
      continue;
    }
    if (before == '<' || before == '>' || before == '!') continue;
    return true;
  }
  return false;
}

}  // namespace

ExpressionDynamics::ExpressionDynamics(std::vector<std::string> expressions,
                                       const Eigen::VectorXd& target)
    : Dynamics(CheckedCount(expressions), target),
      expressions_(std::move(expressions)),
      impl_(std::make_unique<Impl>()) {
  const int d = dimension();
  for (int i = 0; i < d; ++i) impl_->target[i] = target[i];
  impl_->parsers.resize(d);
  for (int i = 0; i < d; ++i) {
    const std::string& formula = expressions_[i];
    if (formula.find_first_not_of(" \t\n\r") == std::string::npos) {
      throw DynamicsError(Field(i), "empty formula");
    }
    if (HasAssignment(formula)) {
      throw DynamicsError(
          Field(i),
          "assignments are not allowed in a formula, got \"" + formula + "\"");
    }
    mu::Parser& parser = impl_->parsers[i];
    try {
      for (int j = 0; j < d; ++j) {
        parser.DefineVar("x" + std::to_string(j + 1), &impl_->x[j]);
        parser.DefineVar("target" + std::to_string(j + 1), &impl_->target[j]);
      }
      parser.DefineVar("t", &impl_->t);
      parser.SetExpr(formula);
      // GetUsedVar parses the formula again; keep it before the compiling
      // Eval so that the bytecode is what Evaluate runs.
      if (parser.GetUsedVar().count("t") > 0) time_dependent_ = true;
      // Compiles the bytecode now: errors surface here, not in Evaluate.
      parser.Eval();
      if (parser.GetNumResults() != 1) {
        throw DynamicsError(Field(i),
                            "one formula per component, got a "
                            "comma-separated list of " +
                                std::to_string(parser.GetNumResults()));
      }
    } catch (const mu::Parser::exception_type& error) {
      std::string message = error.GetMsg();
      if (!message.empty() && message.back() == '.') message.pop_back();
      if (error.GetCode() == mu::ecINTERNAL_ERROR) {
        // muParser 2.3 reports e.g. "x2 ++" (a trailing unary sign) as an
        // internal value-stack error.
        message = "an operator lacks its operand";
      }
      std::string problem = "muParser: " + message;
      if (error.GetCode() == mu::ecUNASSIGNABLE_TOKEN) {
        problem += " (variables: x1..x" + std::to_string(d) +
                   ", t, target1..target" + std::to_string(d) + ")";
      }
      problem += " in \"" + formula + "\"";
      throw DynamicsError(Field(i), problem);
    }
  }
}

ExpressionDynamics::~ExpressionDynamics() = default;

void ExpressionDynamics::Evaluate(double t,
                                  const Eigen::Ref<const Eigen::VectorXd>& x_W,
                                  Eigen::Ref<Eigen::VectorXd> f_W) const {
  CheckSizes(x_W, f_W);
  const int d = dimension();
  for (int i = 0; i < d; ++i) impl_->x[i] = x_W[i];
  impl_->t = t;
  for (int i = 0; i < d; ++i) f_W[i] = impl_->parsers[i].Eval();
}

void ExpressionDynamics::OnTargetChanged() {
  for (int i = 0; i < dimension(); ++i) impl_->target[i] = target()[i];
}

std::unique_ptr<Dynamics> ExpressionDynamics::Clone() const {
  return std::make_unique<ExpressionDynamics>(expressions_, target());
}

}  // namespace dsavoid
