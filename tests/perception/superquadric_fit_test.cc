#include "dsavoid/perception/superquadric_fit.h"

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include <ceres/gradient_checker.h>
#include <ceres/manifold_test_utils.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "perception/superquadric_cost.h"
#include "synthetic_shapes.h"

namespace dsavoid {
namespace {

using testing::ClusterSpec;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;
using testing::TrueShape;

// Radial distance of x_C to the surface of `s` placed at (c, R).
double RadialDistance(const Superquadric& s, const Eigen::Vector3d& c,
                      const Eigen::Matrix3d& R, const Eigen::Vector3d& x_C) {
  const Eigen::Vector3d q = R.transpose() * (x_C - c);
  const double L = q.cwiseAbs().cwiseQuotient(s.axes()).maxCoeff();
  const double phi = L * std::pow(s.Gamma(q / L), 0.5 * s.eps1());
  return q.norm() * (1.0 - 1.0 / phi);
}

struct Accuracy {
  double mean_error = 0;     // mean |radial distance| of true surface / size
  double max_error = 0;      // max of the same
  double center_error = 0;   // |c_fit - c_true| / size
  double volume_ratio = 0;   // envelope volume / true volume
  double true_coverage = 0;  // fraction of the true surface in the envelope
};

Accuracy Measure(const SuperquadricFitResult& r, const TrueShape& shape,
                 const Eigen::Vector3d& c, const Eigen::Matrix3d& R,
                 std::mt19937* rng) {
  Accuracy a;
  const double size = shape.half.maxCoeff();
  const testing::Sample truth = testing::SampleSurface(shape, 2000, rng);
  int inside = 0;
  for (int i = 0; i < truth.points.cols(); ++i) {
    const Eigen::Vector3d x = c + R * truth.points.col(i);
    const double d =
        std::abs(RadialDistance(*r.surface, r.center_C, r.R_CS, x)) / size;
    a.mean_error += d / truth.points.cols();
    a.max_error = std::max(a.max_error, d);
    // Covered up to 1e-6 sizes (the noise-free fits are exact to ~1e-9,
    // so true surface points may sit a rounding error outside).
    inside += RadialDistance(*r.envelope, r.center_C, r.R_CS, x) <= 1e-6 * size;
  }
  a.center_error = (r.center_C - c).norm() / size;
  a.volume_ratio = r.envelope->Volume() / shape.Volume();
  a.true_coverage = double(inside) / truth.points.cols();
  return a;
}

void Report(const char* name, const SuperquadricFitResult& r,
            const Accuracy& a) {
  std::printf(
      "[ fit      ] %-28s e=(%.2f, %.2f) err mean %.4f max %.4f centre %.4f "
      "vol/true %.3f true-cov %.3f cov %.3f it %d %.2f ms\n",
      name, r.surface->eps1(), r.surface->eps2(), a.mean_error, a.max_error,
      a.center_error, a.volume_ratio, a.true_coverage, r.coverage, r.iterations,
      r.time_ms);
}

TEST(SuperquadricCostTest, JacobianMatchesGradientChecker) {
  std::mt19937 rng(101);
  std::uniform_real_distribution<double> axis(0.3, 1.5);
  std::uniform_real_distribution<double> eps(0.1, 1.9);
  std::uniform_real_distribution<double> coord(-1.5, 1.5);
  internal::RotationMatrixManifold manifold;
  const std::vector<const ceres::Manifold*> manifolds = {nullptr, nullptr,
                                                         &manifold};
  ceres::NumericDiffOptions numeric;
  numeric.ridders_relative_initial_step_size = 1e-3;
  for (int trial = 0; trial < 300; ++trial) {
    double shape[5] = {axis(rng), axis(rng), axis(rng), eps(rng), eps(rng)};
    double t[3] = {coord(rng) * 0.2, coord(rng) * 0.2, coord(rng) * 0.2};
    double R[9];
    Eigen::Map<Eigen::Matrix3d> R_map(R);
    R_map = testing::RandomRotation3(&rng);
    // Generic points stay 0.1 away from the local coordinate planes: next
    // to a plane the derivative varies like |q_i|^(2/e - 1), which finite
    // differences cannot follow for e close to 2.
    Eigen::Vector3d q;
    for (int i = 0; i < 3; ++i) {
      do {
        q[i] = coord(rng);
      } while (std::abs(q[i]) < 0.1);
    }
    // Also points exactly on the local coordinate planes and axes, where
    // pow(0, .) would break autodiff (with identity pose, so that q is
    // exactly zero there).
    if (trial % 4 == 1 || trial % 8 == 3) {
      R_map.setIdentity();
      t[0] = t[1] = t[2] = 0.0;
      q[trial % 3] = 0.0;
      if (trial % 8 == 3) q[(trial + 1) % 3] = 0.0;
    }
    const Eigen::Vector3d p = Eigen::Map<Eigen::Vector3d>(t) + R_map * q;
    internal::SuperquadricRadialCost cost(p);
    ceres::GradientChecker checker(&cost, &manifolds, numeric);
    const double* parameters[3] = {shape, t, R};
    ceres::GradientChecker::ProbeResults results;
    // Ceres' own test is purely relative, which flags entries that are 0
    // analytically and 1e-15 numerically: compare with an absolute floor.
    checker.Probe(parameters, 1e-6, &results);
    ASSERT_TRUE(results.return_value);
    ASSERT_TRUE(std::isfinite(results.residuals[0]));
    for (int block = 0; block < 3; ++block) {
      const Eigen::MatrixXd& analytic = results.local_jacobians[block];
      const Eigen::MatrixXd& numeric_j = results.local_numeric_jacobians[block];
      ASSERT_TRUE(analytic.allFinite());
      EXPECT_LE((analytic - numeric_j).cwiseAbs().maxCoeff(),
                1e-6 * (1.0 + numeric_j.cwiseAbs().maxCoeff()))
          << "block " << block << " q = " << q.transpose() << "\n"
          << results.error_log;
    }
  }
}

TEST(SizePriorCostTest, JacobianMatchesGradientChecker) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> axis(0.05, 3.0);
  std::uniform_real_distribution<double> eps(0.1, 1.9);
  std::uniform_real_distribution<double> weight(0.01, 5.0);
  ceres::NumericDiffOptions numeric;
  numeric.ridders_relative_initial_step_size = 1e-3;
  for (int trial = 0; trial < 100; ++trial) {
    const double w = weight(rng);
    internal::SizePriorCost cost(w);
    double shape[5] = {axis(rng), axis(rng), axis(rng), eps(rng), eps(rng)};
    const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
    ceres::GradientChecker checker(&cost, no_manifolds, numeric);
    const double* parameters[1] = {shape};
    ceres::GradientChecker::ProbeResults results;
    EXPECT_TRUE(checker.Probe(parameters, 1e-7, &results))
        << "trial " << trial << "\n"
        << results.error_log;
    EXPECT_NEAR(results.residuals[0],
                w * std::cbrt(shape[0] * shape[1] * shape[2]),
                1e-12 * results.residuals[0]);
    // The exponents do not enter the prior.
    EXPECT_EQ(results.jacobians[0](0, 3), 0.0);
    EXPECT_EQ(results.jacobians[0](0, 4), 0.0);
  }
}

TEST(SizePriorCostTest, FailsOnANonPositiveAxis) {
  internal::SizePriorCost cost(1.0);
  double shape[5] = {1.0, 0.0, 1.0, 1.0, 1.0};
  const double* parameters[1] = {shape};
  double residual = 0.0;
  EXPECT_FALSE(cost.Evaluate(parameters, &residual, nullptr));
  shape[1] = -0.5;
  EXPECT_FALSE(cost.Evaluate(parameters, &residual, nullptr));
}

TEST(SuperquadricCostTest, ResidualIsTheRadialDistance) {
  double shape[5] = {1.0, 2.0, 0.5, 1.0, 1.0};
  double t[3] = {0.0, 0.0, 0.0};
  double R[9];
  Eigen::Map<Eigen::Matrix3d> R_map(R);
  R_map.setIdentity();
  const double* parameters[3] = {shape, t, R};
  double residual;
  internal::SuperquadricRadialCost(Eigen::Vector3d(3.0, 0.0, 0.0))
      .Evaluate(parameters, &residual, nullptr);
  EXPECT_NEAR(residual, 2.0, 1e-14);
  internal::SuperquadricRadialCost(Eigen::Vector3d(0.0, -1.0, 0.0))
      .Evaluate(parameters, &residual, nullptr);
  EXPECT_NEAR(residual, -1.0, 1e-14);
  // At the centre: finite, minus the mean axis.
  internal::SuperquadricRadialCost(Eigen::Vector3d::Zero())
      .Evaluate(parameters, &residual, nullptr);
  EXPECT_NEAR(residual, -1.0, 1e-14);
}

// The terms kept from the last evaluation give exactly what a fresh
// functor gives, at the same parameters and after they change (also to
// invalid ones and back).
// Parameter blocks (shape, t, R) of the radial cost tests.
struct CostParameters {
  CostParameters() {
    Eigen::Map<Eigen::Matrix3d> R_map(R);
    R_map = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())
                .toRotationMatrix();
  }
  double shape[5] = {0.8, 1.3, 0.6, 0.4, 1.2};
  double t[3] = {0.1, -0.2, 0.05};
  double R[9];
  const double* blocks[3] = {shape, t, R};
};

