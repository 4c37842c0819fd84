#include "cli/nominal.h"

#include <string>

namespace dsavoid {

void CheckNominalSupported(const Scene& scene) {
  if (scene.ds.type != DsType::kLinear) {
    throw SceneError(scene.source_path, "ds.type",
                     std::string("'") + DsTypeName(scene.ds.type) +
                         "' is not supported by this command yet (only "
                         "linear)");
  }
}

Eigen::VectorXd EvaluateNominal(const Scene& scene, double /*t*/,
                                const Eigen::VectorXd& x) {
  CheckNominalSupported(scene);
  return -(scene.ds.matrix * (x - scene.ds.target));
}

}  // namespace dsavoid
