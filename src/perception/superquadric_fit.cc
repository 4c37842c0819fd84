#include "dsavoid/perception/superquadric_fit.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <random>
#include <sstream>
#include <vector>

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "dsavoid/core/check.h"
#include "dsavoid/core/constants.h"
#include "dsavoid/core/finite_points.h"
#include "dsavoid/core/timer.h"
#include "perception/superquadric_cost.h"

namespace dsavoid {
namespace internal {
namespace {

Eigen::Matrix3d Skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d S;
  S << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return S;
}

Eigen::Matrix3d Exp(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (angle < 1e-12) return Eigen::Matrix3d::Identity() + Skew(w);
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

Eigen::Vector3d Log(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

// The parameter blocks (shape, t, R) of the radial cost, unpacked.
struct RadialParameters {
  explicit RadialParameters(double const* const* parameters)
      : t(parameters[1]),
        R(parameters[2]),
        a{parameters[0][0], parameters[0][1], parameters[0][2]},
        e1(parameters[0][3]),
        e2(parameters[0][4]) {}
  bool Valid() const {
    return a[0] > 0 && a[1] > 0 && a[2] > 0 && e1 > 0 && e2 > 0;
  }
  Eigen::Map<const Eigen::Vector3d> t;
  Eigen::Map<const Eigen::Matrix3d> R;
  double a[3];
  double e1, e2;
};

// x log x -> 0 as x -> 0: the products T ln u and G ln A vanish with T, G.
double TimesLog(double t, double log_u) { return t > 0.0 ? t * log_u : 0.0; }

}  // namespace

void SuperquadricRadialTerm::Update(double const* const* parameters,
                                    bool kept) const {
  if (kept && have_terms_) return;
  double key[kNumParameters];
  std::copy(parameters[0], parameters[0] + kShapeBlockSize, key);
  std::copy(parameters[1], parameters[1] + kTranslationSize,
            key + kShapeBlockSize);
  std::copy(parameters[2], parameters[2] + kRotationSize,
            key + kShapeBlockSize + kTranslationSize);
  if (have_terms_ && terms_.keyed &&
      std::equal(key, key + kNumParameters, terms_.parameters)) {
    return;
  }
  Terms& k = terms_;
  std::copy(key, key + kNumParameters, k.parameters);
  k.keyed = true;
  have_terms_ = true;
  const RadialParameters x(parameters);
  const auto& t = x.t;
  const auto& R = x.R;
  const double* a = x.a;
  const double e1 = x.e1;
  const double e2 = x.e2;
  k.kind = Terms::kInvalid;
  if (!x.Valid()) return;

  k.v = point_ - t;
  k.q = R.transpose() * k.v;
  k.norm_q = k.q.norm();
  const double p1 = 2.0 / e1;  // exponent of z and of the x-y term
  const double p2 = 2.0 / e2;  // in-plane exponent

  double u[3];
  for (int i = 0; i < 3; ++i) {
    u[i] = std::abs(k.q[i]) / a[i];
    k.log_u[i] = u[i] > 0.0 ? std::log(u[i]) : 0.0;
  }
  k.tx = u[0] > 0.0 ? std::exp(p2 * k.log_u[0]) : 0.0;
  k.ty = u[1] > 0.0 ? std::exp(p2 * k.log_u[1]) : 0.0;
  k.sum_xy = k.tx + k.ty;
  k.log_sum = k.sum_xy > 0.0 ? std::log(k.sum_xy) : 0.0;
  k.g = k.sum_xy > 0.0 ? std::exp((e2 / e1) * k.log_sum) : 0.0;
  k.tz = u[2] > 0.0 ? std::exp(p1 * k.log_u[2]) : 0.0;
  k.f = k.g + k.tz;
  if (k.f == 0.0) {
    k.kind = Terms::kCentre;
    return;
  }
  if (!std::isfinite(k.f)) {
    k.kind = Terms::kNotFinite;
    return;
  }
  k.log_f = std::log(k.f);
  k.phi = std::exp(0.5 * e1 * k.log_f);  // F^(e1/2)
  k.kind = Terms::kOk;
}

bool SuperquadricRadialTerm::Evaluate(double const* const* parameters,
                                      double* residuals, double** jacobians,
                                      bool kept) const {
  Update(parameters, kept);
  const Terms& k = terms_;
  if (k.kind == Terms::kInvalid || k.kind == Terms::kNotFinite) return false;
  const double* shape = parameters[0];
  const Eigen::Map<const Eigen::Matrix3d> R(parameters[2]);
  const double a[3] = {shape[0], shape[1], shape[2]};
  const double e1 = shape[3];
  const double e2 = shape[4];
  const Eigen::Vector3d& v = k.v;
  const Eigen::Vector3d& q = k.q;
  const double norm_q = k.norm_q;
  const double p1 = 2.0 / e1;
  const double* log_u = k.log_u;
  const double tx = k.tx;
  const double ty = k.ty;
  const double sum_xy = k.sum_xy;
  const double log_sum = k.log_sum;
  const double g = k.g;
  const double tz = k.tz;
  const double f = k.f;

  if (k.kind == Terms::kCentre) {
    // The point is the centre: no ray. Residual minus the mean axis (the
    // distance to the surface is of that order whatever the direction).
    const double mean_axis = std::cbrt(a[0] * a[1] * a[2]);
    residuals[0] = -mean_axis;
    if (jacobians != nullptr) {
      if (jacobians[0] != nullptr) {
        for (int i = 0; i < 3; ++i) {
          jacobians[0][i] = -mean_axis / (3.0 * a[i]);
        }
        jacobians[0][3] = jacobians[0][4] = 0.0;
      }
      if (jacobians[1] != nullptr)
        std::fill(jacobians[1], jacobians[1] + 3, 0.0);
      if (jacobians[2] != nullptr)
        std::fill(jacobians[2], jacobians[2] + 9, 0.0);
    }
    return true;
  }

  const double log_f = k.log_f;
  const double phi = k.phi;
  residuals[0] = norm_q * (1.0 - 1.0 / phi);
  if (jacobians == nullptr) return true;

  const double c = norm_q / phi;
  const double half_e1_over_f = 0.5 * e1 / f;
  const double gx = sum_xy > 0.0 ? g * tx / sum_xy : 0.0;  // G T_x / A
  const double gy = sum_xy > 0.0 ? g * ty / sum_xy : 0.0;
  if (jacobians[0] != nullptr) {
    double* J = jacobians[0];
    const double f_a0 = -p1 * gx / a[0];
    const double f_a1 = -p1 * gy / a[1];
    const double f_a2 = -p1 * tz / a[2];
    const double f_e1 = -(e2 / (e1 * e1)) * TimesLog(g, log_sum) -
                        (2.0 / (e1 * e1)) * TimesLog(tz, log_u[2]);
    const double f_e2 = sum_xy > 0.0
                            ? g * log_sum / e1 - (2.0 / (e1 * e2)) *
                                                     (TimesLog(tx, log_u[0]) +
                                                      TimesLog(ty, log_u[1])) *
                                                     g / sum_xy
                            : 0.0;
    J[0] = c * half_e1_over_f * f_a0;
    J[1] = c * half_e1_over_f * f_a1;
    J[2] = c * half_e1_over_f * f_a2;
    J[3] = c * (0.5 * log_f + half_e1_over_f * f_e1);
    J[4] = c * half_e1_over_f * f_e2;
  }
  if (jacobians[1] == nullptr && jacobians[2] == nullptr) return true;

  // d residual / dq.
  Eigen::Vector3d grad_f;
  grad_f[0] = q[0] != 0.0 ? p1 * gx / q[0] : 0.0;
  grad_f[1] = q[1] != 0.0 ? p1 * gy / q[1] : 0.0;
  grad_f[2] = q[2] != 0.0 ? p1 * tz / q[2] : 0.0;
  Eigen::Vector3d d_q = c * half_e1_over_f * grad_f;
  if (norm_q > 0.0) d_q += (q / norm_q) * (1.0 - 1.0 / phi);
  if (jacobians[1] != nullptr) {
    Eigen::Map<Eigen::Vector3d> d_t(jacobians[1]);
    d_t = -(R * d_q);
  }
  if (jacobians[2] != nullptr) {
    // q_i = sum_j R(j, i) v_j; R(j, i) is entry i * 3 + j (column-major).
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) jacobians[2][i * 3 + j] = d_q[i] * v[j];
    }
  }
  return true;
}

SuperquadricRadialCosts::SuperquadricRadialCosts(const Eigen::Matrix3Xd& points,
                                                 int num_points,
                                                 double loss_scale)
    : loss_(loss_scale) {
  DSAVOID_THROW_UNLESS(num_points >= 1 && num_points <= points.cols(),
                       num_points);
  terms_.reserve(num_points);
  for (int i = 0; i < num_points; ++i) terms_.emplace_back(points.col(i));
  rho0_.resize(num_points);
  scale_.resize(num_points);
  for (Eigen::ArrayXd* a :
       {&u_[0], &u_[1], &u_[2], &log_u_[0], &log_u_[1], &log_u_[2], &t_[0],
        &t_[1], &t_[2], &sum_, &log_sum_, &g_, &f_, &log_f_, &phi_, &work_}) {
    a->resize(num_points);
  }
  set_num_residuals(num_points + 1);
  mutable_parameter_block_sizes()->assign(
      {kShapeBlockSize, kTranslationSize, kRotationSize});
}

void SuperquadricRadialCosts::UpdateAll(double const* const* parameters) const {
  using Term = SuperquadricRadialTerm;
  const int n = static_cast<int>(terms_.size());
  const RadialParameters x(parameters);
  // The parameters are kept once, by Evaluate (kept_parameters_), not in
  // every term.
  for (const Term& term : terms_) {
    term.terms_.keyed = false;
    term.have_terms_ = true;
    term.terms_.kind = Term::Terms::kInvalid;
  }
  if (!x.Valid()) return;
  for (int i = 0; i < n; ++i) {
    Term::Terms& k = terms_[i].terms_;
    k.v = terms_[i].point_ - x.t;
    k.q = x.R.transpose() * k.v;
    k.norm_q = k.q.norm();
    for (int j = 0; j < 3; ++j) u_[j][i] = std::abs(k.q[j]) / x.a[j];
  }
  // What Term::Update computes point by point; each log and exp over all
  // points first (vectorised), then the zeros where an argument vanishes.
  const double p1 = 2.0 / x.e1;
  const double p2 = 2.0 / x.e2;
  for (int j = 0; j < 3; ++j) {
    work_ = u_[j].log();
    log_u_[j] = (u_[j] > 0.0).select(work_, 0.0);
    work_ = ((j < 2 ? p2 : p1) * log_u_[j]).exp();
    t_[j] = (u_[j] > 0.0).select(work_, 0.0);
  }
  sum_ = t_[0] + t_[1];
  work_ = sum_.log();
  log_sum_ = (sum_ > 0.0).select(work_, 0.0);
  work_ = ((x.e2 / x.e1) * log_sum_).exp();
  g_ = (sum_ > 0.0).select(work_, 0.0);
  f_ = g_ + t_[2];
  log_f_ = f_.log();
  phi_ = (0.5 * x.e1 * log_f_).exp();
  for (int i = 0; i < n; ++i) {
    Term::Terms& k = terms_[i].terms_;
    for (int j = 0; j < 3; ++j) k.log_u[j] = log_u_[j][i];
    k.tx = t_[0][i];
    k.ty = t_[1][i];
    k.tz = t_[2][i];
    k.sum_xy = sum_[i];
    k.log_sum = log_sum_[i];
    k.g = g_[i];
    k.f = f_[i];
    if (k.f == 0.0) {
      k.kind = Term::Terms::kCentre;
    } else if (!std::isfinite(k.f)) {
      k.kind = Term::Terms::kNotFinite;
    } else {
      k.log_f = log_f_[i];
      k.phi = phi_[i];
      k.kind = Term::Terms::kOk;
    }
  }
}

bool SuperquadricRadialCosts::Evaluate(double const* const* parameters,
                                       double* residuals,
                                       double** jacobians) const {
  constexpr int kSizes[3] = {kShapeBlockSize, kTranslationSize, kRotationSize};
  const int n = static_cast<int>(terms_.size());
  // Kept from the last complete evaluation at the same parameters (the
  // residual at a candidate step, then residual and Jacobian there): every
  // term's values and the loss of each point.
  double key[kNumParameters];
  for (int b = 0, at = 0; b < 3; at += kSizes[b], ++b) {
    std::copy(parameters[b], parameters[b] + kSizes[b], key + at);
  }
  const bool kept =
      have_kept_ && std::equal(key, key + kNumParameters, kept_parameters_);
  have_kept_ = false;
  if (!kept) UpdateAll(parameters);
  double sum_rho = 0.0;
  double sum_corrected = 0.0;
  for (int i = 0; i < n; ++i) {
    double* row[3] = {nullptr, nullptr, nullptr};
    if (jacobians != nullptr) {
      for (int b = 0; b < 3; ++b) {
        if (jacobians[b] != nullptr) row[b] = jacobians[b] + i * kSizes[b];
      }
    }
    double r;
    if (!terms_[i].Evaluate(parameters, &r,
                            jacobians != nullptr ? row : nullptr, true)) {
      return false;
    }
    // Ceres' Corrector for rho'' <= 0: residual and row times sqrt(rho').
    if (!kept) {
      double rho[3];
      loss_.Evaluate(r * r, rho);
      rho0_[i] = rho[0];
      scale_[i] = std::sqrt(rho[1]);
    }
    const double scale = scale_[i];
    r *= scale;
    residuals[i] = r;
    sum_rho += rho0_[i];
    sum_corrected += r * r;
    for (int b = 0; b < 3; ++b) {
      if (row[b] == nullptr) continue;
      for (int k = 0; k < kSizes[b]; ++k) row[b][k] *= scale;
    }
  }
  residuals[n] = std::sqrt(std::max(sum_rho - sum_corrected, 0.0));
  if (jacobians != nullptr) {
    for (int b = 0; b < 3; ++b) {
      if (jacobians[b] == nullptr) continue;
      std::fill(jacobians[b] + n * kSizes[b],
                jacobians[b] + (n + 1) * kSizes[b], 0.0);
    }
  }
  std::copy(key, key + kNumParameters, kept_parameters_);
  have_kept_ = true;
  return true;
}

bool RotationMatrixManifold::Plus(const double* x, const double* delta,
                                  double* x_plus_delta) const {
  const Eigen::Map<const Eigen::Matrix3d> R(x);
  Eigen::Map<Eigen::Matrix3d> out(x_plus_delta);
  out = R * Exp(Eigen::Map<const Eigen::Vector3d>(delta));
  return true;
}

bool RotationMatrixManifold::PlusJacobian(const double* x,
                                          double* jacobian) const {
  // d(R Exp(delta)) / d delta_k at 0 = R [e_k]x; row = ambient entry.
  const Eigen::Map<const Eigen::Matrix3d> R(x);
  for (int k = 0; k < 3; ++k) {
    const Eigen::Matrix3d D = R * Skew(Eigen::Vector3d::Unit(k));
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) jacobian[(i * 3 + j) * 3 + k] = D(j, i);
    }
  }
  return true;
}