TEST(SuperquadricCostTest, KeptTermsGiveTheSameResidualAndJacobian) {
  CostParameters p;
  double* shape = p.shape;
  double* t = p.t;
  double* R = p.R;
  const double* const* parameters = p.blocks;
  const Eigen::Vector3d point(0.9, 0.4, -0.3);
  const internal::SuperquadricRadialCost kept(point);
  const auto expect_as_fresh = [&](bool valid) {
    double r_fresh = 0, r_kept = 0, r_only = 0;
    double jf[3][9] = {}, jk[3][9] = {};
    double* jacobians_fresh[3] = {jf[0], jf[1], jf[2]};
    double* jacobians_kept[3] = {jk[0], jk[1], jk[2]};
    const internal::SuperquadricRadialCost fresh(point);
    EXPECT_EQ(fresh.Evaluate(parameters, &r_fresh, jacobians_fresh), valid);
    // The residual alone first (the candidate step), then with the
    // Jacobian at the same parameters (the step taken).
    EXPECT_EQ(kept.Evaluate(parameters, &r_only, nullptr), valid);
    EXPECT_EQ(kept.Evaluate(parameters, &r_kept, jacobians_kept), valid);
    if (!valid) return;
    EXPECT_EQ(r_only, r_fresh);
    EXPECT_EQ(r_kept, r_fresh);
    for (int b = 0; b < 3; ++b) {
      for (int i = 0; i < 9; ++i) EXPECT_EQ(jk[b][i], jf[b][i]) << b << i;
    }
  };
  expect_as_fresh(true);
  shape[3] = 0.9;
  t[2] = -0.1;
  expect_as_fresh(true);
  R[4] += 1e-3;
  expect_as_fresh(true);
  shape[0] = -1.0;
  expect_as_fresh(false);
  shape[0] = 0.8;
  expect_as_fresh(true);
}

