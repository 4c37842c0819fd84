#pragma once
/// @file
/// Obstacles in YAML: one obstacle mapping (the entry format of a scene's
/// `obstacles:` list, of an obstacles file and of the object library), a
/// list of them, and an obstacles file (`dimension:` and `obstacles:`), read
/// and written.
///
/// ```yaml
/// name: blob              # optional, non-empty
/// center: [0, 0]          # d numbers, world frame
/// orientation: 0.0        # optional, default identity: R_WO, the rotation
///                         # of the obstacle frame O in the world frame W.
///                         # 2-D: radians; 3-D: quaternion [w, x, y, z];
///                         # any d: a rotation matrix as a list of d rows
/// shape: {type: sphere, radius: 1}    # shape_yaml.h
/// safety_factor: 1.0      # optional eta, scalar or d numbers, >= 1
/// reactivity: 1.0         # optional rho > 0, default 1
/// tail_effect: true       # optional, default true (kappa = 1)
/// velocity: [0, 0]        # optional, default zero
/// ```
///
/// Every key is checked (an unknown or repeated key is an error); every
/// error is a YamlError `<file>: <field path>: <problem>`.
///
/// Writing gives the shortest decimal form of every number that reads back
/// exactly, so center, shape, safety_factor, reactivity, tail_effect,
/// velocity and name read back bit for bit; the orientation is written in
/// the readable form above (an angle in 2-D, a unit quaternion in 3-D, rows
/// otherwise) and reads back to within rounding (|dR| ~ 1e-16).
///
/// This header keeps yaml-cpp out: the node-level functions take the
/// YamlField and YAML::Emitter of yaml_field.h / yaml-cpp, which their
/// callers include.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "dsavoid/core/obstacle.h"
#include "dsavoid/io/yaml_error.h"

namespace YAML {
class Emitter;
}  // namespace YAML

namespace dsavoid {

class YamlField;

/// Reads one obstacle mapping of dimension `dimension` (2..16). An absent
/// `name` leaves the name empty.
/// @throws YamlError naming the field (unknown or repeated key, missing
///   center or shape, wrong length, value out of range, non-finite number,
///   invalid rotation).
Obstacle<Eigen::Dynamic> ObstacleFromYaml(const YamlField& field,
                                          int dimension);

/// Reads a YAML list of obstacle mappings, in order.
/// @throws YamlError as ObstacleFromYaml, or if `list` is not a list.
std::vector<Obstacle<Eigen::Dynamic>> ObstacleListFromYaml(
    const YamlField& list, int dimension);

/// Emits `obstacle` as one block mapping (the keys above, all written;
/// `name` only if non-empty).
/// @throws std::invalid_argument if the shape type has no YAML form.
void EmitObstacle(const Obstacle<Eigen::Dynamic>& obstacle, YAML::Emitter* out);

/// Parses one obstacle mapping from `yaml_text`; `source_name` stands for
/// the file in messages.
/// @throws YamlError as ObstacleFromYaml, or on a YAML syntax error.
Obstacle<Eigen::Dynamic> ParseObstacle(const std::string& yaml_text,
                                       const std::string& source_name,
                                       int dimension);

/// `obstacle` as a YAML document holding one obstacle mapping, readable back
/// by ParseObstacle.
/// @throws std::invalid_argument if the shape type has no YAML form.
std::string ObstacleToYaml(const Obstacle<Eigen::Dynamic>& obstacle);

/// Parses an obstacles document (top-level `obstacles:` list, optional
/// `dimension:`). `dimension` > 0 requires that dimension; 0 takes it from
/// the `dimension` key or else the first obstacle's center. Unnamed
/// obstacles keep an empty name.
/// @throws YamlError on any problem, naming `source_name`.
std::vector<Obstacle<Eigen::Dynamic>> ParseObstacles(
    const std::string& yaml_text, const std::string& source_name,
    int dimension = 0);

/// Reads an obstacles file (see ParseObstacles); unnamed obstacles are
/// named `obstacle<k>`, k their index in the file.
/// @throws YamlError on any problem (missing file included), naming `path`.
std::vector<Obstacle<Eigen::Dynamic>> LoadObstacles(const std::string& path,
                                                    int dimension = 0);

/// The obstacles document (`dimension:` and `obstacles:`), readable back by
/// ParseObstacles / LoadObstacles / a scene's `obstacles_file`.
/// @throws std::invalid_argument if obstacles have different dimensions or a
///   shape type has no YAML form.
std::string ObstaclesToYaml(
    const std::vector<Obstacle<Eigen::Dynamic>>& obstacles);

/// Writes ObstaclesToYaml atomically (temp file in the same folder, then
/// rename): `path` is either untouched or complete.
/// @throws InputError if the file cannot be written;
///   std::invalid_argument as ObstaclesToYaml.
void SaveObstacles(const std::string& path,
                   const std::vector<Obstacle<Eigen::Dynamic>>& obstacles);

}  // namespace dsavoid
