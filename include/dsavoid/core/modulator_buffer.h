#pragma once
/// @file
/// Hand-over of obstacle sets from a producer thread (perception, the world
/// model) to the control thread, which must neither allocate nor wait: a
/// lock-free triple buffer of Modulators.

#include <cstdint>
#include <utility>
#include <vector>

#include "dsavoid/core/modulator.h"
#include "dsavoid/core/triple_buffer.h"

namespace dsavoid {

/// A single-producer, single-consumer triple buffer of Modulator<D>
/// (TripleBuffer<Modulator<D>>, whose comment gives the guarantees).
///
/// Three slots: the consumer's `front` (the Modulator the control thread
/// evaluates), the producer's `back` (where the next obstacle set is built)
/// and a shared `middle`, exchanged atomically. Hence
/// - the consumer never waits and never allocates or frees: the Modulator
///   it gives up is destroyed later by the producer, when Publish
///   overwrites that slot;
/// - the consumer always sees a whole obstacle set (every obstacle, the
///   options and the per-obstacle scratch of one Publish), never a mix;
/// - sets published faster than the consumer acquires them are skipped:
///   Acquire returns the newest, which is what a controller wants of a
///   perceived scene.
///
/// The obstacle count may change from one set to the next (each Modulator
/// owns scratch sized for its own obstacles). Publish allocates (on the
/// producer's thread). Exactly one thread may call Publish and exactly one
/// (possibly another) may call Acquire and current(); the Modulator that
/// Acquire returns stays valid and unchanged until that thread's next
/// Acquire.
template <int D>
class ModulatorBuffer {
 public:
  /// All three slots start as copies of `initial` (the obstacle set the
  /// controller uses until the first Publish; may have no obstacles).
  explicit ModulatorBuffer(const Modulator<D>& initial) : buffer_(initial) {}

  ModulatorBuffer(const ModulatorBuffer&) = delete;
  ModulatorBuffer& operator=(const ModulatorBuffer&) = delete;

  /// Producer thread: makes `next` the newest obstacle set. Destroys the
  /// Modulator left in the reused slot (on this thread). Never blocks.
  void Publish(Modulator<D> next) { buffer_.Publish(std::move(next)); }

  /// Producer thread: Publish(Modulator<D>(obstacles, options)).
  /// @throws std::invalid_argument as the Modulator constructor; nothing is
  ///   published then.
  void Publish(std::vector<Obstacle<D>> obstacles,
               const ModulationOptions& options = {});

  /// Consumer thread: switches to the newest published set, if there is one
  /// not yet acquired (then `*changed` = true), and returns the current
  /// Modulator. Wait-free; allocates and frees nothing.
  const Modulator<D>& Acquire(bool* changed = nullptr) {
    return buffer_.Acquire(changed);
  }

  /// Consumer thread: the Modulator of the last Acquire (the initial one
  /// before any). Allocates nothing.
  const Modulator<D>& current() const { return buffer_.current(); }

  /// Consumer thread: the number of sets the consumer has switched to.
  std::uint64_t acquired() const { return buffer_.acquired(); }

 private:
  TripleBuffer<Modulator<D>> buffer_;
};

extern template class ModulatorBuffer<2>;
extern template class ModulatorBuffer<3>;
extern template class ModulatorBuffer<Eigen::Dynamic>;

}  // namespace dsavoid
