#pragma once
/// @file
/// A lock-free single-producer, single-consumer triple buffer: hands whole
/// values (obstacle sets, world snapshots) from a producer thread to a
/// consumer that must neither allocate nor wait.

#include <atomic>
#include <cstdint>
#include <utility>

namespace dsavoid {

/// Three slots of T: the consumer's `front` (the value it reads), the
/// producer's `back` (where the next value is written) and a shared
/// `middle`, whose index is exchanged atomically together with a "fresh"
/// flag. Publish() moves a complete value into `back` and swaps `back` with
/// `middle`; Acquire() swaps `front` with `middle` only if the middle is
/// fresh. Hence
/// - the consumer never waits (Acquire is one atomic load, plus one
///   exchange when a new value is there) and never allocates or frees: the
///   value it gives up is destroyed later by the producer, when Publish
///   overwrites that slot;
/// - the consumer always sees a whole value of one Publish, never a mix;
/// - values published faster than the consumer acquires them are skipped:
///   Acquire returns the newest.
///
/// Exactly one thread may call Publish and exactly one (possibly another)
/// may call Acquire and current(). The front value belongs to the consumer
/// until its next Acquire: it may modify it (e.g. per-value scratch), and
/// the producer never touches it.
template <typename T>
class TripleBuffer {
 public:
  /// All three slots start as copies of `initial`.
  explicit TripleBuffer(const T& initial) : slots_{initial, initial, initial} {}

  TripleBuffer(const TripleBuffer&) = delete;
  TripleBuffer& operator=(const TripleBuffer&) = delete;

  /// Producer thread: makes `next` the newest value. Destroys the value
  /// left in the reused slot (on this thread). Never blocks.
  void Publish(T next) {
    slots_[back_] = std::move(next);
    // release: the consumer that takes this slot sees the whole value;
    // acquire: the slot handed back is no longer read by the consumer.
    const std::uint8_t previous = middle_.exchange(
        static_cast<std::uint8_t>(back_ | kFresh), std::memory_order_acq_rel);
    back_ = previous & kIndex;
  }

  /// Consumer thread: switches to the newest published value, if there is
  /// one not yet acquired (then `*changed` = true), and returns the current
  /// value. Wait-free; allocates and frees nothing.
  T& Acquire(bool* changed = nullptr) {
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

  /// Consumer thread: the value of the last Acquire (the initial one before
  /// any). Allocates nothing.
  const T& current() const { return slots_[front_]; }
  T& mutable_current() { return slots_[front_]; }

  /// Consumer thread: the number of values the consumer has switched to.
  std::uint64_t acquired() const { return acquired_; }

 private:
  static constexpr std::uint8_t kIndex = 3;
  static constexpr std::uint8_t kFresh = 4;

  T slots_[3];
  // Index of the middle slot, | kFresh if it holds a value not yet acquired.
  std::atomic<std::uint8_t> middle_{1};
  std::uint8_t front_ = 0;  // consumer-owned
  std::uint8_t back_ = 2;   // producer-owned
  std::uint64_t acquired_ = 0;
};

}  // namespace dsavoid
