#pragma once
/// @file
/// Hand-over of obstacle sets from a producer thread (perception, the world
/// model) to the control thread, which must neither allocate nor wait: a
/// lock-free triple buffer of Modulators.

#include <atomic>
#include <cstdint>
#include <vector>

#include "dsavoid/core/modulator.h"

namespace dsavoid {

/// A single-producer, single-consumer triple buffer of Modulator<D>.
///
/// Three slots: the consumer's `front` (the Modulator the control thread
/// evaluates), the producer's `back` (where the next obstacle set is built)
/// and a shared `middle`, whose index is exchanged atomically together with
/// a "fresh" flag. Publish() moves a complete Modulator into `back` and
/// swaps `back` with `middle`; Acquire() swaps `front` with `middle` only if
/// the middle is fresh. Hence
/// - the consumer never waits (Acquire is one atomic load, plus one
///   exchange when a new set is there) and never allocates or frees: the
///   Modulator it gives up is destroyed later by the producer, when Publish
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
  explicit ModulatorBuffer(const Modulator<D>& initial);

  ModulatorBuffer(const ModulatorBuffer&) = delete;
  ModulatorBuffer& operator=(const ModulatorBuffer&) = delete;

  /// Producer thread: makes `next` the newest obstacle set. Destroys the
  /// Modulator left in the reused slot (on this thread). Never blocks.
  void Publish(Modulator<D> next);

  /// Producer thread: Publish(Modulator<D>(obstacles, options)).
  /// @throws std::invalid_argument as the Modulator constructor; nothing is
  ///   published then.
  void Publish(std::vector<Obstacle<D>> obstacles,
               const ModulationOptions& options = {});

  /// Consumer thread: switches to the newest published set, if there is one
  /// not yet acquired (then `*changed` = true), and returns the current
  /// Modulator. Wait-free; allocates and frees nothing.
  const Modulator<D>& Acquire(bool* changed = nullptr);

  /// Consumer thread: the Modulator of the last Acquire (the initial one
  /// before any). Allocates nothing.
  const Modulator<D>& current() const { return slots_[front_]; }

  /// Consumer thread: the number of sets the consumer has switched to.
  std::uint64_t acquired() const { return acquired_; }

 private:
  static constexpr std::uint8_t kIndex = 3;
  static constexpr std::uint8_t kFresh = 4;

  Modulator<D> slots_[3];
  // Index of the middle slot, | kFresh if it holds a set not yet acquired.
  std::atomic<std::uint8_t> middle_{1};
  std::uint8_t front_ = 0;  // consumer-owned
  std::uint8_t back_ = 2;   // producer-owned
  std::uint64_t acquired_ = 0;
};

extern template class ModulatorBuffer<2>;
extern template class ModulatorBuffer<3>;
extern template class ModulatorBuffer<Eigen::Dynamic>;

}  // namespace dsavoid