// One block of all points gives Levenberg-Marquardt what one block per
// point with a ceres::CauchyLoss gives: residual and Jacobian row of each
// point times sqrt(rho'(r^2)) (Ceres' correction for rho'' <= 0), and a
// last residual with a zero row that brings the cost to sum rho(r^2) / 2;
// to the rounding of the vectorised log and exp (kTol, relative).
TEST(SuperquadricCostTest, OneBlockMatchesPerPointBlocksWithCauchyLoss) {
  constexpr int kPoints = 40;
  constexpr double kTol = 1e-12;
  constexpr double kLossScale = 0.05;
  std::mt19937 rng(11);
  std::normal_distribution<double> normal(0.0, 0.6);
  Eigen::Matrix3Xd points(3, kPoints + 3);  // the last 3 are not used
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    points.col(i) = Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
  }
  CostParameters p;
  double* shape = p.shape;
  double* t = p.t;
  const double* const* parameters = p.blocks;
  const internal::SuperquadricRadialCosts block(points, kPoints, kLossScale);
  ASSERT_EQ(block.num_residuals(), kPoints + 1);
  ASSERT_THAT(block.parameter_block_sizes(), ::testing::ElementsAre(5, 3, 9));
  const ceres::CauchyLoss loss(kLossScale);
  const auto expect_per_point = [&](bool valid) {
    std::vector<double> r(kPoints + 1), r_only(kPoints + 1);
    std::vector<double> j0(5 * (kPoints + 1)), j1(3 * (kPoints + 1)),
        j2(9 * (kPoints + 1));
    double* jacobians[3] = {j0.data(), j1.data(), j2.data()};
    // The residuals alone first (a candidate step), then with the
    // Jacobian at the same parameters (the kept terms).
    EXPECT_EQ(block.Evaluate(parameters, r_only.data(), nullptr), valid);
    EXPECT_EQ(block.Evaluate(parameters, r.data(), jacobians), valid);
    if (!valid) return;
    double cost = 0.0;
    double sum_squares = 0.0;
    for (int i = 0; i < kPoints; ++i) {
      const internal::SuperquadricRadialCost one(points.col(i));
      double ri = 0.0;
      double ji[3][9] = {};
      double* jacobians_i[3] = {ji[0], ji[1], ji[2]};
      ASSERT_TRUE(one.Evaluate(parameters, &ri, jacobians_i));
      double rho[3];
      loss.Evaluate(ri * ri, rho);
      const double scale = std::sqrt(rho[1]);
      cost += 0.5 * rho[0];
      EXPECT_NEAR(r[i], scale * ri, kTol * (1.0 + std::abs(ri))) << i;
      EXPECT_EQ(r_only[i], r[i]) << i;
      sum_squares += r[i] * r[i];
      const auto expect_row = [&](const std::vector<double>& j, int size,
                                  const double* one) {
        for (int k = 0; k < size; ++k) {
          EXPECT_NEAR(j[size * i + k], scale * one[k],
                      kTol * (1.0 + std::abs(one[k])))
              << i << " " << k;
        }
      };
      expect_row(j0, 5, ji[0]);
      expect_row(j1, 3, ji[1]);
      expect_row(j2, 9, ji[2]);
    }
    EXPECT_GE(r[kPoints], 0.0);
    EXPECT_EQ(r_only[kPoints], r[kPoints]);
    EXPECT_NEAR(0.5 * (sum_squares + r[kPoints] * r[kPoints]), cost,
                kTol * cost);
    for (int k = 0; k < 5; ++k) EXPECT_EQ(j0[5 * kPoints + k], 0.0);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(j1[3 * kPoints + k], 0.0);
    for (int k = 0; k < 9; ++k) EXPECT_EQ(j2[9 * kPoints + k], 0.0);
  };
  expect_per_point(true);
  shape[3] = 0.9;
  t[2] = -0.1;
  expect_per_point(true);
  shape[0] = -1.0;  // every point's term fails: so does the block
  expect_per_point(false);
  shape[0] = 0.8;
  expect_per_point(true);
}

