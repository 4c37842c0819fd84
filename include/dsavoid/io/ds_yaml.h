#pragma once
/// @file
/// The `ds` key of the YAML files (scene files, stream scenes' `robot.ds`):
/// the nominal dynamical system as a DsSpec (scene.h documents the types
/// and their keys). One reader for every file that names a DS.

#include "dsavoid/io/scene.h"
#include "dsavoid/io/yaml_field.h"

namespace dsavoid {

/// Reads `field` (a mapping with `type` and that type's keys) as the DS of
/// a `dimension`-D system.
/// @throws YamlError naming the field: not a mapping, unknown type or key,
///   wrong sizes, non-finite numbers, bad GMR covariances.
DsSpec ReadDsSpec(const YamlField& field, int dimension);

}  // namespace dsavoid
