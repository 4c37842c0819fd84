#pragma once
/// @file
/// The equilibrium points that the modulation creates on obstacle
/// boundaries in 2-D (paper Sec. 4, Eq. 20 and Fig. 4): the saddle points
/// and local minima where Algorithm 1 is needed.
///
/// On the (inflated) boundary of obstacle k, Gamma_k = 1, so omega_k = 1,
/// omega_i = 0 for every other obstacle (Eq. 25), lambda_1 = 0 (with the
/// tail effect, or when f flows into the obstacle) and the modulated
/// velocity is lambda_t (t^T f) t (Table 1): it vanishes exactly where the
/// nominal f is normal to the boundary (Eq. 20). Such a point is
/// - a *local minimum* if f points into the obstacle (n^T f < 0, the
///   boundary attracts) and the tangential flow t^T f converges onto it
///   along the boundary (Fig. 4b, (-3, 0));
/// - a *saddle* if exactly one of the two directions attracts (Fig. 4a:
///   (-3, 0) attracts across the boundary and repels along it; (1, 0)
///   repels across and attracts along);
/// - a *source* if both repel.
/// With kappa = 0 (no tail effect) and n^T f >= 0 the modulated velocity is
/// f itself (lambda_1 = 1), so no equilibrium is reported there.

#include <vector>

#include <Eigen/Core>

#include "dsavoid/core/obstacle.h"
#include "dsavoid/sim/dynamics.h"

namespace dsavoid {

/// Kind of a boundary equilibrium (see the file comment).
enum class BoundaryEquilibriumKind { kMinimum, kSaddle, kSource };

/// "minimum", "saddle" or "source".
const char* BoundaryEquilibriumKindName(BoundaryEquilibriumKind kind);

/// One equilibrium of the modulated DS on an obstacle boundary.
struct BoundaryEquilibrium {
  /// The point in W, on the inflated boundary (|Gamma - 1| <= 1e-9).
  Eigen::Vector2d x_W;
  /// Index of the obstacle in the list passed in.
  int obstacle = 0;
  BoundaryEquilibriumKind kind = BoundaryEquilibriumKind::kSaddle;
  /// n^T f / |f| at x (outward unit normal n): -1 flows straight in.
  double normal_flow = 0.0;
};

/// Settings of FindBoundaryEquilibria.
struct BoundaryEquilibriaOptions {
  /// Boundary points sampled per obstacle (rays from its centre at equal
  /// angles), >= 8. A pair of equilibria closer than 2 pi / samples in
  /// angle can be missed.
  int samples = 1440;
  /// Time t in s at which the (possibly non-autonomous) DS is evaluated.
  double time = 0.0;

  /// True if samples >= 8 and time is finite; otherwise `why` (if non-null)
  /// says what is wrong (`samples must be >= 8, got 4`).
  bool IsValid(std::string* why) const;
};

/// Every equilibrium of the modulated DS xdot = M(x) f(t, x) on the
/// boundaries of `obstacles` (2-D, static), sorted by obstacle then angle
/// about its centre. Each obstacle's boundary is found along rays from its
/// centre (which must lie inside it: the shapes of the core are star-shaped
/// about it); boundary points inside another obstacle are skipped, and so
/// are points where f = 0 (an attractor on the boundary).
/// @throws std::invalid_argument if `dynamics` is not 2-D, or
///   `FindBoundaryEquilibria: options: <why>` unless options.IsValid.
std::vector<BoundaryEquilibrium> FindBoundaryEquilibria(
    const Dynamics& dynamics, const std::vector<Obstacle<2>>& obstacles,
    const BoundaryEquilibriaOptions& options = {});

}  // namespace dsavoid