TEST(ShapeManifoldTest, InvariantsHoldAndBoundsAreKept) {
  using namespace ceres;  // NOLINT(build/namespaces)
  std::mt19937 rng(105);
  std::uniform_real_distribution<double> axis(0.1, 2.0);
  std::uniform_real_distribution<double> eps(0.15, 1.85);
  internal::ShapeManifold manifold(1e-3, 3.0, 0.1, 1.9);
  for (int trial = 0; trial < 20; ++trial) {
    Vector x(5), y(5), delta(5);
    x << axis(rng), axis(rng), axis(rng), eps(rng), eps(rng);
    y << axis(rng), axis(rng), axis(rng), eps(rng), eps(rng);
    for (int i = 0; i < 5; ++i) delta[i] = 0.3 * (i - 2);
    EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD(manifold, x, delta, y, 1e-9);
    // Any step keeps a > 0 and e inside the bounds.
    Vector far(5), out(5);
    far << -50, 50, -700, -1e6, 1e6;
    manifold.Plus(x.data(), far.data(), out.data());
    EXPECT_GE(out.head(3).minCoeff(), 1e-3);
    EXPECT_LE(out.head(3).maxCoeff(), 3.0);
    EXPECT_GE(out[3], 0.1);
    EXPECT_LE(out[4], 1.9);
  }
}

TEST(RotationMatrixManifoldTest, InvariantsHold) {
  // The macro names ceres' matchers unqualified.
  using namespace ceres;  // NOLINT(build/namespaces)
  std::mt19937 rng(103);
  internal::RotationMatrixManifold manifold;
  for (int trial = 0; trial < 20; ++trial) {
    Vector x(9), y(9), delta(3);
    Eigen::Map<Eigen::Matrix3d>(x.data()) = testing::RandomRotation3(&rng);
    Eigen::Map<Eigen::Matrix3d>(y.data()) = testing::RandomRotation3(&rng);
    delta = 0.5 * testing::RandomUnit(&rng);
    EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD(manifold, x, delta, y, 1e-9);
  }
}

TEST(SuperquadricFitTest, RecoversNoiseFreeSuperquadrics) {
  std::mt19937 rng(107);
  const std::vector<std::pair<double, double>> exponents = {
      {1.0, 1.0}, {0.3, 0.3}, {0.2, 1.0}, {1.0, 0.3}, {0.6, 1.5}, {1.5, 0.6}};
  for (const auto& [e1, e2] : exponents) {
    ClusterSpec spec;
    spec.shape.kind = TrueShape::kSuperquadric;
    spec.shape.half = Eigen::Vector3d(0.05, 0.08, 0.12);
    spec.shape.eps1 = e1;
    spec.shape.eps2 = e2;
    const Eigen::Vector3d c(0.1, -0.2, 1.0);
    const Eigen::Matrix3d R = testing::RandomRotation3(&rng);
    const testing::Cluster cluster = MakeCluster(spec, c, R, &rng);
    const SuperquadricFitResult r = FitSuperquadric(cluster.points_C);
    ASSERT_TRUE(r.IsUsable()) << r.message;
    const Accuracy a = Measure(r, spec.shape, c, R, &rng);
    Report(("superquadric e=" + std::to_string(e1).substr(0, 4) + "," +
            std::to_string(e2).substr(0, 4))
               .c_str(),
           r, a);
    EXPECT_LT(a.mean_error, 0.005) << e1 << ", " << e2;
    EXPECT_LT(a.max_error, 0.03) << e1 << ", " << e2;
    EXPECT_LT(a.center_error, 0.01);
    EXPECT_EQ(r.coverage, 1.0);
    EXPECT_EQ(a.true_coverage, 1.0);
    EXPECT_NEAR(a.volume_ratio, 1.0, 0.05);
  }
}

struct NoisyCase {
  const char* name;
  TrueShape shape;
  double mean_error;  // tolerance on the mean surface error / size
  double eps1_max;    // expected exponent ranges
  double eps2_lo, eps2_hi;
};

std::vector<NoisyCase> NoisyCases() {
  TrueShape box;
  box.kind = TrueShape::kBox;
  box.half = Eigen::Vector3d(0.04, 0.07, 0.10);
  TrueShape can;
  can.kind = TrueShape::kCylinder;
  can.half = Eigen::Vector3d(0.033, 0.033, 0.06);
  TrueShape puck = can;
  puck.half = Eigen::Vector3d(0.06, 0.06, 0.02);
  TrueShape ellipsoid;
  ellipsoid.kind = TrueShape::kSuperquadric;
  ellipsoid.half = Eigen::Vector3d(0.05, 0.07, 0.09);
  return {{"box", box, 0.02, 0.3, 0.1, 0.3},
          {"cylinder (tall)", can, 0.02, 0.3, 0.7, 1.3},
          {"cylinder (flat)", puck, 0.02, 0.3, 0.7, 1.3},
          {"ellipsoid", ellipsoid, 0.02, 1.2, 0.8, 1.2}};
}

