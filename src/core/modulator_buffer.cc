#include "dsavoid/core/modulator_buffer.h"

#include <utility>

namespace dsavoid {

template <int D>
ModulatorBuffer<D>::ModulatorBuffer(const Modulator<D>& initial)
    : slots_{initial, initial, initial} {}

template <int D>
void ModulatorBuffer<D>::Publish(Modulator<D> next) {
  slots_[back_] = std::move(next);
  // release: the consumer that takes this slot sees the whole Modulator;
  // acquire: the slot handed back is no longer read by the consumer.
  const std::uint8_t previous = middle_.exchange(
      static_cast<std::uint8_t>(back_ | kFresh), std::memory_order_acq_rel);
  back_ = previous & kIndex;
}

template <int D>
void ModulatorBuffer<D>::Publish(std::vector<Obstacle<D>> obstacles,
                                 const ModulationOptions& options) {
  Publish(Modulator<D>(std::move(obstacles), options));
}

template <int D>
const Modulator<D>& ModulatorBuffer<D>::Acquire(bool* changed) {
  const bool fresh = (middle_.load(std::memory_order_relaxed) & kFresh) != 0;
  if (fresh) {
    const std::uint8_t previous =
        middle_.exchange(front_, std::memory_order_acq_rel);
    front_ = previous & kIndex;
    ++acquired_;
  }
  if (changed != nullptr) *changed = fresh;
  return slots_[front_];
}

template class ModulatorBuffer<2>;
template class ModulatorBuffer<3>;
template class ModulatorBuffer<Eigen::Dynamic>;

}  // namespace dsavoid
