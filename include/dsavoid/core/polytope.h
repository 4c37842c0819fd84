#pragma once
/// @file
/// Smooth (C1) convex envelope of a convex polytope given by its planes: the
/// shape of the convex-hull fallback of the perception stage (issue 4), in
/// any dimension.

#include <memory>
#include <string>

#include <Eigen/Core>

#include "dsavoid/core/shape.h"

namespace dsavoid {

/// Default `smoothing` of Polytope: the envelope lies within 5 % of the
/// polytope (in the gauge, see Polytope).
inline constexpr double kDefaultPolytopeSmoothing = 0.05;
/// Smallest accepted `smoothing`: below it the rounded edges are sharper
/// than double rounding of c_j . x - 1 can resolve reliably.
inline constexpr double kMinPolytopeSmoothing = 1e-4;

/// A convex polytope P = {x : n_j . x <= b_j, j = 1..m} in the shape frame
/// S, with the reference point (origin) strictly inside (b_j > 0) and P
/// bounded, wrapped in a C1 convex boundary function whose level set
/// Gamma = 1 contains P.
///
/// Construction. With c_j = n_j / b_j, P's own gauge is
/// h(x) = max_j c_j . x (P = {h <= 1}), which has creases. For a smoothing
/// r > 0 take the squared-hinge penalty
///
///   psi(x) = sum_j max(0, c_j . x - 1)^2,
///
/// which is 0 on P, convex and C1, and the convex body Q = {psi <= r^2}.
/// Gamma is the squared gauge of Q:
///
///   Gamma(x) = gamma(x)^2,  gamma(x) = min{t > 0 : psi(x / t) <= r^2}.
///
/// Properties (the Shape contract):
/// - P is contained in Q = {Gamma <= 1} (psi = 0 on P), and Q is contained
///   in (1 + r) P (psi <= r^2 forces each c_j . x <= 1 + r), that is
///   h(x) / (1 + r) <= gamma(x) <= h(x) everywhere. The worst-case radial
///   inflation factor of the envelope over P is exactly 1 + r, reached at
///   the facets (each facet is pushed out by r b_j / |n_j|); near edges and
///   vertices it is smaller (a vertex where k facets meet moves out by about
///   r / sqrt(k) in the same units). Edges and vertices are rounded with a
///   radius of about r b_j / |n_j|.
/// - Convex: gamma is the gauge of a convex body with 0 inside; Gamma =
///   gamma^2 with gamma >= 0 is convex. Homogeneous of degree 2, so
///   Gamma(0) = 0 and Gamma grows strictly along every ray.
/// - C1: the boundary of Q is a level set of the C1 function psi with
///   grad psi . x >= psi(x) - psi(0) = r^2 > 0 on it, so gamma is C1 off the
///   origin (implicit function theorem) with
///     grad gamma = grad psi(p) / (grad psi(p) . p),  p = x / gamma(x),
///   and gamma^2 is C1 at the origin too.
///
/// Evaluation: along the ray, psi(s x) is piecewise quadratic in s, so
/// s = 1 / gamma is found exactly by adding the constraints in decreasing
/// order of c_j . x until the next one is inactive (only constraints with
/// c_j . x > h(x) / (1 + r) can be active). Cost O(k m d) for k active
/// constraints (k = 1 on a facet: one pass); no allocation; overflow-safe as
/// Superquadric (the point is rescaled first; Gamma clamped to kGammaMax;
/// a positive multiple of the gradient where its largest entry is outside
/// [1e-150, 1e150]). Gamma and GammaAndGradient throw
/// std::invalid_argument on vectors of the wrong size.
class Polytope final : public Shape {
 public:
  /// @param normals d x m matrix, column j = n_j (any non-zero length),
  ///   2 <= d <= 16, m >= d + 1, finite.
  /// @param offsets the m values b_j > 0 (the origin is strictly inside);
  ///   n_j / b_j must be finite.
  /// @param smoothing r, dimensionless (the relative inflation bound above),
  ///   kMinPolytopeSmoothing <= r <= 1.
  /// @throws std::invalid_argument on sizes or values out of range, or if
  ///   P is unbounded (the c_j do not positively span R^d).
  Polytope(const Eigen::MatrixXd& normals, const Eigen::VectorXd& offsets,
           double smoothing = kDefaultPolytopeSmoothing);

  /// The n_j, one per column (as given).
  const Eigen::MatrixXd& normals() const { return normals_; }
  /// The b_j (as given).
  const Eigen::VectorXd& offsets() const { return offsets_; }
  int num_planes() const { return static_cast<int>(offsets_.size()); }
  double smoothing() const { return smoothing_; }
  /// 1 + r: the envelope {Gamma <= 1} lies inside (1 + r) P.
  double inflation_bound() const { return 1.0 + smoothing_; }

  /// The polytope's own gauge h(x) = max_j n_j . x / b_j (P = {h <= 1}).
  /// @throws std::invalid_argument if x_S has the wrong size.
  double PlaneGauge(const Eigen::Ref<const Eigen::VectorXd>& x_S) const;

  std::string type_name() const override { return "polytope"; }
  double Gamma(const Eigen::Ref<const Eigen::VectorXd>& x_S) const override;
  double GammaAndGradient(const Eigen::Ref<const Eigen::VectorXd>& x_S,
                          Eigen::Ref<Eigen::VectorXd> grad_S) const override;
  std::unique_ptr<Shape> Clone() const override;

  /// Null (Eq. 21's scaling inflates P exactly) when eta is isotropic or
  /// every n_j lies along an axis (a box). Otherwise the polytope with the
  /// same normals and smoothing and each offset moved out to
  ///
  ///   b_j' = b_j |n_j| / |n_j ./ eta|  (>= b_j, as |n_j ./ eta| <= |n_j|),
  ///
  /// which contains this envelope (c_j' = c_j b_j / b_j', so psi' <= psi) and
  /// equals the scaled copy of Eq. 21 for a face along axis i (b_j' =
  /// b_j eta_i); the scaled copy itself tilts the faces and can leave
  /// P's corners outside.
  /// @throws std::invalid_argument if eta has the wrong size.
  std::unique_ptr<Shape> InflatedCopy(
      const Eigen::VectorXd& eta) const override;

 private:
  // Gamma, and the gradient if `grad` is non-null (d entries).
  double Evaluate(const Eigen::Ref<const Eigen::VectorXd>& x_S,
                  double* grad) const;

  Eigen::MatrixXd normals_;
  Eigen::VectorXd offsets_;
  double smoothing_;
  // Row j = c_j = n_j / b_j.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> c_;
};

}  // namespace dsavoid
