#pragma once
/// @file
/// Builds the evaluable nominal DS of a scene's `ds` key.

#include <memory>

#include "dsavoid/io/scene.h"
#include "dsavoid/sim/dynamics.h"

namespace dsavoid {

/// The Dynamics described by `spec` (see DsSpec and the scene format in
/// scene.h) in dimension `dimension`:
/// - `linear`: LinearDynamics(spec.matrix, target);
/// - `expression`: ExpressionDynamics(spec.expressions, target), each
///   formula parsed once by muParser;
/// - `limit_cycle`: LimitCycleDynamics(spec.radius, spec.speed, target), the
///   target being the cycle's centre;
/// - `gmr`: GmrDynamics(spec.priors, spec.means, spec.covariances, target).
/// An empty `spec.target` means the origin.
/// @throws DynamicsError whose field is a path below the scene's top level,
///   e.g. `ds.expressions[1]: muParser: Unexpected operator "+" found at
///   position 3 in "x1 ++"`, `ds.covariances[0]: must be positive definite
///   (Cholesky failed)`, `ds.target: needs 2 numbers, got 3`.
std::unique_ptr<Dynamics> MakeDynamics(const DsSpec& spec, int dimension);

}  // namespace dsavoid
