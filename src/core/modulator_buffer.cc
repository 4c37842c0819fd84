#include "dsavoid/core/modulator_buffer.h"

#include <utility>

namespace dsavoid {

template <int D>
void ModulatorBuffer<D>::Publish(std::vector<Obstacle<D>> obstacles,
                                 const ModulationOptions& options) {
  Publish(Modulator<D>(std::move(obstacles), options));
}

template class ModulatorBuffer<2>;
template class ModulatorBuffer<3>;
template class ModulatorBuffer<Eigen::Dynamic>;

}  // namespace dsavoid