TEST(SuperquadricFitTest, RobustToNoiseAndTwentyPercentOutliers) {
  std::mt19937 rng(109);
  for (const NoisyCase& nc : NoisyCases()) {
    ClusterSpec spec;
    spec.shape = nc.shape;
    spec.noise_sigma = 0.001;  // 1 mm
    for (double outliers : {0.0, 0.2}) {
      spec.outlier_fraction = outliers;
      const Eigen::Vector3d c(-0.1, 0.05, 0.8);
      const Eigen::Matrix3d R = testing::RandomRotation3(&rng);
      const testing::Cluster cluster = MakeCluster(spec, c, R, &rng);
      const SuperquadricFitResult r = FitSuperquadric(cluster.points_C);
      ASSERT_TRUE(r.IsUsable()) << nc.name << ": " << r.message;
      const Accuracy a = Measure(r, spec.shape, c, R, &rng);
      Report((std::string(nc.name) + (outliers > 0 ? " +20% out" : "")).c_str(),
             r, a);
      EXPECT_LT(a.mean_error, nc.mean_error) << nc.name << " " << outliers;
      EXPECT_LT(a.center_error, 0.03) << nc.name << " " << outliers;
      EXPECT_LE(r.surface->eps1(), nc.eps1_max) << nc.name;
      EXPECT_GE(r.surface->eps2(), nc.eps2_lo) << nc.name;
      EXPECT_LE(r.surface->eps2(), nc.eps2_hi) << nc.name;
      EXPECT_EQ(r.coverage, 1.0);
      EXPECT_EQ(a.true_coverage, 1.0);
      // Without outliers the envelope is tight up to the noise; with them
      // it must also contain the outliers.
      // (The outliers fill a box 1.3 times the object's: an ellipsoid
      // through its corners is 2.25 times larger, 11 times in volume.)
      EXPECT_LT(a.volume_ratio, outliers > 0 ? 12.0 : 1.5) << nc.name;
      EXPECT_GE(a.volume_ratio, 0.99) << nc.name;
    }
  }
}

// The fit with one residual block and the normal equations ends where the
// earlier one (a block per point with the Cauchy loss, QR) ends, up to the
// rounding that the different summation and factorisation leave: the same
// problem, the same Levenberg-Marquardt steps in exact arithmetic.
TEST(SuperquadricFitTest, OneBlockFitEndsWhereThePerPointFitEnds) {
  std::mt19937 rng(113);
  SuperquadricFitOptions before;
  before.single_residual_block = false;
  before.normal_equations = false;
  for (const NoisyCase& nc : NoisyCases()) {
    ClusterSpec spec;
    spec.shape = nc.shape;
    spec.noise_sigma = 0.001;
    spec.outlier_fraction = 0.1;
    const Eigen::Matrix3d R = testing::RandomRotation3(&rng);
    const testing::Cluster cluster =
        MakeCluster(spec, Eigen::Vector3d(0.1, 0.0, 0.9), R, &rng);
    const SuperquadricFitResult now = FitSuperquadric(cluster.points_C);
    const SuperquadricFitResult was = FitSuperquadric(cluster.points_C, before);
    ASSERT_TRUE(now.IsUsable()) << nc.name << ": " << now.message;
    ASSERT_TRUE(was.IsUsable()) << nc.name << ": " << was.message;
    const double size = was.surface->axes().maxCoeff();
    EXPECT_NEAR(now.final_cost, was.final_cost, 1e-6 * was.final_cost)
        << nc.name;
    EXPECT_LT((now.surface->axes() - was.surface->axes()).norm(), 1e-4 * size)
        << nc.name;
    EXPECT_LT((now.center_C - was.center_C).norm(), 1e-4 * size) << nc.name;
    EXPECT_NEAR(now.envelope->Volume(), was.envelope->Volume(),
                1e-3 * was.envelope->Volume())
        << nc.name;
    EXPECT_EQ(now.coverage, 1.0) << nc.name;
  }
}

TEST(SuperquadricFitTest, NoiseMarginIsRadialClearance) {
  std::mt19937 rng(113);
  ClusterSpec spec;
  spec.shape.kind = TrueShape::kBox;
  spec.shape.half = Eigen::Vector3d(0.04, 0.05, 0.06);
  spec.noise_sigma = 0.0005;
  const testing::Cluster cluster = MakeCluster(
      spec, Eigen::Vector3d(0, 0, 1), Eigen::Matrix3d::Identity(), &rng);
  SuperquadricFitOptions options;
  options.noise_margin = 0.003;
  const SuperquadricFitResult r = FitSuperquadric(cluster.points_C, options);
  ASSERT_TRUE(r.IsUsable());
  EXPECT_EQ(r.coverage, 1.0);
  // Along each point's ray from the centre the envelope surface is at least
  // the margin beyond the point, and the tightest point is exactly there.
  double tightest = 1e9;
  for (int i = 0; i < cluster.points_C.cols(); ++i) {
    const Eigen::Vector3d q =
        r.R_CS.transpose() * (cluster.points_C.col(i) - r.center_C);
    const Eigen::VectorXd surface = r.envelope->SurfacePoint(q);
    tightest = std::min(tightest, surface.norm() - q.norm());
  }
  EXPECT_NEAR(tightest, 0.003, 1e-9);
}