bool RotationMatrixManifold::Minus(const double* y, const double* x,
                                   double* y_minus_x) const {
  const Eigen::Map<const Eigen::Matrix3d> R_x(x);
  const Eigen::Map<const Eigen::Matrix3d> R_y(y);
  Eigen::Map<Eigen::Vector3d> out(y_minus_x);
  out = Log(R_x.transpose() * R_y);
  return true;
}

bool RotationMatrixManifold::MinusJacobian(const double* x,
                                           double* jacobian) const {
  // delta = vee(skew(R_x^T Y)) to first order at Y = R_x; row k, column
  // = ambient entry i * 3 + j of Y(j, i).
  const Eigen::Map<const Eigen::Matrix3d> R(x);
  std::fill(jacobian, jacobian + 27, 0.0);
  // delta_k = 0.5 (M(b, a) - M(a, b)) with (k, a, b) cyclic, M = R^T Y,
  // dM(a, b) / dY(j, i) = R(j, a) [b == i].
  const int cyclic[3][2] = {{1, 2}, {2, 0}, {0, 1}};
  for (int k = 0; k < 3; ++k) {
    const int a = cyclic[k][0];
    const int b = cyclic[k][1];
    for (int j = 0; j < 3; ++j) {
      jacobian[k * 9 + a * 3 + j] += 0.5 * R(j, b);  // M(b, a) term, i = a
      jacobian[k * 9 + b * 3 + j] -= 0.5 * R(j, a);  // M(a, b) term, i = b
    }
  }
  return true;
}

