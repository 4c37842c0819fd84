#include "dsavoid/sim/gmr_dynamics.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "dsavoid/core/constants.h"
#include "sim_test_utils.h"

namespace dsavoid {
namespace {

using ::dsavoid::testing::ErrorOf;
using ::dsavoid::testing::V;

struct Mixture {
  Eigen::VectorXd priors;
  Eigen::MatrixXd means;
  std::vector<Eigen::MatrixXd> covariances;
};

Mixture RandomMixture(int K, int d, std::mt19937* rng) {
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> prior(0.2, 1.0);
  Mixture m;
  m.priors.resize(K);
  m.means.resize(K, 2 * d);
  for (int k = 0; k < K; ++k) {
    m.priors[k] = prior(*rng);
    for (int j = 0; j < 2 * d; ++j) m.means(k, j) = 2.0 * normal(*rng);
    Eigen::MatrixXd B(2 * d, 2 * d);
    for (int i = 0; i < 2 * d; ++i)
      for (int j = 0; j < 2 * d; ++j) B(i, j) = normal(*rng);
    m.covariances.push_back(B * B.transpose() +
                            0.5 * Eigen::MatrixXd::Identity(2 * d, 2 * d));
  }
  return m;
}

// The mixture evaluated literally: Gaussian densities, explicit inverses.
Eigen::VectorXd DirectGmr(const Mixture& m, const Eigen::VectorXd& xi) {
  const int d = static_cast<int>(xi.size());
  const int K = static_cast<int>(m.priors.size());
  Eigen::VectorXd numerator = Eigen::VectorXd::Zero(d);
  double denominator = 0.0;
  for (int k = 0; k < K; ++k) {
    const Eigen::MatrixXd& S = m.covariances[k];
    const Eigen::MatrixXd Sxx = S.topLeftCorner(d, d);
    const Eigen::MatrixXd Svx = S.bottomLeftCorner(d, d);
    const Eigen::VectorXd mx = m.means.row(k).head(d).transpose();
    const Eigen::VectorXd mv = m.means.row(k).tail(d).transpose();
    const Eigen::VectorXd e = xi - mx;
    const double density =
        std::exp(-0.5 * e.dot(Sxx.inverse() * e)) /
        std::sqrt(std::pow(2.0 * kPi, d) * Sxx.determinant());
    const double w = m.priors[k] * density;
    numerator += w * (mv + Svx * Sxx.inverse() * e);
    denominator += w;
  }
  return numerator / denominator;
}

TEST(GmrDynamicsTest, SingleComponentByHand) {
  // Sxx = I, Svx = diag(-1, -2): f = diag(-1, -2) (x - target).
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(4, 4);
  S.diagonal() << 1, 1, 2, 5;
  S(2, 0) = S(0, 2) = -1;
  S(3, 1) = S(1, 3) = -2;
  const GmrDynamics ds(V({1}), Eigen::MatrixXd::Zero(1, 4), {S}, V({1, 1}));
  Eigen::VectorXd f(2);
  ds.Evaluate(0.0, V({2, 3}), f);
  EXPECT_NEAR(f[0], -1.0, 1e-14);
  EXPECT_NEAR(f[1], -4.0, 1e-14);
  EXPECT_EQ(ds.type_name(), "gmr");
  EXPECT_EQ(ds.num_components(), 1);
}

TEST(GmrDynamicsTest, TwoComponentsByHand) {
  // Equal, isotropic components at x = +-1 with velocities -+1 and no
  // coupling: at x = (0.5, 0), h = (e^-1.125, e^-0.125) / sum.
  Eigen::MatrixXd S = Eigen::MatrixXd::Identity(4, 4);
  Eigen::MatrixXd means(2, 4);
  means << -1, 0, 1, 0,  //
      1, 0, -1, 0;
  const GmrDynamics ds(V({1, 1}), means, {S, S}, V({0, 0}));
  Eigen::VectorXd f(2);
  ds.Evaluate(0.0, V({0.5, 0}), f);
  const double a = std::exp(-0.5 * 1.5 * 1.5), b = std::exp(-0.5 * 0.25);
  EXPECT_NEAR(f[0], (a * 1.0 + b * -1.0) / (a + b), 1e-14);
  EXPECT_NEAR(f[1], 0.0, 1e-15);
  const Eigen::VectorXd h = ds.Responsibilities(V({0.5, 0}));
  EXPECT_NEAR(h[0], a / (a + b), 1e-14);
  EXPECT_NEAR(h.sum(), 1.0, 1e-15);
}

TEST(GmrDynamicsTest, MatchesDirectMixtureEvaluation) {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  for (int d : {2, 3, 7}) {
    for (int K : {1, 3, 6}) {
      const Mixture m = RandomMixture(K, d, &rng);
      Eigen::VectorXd target(d);
      for (int i = 0; i < d; ++i) target[i] = normal(rng);
      const GmrDynamics ds(m.priors, m.means, m.covariances, target);
      Eigen::VectorXd f(d);
      for (int trial = 0; trial < 20; ++trial) {
        Eigen::VectorXd x(d);
        for (int i = 0; i < d; ++i) x[i] = target[i] + 2.0 * normal(rng);
        ds.Evaluate(0.0, x, f);
        const Eigen::VectorXd expected = DirectGmr(m, x - target);
        EXPECT_LE((f - expected).norm(), 1e-9 * (1.0 + expected.norm()))
            << "d = " << d << " K = " << K;
      }
    }
  }
}

TEST(GmrDynamicsTest, FarFromEveryComponentStaysFinite) {
  std::mt19937 rng(11);
  const Mixture m = RandomMixture(3, 2, &rng);
  const GmrDynamics ds(m.priors, m.means, m.covariances, V({0, 0}));
  Eigen::VectorXd f(2);
  for (double scale : {1e2, 1e5, 1e160}) {
    ds.Evaluate(0.0, V({scale, -scale}), f);  // every density underflows
    EXPECT_TRUE(f.allFinite()) << scale;
    const Eigen::VectorXd h = ds.Responsibilities(V({scale, -scale}));
    EXPECT_NEAR(h.sum(), 1.0, 1e-12);
    EXPECT_NEAR(h.maxCoeff(), 1.0, 1e-6) << scale;  // one component decides
  }
}

TEST(GmrDynamicsTest, ZeroPriorDropsAComponentAndTargetShifts) {
  std::mt19937 rng(5);
  Mixture m = RandomMixture(3, 2, &rng);
  Mixture two = m;
  m.priors[1] = 0.0;
  two.priors = V({m.priors[0], m.priors[2]});
  two.means.resize(2, 4);
  two.means << m.means.row(0), m.means.row(2);
  two.covariances = {m.covariances[0], m.covariances[2]};
  GmrDynamics ds(m.priors, m.means, m.covariances, V({0, 0}));
  const GmrDynamics reference(two.priors, two.means, two.covariances,
                              V({0, 0}));
  Eigen::VectorXd f(2), g(2);
  ds.Evaluate(0.0, V({0.3, -0.2}), f);
  reference.Evaluate(0.0, V({0.3, -0.2}), g);
  EXPECT_LE((f - g).norm(), 1e-12);
  ds.SetTarget(V({1, 2}));
  ds.Evaluate(0.0, V({1.3, 1.8}), f);
  EXPECT_LE((f - g).norm(), 1e-12);
}

TEST(GmrDynamicsTest, BadMixturesNameTheField) {
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(4, 4);
  const Eigen::MatrixXd mu = Eigen::MatrixXd::Zero(1, 4);
  const Eigen::VectorXd o = V({0, 0});
  EXPECT_EQ(ErrorOf<DynamicsError>(
                [&] { GmrDynamics(Eigen::VectorXd(0), mu, {I}, o); }),
            "priors: needs at least one component");
  EXPECT_EQ(ErrorOf<DynamicsError>([&] { GmrDynamics(V({-1}), mu, {I}, o); }),
            "priors: each prior must be finite and >= 0");
  EXPECT_EQ(ErrorOf<DynamicsError>([&] { GmrDynamics(V({0}), mu, {I}, o); }),
            "priors: must have a positive sum");
  EXPECT_EQ(ErrorOf<DynamicsError>([&] {
              GmrDynamics(V({1}), Eigen::MatrixXd::Zero(1, 3), {I}, o);
            }),
            "means: must be K x 2d = 1 x 4 (one row of [x; xdot] per "
            "component), got 1 x 3");
  Eigen::MatrixXd nan_mu = mu;
  nan_mu(0, 2) = NAN;
  EXPECT_EQ(
      ErrorOf<DynamicsError>([&] { GmrDynamics(V({1}), nan_mu, {I}, o); }),
      "means: must be finite");
  EXPECT_EQ(ErrorOf<DynamicsError>([&] {
              GmrDynamics(V({1}), mu, {I, I}, o);
            }),
            "covariances: needs one matrix per component (1), got 2");
  EXPECT_EQ(ErrorOf<DynamicsError>([&] {
              GmrDynamics(V({1}), mu, {Eigen::MatrixXd::Identity(3, 3)}, o);
            }),
            "covariances[0]: must be 2d x 2d = 4 x 4, got 3 x 3");
  Eigen::MatrixXd asym = I;
  asym(0, 3) = 0.5;
  EXPECT_EQ(ErrorOf<DynamicsError>([&] {
              GmrDynamics(V({1, 1}), Eigen::MatrixXd::Zero(2, 4), {I, asym}, o);
            }),
            "covariances[1]: must be symmetric, entries (3, 0) = 0 and "
            "(0, 3) = 0.5");
  Eigen::MatrixXd indefinite = I;
  indefinite(3, 3) = -1.0;
  EXPECT_EQ(
      ErrorOf<DynamicsError>([&] { GmrDynamics(V({1}), mu, {indefinite}, o); }),
      "covariances[0]: must be positive definite (Cholesky failed)");
  Eigen::MatrixXd singular = Eigen::MatrixXd::Ones(4, 4);
  EXPECT_EQ(
      ErrorOf<DynamicsError>([&] { GmrDynamics(V({1}), mu, {singular}, o); }),
      "covariances[0]: must be positive definite (Cholesky failed)");
  Eigen::MatrixXd inf_cov = I;
  inf_cov(1, 1) = INFINITY;
  EXPECT_EQ(
      ErrorOf<DynamicsError>([&] { GmrDynamics(V({1}), mu, {inf_cov}, o); }),
      "covariances[0]: must be finite");
}

}  // namespace
}  // namespace dsavoid
