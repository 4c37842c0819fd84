#pragma once
// What the batch commands (`fit`, `validate`) share: the --shard I/N flag
// and the progress bar on stderr.

#include <cstddef>
#include <mutex>
#include <string>

namespace dsavoid {

/// Shard I of N: the inputs whose position k in the sorted list has
/// k mod N == I.
struct Shard {
  int index = 0;
  int count = 1;
};

/// Parses `I/N` (integers, 0 <= I < N).
/// @throws InputError `command line: --shard: expected I/N ...`.
Shard ParseShard(const std::string& text);

/// A progress bar on stderr, redrawn by Update (thread-safe).
class Progress {
 public:
  /// `enabled`: draw the bar (when stderr is a terminal); messages are
  /// printed either way.
  Progress(std::size_t total, bool enabled)
      : total_(total), enabled_(enabled) {}

  /// Prints `message` (may be empty) above the bar and redraws it.
  void Update(std::size_t done, std::size_t failed, const std::string& message);

 private:
  std::size_t total_;
  bool enabled_;
  std::mutex mutex_;
};

}  // namespace dsavoid