namespace {

// S^-1: the logit of e in (lo, hi).
double Logit(double e, double lo, double hi) {
  return std::log((e - lo) / (hi - e));
}

double Sigmoid(double t, double lo, double hi) {
  return lo + (hi - lo) / (1.0 + std::exp(-t));
}

}  // namespace

bool ShapeManifold::Plus(const double* x, const double* delta,
                         double* x_plus_delta) const {
  for (int i = 0; i < 5; ++i) {
    x_plus_delta[i] =
        Sigmoid(Logit(x[i], lo_[i], hi_[i]) + delta[i], lo_[i], hi_[i]);
  }
  return true;
}

bool ShapeManifold::PlusJacobian(const double* x, double* jacobian) const {
  std::fill(jacobian, jacobian + 25, 0.0);
  for (int i = 0; i < 5; ++i) {
    jacobian[i * 6] = (x[i] - lo_[i]) * (hi_[i] - x[i]) / (hi_[i] - lo_[i]);
  }
  return true;
}

bool ShapeManifold::Minus(const double* y, const double* x,
                          double* y_minus_x) const {
  for (int i = 0; i < 5; ++i) {
    y_minus_x[i] = Logit(y[i], lo_[i], hi_[i]) - Logit(x[i], lo_[i], hi_[i]);
  }
  return true;
}

