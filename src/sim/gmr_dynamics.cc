#include "dsavoid/sim/gmr_dynamics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Cholesky>

#include "dsavoid/core/constants.h"

namespace dsavoid {
namespace {

constexpr double kSymmetryTolerance = 1e-9;

std::string CovarianceField(int k) {
  return "covariances[" + std::to_string(k) + "]";
}

}  // namespace

GmrDynamics::GmrDynamics(const Eigen::VectorXd& priors,
                         const Eigen::MatrixXd& means,
                         const std::vector<Eigen::MatrixXd>& covariances,
                         const Eigen::VectorXd& target)
    : Dynamics(static_cast<int>(target.size()), target) {
  const int d = dimension();
  const int K = static_cast<int>(priors.size());
  if (K < 1) throw DynamicsError("priors", "needs at least one component");
  if (!priors.allFinite() || priors.minCoeff() < 0.0) {
    throw DynamicsError("priors", "each prior must be finite and >= 0");
  }
  if (!(priors.sum() > 0.0)) {
    throw DynamicsError("priors", "must have a positive sum");
  }
  if (means.rows() != K || means.cols() != 2 * d) {
    std::ostringstream problem;
    problem << "must be K x 2d = " << K << " x " << 2 * d << " (one row of [x; "
            << "xdot] per component), got " << means.rows() << " x "
            << means.cols();
    throw DynamicsError("means", problem.str());
  }
  if (!means.allFinite()) throw DynamicsError("means", "must be finite");
  if (static_cast<int>(covariances.size()) != K) {
    throw DynamicsError("covariances", "needs one matrix per component (" +
                                           std::to_string(K) + "), got " +
                                           std::to_string(covariances.size()));
  }
  components_.reserve(K);
  for (int k = 0; k < K; ++k) {
    const Eigen::MatrixXd& S = covariances[k];
    if (S.rows() != 2 * d || S.cols() != 2 * d) {
      std::ostringstream problem;
      problem << "must be 2d x 2d = " << 2 * d << " x " << 2 * d << ", got "
              << S.rows() << " x " << S.cols();
      throw DynamicsError(CovarianceField(k), problem.str());
    }
    if (!S.allFinite()) {
      throw DynamicsError(CovarianceField(k), "must be finite");
    }
    const double scale = std::max(1.0, S.cwiseAbs().maxCoeff());
    Eigen::Index i = 0;
    Eigen::Index j = 0;
    const double asymmetry = (S - S.transpose()).cwiseAbs().maxCoeff(&i, &j);
    if (asymmetry > kSymmetryTolerance * scale) {
      std::ostringstream problem;
      problem.precision(17);
      problem << "must be symmetric, entries (" << i << ", " << j
              << ") = " << S(i, j) << " and (" << j << ", " << i
              << ") = " << S(j, i);
      throw DynamicsError(CovarianceField(k), problem.str());
    }
    const Eigen::LLT<Eigen::MatrixXd> full(S);
    const Eigen::MatrixXd Sxx = S.topLeftCorner(d, d);
    const Eigen::LLT<Eigen::MatrixXd> llt(Sxx);
    if (full.info() != Eigen::Success || llt.info() != Eigen::Success) {
      throw DynamicsError(CovarianceField(k),
                          "must be positive definite (Cholesky failed)");
    }
    Component c;
    const Eigen::MatrixXd L = llt.matrixL();
    c.inv_chol =
        L.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(d, d));
    const Eigen::MatrixXd Sxv = S.topRightCorner(d, d);
    c.A = llt.solve(Sxv).transpose();  // (Sxx^-1 Sxv)^T = Svx Sxx^-1
    c.mean_x = means.row(k).head(d).transpose();
    c.b = means.row(k).tail(d).transpose() - c.A * c.mean_x;
    const double log_det = 2.0 * L.diagonal().array().log().sum();
    c.log_weight =
        std::log(priors[k]) - 0.5 * (d * std::log(2.0 * kPi) + log_det);
    if (!(c.A.allFinite() && c.b.allFinite() && c.inv_chol.allFinite() &&
          std::isfinite(log_det))) {
      throw DynamicsError(CovarianceField(k),
                          "position block is too ill-conditioned to invert");
    }
    components_.push_back(std::move(c));
  }
  xi_ = diff_ = y_ = v_ = Eigen::VectorXd::Zero(d);
  log_h_.assign(K, 0.0);
}

int GmrDynamics::LogResponsibilities() const {
  const int K = num_components();
  constexpr double kMinusInf = -std::numeric_limits<double>::infinity();
  double max_log = kMinusInf;
  double min_q = std::numeric_limits<double>::infinity();
  int nearest = -1;
  for (int k = 0; k < K; ++k) {
    const Component& c = components_[k];
    diff_ = xi_ - c.mean_x;
    y_.noalias() = c.inv_chol.triangularView<Eigen::Lower>() * diff_;
    const double q = y_.squaredNorm();  // Mahalanobis distance squared
    const double l = c.log_weight - 0.5 * q;
    log_h_[k] = l;
    max_log = std::max(max_log, l);
    if (c.log_weight > kMinusInf && (nearest < 0 || q < min_q)) {
      min_q = q;
      nearest = k;
    }
  }
  if (!(max_log > kMinusInf)) {
    // Every q overflowed (|x| ~ 1e154): the nearest component decides.
    return nearest;
  }
  double sum = 0.0;
  for (int k = 0; k < K; ++k) sum += std::exp(log_h_[k] - max_log);
  const double log_norm = max_log + std::log(sum);
  for (int k = 0; k < K; ++k) log_h_[k] -= log_norm;
  return -1;
}

Eigen::VectorXd GmrDynamics::Responsibilities(
    const Eigen::Ref<const Eigen::VectorXd>& x_W) const {
  Eigen::VectorXd f(dimension());
  CheckSizes(x_W, f);
  xi_ = x_W - target();
  const int only = LogResponsibilities();
  Eigen::VectorXd h(num_components());
  for (int k = 0; k < num_components(); ++k) {
    h[k] = only >= 0 ? (k == only ? 1.0 : 0.0) : std::exp(log_h_[k]);
  }
  return h;
}

void GmrDynamics::Evaluate(double /*t*/,
                           const Eigen::Ref<const Eigen::VectorXd>& x_W,
                           Eigen::Ref<Eigen::VectorXd> f_W) const {
  CheckSizes(x_W, f_W);
  xi_ = x_W - target();
  const int only = LogResponsibilities();
  f_W.setZero();
  for (int k = 0; k < num_components(); ++k) {
    const double h = only >= 0 ? (k == only ? 1.0 : 0.0) : std::exp(log_h_[k]);
    if (h == 0.0) continue;
    const Component& c = components_[k];
    v_.noalias() = c.A * xi_;
    v_ += c.b;
    f_W += h * v_;
  }
}

std::unique_ptr<Dynamics> GmrDynamics::Clone() const {
  return std::make_unique<GmrDynamics>(*this);
}

}  // namespace dsavoid
