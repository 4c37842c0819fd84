#pragma once
/// @file
/// A learned DS in the SEDS form (scene `ds: {type: gmr}`): Gaussian mixture
/// regression over the joint density of [x; xdot] (paper Secs. 1 and 8.3;
/// Khansari-Zadeh & Billard 2011, "Learning stable non-linear dynamical
/// systems with Gaussian mixture models").

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dsavoid/sim/dynamics.h"

namespace dsavoid {

/// K Gaussian components over [xi; xidot] in R^(2d), with priors pi_k,
/// means mu_k = [mu_x,k; mu_v,k] and covariances
/// Sigma_k = [Sigma_xx,k Sigma_xv,k; Sigma_vx,k Sigma_vv,k]. With
/// xi = x - xi* (the target is an offset: models learned with the
/// attractor at the origin are moved by SetTarget), GMR gives
///
///   f(x) = sum_k h_k(xi) (A_k xi + b_k),
///   A_k = Sigma_vx,k Sigma_xx,k^-1,   b_k = mu_v,k - A_k mu_x,k,
///   h_k(xi) = pi_k N(xi; mu_x,k, Sigma_xx,k) / sum_j pi_j N(xi; mu_x,j,
///             Sigma_xx,j).
///
/// A SEDS model (b_k = 0, A_k + A_k^T negative definite) is globally
/// asymptotically stable at xi*; any valid mixture is accepted. Autonomous.
///
/// Everything that does not depend on x (A_k, b_k, the inverse Cholesky
/// factor of Sigma_xx,k, log pi_k - log sqrt(det(2 pi Sigma_xx,k))) is
/// computed once; the responsibilities h_k are evaluated in log space with
/// log-sum-exp, so they stay exact far from every component (where each
/// N(...) underflows to 0). Evaluation is O(K d^2) and allocates nothing.
class GmrDynamics final : public Dynamics {
 public:
  /// @param priors K weights, finite, >= 0, with a positive sum (they need
  ///   not sum to 1: only their ratios matter).
  /// @param means K x 2d, one component per row, finite.
  /// @param covariances K matrices 2d x 2d, finite, symmetric (to 1e-9
  ///   relative) and positive definite (Cholesky).
  /// @param target xi*, the offset; its size sets d.
  /// @throws DynamicsError naming `priors`, `means`, `covariances`,
  ///   `covariances[k]` or `target`, with the sizes or values at fault.
  GmrDynamics(const Eigen::VectorXd& priors, const Eigen::MatrixXd& means,
              const std::vector<Eigen::MatrixXd>& covariances,
              const Eigen::VectorXd& target);

  int num_components() const { return static_cast<int>(components_.size()); }

  /// The responsibilities h_k at x (size K, summing to 1), for inspection.
  /// Allocates (returns a new vector).
  /// @throws std::invalid_argument if x has the wrong size.
  Eigen::VectorXd Responsibilities(
      const Eigen::Ref<const Eigen::VectorXd>& x_W) const;

  std::string type_name() const override { return "gmr"; }
  void Evaluate(double t, const Eigen::Ref<const Eigen::VectorXd>& x_W,
                Eigen::Ref<Eigen::VectorXd> f_W) const override;
  std::unique_ptr<Dynamics> Clone() const override;

 private:
  struct Component {
    double log_weight;         // log pi_k - 0.5 log det(2 pi Sigma_xx)
    Eigen::VectorXd mean_x;    // mu_x
    Eigen::MatrixXd inv_chol;  // L^-1, Sigma_xx = L L^T
    Eigen::MatrixXd A;         // Sigma_vx Sigma_xx^-1
    Eigen::VectorXd b;         // mu_v - A mu_x
  };
  // Fills log_h_ with normalised log responsibilities at xi_; returns the
  // index of a component to use alone when every weight underflows, or -1.
  int LogResponsibilities() const;

  std::vector<Component> components_;
  mutable Eigen::VectorXd xi_, diff_, y_, v_;  // scratch, size d
  mutable std::vector<double> log_h_;          // scratch, size K
};

}  // namespace dsavoid