bool ShapeManifold::MinusJacobian(const double* x, double* jacobian) const {
  std::fill(jacobian, jacobian + 25, 0.0);
  for (int i = 0; i < 5; ++i) {
    jacobian[i * 6] = (hi_[i] - lo_[i]) / ((x[i] - lo_[i]) * (hi_[i] - x[i]));
  }
  return true;
}

}  // namespace internal

namespace {

// Axis bounds of the fit, in cluster sizes (the largest half extent of the
// oriented bounding box): a_i in (kMinAxis, max_axis_ratio).
constexpr double kMinAxis = 1e-3;

// A fit with a diamond-like cross-section (e2 > kDiamondEps) is replaced by the
// turned square-like one if its cost is at most this factor higher.
constexpr double kTurnedCostFactor = 1.25;
// The e2 above which a cross-section counts as diamond-like.
constexpr double kDiamondEps = 1.3;

// Closest proper rotation (SVD projection).
Eigen::Matrix3d Orthonormalize(const Eigen::Matrix3d& M) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(
      M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0) {
    Eigen::Matrix3d U = svd.matrixU();
    U.col(2) *= -1.0;
    R = U * svd.matrixV().transpose();
  }
  return R;
}

// One Levenberg-Marquardt solve in normalised coordinates.
struct Solve {
  double shape[5];
  double t[3];
  double R[9];
  ceres::Solver::Summary summary;
};

// The initial guess: principal axes R0 (z chosen), half extents, centre t0.
Solve InitialGuess(const Eigen::Matrix3d& R0, const Eigen::Vector3d& half0,
                   const SuperquadricFitOptions& options) {
  Solve solve;
  // The exponents start at 1 (ellipsoid), or mid-range if 1 is excluded;
  // they must be strictly inside (eps_min, eps_max) for ShapeManifold.
  double e0 = 1.0;
  if (!(e0 > options.eps_min && e0 < options.eps_max)) {
    e0 = 0.5 * (options.eps_min + options.eps_max);
  }
  for (int i = 0; i < 3; ++i) {
    solve.shape[i] =
        std::clamp(half0[i], 2.0 * kMinAxis, 0.9 * options.max_axis_ratio);
    solve.t[i] = 0.0;
  }
  solve.shape[3] = solve.shape[4] = e0;
  Eigen::Map<Eigen::Matrix3d>(solve.R) = R0;
  return solve;
}

// Runs Levenberg-Marquardt from `solve`'s parameters on the first
// `num_points` columns of `points`, for at most `max_iterations`.
void RunSolve(const Eigen::Matrix3Xd& points, int num_points,
              int max_iterations, const SuperquadricFitOptions& options,
              Solve* solve_ptr) {
  Solve& solve = *solve_ptr;
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  ceres::CauchyLoss loss(options.loss_scale);
  internal::RotationMatrixManifold rotation_manifold;
  internal::ShapeManifold shape_manifold(kMinAxis, options.max_axis_ratio,
                                         options.eps_min, options.eps_max);
  if (options.single_residual_block) {
    problem.AddResidualBlock(new internal::SuperquadricRadialCosts(
                                 points, num_points, options.loss_scale),
                             nullptr, solve.shape, solve.t, solve.R);
  } else {
    for (int i = 0; i < num_points; ++i) {
      problem.AddResidualBlock(
          new internal::SuperquadricRadialCost(points.col(i)), &loss,
          solve.shape, solve.t, solve.R);
    }
  }
  if (options.size_weight > 0) {
    problem.AddResidualBlock(
        new internal::SizePriorCost(options.size_weight *
                                    std::sqrt(double(num_points))),
        nullptr, solve.shape);
  }
  problem.SetManifold(solve.R, &rotation_manifold);
  problem.SetManifold(solve.shape, &shape_manifold);
  ceres::Solver::Options solver_options;
  solver_options.minimizer_type = ceres::TRUST_REGION;
  solver_options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  solver_options.linear_solver_type =
      options.normal_equations ? ceres::DENSE_NORMAL_CHOLESKY : ceres::DENSE_QR;
  solver_options.max_num_iterations = max_iterations;
  solver_options.parameter_tolerance = options.parameter_tolerance;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.num_threads = 1;
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  ceres::Solve(solver_options, &problem, &solve.summary);
}

// The principal axis to use as the superquadric's z: the one whose half
// extent stands apart (in log scale) from the other two.
int DistinctAxis(const Eigen::Vector3d& half) {
  const Eigen::Vector3d l = half.cwiseMax(1e-12).array().log();
  return (l[0] - l[1]) > (l[1] - l[2]) ? 0 : 2;
}

