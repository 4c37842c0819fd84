#pragma once
/// @file
/// The modulated field of a scene at many points at once, spread over
/// threads (TBB): what `dsavoid field` and the Python `Scene.field` use.

#include <Eigen/Core>

#include "dsavoid/core/modulator.h"
#include "dsavoid/io/scene.h"
#include "dsavoid/sim/dynamics.h"

namespace dsavoid {

/// Where a batch writes. Every array holds one point per column, column
/// major: `modulated` and `nominal` are d x N (the memory of a row-major
/// N x d array, i.e. a C-order NumPy (N, d) array), `gamma_min` has N
/// entries. `modulated` is required; a null `nominal` or `gamma_min` is not
/// written. The arrays must not overlap the points.
struct FieldBatchOutput {
  double* modulated = nullptr;  ///< xdot of Table 1 in W, d x N.
  double* nominal = nullptr;    ///< f(t, x) in W, d x N, or null.
  double* gamma_min = nullptr;  ///< min_k Gamma_k(x), N, or null.
  /// Doubles from one point's entries to the next's in all three arrays;
  /// 0 = packed (d for the velocities, 1 for gamma_min). E.g. 3d + 1 with
  /// the three pointers into the columns of one (3d + 1) x N table whose
  /// column j is point j's row of `dsavoid field`'s output.
  Eigen::Index stride = 0;
};

/// Options of a batch.
struct FieldBatchOptions {
  /// Threads used at most; 0 = TBB's default (every core). Results do not
  /// depend on it: each point is computed exactly as Modulator::Modulate
  /// computes it alone.
  int max_threads = 0;
};

/// What a batch found besides the values.
struct FieldBatchResult {
  /// Index (column) of the first point where the nominal velocity is not
  /// finite, -1 if none. The outputs of every such point are NaN (its
  /// nominal velocity as evaluated); the others are complete.
  Eigen::Index first_nonfinite_nominal = -1;

  bool ok() const { return first_nonfinite_nominal < 0; }
};

/// Evaluates, at every column x_j of `points_W` (d x N), the nominal
/// velocity f_j = f(t, x_j), the modulated velocity
/// xdot_j = modulator.Modulate(x_j, f_j).velocity (Eq. 27) and
/// Gamma_min(x_j), bit for bit as a serial loop over Modulate would.
///
/// Chunks of points run on TBB threads; each thread copies the modulator
/// and clones the dynamics once (neither may be evaluated from two threads
/// at once), then evaluates its points with no allocation per point.
/// @throws std::invalid_argument if points_W has not d = dimension rows,
///   an entry of points_W is not finite (naming the first such column),
///   the dimensions of modulator and dynamics differ, `out.modulated` is
///   null or options.max_threads < 0.
template <int D>
FieldBatchResult EvaluateFieldBatch(
    const Modulator<D>& modulator, const Dynamics& dynamics, double t,
    const Eigen::Ref<const Eigen::MatrixXd>& points_W,
    const FieldBatchOutput& out, const FieldBatchOptions& options = {});

/// EvaluateFieldBatch with the scene's obstacles, modulation options and
/// nominal DS `dynamics` (e.g. MakeSceneDynamics(scene)), with the
/// fixed-size Modulator<2> or <3> when the scene's dimension allows.
/// @throws std::invalid_argument as EvaluateFieldBatch.
FieldBatchResult EvaluateSceneField(
    const Scene& scene, const Dynamics& dynamics, double t,
    const Eigen::Ref<const Eigen::MatrixXd>& points_W,
    const FieldBatchOutput& out, const FieldBatchOptions& options = {});

extern template FieldBatchResult EvaluateFieldBatch<2>(
    const Modulator<2>&, const Dynamics&, double,
    const Eigen::Ref<const Eigen::MatrixXd>&, const FieldBatchOutput&,
    const FieldBatchOptions&);
extern template FieldBatchResult EvaluateFieldBatch<3>(
    const Modulator<3>&, const Dynamics&, double,
    const Eigen::Ref<const Eigen::MatrixXd>&, const FieldBatchOutput&,
    const FieldBatchOptions&);
extern template FieldBatchResult EvaluateFieldBatch<Eigen::Dynamic>(
    const Modulator<Eigen::Dynamic>&, const Dynamics&, double,
    const Eigen::Ref<const Eigen::MatrixXd>&, const FieldBatchOutput&,
    const FieldBatchOptions&);

}  // namespace dsavoid
