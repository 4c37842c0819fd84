#include "dsavoid/core/timer.h"

#include <chrono>
#include <cmath>
#include <thread>

#include <gtest/gtest.h>

namespace dsavoid {
namespace {

TEST(TimerTest, MeasuresMilliseconds) {
  const Timer timer;
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const double first = timer.ElapsedMs();
  EXPECT_TRUE(std::isfinite(first));
  // At least the sleep (milliseconds, not seconds or microseconds); the
  // upper bound only guards the unit on a loaded machine.
  EXPECT_GE(first, 20.0);
  EXPECT_LT(first, 20000.0);
  EXPECT_GE(timer.ElapsedMs(), first);  // monotonic
}

}  // namespace
}  // namespace dsavoid