// Rotation whose z column is principal axis `z` (x, y: the other two in
// order), right-handed; and the half extents in that order.
void AxesWithZ(const Eigen::Matrix3d& axes, const Eigen::Vector3d& half, int z,
               Eigen::Matrix3d* R, Eigen::Vector3d* h) {
  const int x = (z + 1) % 3;
  const int y = (z + 2) % 3;
  R->col(0) = axes.col(x);
  R->col(1) = axes.col(y);
  R->col(2) = axes.col(z);
  if (R->determinant() < 0) R->col(1) *= -1.0;
  *h = Eigen::Vector3d(half[x], half[y], half[z]);
}

}  // namespace

PrincipalAxes ComputePrincipalAxes(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_C) {
  const Eigen::Index n = points_C.cols();
  DSAVOID_THROW_UNLESS(n >= 1, n);
  CheckFinitePoints(points_C, "ComputePrincipalAxes");
  PrincipalAxes pa;
  pa.centroid_C = points_C.rowwise().mean();
  const Eigen::Matrix3Xd centered = points_C.colwise() - pa.centroid_C;
  const Eigen::Matrix3d cov = centered * centered.transpose() / double(n);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  // Eigen sorts increasingly: reverse.
  for (int k = 0; k < 3; ++k) {
    pa.axes_C.col(k) = eig.eigenvectors().col(2 - k);
    pa.sigma[k] = std::sqrt(std::max(eig.eigenvalues()[2 - k], 0.0));
  }
  if (pa.axes_C.determinant() < 0) pa.axes_C.col(2) *= -1.0;
  const Eigen::Matrix3Xd local = pa.axes_C.transpose() * centered;
  const Eigen::Vector3d lo = local.rowwise().minCoeff();
  const Eigen::Vector3d hi = local.rowwise().maxCoeff();
  pa.box_half_extents = 0.5 * (hi - lo);
  pa.box_center_C = pa.centroid_C + pa.axes_C * (0.5 * (hi + lo));
  return pa;
}

const char* ToString(SuperquadricFitStatus status) {
  switch (status) {
    case SuperquadricFitStatus::kConverged:
      return "converged";
    case SuperquadricFitStatus::kNoConvergence:
      return "no_convergence";
    case SuperquadricFitStatus::kFailed:
      return "failed";
  }
  return "failed";
}

