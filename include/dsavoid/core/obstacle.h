#pragma once
/// @file
/// An obstacle: a Shape placed in the world with the user preferences of
/// paper Sec. 5 (safety factor eta, reactivity rho, tail effect kappa) and an
/// optional velocity.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "dsavoid/core/shape.h"
#include "dsavoid/core/types.h"

namespace dsavoid {

/// Obstacle k of Table 1 in the world frame W. The shape is expressed in the
/// obstacle frame O, centred on the reference point xi_o = `center()` and
/// rotated by R_WO = `rotation()`. With x~ = R^T (x - c) ./ eta (Table 1,
/// a.1; Eq. 21) the obstacle's boundary function is Gamma(x~), and its
/// normal is the world-frame gradient
///
///   n(x) = d/dx Gamma(R^T (x - c) ./ eta) = R (grad Gamma(x~) ./ eta),
///
/// so the inflated surface Gamma(x~) = 1 is itself impenetrable, also for an
/// anisotropic eta.
///
/// The scaling of Eq. 21 contains the shape only when the shape is monotone
/// along its frame's axes (Shape::InflatedCopy): every shape of the paper
/// is, a polytope with slanted faces is not. For such a shape and an
/// anisotropic eta the obstacle evaluates Shape::InflatedCopy(eta), a shape
/// that contains the true one, at R^T (x - c) instead; `shape()` stays the
/// true shape.
///
/// Spheres and ellipsoids (Shape::QuadraticWeights) are evaluated as one
/// quadratic form Gamma = (x - c)^T Q (x - c), Q = R diag(w ./ eta.^2) R^T,
/// kept up to date with the pose: the same function, in fewer operations.
///
/// Evaluation allocates nothing; copies are deep.
template <int D>
class Obstacle {
 public:
  using Vector = Vec<D>;
  using Matrix = Mat<D>;

  /// The obstacle at the origin, R = I, eta = 1, rho = 1, tail effect on,
  /// at rest.
  /// @throws std::invalid_argument if shape is null or its dimension does
  ///   not fit D.
  explicit Obstacle(std::unique_ptr<Shape> shape);

  Obstacle(const Obstacle& other);
  Obstacle& operator=(const Obstacle& other);
  Obstacle(Obstacle&&) noexcept = default;
  Obstacle& operator=(Obstacle&&) noexcept = default;
  ~Obstacle() = default;

  int dimension() const { return shape_->dimension(); }
  const Shape& shape() const { return *shape_; }

  const std::string& name() const { return name_; }
  void set_name(std::string name) { name_ = std::move(name); }

  /// Reference point xi_o in W.
  const Vector& center() const { return center_; }
  /// R_WO, the orientation of the obstacle frame in W.
  const Matrix& rotation() const { return rotation_; }
  /// Moves the obstacle (e.g. from tracking). Allocates nothing.
  /// @throws std::invalid_argument on a wrong size, a non-finite center or a
  ///   matrix that is not a rotation.
  void SetPose(const Vector& center_W, const Matrix& R_WO);

  /// Safety factor eta per obstacle axis (Eq. 21), each >= 1.
  const Vector& safety_factor() const { return eta_; }
  /// @throws std::invalid_argument unless every eta_i is finite and >= 1.
  void set_safety_factor(const Vector& eta);
  /// Same eta on every axis.
  /// @throws std::invalid_argument unless eta is finite and >= 1.
  void set_safety_factor(double eta);

  /// Reactivity rho > 0 (Eq. 22).
  double reactivity() const { return rho_; }
  /// @throws std::invalid_argument unless rho is finite and > 0.
  void set_reactivity(double rho);

  /// Tail effect kept (kappa = 1, the default) or removed (kappa = 0, Eq. 23).
  bool tail_effect() const { return tail_effect_; }
  void set_tail_effect(bool keep) { tail_effect_ = keep; }

