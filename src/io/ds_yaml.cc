#include "dsavoid/io/ds_yaml.h"

#include <string>

#include <Eigen/Cholesky>

namespace dsavoid {
namespace {

// Relative tolerance of the symmetry check of GMR covariances.
constexpr double kSymmetryTolerance = 1e-9;

DsType ReadDsType(const YamlField& field) {
  const std::string type = field.String();
  for (DsType t : {DsType::kLinear, DsType::kExpression, DsType::kLimitCycle,
                   DsType::kGmr}) {
    if (type == DsTypeName(t)) return t;
  }
  field.Fail("unknown ds type '" + type +
             "' (expected one of: linear, expression, limit_cycle, gmr)");
}

// A symmetric positive definite matrix, or an error on `field`.
void CheckCovariance(const YamlField& field, const Eigen::MatrixXd& sigma) {
  const double scale = sigma.cwiseAbs().maxCoeff();
  const double asymmetry = (sigma - sigma.transpose()).cwiseAbs().maxCoeff();
  if (asymmetry > kSymmetryTolerance * scale) {
    field.Fail("must be symmetric, max |S - S^T| = " + FormatNumber(asymmetry));
  }
  const Eigen::LLT<Eigen::MatrixXd> llt(sigma);
  if (llt.info() != Eigen::Success || scale == 0.0) {
    field.Fail("must be positive definite");
  }
}

}  // namespace

DsSpec ReadDsSpec(const YamlField& field, int d) {
  if (!field.node().IsMap()) {
    field.Fail(
        "must be a mapping, e.g. {type: linear, target: [0, 0], "
        "gain: 1}");
  }
  DsSpec ds;
  ds.type = ReadDsType(field.Required("type"));
  switch (ds.type) {
    case DsType::kLinear:
      field.ExpectMap({"type", "target", "gain", "matrix"});
      break;
    case DsType::kExpression:
      field.ExpectMap({"type", "target", "expressions"});
      break;
    case DsType::kLimitCycle:
      field.ExpectMap({"type", "target", "radius", "speed"});
      break;
    case DsType::kGmr:
      field.ExpectMap({"type", "target", "priors", "means", "covariances"});
      break;
  }
  const YamlField target = field.Child("target");
  ds.target_given = target.IsDefined();
  ds.target = ds.target_given ? target.Vector(d) : Eigen::VectorXd::Zero(d);

  switch (ds.type) {
    case DsType::kLinear: {
      const YamlField gain = field.Child("gain");
      const YamlField matrix = field.Child("matrix");
      if (gain.IsDefined() && matrix.IsDefined()) {
        field.Fail(
            "linear ds takes one of gain (diagonal of A) or matrix (rows of "
            "A), not both");
      }
      // Neither: gain 1, the paper's xdot = -(x - x*).
      ds.matrix = matrix.IsDefined() ? matrix.Matrix(d, d)
                  : gain.IsDefined()
                      ? Eigen::MatrixXd(gain.ScalarOrVector(d).asDiagonal())
                      : Eigen::MatrixXd::Identity(d, d);
      break;
    }
    case DsType::kExpression: {
      const YamlField list = field.Required("expressions");
      const int n = list.SequenceSize();
      if (n != d) {
        list.Fail("must have " + std::to_string(d) +
                  " formulas (one per component), got " + std::to_string(n));
      }
      for (int i = 0; i < n; ++i) {
        const YamlField formula = list.Element(i);
        const std::string text = formula.String();
        if (text.find_first_not_of(" \t") == std::string::npos) {
          formula.Fail("must not be empty");
        }
        ds.expressions.push_back(text);
      }
      break;
    }
    case DsType::kLimitCycle: {
      const YamlField radius = field.Child("radius");
      if (radius.IsDefined()) ds.radius = radius.NumberAbove(0.0);
      const YamlField speed = field.Child("speed");
      if (speed.IsDefined()) {
        ds.speed = speed.Number();
        if (ds.speed == 0.0) speed.Fail("must not be 0");
      }
      break;
    }
    case DsType::kGmr: {
      const YamlField priors = field.Required("priors");
      ds.priors = priors.Vector();
      const int k = static_cast<int>(ds.priors.size());
      if (k == 0) priors.Fail("must have at least one component");
      for (int i = 0; i < k; ++i) priors.Element(i).NumberAbove(0.0);
      ds.means = field.Required("means").Matrix(k, 2 * d);
      const YamlField covariances = field.Required("covariances");
      const int n = covariances.SequenceSize();
      if (n != k) {
        covariances.Fail("must have " + std::to_string(k) +
                         " matrices (one per prior), got " + std::to_string(n));
      }
      for (int i = 0; i < k; ++i) {
        const YamlField sigma_field = covariances.Element(i);
        const Eigen::MatrixXd sigma = sigma_field.Matrix(2 * d, 2 * d);
        CheckCovariance(sigma_field, sigma);
        ds.covariances.push_back(sigma);
      }
      break;
    }
  }
  return ds;
}

}  // namespace dsavoid
