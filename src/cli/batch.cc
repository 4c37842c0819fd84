#include "cli/batch.h"

#include <algorithm>
#include <iostream>

#include "dsavoid/io/input_error.h"

namespace dsavoid {

Shard ParseShard(const std::string& text) {
  Shard shard;
  const std::size_t slash = text.find('/');
  const auto fail = [&]() {
    throw InputError(
        "command line", "--shard",
        "expected I/N with integers 0 <= I < N, got '" + text + "'");
  };
  if (slash == std::string::npos) fail();
  const std::string i = text.substr(0, slash);
  const std::string n = text.substr(slash + 1);
  const auto is_number = [](const std::string& s) {
    return !s.empty() && s.size() <= 9 &&
           std::all_of(s.begin(), s.end(),
                       [](char c) { return c >= '0' && c <= '9'; });
  };
  if (!is_number(i) || !is_number(n)) fail();
  shard.index = std::stoi(i);
  shard.count = std::stoi(n);
  if (shard.count < 1 || shard.index >= shard.count) fail();
  return shard;
}

void Progress::Update(std::size_t done, std::size_t failed,
                      const std::string& message) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (enabled_) std::cerr << "\r\033[K";
  if (!message.empty()) std::cerr << message << "\n";
  if (enabled_) {
    constexpr int kWidth = 30;
    const int filled =
        total_ == 0 ? kWidth : static_cast<int>(kWidth * done / total_);
    std::cerr << "[" << std::string(filled, '#')
              << std::string(kWidth - filled, '.') << "] " << done << "/"
              << total_;
    if (failed > 0) std::cerr << " (" << failed << " failed)";
    if (done == total_) std::cerr << "\n";
  }
  std::cerr.flush();
}

}  // namespace dsavoid
