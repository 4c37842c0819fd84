#include "dsavoid/core/obstacle.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <utility>

#include "dsavoid/core/check.h"
#include "dsavoid/core/rotation.h"

namespace dsavoid {
namespace {

// Revisions of obstacles, never reused (atomic: obstacles are built on
// several threads).
std::uint64_t NextRevision() {
  static std::atomic<std::uint64_t> next{1};
  return next.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace

template <int D>
Obstacle<D>::Obstacle(std::unique_ptr<Shape> shape)
    : shape_(std::move(shape)), revision_(NextRevision()) {
  DSAVOID_THROW_UNLESS(shape_ != nullptr);
  const int d = shape_->dimension();
  DSAVOID_THROW_UNLESS(IsSupportedDimension<D>(d), d, D);
  center_ = Vector::Zero(d);
  rotation_ = Matrix::Identity(d, d);
  eta_ = Vector::Ones(d);
  inv_eta_ = Vector::Ones(d);
  inv_scale_ = Vector::Ones(d);
  velocity_ = Vector::Zero(d);
  quadratic_weights_ = Vector::Zero(d);
  quadratic_ = shape_->QuadraticWeights(quadratic_weights_);
  UpdateQuadraticForm();
}

template <int D>
void Obstacle<D>::UpdateQuadraticForm() {
  if (!quadratic_) return;
  const Vector w = quadratic_weights_.cwiseProduct(inv_eta_.cwiseAbs2());
  Q_ = rotation_ * w.asDiagonal() * rotation_.transpose();
}

template <int D>
Obstacle<D>::Obstacle(const Obstacle& other)
    : shape_(other.shape_->Clone()),
      name_(other.name_),
      center_(other.center_),
      rotation_(other.rotation_),
      eta_(other.eta_),
      inv_eta_(other.inv_eta_),
      inflated_(other.inflated_ ? other.inflated_->Clone() : nullptr),
      inv_scale_(other.inv_scale_),
      rho_(other.rho_),
      revision_(other.revision_),
      tail_effect_(other.tail_effect_),
      velocity_(other.velocity_),
      quadratic_(other.quadratic_),
      quadratic_weights_(other.quadratic_weights_),
      Q_(other.Q_) {}

template <int D>
Obstacle<D>& Obstacle<D>::operator=(const Obstacle& other) {
  if (this != &other) *this = Obstacle(other);
  return *this;
}

template <int D>
void Obstacle<D>::SetPose(const Vector& center_W, const Matrix& R_WO) {
  const int d = dimension();
  DSAVOID_THROW_UNLESS(center_W.size() == d, center_W.size(), d);
  DSAVOID_THROW_UNLESS(center_W.allFinite());
  DSAVOID_THROW_UNLESS(R_WO.rows() == d && R_WO.cols() == d, R_WO.rows(),
                       R_WO.cols(), d);
  ValidateRotation(R_WO);
  center_ = center_W;
  rotation_ = R_WO;
  UpdateQuadraticForm();
}

template <int D>
void Obstacle<D>::set_safety_factor(const Vector& eta) {
  const int d = dimension();
  DSAVOID_THROW_UNLESS(eta.size() == d, eta.size(), d);
  for (int i = 0; i < d; ++i) {
    const double eta_i = eta[i];
    DSAVOID_THROW_UNLESS(std::isfinite(eta_i) && eta_i >= 1.0, i, eta_i);
  }
  eta_ = eta;
  inv_eta_ = eta.cwiseInverse();
  inflated_ = shape_->InflatedCopy(Eigen::VectorXd(eta));
  inv_scale_ = inflated_ ? Vector::Ones(d) : inv_eta_;
  revision_ = NextRevision();
  UpdateQuadraticForm();
}

template <int D>
void Obstacle<D>::set_safety_factor(double eta) {
  DSAVOID_THROW_UNLESS(std::isfinite(eta) && eta >= 1.0, eta);
  set_safety_factor(Vector::Constant(dimension(), eta));
}

template <int D>
void Obstacle<D>::set_reactivity(double rho) {
  DSAVOID_THROW_UNLESS(std::isfinite(rho) && rho > 0, rho);
  rho_ = rho;
  revision_ = NextRevision();
}

template <int D>
void Obstacle<D>::set_velocity(const Vector& v_W) {
  DSAVOID_THROW_UNLESS(v_W.size() == dimension(), v_W.size(), dimension());
  DSAVOID_THROW_UNLESS(v_W.allFinite());
  velocity_ = v_W;
}

template <int D>
typename Obstacle<D>::Vector Obstacle<D>::ScaledLocal(const Vector& x_W) const {
  const Vector offset_W = x_W - center_;
  Vector x_O = rotation_.transpose() * offset_W;
  x_O.array() *= inv_eta_.array();
  return x_O;
}

template <int D>
typename Obstacle<D>::Vector Obstacle<D>::EvaluatedLocal(
    const Vector& x_W) const {
  const Vector offset_W = x_W - center_;
  Vector x_O = rotation_.transpose() * offset_W;
  x_O.array() *= inv_scale_.array();
  return x_O;
}

template <int D>
double Obstacle<D>::Gamma(const Vector& x_W) const {
  if (quadratic_) {
    const Vector offset_W = x_W - center_;
    const double gamma = offset_W.dot(Q_ * offset_W);
    if (std::isfinite(gamma)) return std::min(gamma, kGammaMax);
  }
  const Vector x_O = EvaluatedLocal(x_W);
  return evaluated_shape().Gamma(x_O);
}

template <int D>
double Obstacle<D>::GammaAndNormal(const Vector& x_W, Vector* n_W) const {
  if (quadratic_) {
    const Vector offset_W = x_W - center_;
    const Vector Q_offset = Q_ * offset_W;
    const double gamma = offset_W.dot(Q_offset);
    if (std::isfinite(gamma) && Q_offset.allFinite()) {
      *n_W = 2.0 * Q_offset;
      return std::min(gamma, kGammaMax);
    }
    // Overflow: the general path below scales the gradient safely.
  }
  const Vector x_O = EvaluatedLocal(x_W);
  Vector grad_O(x_O.size());
  const double gamma = evaluated_shape().GammaAndGradient(x_O, grad_O);
  // Chain rule through x~ = R^T (x - c) ./ eta (or unscaled, see the class
  // comment).
  grad_O.array() *= inv_scale_.array();
  *n_W = rotation_ * grad_O;
  if (!n_W->allFinite()) {
    grad_O /= grad_O.cwiseAbs().maxCoeff();
    *n_W = rotation_ * grad_O;
  }
  return gamma;
}

template class Obstacle<2>;
template class Obstacle<3>;
template class Obstacle<Eigen::Dynamic>;

}  // namespace dsavoid