SuperquadricFitResult FitSuperquadric(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
    const SuperquadricFitOptions& options) {
  const Timer timer;
  std::string why;
  if (!options.IsValid(&why)) {
    throw std::invalid_argument("FitSuperquadric: options: " + why);
  }
  CheckFinitePoints(points_C, "FitSuperquadric");
  SuperquadricFitResult result;
  const int n = static_cast<int>(points_C.cols());
  result.num_points = n;
  constexpr int kMinPoints = 20;
  if (n < kMinPoints) {
    result.message = "too few points: " + std::to_string(n) + " < " +
                     std::to_string(kMinPoints);
    result.time_ms = timer.ElapsedMs();
    return result;
  }

  // 1. Normalise on the oriented bounding box.
  const PrincipalAxes pa = ComputePrincipalAxes(points_C);
  const double size = pa.box_half_extents.maxCoeff();
  if (!(size > 0)) {
    result.message = "all points coincide";
    result.time_ms = timer.ElapsedMs();
    return result;
  }
  // A fixed-seed random order: its first m points are the fit subset, its
  // first axis_probe_points the probe subset.
  std::vector<int> index(n);
  std::iota(index.begin(), index.end(), 0);
  std::shuffle(index.begin(), index.end(), std::mt19937(20240607));
  const int m = std::min(n, options.max_fit_points);
  Eigen::Matrix3Xd fit_points(3, m);
  for (int i = 0; i < m; ++i) {
    fit_points.col(i) = (points_C.col(index[i]) - pa.box_center_C) / size;
  }
  result.num_fit_points = m;

  // 2-3. Initialise from PCA and solve. The heuristic z axis first; with
  // probes, every principal axis as z gets a short solve on a subset and
  // the best one is continued on all fit points.
  const Eigen::Vector3d half = pa.box_half_extents / size;
  const int z_first = DistinctAxis(half);
  std::vector<int> z_axes = {z_first};
  const bool probe = !options.try_all_axes && options.axis_probe_iterations > 0;
  if (options.try_all_axes || probe) {
    for (int z = 0; z < 3; ++z) {
      if (z != z_first) z_axes.push_back(z);
    }
  }
  Solve best;
  bool have_best = false;
  const int probe_points = std::min(m, options.axis_probe_points);
  // With probes, each z axis is also tried with x, y turned by 45 degrees
  // about it: a box seen across an edge (two faces, a V-shaped cloud) has
  // principal axes on its diagonals.
  struct Start {
    int z;
    bool turned;
  };
  std::vector<Start> starts;
  for (int z : z_axes) {
    starts.push_back({z, false});
    if (probe) starts.push_back({z, true});
  }
  for (const Start& start : starts) {
    Eigen::Matrix3d R0;
    Eigen::Vector3d h0;
    AxesWithZ(pa.axes_C, half, start.z, &R0, &h0);
    if (start.turned) {
      R0 = R0 * Eigen::AngleAxisd(0.25 * kPi, Eigen::Vector3d::UnitZ())
                    .toRotationMatrix();
      const double side = std::max(h0[0], h0[1]) / std::sqrt(2.0);
      h0[0] = h0[1] = side;
    }
    Solve solve = InitialGuess(R0, h0, options);
    if (probe) {
      RunSolve(fit_points, probe_points, options.axis_probe_iterations, options,
               &solve);
    } else {
      RunSolve(fit_points, m, options.max_iterations, options, &solve);
    }
    result.iterations += static_cast<int>(solve.summary.iterations.size());
    if (!solve.summary.IsSolutionUsable()) continue;
    if (!have_best || solve.summary.final_cost < best.summary.final_cost) {
      best = solve;
      have_best = true;
    }
  }
  if (have_best && probe) {
    RunSolve(fit_points, m, options.max_iterations, options, &best);
    result.iterations += static_cast<int>(best.summary.iterations.size());
    have_best = best.summary.IsSolutionUsable();
  }
  // The 45-degree ambiguity of the cross-section: e2 near 2 is a diamond,
  // the square of e2 near 0 turned by 45 degrees about z. Where the fit
  // ends with e2 > 1.3, the turned shape (e2' = 2 - e2, in-plane axes over
  // sqrt 2) is solved too and kept unless its cost is clearly worse.
  if (have_best && best.shape[4] > kDiamondEps) {
    Solve turned = best;
    Eigen::Map<Eigen::Matrix3d> R_turned(turned.R);
    R_turned = Eigen::Map<const Eigen::Matrix3d>(best.R) *
               Eigen::AngleAxisd(0.25 * kPi, Eigen::Vector3d::UnitZ())
                   .toRotationMatrix();
    const double side = 0.5 * (best.shape[0] + best.shape[1]) / std::sqrt(2.0);
    turned.shape[0] = turned.shape[1] =
        std::clamp(side, 2.0 * kMinAxis, 0.9 * options.max_axis_ratio);
    const double margin = 0.01 * (options.eps_max - options.eps_min);
    turned.shape[4] = std::clamp(2.0 - best.shape[4], options.eps_min + margin,
                                 options.eps_max - margin);
    RunSolve(fit_points, m, options.max_iterations, options, &turned);
    result.iterations += static_cast<int>(turned.summary.iterations.size());
    if (turned.summary.IsSolutionUsable() &&
        turned.summary.final_cost <=
            kTurnedCostFactor * best.summary.final_cost) {
      best = turned;
    }
  }
  if (!have_best) {
    result.message = "solver failed: " + best.summary.message;
    result.time_ms = timer.ElapsedMs();
    return result;
  }
  const ceres::Solver::Summary& summary = best.summary;
  result.message = summary.message;
  result.initial_cost = summary.initial_cost;
  result.final_cost = summary.final_cost;
  result.status = summary.termination_type == ceres::CONVERGENCE
                      ? SuperquadricFitStatus::kConverged
                      : SuperquadricFitStatus::kNoConvergence;

  // Back to the point frame.
  const Eigen::Vector3d axes =
      size * Eigen::Vector3d(best.shape[0], best.shape[1], best.shape[2]);
  const double e1 = std::clamp(best.shape[3], options.eps_min, options.eps_max);
  const double e2 = std::clamp(best.shape[4], options.eps_min, options.eps_max);
  result.R_CS = Orthonormalize(Eigen::Map<const Eigen::Matrix3d>(best.R));
  result.center_C =
      pa.box_center_C + size * Eigen::Map<const Eigen::Vector3d>(best.t);
  result.surface.emplace(axes, e1, e2);
  const Superquadric& surface = *result.surface;

  // Inlier statistics of the surface fit (point units).
  {
    const double inlier_bound = 3.0 * options.loss_scale * size;
    double sum2 = 0.0;
    int inliers = 0;
    for (int i = 0; i < m; ++i) {
      const Eigen::Vector3d q =
          result.R_CS.transpose() * (points_C.col(index[i]) - result.center_C);
      const double phi = surface.RadialGauge(q);
      const double d =
          phi > 0.0 ? q.norm() * (1.0 - 1.0 / phi) : -axes.minCoeff();
      if (std::abs(d) <= inlier_bound) {
        sum2 += d * d;
        ++inliers;
      }
    }
    result.inlier_fraction = double(inliers) / m;
    result.rms_inlier_residual = inliers > 0 ? std::sqrt(sum2 / inliers) : 0.0;
  }

  // 4. Enclosing scale.
  if (!EncloseSuperquadric(points_C, options.noise_margin, &result)) {
    result.status = SuperquadricFitStatus::kFailed;
    result.message = "degenerate enclosing scale";
  }
  result.time_ms = timer.ElapsedMs();
  return result;
}

bool EncloseSuperquadric(const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
                         double noise_margin, SuperquadricFitResult* fit) {
  DSAVOID_THROW_UNLESS(fit != nullptr && fit->surface.has_value(),
                       "the fit has no surface");
  DSAVOID_THROW_UNLESS(std::isfinite(noise_margin) && noise_margin >= 0,
                       noise_margin);
  CheckFinitePoints(points_C, "EncloseSuperquadric");
  const int n = static_cast<int>(points_C.cols());
  const Superquadric& surface = *fit->surface;
  // s = max_i (Phi_i + delta Phi_i / |x_i|). A convex superquadric
  // (e <= 2) contains the octahedron with the same axes, whose inradius
  // about the centre is at least min a / sqrt(3): the need of a point at
  // the centre.
  const double delta = noise_margin;
  const double rho_min = surface.axes().minCoeff() / std::sqrt(3.0);
  double scale = 0.0;
  std::vector<Eigen::Vector3d> local(n);
  std::vector<double> need(n);
  for (int i = 0; i < n; ++i) {
    local[i] = fit->R_CS.transpose() * (points_C.col(i) - fit->center_C);
    const double r = local[i].norm();
    const double phi = surface.RadialGauge(local[i]);
    need[i] = r > 0.0 ? phi + delta * phi / r : delta / rho_min;
    scale = std::max(scale, need[i]);
  }
  fit->envelope.reset();
  fit->enclosing_scale = 0.0;
  fit->coverage = 0.0;
  if (!(scale > 0) || !std::isfinite(scale)) return false;
  // Check the coverage with the envelope's own Gamma. Points whose need is
  // below s (1 - 1e-9) are inside by far more than the rounding of Gamma
  // (~1e-15 relative), so only the points near the envelope are evaluated;
  // rounding can leave one of them a few ulps outside: nudge s up.
  std::vector<int> near;
  for (int i = 0; i < n; ++i) {
    if (need[i] >= scale * (1.0 - 1e-9)) near.push_back(i);
  }
  for (int attempt = 0;; ++attempt) {
    const Superquadric envelope = surface.Scaled(scale);
    int outside = 0;
    for (int i : near) outside += !(envelope.Gamma(local[i]) <= 1.0);
    if (outside == 0 || attempt == 60) {
      fit->coverage = double(n - outside) / n;
      fit->enclosing_scale = scale;
      fit->envelope.emplace(envelope);
      return outside == 0;
    }
    scale *= 1.0 + 1e-15 * std::ldexp(1.0, attempt);
  }
}