TEST(SuperquadricFitTest, AxisProbesFindTheRightZAxis) {
  // Without probes the z axis is chosen from the extents alone, which
  // cannot tell which axis carries e1 here: the fit lands in a wrong basin.
  std::mt19937 rng(139);
  ClusterSpec spec;
  spec.shape.kind = TrueShape::kSuperquadric;
  spec.shape.half = Eigen::Vector3d(0.05, 0.08, 0.12);
  spec.shape.eps1 = 0.2;
  spec.shape.eps2 = 1.0;
  const Eigen::Vector3d c(0.0, 0.0, 1.0);
  const Eigen::Matrix3d R = testing::RandomRotation3(&rng);
  const testing::Cluster cluster = MakeCluster(spec, c, R, &rng);
  SuperquadricFitOptions options;
  options.axis_probe_iterations = 0;
  const SuperquadricFitResult heuristic =
      FitSuperquadric(cluster.points_C, options);
  const SuperquadricFitResult probed = FitSuperquadric(cluster.points_C);
  ASSERT_TRUE(heuristic.IsUsable());
  ASSERT_TRUE(probed.IsUsable());
  EXPECT_GT(Measure(heuristic, spec.shape, c, R, &rng).mean_error, 0.01);
  EXPECT_LT(Measure(probed, spec.shape, c, R, &rng).mean_error, 1e-4);
  EXPECT_NEAR(probed.surface->eps1(), 0.2, 1e-3);
  EXPECT_NEAR(probed.surface->eps2(), 1.0, 1e-3);
}

TEST(SuperquadricFitTest, TryAllAxesIsNoWorse) {
  std::mt19937 rng(127);
  ClusterSpec spec;
  spec.shape.kind = TrueShape::kCylinder;
  spec.shape.half = Eigen::Vector3d(0.04, 0.04, 0.05);  // nearly isotropic
  spec.noise_sigma = 0.0005;
  const testing::Cluster cluster = MakeCluster(
      spec, Eigen::Vector3d(0, 0, 1), testing::RandomRotation3(&rng), &rng);
  SuperquadricFitOptions options;
  const SuperquadricFitResult one = FitSuperquadric(cluster.points_C, options);
  options.try_all_axes = true;
  const SuperquadricFitResult all = FitSuperquadric(cluster.points_C, options);
  ASSERT_TRUE(one.IsUsable());
  ASSERT_TRUE(all.IsUsable());
  EXPECT_LE(all.final_cost, one.final_cost * (1 + 1e-3));
  EXPECT_GT(all.iterations, one.iterations);
}

TEST(SuperquadricFitTest, PrincipalAxesOfABox) {
  Eigen::Matrix3Xd points(3, 8);
  for (int v = 0; v < 8; ++v) {
    points.col(v) = Eigen::Vector3d((v & 1) ? 3.0 : -3.0, (v & 2) ? 1.0 : -1.0,
                                    (v & 4) ? 2.0 : -2.0) +
                    Eigen::Vector3d(1, 2, 3);
  }
  const PrincipalAxes pa = ComputePrincipalAxes(points);
  EXPECT_NEAR(pa.sigma[0], 3.0, 1e-12);
  EXPECT_NEAR(pa.sigma[1], 2.0, 1e-12);
  EXPECT_NEAR(pa.sigma[2], 1.0, 1e-12);
  EXPECT_NEAR(std::abs(pa.axes_C(0, 0)), 1.0, 1e-12);
  EXPECT_NEAR(pa.axes_C.determinant(), 1.0, 1e-12);
  EXPECT_LE((pa.box_center_C - Eigen::Vector3d(1, 2, 3)).norm(), 1e-12);
  EXPECT_NEAR(pa.box_half_extents[0], 3.0, 1e-12);
}

TEST(SuperquadricFitTest, TooFewOrCoincidentPointsFailWithAReason) {
  const SuperquadricFitResult few =
      FitSuperquadric(Eigen::Matrix3Xd::Ones(3, 5));
  EXPECT_EQ(few.status, SuperquadricFitStatus::kFailed);
  EXPECT_FALSE(few.IsUsable());
  EXPECT_EQ(few.message, "too few points: 5 < 20");
  const SuperquadricFitResult same =
      FitSuperquadric(Eigen::Matrix3Xd::Ones(3, 50));
  EXPECT_EQ(same.status, SuperquadricFitStatus::kFailed);
  EXPECT_EQ(same.message, "all points coincide");
  EXPECT_STREQ(ToString(same.status), "failed");
  EXPECT_STREQ(ToString(SuperquadricFitStatus::kConverged), "converged");
  EXPECT_STREQ(ToString(SuperquadricFitStatus::kNoConvergence),
               "no_convergence");
}