  /// Obstacle velocity v_o in W (scene units per second); zero = quasi-static.
  const Vector& velocity() const { return velocity_; }
  /// @throws std::invalid_argument on a wrong size or non-finite entry.
  void set_velocity(const Vector& v_W);

  /// Identifies the obstacle's shape, eta and rho: equal revisions mean
  /// the same three (a copy keeps its original's; construction and every
  /// set_safety_factor or set_reactivity draw a new, never reused value).
  /// Lets the Modulator keep per-obstacle data derived from them.
  std::uint64_t revision() const { return revision_; }

  /// x~ = R^T (x - c) ./ eta, the scaled position in O (Table 1, a.1).
  Vector ScaledLocal(const Vector& x_W) const;

  /// True if eta is applied as Shape::InflatedCopy(eta) rather than as the
  /// scaling x~ of Eq. 21 (see the class comment).
  bool uses_inflated_copy() const { return inflated_ != nullptr; }

  /// Gamma(x~) of the inflated obstacle, clamped to kGammaMax.
  double Gamma(const Vector& x_W) const;

  /// Gamma(x~) and the unnormalised world-frame normal n(x) (see above).
  /// Where the gradient overflows, a positive multiple of n is returned.
  double GammaAndNormal(const Vector& x_W, Vector* n_W) const;

 private:
  std::unique_ptr<Shape> shape_;
  std::string name_;
  Vector center_;
  Matrix rotation_;
  Vector eta_;
  Vector inv_eta_;
  // Shape::InflatedCopy(eta_) when the scaling does not contain the shape
  // (then evaluated with scale 1), else null; inv_scale_ is what multiplies
  // R^T (x - c) before the evaluated shape sees it (inv_eta_ or ones).
  std::unique_ptr<Shape> inflated_;
  Vector inv_scale_;
  double rho_ = 1.0;
  std::uint64_t revision_ = 0;
  bool tail_effect_ = true;
  Vector velocity_;
  // Quadratic-form fast path (see the class comment).
  bool quadratic_ = false;
  Vector quadratic_weights_;
  Matrix Q_;
  void UpdateQuadraticForm();
  const Shape& evaluated_shape() const {
    return inflated_ ? *inflated_ : *shape_;
  }
  Vector EvaluatedLocal(const Vector& x_W) const;
};

extern template class Obstacle<2>;
extern template class Obstacle<3>;
extern template class Obstacle<Eigen::Dynamic>;

/// The same obstacle with compile-time dimension `To` (e.g. an
/// Obstacle<Eigen::Dynamic> read from a scene file into an Obstacle<2> for
/// the fixed-size hot path, or back). Deep copy; not a hot path.
/// @throws std::invalid_argument if the obstacle's dimension does not fit To.
template <int To, int From>
Obstacle<To> ConvertObstacle(const Obstacle<From>& from) {
  Obstacle<To> to(from.shape().Clone());
  to.set_name(from.name());
  const typename Obstacle<To>::Vector center = from.center();
  const typename Obstacle<To>::Matrix rotation = from.rotation();
  to.SetPose(center, rotation);
  const typename Obstacle<To>::Vector eta = from.safety_factor();
  to.set_safety_factor(eta);
  to.set_reactivity(from.reactivity());
  to.set_tail_effect(from.tail_effect());
  const typename Obstacle<To>::Vector velocity = from.velocity();
  to.set_velocity(velocity);
  return to;
}

/// ConvertObstacle applied to each obstacle of a list, in order.
/// @throws std::invalid_argument as ConvertObstacle.
template <int To, int From>
std::vector<Obstacle<To>> ConvertObstacles(
    const std::vector<Obstacle<From>>& from) {
  std::vector<Obstacle<To>> to;
  to.reserve(from.size());
  for (const Obstacle<From>& obstacle : from) {
    to.push_back(ConvertObstacle<To>(obstacle));
  }
  return to;
}

}  // namespace dsavoid
