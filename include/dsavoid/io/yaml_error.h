#pragma once
/// @file
/// YamlError, the one error type of every YAML config file (scene, obstacles,
/// perception settings), thrown by the YAML helpers of yaml_field.h and the
/// readers built on them. A header of its own so that the readers' public
/// headers (scene.h, obstacle_yaml.h, perception_config.h) need not include
/// yaml-cpp.

#include "dsavoid/io/input_error.h"

namespace dsavoid {

/// A bad YAML config file. Message: `<file>: <field path>: <problem>`, e.g.
/// `scene.yaml: obstacles[1].safety_factor: must be >= 1, got 0.5`;
/// file(), field() and problem() give the parts (see InputError).
class YamlError : public InputError {
 public:
  using InputError::InputError;
};

}  // namespace dsavoid
