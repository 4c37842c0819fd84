#pragma once
/// @file
/// The one interface behind which every obstacle shape lives: an analytic
/// boundary function Gamma (paper Sec. 3.2, Eqs. 8-11).

#include <memory>
#include <string>

#include <Eigen/Core>

namespace dsavoid {

/// Values of Gamma are clamped to this bound, so that no overflow reaches
/// the modulation (Gamma^(-1/rho) is then 0 to machine precision, and sums
/// of two clamped values stay finite).
inline constexpr double kGammaMax = 1e300;

/// A convex, C1 boundary function Gamma: R^d -> [0, kGammaMax] in the shape
/// frame S, whose origin is the obstacle's reference point xi_o.
///
/// Contract of every implementation (paper Sec. 3.2):
/// - Gamma(0) < 1; Gamma = 1 on the surface (Eq. 10), > 1 outside (Eq. 11);
/// - Gamma increases monotonically along every ray from the origin, and each
///   sublevel set {Gamma <= c} is convex;
/// - Gamma is C1.
///
/// Points are given in S, in the units of the scene (metres in Cartesian
/// space, radians in joint space). Implementations are immutable and
/// thread-safe; evaluation allocates nothing.
class Shape {
 public:
  virtual ~Shape() = default;

  /// The dimension d of the space the shape lives in.
  int dimension() const { return dimension_; }

  /// Type name as written in scene files, e.g. "sphere".
  virtual std::string type_name() const = 0;

  /// Gamma at `x_S` (size d, finite), clamped to kGammaMax.
  virtual double Gamma(const Eigen::Ref<const Eigen::VectorXd>& x_S) const = 0;

  /// Gamma at `x_S`, and its gradient dGamma/dx_S (Eqs. 12-13) written to
  /// `grad_S` (size d). Where the gradient overflows a double, a positive
  /// multiple of it is returned instead: the modulation only uses its
  /// direction. The gradient is zero only at the reference point.
  virtual double GammaAndGradient(const Eigen::Ref<const Eigen::VectorXd>& x_S,
                                  Eigen::Ref<Eigen::VectorXd> grad_S) const = 0;

  /// A deep copy.
  virtual std::unique_ptr<Shape> Clone() const = 0;

  /// True if Gamma(x) = sum_i w_i x_i^2 exactly (a sphere or ellipsoid);
  /// then `weights` (size d) receives w. Lets Obstacle evaluate Gamma as one
  /// quadratic form in world coordinates. Default: false.
  virtual bool QuadraticWeights(Eigen::Ref<Eigen::VectorXd> weights) const;

  /// A radial lower bound of Gamma, which lets the Modulator cull a far
  /// obstacle without evaluating it (docs/world_model.md, "Pre-filter"). If
  /// true, `radius` R > 0 bounds |x_S| on the surface Gamma = 1 and every
  /// x_S with |x_S| >= R has
  ///
  ///   Gamma(x_S) >= (|x_S| / R)^degree,   degree > 0.
  ///
  /// (For a shape positively homogeneous of degree q about its reference
  /// point, degree = q and the bound holds with R = max |x_S| on the
  /// surface.) Default: false, no bound known (never pre-filtered).
  virtual bool RadialLowerBound(double* radius, double* degree) const;

  /// The safety margin of Eq. 21 scales the shape frame, x~ = x ./ eta. That
  /// inflates the shape (the scaled copy contains it) for every eta >= 1
  /// when Gamma never decreases as one coordinate moves away from 0 within
  /// an orthant: true of the paper's shapes (spheres, ellipsoids,
  /// superellipsoids, piecewise or not, and superquadrics), and of any
  /// shape for an isotropic eta (its sublevel sets are convex around the
  /// origin). It is not true of a polytope with a face that is not along
  /// the frame's axes: a corner of it can stay outside the scaled copy
  /// (found by `dsavoid soak`, docs/reliability.md). Such a shape returns
  /// here a shape that contains it and is inflated by eta_i along axis i
  /// where that is defined; Obstacle then evaluates that shape at
  /// R^T (x - c), unscaled. Null (the default): Eq. 21's scaling inflates
  /// this shape. Not a hot path (allocates).
  /// @param eta size d, each entry finite and >= 1.
  /// @throws std::invalid_argument if eta has the wrong size.
  virtual std::unique_ptr<Shape> InflatedCopy(const Eigen::VectorXd& eta) const;

  /// The point t u on the surface Gamma = 1 along the ray through the unit
  /// direction `u_S`, found by bisection on t (exact to ~1e-12 relative).
  /// Used to draw and mesh envelopes; not a hot path.
  /// @throws std::invalid_argument if u_S has the wrong size or is zero.
  Eigen::VectorXd SurfacePoint(
      const Eigen::Ref<const Eigen::VectorXd>& u_S) const;

 protected:
  /// @throws std::invalid_argument unless 2 <= dimension <= 16.
  explicit Shape(int dimension);

 private:
  int dimension_;
};

}  // namespace dsavoid
