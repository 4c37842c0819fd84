#pragma once
// The nominal dynamical system f(t, x) of a scene, for the CLI.
//
// The one call site through which `dsavoid field` evaluates the scene's
// nominal DS. It supports `linear` (f = -A (x - target)) until the sim stage
// provides every DS type; then this function forwards to it.

#include <Eigen/Core>

#include "dsavoid/io/scene.h"

namespace dsavoid {

/// Throws SceneError on `ds.type` unless EvaluateNominal supports the type.
void CheckNominalSupported(const Scene& scene);

/// f(t, x) of the scene's DS at time `t` (s) and state `x` (size d).
/// @throws SceneError as CheckNominalSupported.
Eigen::VectorXd EvaluateNominal(const Scene& scene, double t,
                                const Eigen::VectorXd& x);

}  // namespace dsavoid