TEST(SuperquadricFitTest, IterationLimitIsReported) {
  std::mt19937 rng(131);
  ClusterSpec spec;
  spec.shape.kind = TrueShape::kBox;
  spec.shape.half = Eigen::Vector3d(0.04, 0.07, 0.10);
  const testing::Cluster cluster = MakeCluster(
      spec, Eigen::Vector3d(0, 0, 1), testing::RandomRotation3(&rng), &rng);
  SuperquadricFitOptions options;
  options.max_iterations = 1;
  const SuperquadricFitResult r = FitSuperquadric(cluster.points_C, options);
  EXPECT_EQ(r.status, SuperquadricFitStatus::kNoConvergence);
  EXPECT_FALSE(r.IsUsable());
  ASSERT_TRUE(r.envelope.has_value());  // still a valid, enclosing shape
  EXPECT_EQ(r.coverage, 1.0);
}

// TightenSuperquadric: the enclosed volume only goes down, every point
// stays inside with the margin, the exponents stay in bounds.
TEST(SuperquadricFitTest, TighteningShrinksTheEnvelopeAndKeepsEveryPoint) {
  std::mt19937 rng(131);
  ClusterSpec spec;
  spec.shape.kind = TrueShape::kBox;
  spec.shape.half = Eigen::Vector3d(0.04, 0.07, 0.10);
  spec.noise_sigma = 0.001;
  const testing::Cluster cluster = MakeCluster(
      spec, Eigen::Vector3d(0.1, 0, 1), testing::RandomRotation3(&rng), &rng);
  SuperquadricFitOptions options;
  options.noise_margin = 0.002;
  SuperquadricFitResult fit = FitSuperquadric(cluster.points_C, options);
  ASSERT_TRUE(fit.IsUsable());
  const double before = fit.envelope->Volume();
  // Every point as the support (the hull vertices would do).
  const bool tightened = TightenSuperquadric(cluster.points_C, cluster.points_C,
                                             0.002, options, &fit);
  EXPECT_TRUE(tightened);
  EXPECT_GT(fit.tighten_evaluations, 0);
  EXPECT_LT(fit.envelope->Volume(), before);
  EXPECT_EQ(fit.coverage, 1.0);
  for (int i = 0; i < cluster.points_C.cols(); ++i) {
    const Eigen::Vector3d q =
        fit.R_CS.transpose() * (cluster.points_C.col(i) - fit.center_C);
    EXPECT_LE(fit.envelope->Gamma(q), 1.0);
    EXPECT_GE(fit.envelope->SurfacePoint(q).norm() - q.norm(), 0.002 - 1e-9);
  }
  EXPECT_GE(fit.envelope->eps1(), options.eps_min);
  EXPECT_LE(fit.envelope->eps2(), options.eps_max);
  std::printf("[ tighten  ] box: volume %.3g -> %.3g m^3, %d evaluations\n",
              before, fit.envelope->Volume(), fit.tighten_evaluations);

  SuperquadricFitResult empty;
  EXPECT_THAT(
      [&] {
        TightenSuperquadric(cluster.points_C, cluster.points_C, 0.0, options,
                            &empty);
      },
      ThrowsMessage<std::invalid_argument>(
          HasSubstr("the fit has no surface")));
  EXPECT_THAT(
      [&] {
        TightenSuperquadric(cluster.points_C, cluster.points_C, -1.0, options,
                            &fit);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("noise_margin")));
  SuperquadricFitOptions bad_options;
  bad_options.tighten_evaluations = 1;
  EXPECT_THAT(
      [&] {
        TightenSuperquadric(cluster.points_C, cluster.points_C, 0.0,
                            bad_options, &fit);
      },
      ThrowsMessage<std::invalid_argument>(
          "TightenSuperquadric: options: tighten_evaluations must be >= 20, "
          "got 1"));
  Eigen::Matrix3Xd bad = cluster.points_C;
  bad(0, 3) = NAN;
  EXPECT_THAT(
      [&] { TightenSuperquadric(bad, cluster.points_C, 0.0, options, &fit); },
      ThrowsMessage<std::invalid_argument>(
          HasSubstr("TightenSuperquadric: point 3 is not finite")));
}

