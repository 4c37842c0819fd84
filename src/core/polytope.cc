#include "dsavoid/core/polytope.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Dense>

#include "dsavoid/core/check.h"
#include "dsavoid/core/types.h"

namespace dsavoid {
namespace {

// Lawson-Hanson non-negative least squares: min |A z - b| subject to z >= 0.
// Returns the residual norm; z is written to `z_out`.
double NonNegativeLeastSquares(const Eigen::MatrixXd& A,
                               const Eigen::VectorXd& b,
                               Eigen::VectorXd* z_out) {
  const int n = static_cast<int>(A.cols());
  Eigen::VectorXd z = Eigen::VectorXd::Zero(n);
  std::vector<bool> passive(n, false);
  const double tol = 1e-13 * (A.cwiseAbs().maxCoeff() * (1.0 + b.norm()));
  Eigen::VectorXd w = A.transpose() * (b - A * z);
  for (int outer = 0; outer < 3 * n + 10; ++outer) {
    int t = -1;
    double best = tol;
    for (int j = 0; j < n; ++j) {
      if (!passive[j] && w[j] > best) {
        best = w[j];
        t = j;
      }
    }
    if (t < 0) break;
    passive[t] = true;
    for (int inner = 0; inner < 3 * n + 10; ++inner) {
      std::vector<int> index;
      for (int j = 0; j < n; ++j) {
        if (passive[j]) index.push_back(j);
      }
      Eigen::MatrixXd A_p(A.rows(), static_cast<int>(index.size()));
      for (size_t i = 0; i < index.size(); ++i) A_p.col(i) = A.col(index[i]);
      const Eigen::VectorXd s_p = A_p.colPivHouseholderQr().solve(b);
      if (s_p.minCoeff() > 0.0) {
        for (size_t i = 0; i < index.size(); ++i) z[index[i]] = s_p[i];
        break;
      }
      double alpha = 1.0;
      for (size_t i = 0; i < index.size(); ++i) {
        const double zi = z[index[i]];
        if (s_p[i] <= 0.0) alpha = std::min(alpha, zi / (zi - s_p[i]));
      }
      for (size_t i = 0; i < index.size(); ++i) {
        const int j = index[i];
        z[j] += alpha * (s_p[i] - z[j]);
        if (z[j] <= 1e-300) {
          z[j] = 0.0;
          passive[j] = false;
        }
      }
    }
    w = A.transpose() * (b - A * z);
  }
  *z_out = z;
  return (A * z - b).norm();
}

// Outside [kSmallestGradient, kLargestGradient] (largest entry) the squared
// norm of a gradient under- or overflows, so it could not be normalised: a
// rescaled gradient is returned instead.
constexpr double kSmallestGradient = 1e-150;
constexpr double kLargestGradient = 1e150;

// Key order of the constraint values: by value, ties by lower index first.
bool Before(double y_a, int j_a, double y_b, int j_b) {
  return y_a > y_b || (y_a == y_b && j_a < j_b);
}

}  // namespace

Polytope::Polytope(const Eigen::MatrixXd& normals,
                   const Eigen::VectorXd& offsets, double smoothing)
    : Shape(static_cast<int>(normals.rows())),
      normals_(normals),
      offsets_(offsets),
      smoothing_(smoothing) {
  const int d = dimension();
  const int m = static_cast<int>(normals.cols());
  DSAVOID_THROW_UNLESS(m >= d + 1, m, d);
  DSAVOID_THROW_UNLESS(offsets.size() == m, offsets.size(), m);
  DSAVOID_THROW_UNLESS(std::isfinite(smoothing) &&
                           smoothing >= kMinPolytopeSmoothing &&
                           smoothing <= 1.0,
                       smoothing);
  c_.resize(m, d);
  for (int j = 0; j < m; ++j) {
    const double b = offsets[j];
    const double n_norm = normals.col(j).norm();
    DSAVOID_THROW_UNLESS(normals.col(j).allFinite() && n_norm > 0, j, n_norm);
    // b_j > 0: the reference point (origin) is strictly inside every plane.
    DSAVOID_THROW_UNLESS(std::isfinite(b) && b > 0, j, b);
    c_.row(j) = normals.col(j).transpose() / b;
    const double c_norm1 = c_.row(j).cwiseAbs().sum();
    DSAVOID_THROW_UNLESS(std::isfinite(c_norm1), j, n_norm, b);
  }
  // Bounded iff the c_j positively span R^d: rank d and some lambda > 0 with
  // sum_j lambda_j c_j = 0. With lambda = 1 + z, z >= 0, that is a
  // non-negative least-squares problem with zero residual.
  const Eigen::MatrixXd C = c_;
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(C);
  qr.setThreshold(1e-10);
  const int rank = static_cast<int>(qr.rank());
  const Eigen::MatrixXd A = C.transpose();
  const Eigen::VectorXd b = -A * Eigen::VectorXd::Ones(m);
  Eigen::VectorXd z;
  const double residual = NonNegativeLeastSquares(A, b, &z);
  const double scale = C.cwiseAbs().maxCoeff() * (m + z.sum());
  const bool bounded = rank == d && residual <= 1e-9 * scale;
  DSAVOID_THROW_UNLESS(bounded, rank, d, residual);
}

double Polytope::PlaneGauge(
    const Eigen::Ref<const Eigen::VectorXd>& x_S) const {
  DSAVOID_THROW_UNLESS(x_S.size() == dimension(), x_S.size(), dimension());
  return (c_ * x_S).maxCoeff();
}

double Polytope::Evaluate(const Eigen::Ref<const Eigen::VectorXd>& x_S,
                          double* grad) const {
  const int d = dimension();
  const int m = num_planes();
  const double scale = x_S.cwiseAbs().maxCoeff();
  if (scale == 0.0) {
    if (grad != nullptr) std::fill(grad, grad + d, 0.0);
    return 0.0;
  }
  // Homogeneity: Gamma(x) = scale^2 Gamma(x / scale), with |x / scale| <= 1
  // so every c_j . x_hat is finite (|c_j|_1 is).
  const Vec<Eigen::Dynamic> x_hat = x_S / scale;
  const double kInf = std::numeric_limits<double>::infinity();

  // Pass 1: the two largest constraint values y_j = c_j . x_hat.
  double y1 = -kInf, y2 = -kInf;
  int j1 = -1, j2 = -1;
  for (int j = 0; j < m; ++j) {
    const double y = c_.row(j).dot(x_hat);
    if (Before(y, j, y1, j1)) {
      y2 = y1;
      j2 = j1;
      y1 = y;
      j1 = j;
    } else if (Before(y, j, y2, j2)) {
      y2 = y;
      j2 = j;
    }
  }
  // P is bounded (checked in the constructor), so h(x_hat) > 0.
  DSAVOID_DEMAND(y1 > 0.0);

  // s = 1 / gamma(x_hat) solves sum_{active} (s y_j - 1)^2 = r^2, where the
  // active set is the top-k constraints with s y_j > 1. With
  // A = sum y_j, B = sum y_j^2 over the top k: s^2 B - 2 s A + k = r^2.
  const double r = smoothing_;
  double sum_y = y1, sum_y2 = y1 * y1;
  int k = 1;
  double s = (1.0 + r) / y1;
  double y_last = y1;
  int j_last = j1;
  double y_next = y2;
  int j_next = j2;
  while (j_next >= 0 && y_next > 0.0 && s * y_next > 1.0) {
    sum_y += y_next;
    sum_y2 += y_next * y_next;
    ++k;
    y_last = y_next;
    j_last = j_next;
    const double disc = sum_y * sum_y - sum_y2 * (k - r * r);
    s = (sum_y + std::sqrt(std::max(disc, 0.0))) / sum_y2;
    j_next = -1;
    y_next = -kInf;
    for (int j = 0; j < m; ++j) {
      const double y = c_.row(j).dot(x_hat);
      if (Before(y_last, j_last, y, j) && Before(y, j, y_next, j_next)) {
        y_next = y;
        j_next = j;
      }
    }
  }

  const double gamma_root = scale / s;
  const double gamma = std::min(gamma_root * gamma_root, kGammaMax);
  if (grad == nullptr) return gamma;

  // grad Gamma(x_hat) = 2 sum w_j c_j / (s^2 sum w_j y_j), w_j = s y_j - 1,
  // and grad Gamma(x) = scale grad Gamma(x_hat).
  Eigen::Map<Eigen::VectorXd> g(grad, d);
  double den = 0.0;
  if (k == 1) {
    g = c_.row(j1).transpose();
    den = y1;
  } else {
    g.setZero();
    for (int j = 0; j < m; ++j) {
      const double y = c_.row(j).dot(x_hat);
      if (!Before(y_last, j_last, y, j)) {  // in the active set
        const double w = std::max(s * y - 1.0, 0.0);
        g += w * c_.row(j).transpose();
        den += w * y;
      }
    }
  }
  const double factor = 2.0 * scale / (s * s * den);
  bool finite = std::isfinite(factor);
  double largest = 0.0;
  for (int i = 0; i < d && finite; ++i) {
    const double gi = factor * g[i];
    finite = std::isfinite(gi);
    largest = std::max(largest, std::abs(gi));
  }
  if (finite && largest >= kSmallestGradient && largest <= kLargestGradient)
    g *= factor;
  // Otherwise g is kept: a positive multiple of the gradient.
  return gamma;
}

double Polytope::Gamma(const Eigen::Ref<const Eigen::VectorXd>& x_S) const {
  DSAVOID_THROW_UNLESS(x_S.size() == dimension(), x_S.size(), dimension());
  return Evaluate(x_S, nullptr);
}

double Polytope::GammaAndGradient(const Eigen::Ref<const Eigen::VectorXd>& x_S,
                                  Eigen::Ref<Eigen::VectorXd> grad_S) const {
  DSAVOID_THROW_UNLESS(
      x_S.size() == dimension() && grad_S.size() == dimension(), x_S.size(),
      grad_S.size(), dimension());
  return Evaluate(x_S, grad_S.data());
}

std::unique_ptr<Shape> Polytope::Clone() const {
  return std::make_unique<Polytope>(*this);
}

std::unique_ptr<Shape> Polytope::InflatedCopy(
    const Eigen::VectorXd& eta) const {
  DSAVOID_THROW_UNLESS(eta.size() == dimension(), eta.size(), dimension());
  if ((eta.array() == eta[0]).all()) return nullptr;
  bool along_axes = true;
  for (Eigen::Index j = 0; j < normals_.cols() && along_axes; ++j) {
    along_axes = (normals_.col(j).array() != 0.0).count() == 1;
  }
  if (along_axes) return nullptr;
  Eigen::VectorXd offsets(offsets_.size());
  for (Eigen::Index j = 0; j < normals_.cols(); ++j) {
    const double scaled = normals_.col(j).cwiseQuotient(eta).norm();
    offsets[j] = offsets_[j] * (normals_.col(j).norm() / scaled);
  }
  return std::make_unique<Polytope>(normals_, offsets, smoothing_);
}

}  // namespace dsavoid
