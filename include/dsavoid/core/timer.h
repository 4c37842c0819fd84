#pragma once
/// @file
/// Wall-clock timing of stages and calls (the `*_ms` fields of results and
/// reports), on the monotonic clock.

#include <chrono>

namespace dsavoid {

/// A stopwatch started at construction.
class Timer {
 public:
  using Clock = std::chrono::steady_clock;

  Timer() : start_(Clock::now()) {}

  /// Wall time since construction, milliseconds.
  double ElapsedMs() const {
    return std::chrono::duration<double, std::milli>(Clock::now() - start_)
        .count();
  }

 private:
  Clock::time_point start_;
};

}  // namespace dsavoid