namespace {

// The tightening objective at theta = (ln a1, ln a2, ln a3, e1, e2, t1, t2,
// t3): ln of the volume of the superquadric (a, e) centred at t (fit frame)
// scaled to contain every point of `local` with the radial margin delta.
class EnclosedVolume {
 public:
  EnclosedVolume(const Eigen::Matrix3Xd& local, double delta, double eps_min,
                 double eps_max)
      : local_(local), delta_(delta), eps_min_(eps_min), eps_max_(eps_max) {}

  double operator()(const Eigen::Matrix<double, 8, 1>& theta) const {
    const double e1 = theta[3];
    const double e2 = theta[4];
    if (!(e1 >= eps_min_ && e1 <= eps_max_ && e2 >= eps_min_ &&
          e2 <= eps_max_) ||
        !theta.allFinite() || theta.head<3>().maxCoeff() > 30 ||
        theta.head<3>().minCoeff() < -30) {
      return std::numeric_limits<double>::infinity();
    }
    const Eigen::Vector3d a = theta.head<3>().array().exp();
    const Superquadric shape(a, e1, e2);
    const Eigen::Vector3d t = theta.tail<3>();
    double scale = 0.0;
    for (Eigen::Index i = 0; i < local_.cols(); ++i) {
      const Eigen::Vector3d x = local_.col(i) - t;
      const double r = x.norm();
      const double phi = shape.RadialGauge(x);
      scale = std::max(scale, r > 0 ? phi * (1.0 + delta_ / r)
                                    : std::numeric_limits<double>::infinity());
    }
    if (!(scale > 0) || !std::isfinite(scale)) {
      return std::numeric_limits<double>::infinity();
    }
    return std::log(SuperquadricVolume(a, e1, e2)) + 3.0 * std::log(scale);
  }

 private:
  const Eigen::Matrix3Xd& local_;
  double delta_;
  double eps_min_;
  double eps_max_;
};

// Nelder-Mead (standard coefficients) from x0 with initial steps `step`;
// at most max_evaluations evaluations. Returns the best vertex.
template <typename F>
Eigen::Matrix<double, 8, 1> NelderMead(const F& f,
                                       const Eigen::Matrix<double, 8, 1>& x0,
                                       const Eigen::Matrix<double, 8, 1>& step,
                                       int max_evaluations, double tolerance,
                                       int* evaluations) {
  using Vec = Eigen::Matrix<double, 8, 1>;
  constexpr int kN = 8;
  Vec x[kN + 1];
  double fx[kN + 1];
  x[0] = x0;
  fx[0] = f(x0);
  int count = 1;
  for (int k = 0; k < kN; ++k) {
    x[k + 1] = x0;
    x[k + 1][k] += step[k];
    fx[k + 1] = f(x[k + 1]);
    if (!std::isfinite(fx[k + 1])) {
      x[k + 1][k] = x0[k] - step[k];
      fx[k + 1] = f(x[k + 1]);
      ++count;
    }
    ++count;
  }
  int order[kN + 1];
  while (count < max_evaluations) {
    std::iota(order, order + kN + 1, 0);
    std::sort(order, order + kN + 1,
              [&](int i, int j) { return fx[i] < fx[j]; });
    const int best = order[0];
    const int worst = order[kN];
    const int second = order[kN - 1];
    if (fx[worst] - fx[best] <= tolerance) break;
    Vec centroid = Vec::Zero();
    for (int k = 0; k < kN; ++k) centroid += x[order[k]] / kN;
    const Vec reflected = centroid + (centroid - x[worst]);
    const double f_reflected = f(reflected);
    ++count;
    if (f_reflected < fx[best]) {
      const Vec expanded = centroid + 2.0 * (centroid - x[worst]);
      const double f_expanded = f(expanded);
      ++count;
      if (f_expanded < f_reflected) {
        x[worst] = expanded;
        fx[worst] = f_expanded;
      } else {
        x[worst] = reflected;
        fx[worst] = f_reflected;
      }
      continue;
    }
    if (f_reflected < fx[second]) {
      x[worst] = reflected;
      fx[worst] = f_reflected;
      continue;
    }
    const bool outside = f_reflected < fx[worst];
    const Vec contracted = outside ? centroid + 0.5 * (reflected - centroid)
                                   : centroid + 0.5 * (x[worst] - centroid);
    const double f_contracted = f(contracted);
    ++count;
    if (f_contracted < std::min(f_reflected, fx[worst])) {
      x[worst] = contracted;
      fx[worst] = f_contracted;
      continue;
    }
    for (int k = 1; k <= kN; ++k) {  // shrink towards the best
      const int i = order[k];
      x[i] = x[best] + 0.5 * (x[i] - x[best]);
      fx[i] = f(x[i]);
      ++count;
    }
  }
  int best = 0;
  for (int k = 1; k <= kN; ++k) {
    if (fx[k] < fx[best]) best = k;
  }
  *evaluations = count;
  return x[best];
}

}  // namespace