TEST(SuperquadricFitTest, RejectsBadOptionsAndPoints) {
  const Eigen::Matrix3Xd points = Eigen::Matrix3Xd::Random(3, 50);
  const auto expect_option_error = [&](SuperquadricFitOptions o,
                                       const std::string& message) {
    std::string why;
    EXPECT_FALSE(o.IsValid(&why));
    EXPECT_EQ(why, message);
    EXPECT_FALSE(o.IsValid(nullptr));
    EXPECT_THAT([&] { FitSuperquadric(points, o); },
                ThrowsMessage<std::invalid_argument>(
                    "FitSuperquadric: options: " + message));
  };
  SuperquadricFitOptions o;
  EXPECT_TRUE(o.IsValid(nullptr));
  o.max_iterations = 0;
  expect_option_error(o, "max_iterations must be >= 1, got 0");
  o = {};
  o.function_tolerance = 0;
  expect_option_error(o, "function_tolerance must be in (0, 1), got 0");
  o = {};
  o.parameter_tolerance = 1;
  expect_option_error(o, "parameter_tolerance must be in (0, 1), got 1");
  o = {};
  o.axis_probe_iterations = -1;
  expect_option_error(o, "axis_probe_iterations must be >= 0, got -1");
  o = {};
  o.axis_probe_points = 3;
  expect_option_error(o, "axis_probe_points must be >= 20, got 3");
  o = {};
  o.max_fit_points = 19;
  expect_option_error(o, "max_fit_points must be >= 20, got 19");
  o = {};
  o.loss_scale = -1;
  expect_option_error(o, "loss_scale must be finite and > 0, got -1");
  o = {};
  o.eps_min = 0.05;
  expect_option_error(o,
                      "eps_min, eps_max must satisfy 0.1 <= eps_min < eps_max "
                      "<= 1.9, got 0.05, 1.9");
  o = {};
  o.eps_min = 1.0;
  o.eps_max = 1.0;
  expect_option_error(o,
                      "eps_min, eps_max must satisfy 0.1 <= eps_min < eps_max "
                      "<= 1.9, got 1, 1");
  o = {};
  o.max_axis_ratio = 1.0;
  expect_option_error(o, "max_axis_ratio must be finite and > 1, got 1");
  o = {};
  o.noise_margin = NAN;
  expect_option_error(o, "noise_margin must be finite and >= 0, got nan");
  o = {};
  o.size_weight = -0.5;
  expect_option_error(o, "size_weight must be finite and >= 0, got -0.5");
  o = {};
  o.tighten_evaluations = 19;
  expect_option_error(o, "tighten_evaluations must be >= 20, got 19");

  Eigen::Matrix3Xd bad = points;
  bad(1, 17) = NAN;
  EXPECT_THAT([&] { FitSuperquadric(bad); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("FitSuperquadric: point 17 is not finite (")));
  EXPECT_THAT([&] { ComputePrincipalAxes(bad); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("ComputePrincipalAxes: point 17 is not finite")));
  EXPECT_THAT([&] { ComputePrincipalAxes(Eigen::Matrix3Xd(3, 0)); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("n >= 1")));
}

// The @throws of the enclosing step (EncloseSuperquadric) and of the
// tightening that follows it, with their messages.
TEST(SuperquadricFitTest, EnclosingRejectsWhatItsContractRejects) {
  const Eigen::Matrix3Xd points = 0.1 * Eigen::Matrix3Xd::Random(3, 30);
  SuperquadricFitResult fit;
  fit.surface.emplace(Eigen::Vector3d(0.1, 0.2, 0.3), 1.0, 1.0);
  EXPECT_TRUE(EncloseSuperquadric(points, 0.0, &fit));
  EXPECT_FALSE(EncloseSuperquadric(Eigen::Matrix3Xd(3, 0), 0.0, &fit));

  const std::string no_surface =
      "fit != nullptr && fit->surface.has_value() failed";
  EXPECT_THAT([&] { EncloseSuperquadric(points, 0.0, nullptr); },
              ThrowsMessage<std::invalid_argument>(HasSubstr(no_surface)));
  SuperquadricFitResult empty;
  EXPECT_THAT([&] { EncloseSuperquadric(points, 0.0, &empty); },
              ThrowsMessage<std::invalid_argument>(HasSubstr(no_surface)));
  EXPECT_THAT([&] { TightenSuperquadric(points, points, 0.0, {}, nullptr); },
              ThrowsMessage<std::invalid_argument>(HasSubstr(no_surface)));
  EXPECT_THAT([&] { TightenSuperquadric(points, points, 0.0, {}, &empty); },
              ThrowsMessage<std::invalid_argument>(HasSubstr(no_surface)));

  fit.surface.emplace(Eigen::Vector3d(0.1, 0.2, 0.3), 1.0, 1.0);
  EXPECT_THAT([&] { EncloseSuperquadric(points, -0.01, &fit); },
              ThrowsMessage<std::invalid_argument>(
                  "std::isfinite(noise_margin) && noise_margin >= 0 failed "
                  "(noise_margin = -0.01)"));
  EXPECT_THAT(
      [&] { EncloseSuperquadric(points, NAN, &fit); },
      ThrowsMessage<std::invalid_argument>(HasSubstr("(noise_margin = nan)")));
  Eigen::Matrix3Xd bad = points;
  bad(2, 11) = INFINITY;
  EXPECT_THAT([&] { EncloseSuperquadric(bad, 0.0, &fit); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("EncloseSuperquadric: point 11 is not finite (")));
  EXPECT_THAT([&] { TightenSuperquadric(points, bad, 0.0, {}, &fit); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("TightenSuperquadric: point 11 is not finite (")));
}

}  // namespace
}  // namespace dsavoid
