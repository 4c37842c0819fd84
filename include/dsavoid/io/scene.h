#pragma once
/// @file
/// The scene file (YAML, v1): dimension, nominal dynamical system, obstacles,
/// modulation options and simulation settings, parsed into plain structs.
///
/// Format (every key is checked; an unknown key at any level is an error):
///
/// ```yaml
/// version: 1                  # optional; only 1 is accepted
/// description: "Fig. 4a"      # optional free text
/// dimension: 2                # d, 2 <= d <= 16
/// ds: {type: linear, target: [3, 0], gain: [1, 1]}
/// obstacles_file: obstacles.yaml   # optional, relative to this file;
///                                  # a string or a list of strings
/// obstacles:                  # optional inline list, after the file's
///   - name: blob              # optional, default "obstacle<k>" (k = index
///                             # in the combined list, from 0)
///     center: [0, 0]          # d numbers
///     orientation: 0.0        # optional, default identity. 2-D: radians;
///                             # 3-D: quaternion [w, x, y, z]; any d: a
///                             # rotation matrix as a list of d rows
///     shape: {type: superellipsoid, axes: [1, 2], powers: [1, 1],
///             axes_negative: [3, 2], powers_negative: [2, 1]}
///     safety_factor: 1.0      # optional eta, scalar or d numbers, >= 1
///     reactivity: 1.0         # optional rho > 0, default 1
///     tail_effect: true       # optional, default true (kappa = 1)
///     velocity: [0, 0]        # optional, default zero
/// modulation:                 # optional
///   relevance_threshold: 0.0  # sigma >= 0, default 0
///   interior_policy: escape_normal   # escape_normal | clamp
/// simulation:                 # optional (see SimulationOptions)
///   dt: 0.01
///   duration: 20
///   integrator: rk4           # euler | rk4
///   starts: [[-6, 0], [-6, 1.5]]
///   tolerance: 0.01
///   max_halvings: 6           # 0..20: RK4 step splitting (0: off)
///   escape: {enabled: true, alpha: 0.5}   # Algorithm 1; optional keys
///                             # stall_speed_ratio, stall_gamma,
///                             # resume_speed_ratio, stall_window,
///                             # chatter_ratio (see EscapeOptions)
/// ```
///
/// `ds` by type (see DsSpec): `linear` {target, gain | matrix; default
/// gain 1};
/// `expression` {expressions: [one string per component], target};
/// `limit_cycle` {target, radius, speed}; `gmr` {priors, means,
/// covariances, target}. `target` is optional everywhere (default: origin).
///
/// Obstacles are read by obstacle_yaml.h (which also writes them), shapes by
/// shape_yaml.h (sphere {radius}, superellipsoid {axes, powers,
/// axes_negative, powers_negative}, ...). An obstacles file holds
/// `obstacles:` (same list format) and optionally `dimension:`; see
/// LoadObstacles and SaveObstacles in obstacle_yaml.h.
///
/// All numbers must be finite numbers (`.nan`, `.inf`, strings are errors
/// naming the field). Every error is a YamlError whose message reads
/// `<file>: <field path>: <problem>`.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dsavoid/core/modulator.h"
#include "dsavoid/core/obstacle.h"
#include "dsavoid/io/input_error.h"
#include "dsavoid/io/yaml_error.h"
#include "dsavoid/io/simulation_options.h"

namespace dsavoid {

/// Type of the nominal dynamical system f(t, x) (issue 3).
enum class DsType {
  kLinear,      ///< f = -A (x - target).
  kExpression,  ///< One formula per component in x1..xd and t.
  kLimitCycle,  ///< The stable limit cycle of paper Fig. 3c.
  kGmr,         ///< SEDS-form Gaussian mixture regression over [x; xdot].
};

/// The scene-file name of a DsType: "linear", "expression", "limit_cycle",
/// "gmr".
const char* DsTypeName(DsType type);

/// The nominal DS as parsed and size-checked data; building the evaluable
/// DS is the sim stage's job. Only the members of `type` are filled.
struct DsSpec {
  DsType type = DsType::kLinear;

  /// Attractor (linear, gmr offset) or centre (limit_cycle), size d.
  /// The origin when the key is absent (`target_given` = false).
  Eigen::VectorXd target;
  bool target_given = false;

  /// linear: A (d x d), from `matrix` (list of d rows of d numbers) or
  /// `gain` (scalar or d numbers: A = diag(gain)); at most one is given,
  /// and without either A = I (gain 1: the paper's xdot = -(x - x*)).
  Eigen::MatrixXd matrix;

  /// expression: d non-empty formulas in x1..xd and t (muParser syntax,
  /// checked by the sim stage).
  std::vector<std::string> expressions;

  /// limit_cycle: cycle radius (> 0, scene units) and angular speed
  /// (rad/s, non-zero; its sign sets the direction of rotation). Default
  /// 1 and 1: the unit cycle of Fig. 3c.
  double radius = 1.0;
  double speed = 1.0;

  /// gmr, K components over [x; xdot] (2d): priors (K, each > 0), means
  /// (K x 2d, one row per component), covariances (K matrices 2d x 2d,
  /// symmetric positive definite; YAML: K lists of 2d rows).
  Eigen::VectorXd priors;
  Eigen::MatrixXd means;
  std::vector<Eigen::MatrixXd> covariances;
};

/// The `simulation` key: the settings (see simulation_options.h, same
/// defaults) and the start states.
struct SimulationSpec {
  SimulationOptions options;
  std::vector<Eigen::VectorXd> starts;  ///< Start states, each size d.
};

/// A parsed scene.
struct Scene {
  /// The file as given to LoadScene (or the source name of ParseScene).
  std::string source_path;
  std::string description;
  int dimension = 0;
  DsSpec ds;
  /// Obstacles of `obstacles_file` first, then the inline ones, in order.
  std::vector<Obstacle<Eigen::Dynamic>> obstacles;
  ModulationOptions modulation;
  std::optional<SimulationSpec> simulation;
};

/// Throws unless options.IsValid: YamlError(file, "simulation.<field>",
/// problem), e.g. `scene.yaml: simulation.escape.alpha: must be finite and
/// > 0, got 0`. What the scene reader checks the `simulation` key with.
/// @throws YamlError as said.
void CheckSimulationOptions(const SimulationOptions& options,
                            const std::string& file);

/// Reads and validates a scene file; `obstacles_file` paths are resolved
/// relative to the folder of `path`.
/// @throws YamlError on any problem (missing file, YAML syntax, unknown
///   key, wrong length, value out of range, non-finite number, ...).
Scene LoadScene(const std::string& path);

/// Parses scene YAML text; `source_name` is used in error messages and as
/// `source_path`, and its folder resolves `obstacles_file`.
/// @throws YamlError as LoadScene.
Scene ParseScene(const std::string& yaml_text, const std::string& source_name);

}  // namespace dsavoid
