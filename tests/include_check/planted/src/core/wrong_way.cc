// Planted for the include_direction_catches_wrong_way test: the core may not
// include io, nor a third-party library other than Eigen.
#include "dsavoid/io/scene.h"
#include <yaml-cpp/yaml.h>