bool TightenSuperquadric(const Eigen::Ref<const Eigen::Matrix3Xd>& support_C,
                         const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
                         double noise_margin,
                         const SuperquadricFitOptions& options,
                         SuperquadricFitResult* fit) {
  DSAVOID_THROW_UNLESS(fit != nullptr && fit->surface.has_value(),
                       "the fit has no surface");
  DSAVOID_THROW_UNLESS(std::isfinite(noise_margin) && noise_margin >= 0,
                       noise_margin);
  std::string why;
  if (!options.IsValid(&why)) {
    throw std::invalid_argument("TightenSuperquadric: options: " + why);
  }
  CheckFinitePoints(support_C, "TightenSuperquadric");
  CheckFinitePoints(points_C, "TightenSuperquadric");
  if (support_C.cols() == 0 || points_C.cols() == 0) return false;
  const Timer timer;
  const Superquadric& surface = *fit->surface;
  // Normalised like the fit: the fit frame, in units of the largest axis.
  const double size = surface.axes().maxCoeff();
  const Eigen::Matrix3Xd local =
      fit->R_CS.transpose() * (support_C.colwise() - fit->center_C) / size;
  const double delta = noise_margin / size;
  const int n = static_cast<int>(local.cols());
  // The objective on all support points (the acceptance test) and on a
  // working set: the points that decide the scale at the start, enlarged
  // by the violators of each round's result (an active set: the optimum
  // depends only on the points on the envelope).
  const EnclosedVolume full(local, delta, options.eps_min, options.eps_max);
  Eigen::Matrix<double, 8, 1> theta;
  theta << (surface.axes() / size).array().log(), surface.eps1(),
      surface.eps2(), 0.0, 0.0, 0.0;
  const double before = full(theta);
  if (!std::isfinite(before)) return false;
  // Need of each point (its scale factor) at theta, largest first.
  const auto needs = [&](const Eigen::Matrix<double, 8, 1>& th) {
    const Superquadric shape(th.head<3>().array().exp(), th[3], th[4]);
    std::vector<std::pair<double, int>> need(n);
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d x = local.col(i) - th.tail<3>();
      const double r = x.norm();
      need[i] = {r > 0 ? shape.RadialGauge(x) * (1.0 + delta / r)
                       : std::numeric_limits<double>::infinity(),
                 i};
    }
    std::sort(need.begin(), need.end(), std::greater<>());
    return need;
  };
  constexpr int kWorkingSet = 64;
  constexpr int kAdded = 32;
  constexpr int kRounds = 4;
  std::vector<char> in_set(n, 0);
  std::vector<int> set;
  // The start: the points of largest need in each octant of the fit frame
  // (the envelope is pressed from every side).
  int per_octant[8] = {0};
  for (const auto& [need, i] : needs(theta)) {
    const Eigen::Vector3d x = local.col(i) - theta.tail<3>();
    const int octant = (x[0] > 0) + 2 * (x[1] > 0) + 4 * (x[2] > 0);
    if (per_octant[octant] == kWorkingSet / 8) continue;
    ++per_octant[octant];
    set.push_back(i);
    in_set[i] = 1;
  }
  Eigen::Matrix<double, 8, 1> step;
  const double eps_step = 0.1 * (options.eps_max - options.eps_min);
  step << 0.1, 0.1, 0.1, eps_step, eps_step, 0.03, 0.03, 0.03;
  // Keep the initial exponents strictly inside their bounds.
  for (int k = 3; k < 5; ++k) {
    if (theta[k] + step[k] > options.eps_max) step[k] = -step[k];
  }
  int evaluations = 0;
  Eigen::Matrix<double, 8, 1> best = theta;
  const int per_round = std::max(10, options.tighten_evaluations / kRounds);
  for (int round = 0; round < kRounds; ++round) {
    Eigen::Matrix3Xd working(3, set.size());
    for (size_t k = 0; k < set.size(); ++k) working.col(k) = local.col(set[k]);
    const EnclosedVolume objective(working, delta, options.eps_min,
                                   options.eps_max);
    int used = 0;
    best = NelderMead(objective, best, step, per_round, 1e-6, &used);
    evaluations += used;
    step *= 0.5;
    // Points outside the working set that the result does not contain.
    const double working_scale =
        std::exp((objective(best) -
                  std::log(SuperquadricVolume(best.head<3>().array().exp(),
                                              best[3], best[4]))) /
                 3.0);
    int added = 0;
    for (const auto& [need, i] : needs(best)) {
      if (!(need > working_scale * (1.0 + 1e-9)) || added == kAdded) break;
      if (in_set[i]) continue;
      set.push_back(i);
      in_set[i] = 1;
      ++added;
    }
    if (added == 0) break;
  }
  const auto& objective = full;
  const double after = objective(best);
  if (!(after < before)) return false;
  const Eigen::Vector3d a = size * best.head<3>().array().exp().matrix();
  SuperquadricFitResult tightened = *fit;
  tightened.surface.emplace(
      a, std::clamp(best[3], options.eps_min, options.eps_max),
      std::clamp(best[4], options.eps_min, options.eps_max));
  tightened.center_C = fit->center_C + fit->R_CS * (size * best.tail<3>());
  if (!EncloseSuperquadric(points_C, noise_margin, &tightened)) return false;
  if (fit->envelope.has_value() &&
      !(tightened.envelope->Volume() < fit->envelope->Volume())) {
    return false;
  }
  tightened.tighten_evaluations = evaluations;
  tightened.time_ms += timer.ElapsedMs();
  *fit = std::move(tightened);
  return true;
}

}  // namespace dsavoid
