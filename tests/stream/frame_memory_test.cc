#include "dsavoid/stream/frame_memory.h"

#include <sys/resource.h>

#include <cstdlib>
#include <cstring>
#include <vector>

#include <gtest/gtest.h>

namespace dsavoid {
namespace {

long MinorFaults() {
  rusage usage{};
  getrusage(RUSAGE_THREAD, &usage);
  return usage.ru_minflt;
}

// One frame's buffers: a cloud of `bytes` (each frame a little larger, as
// when more pixels are valid) and a 3 MiB grid, written, read and freed.
// Returns the page faults it took.
long Frame(std::size_t bytes) {
  const long before = MinorFaults();
  char* cloud = static_cast<char*>(std::malloc(bytes));
  char* grid = static_cast<char*>(std::malloc(std::size_t{3} << 20));
  EXPECT_NE(cloud, nullptr);
  EXPECT_NE(grid, nullptr);
  std::memset(cloud, 1, bytes);
  std::memset(grid, 2, std::size_t{3} << 20);
  long sum = 0;
  for (std::size_t i = 0; i < bytes; i += 4096) sum += cloud[i];
  EXPECT_EQ(sum, static_cast<long>((bytes + 4095) / 4096));
  std::free(cloud);
  std::free(grid);
  return MinorFaults() - before;
}

// Without the settings, glibc maps each cloud larger than the last one
// freed with a fresh mmap: about 2,100 faults (8 MiB of 4 KiB pages) every
// frame. With them, only the growth of the heap faults.
TEST(FrameMemoryTest, GrowingFrameBuffersReuseTheirPages) {
  if (!KeepFrameMemory()) {
    GTEST_SKIP() << "malloc thresholds chosen by the environment, or no glibc";
  }
  constexpr std::size_t kCloud = std::size_t{8} << 20;
  constexpr std::size_t kGrowth = std::size_t{64} << 10;  // 16 pages
  std::vector<long> faults;
  for (int frame = 0; frame < 6; ++frame) {
    faults.push_back(Frame(kCloud + frame * kGrowth));
  }
  for (int frame = 2; frame < 6; ++frame) {
    EXPECT_LE(faults[frame], 64) << "frame " << frame;
  }
}

TEST(FrameMemoryTest, LaterCallsReportTheSameState) {
  const bool first = KeepFrameMemory();
  EXPECT_EQ(KeepFrameMemory(), first);
}

}  // namespace
}  // namespace dsavoid
