#include "dsavoid/sim/stall_detector.h"

#include <gtest/gtest.h>

namespace dsavoid {
namespace {

SimulationOptions FourStepWindow() {
  SimulationOptions options;
  options.dt = 0.1;
  options.escape.stall_window = 0.4;  // 4 steps
  return options;
}

TEST(StallDetectorTest, WindowInSteps) {
  const StallDetector<2> detector(FourStepWindow(), 2);
  EXPECT_EQ(detector.window(), 4);
}

TEST(StallDetectorTest, ChatterIsBackAndForthNotMotion) {
  StallDetector<2> detector(FourStepWindow(), 2);
  for (int i = 0; i < 4; ++i) {
    EXPECT_FALSE(detector.IsChattering(Vec<2>(0, 0), false));  // not full
    const double from = i % 2 == 0 ? 0.0 : 1.0;
    detector.Record(Vec<2>(from, 0), Vec<2>(1.0 - from, 0));
  }
  EXPECT_TRUE(detector.IsChattering(Vec<2>(0, 0), false));
  detector.ForgetDsMotion();  // an escape ended
  EXPECT_FALSE(detector.IsChattering(Vec<2>(0, 0), false));
  EXPECT_TRUE(detector.IsChattering(Vec<2>(0, 0), true));

  StallDetector<2> moving(FourStepWindow(), 2);
  for (int i = 0; i < 4; ++i) moving.Record(Vec<2>(i, 0), Vec<2>(i + 1, 0));
  EXPECT_FALSE(moving.IsChattering(Vec<2>(4, 0), false));
  moving.Reset();
  EXPECT_FALSE(moving.IsChattering(Vec<2>(4, 0), true));
}

TEST(StallDetectorTest, FrozenMeansFarLessPathThanTheVelocityGives) {
  StallDetector<2> detector(FourStepWindow(), 2);
  for (int i = 0; i < 4; ++i) {
    detector.Record(Vec<2>(0, 0), Vec<2>(1e-3, 0));
  }
  // Path 4e-3 against |v| W dt = 0.6 * 4 * 0.1.
  EXPECT_TRUE(detector.IsFrozen(Vec<2>(0.6, 0)));
  EXPECT_FALSE(detector.IsFrozen(Vec<2>(0.005, 0)));
  EXPECT_FALSE(detector.IsFrozen(Vec<2>(0, 0)));
}

TEST(StallDetectorTest, SlowNearABoundaryIsAStall) {
  const StallDetector<2> detector(FourStepWindow(), 2);
  Modulated<2> m;
  m.closest = 0;
  m.gamma_min = 1.05;
  m.velocity = Vec<2>(0.001, 0);
  const Vec<2> f(1, 0);
  const Vec<2> target(5, 0);
  EXPECT_TRUE(detector.IsStall(Vec<2>(0, 0), f, m, target));
  EXPECT_FALSE(detector.IsStall(Vec<2>(5, 0), f, m, target));  // at target
  m.gamma_min = 1.2;  // outside the boundary layer
  EXPECT_FALSE(detector.IsStall(Vec<2>(0, 0), f, m, target));
  // ... unless the caller's own layer says it is near (the closed loop's
  // metric layer); and the caller can also say it is not.
  EXPECT_TRUE(detector.IsStall(Vec<2>(0, 0), f, m, target, true));
  m.gamma_min = 1.05;
  EXPECT_FALSE(detector.IsStall(Vec<2>(0, 0), f, m, target, false));
  m.gamma_min = 1.05;
  m.velocity = Vec<2>(0.5, 0);  // moving on
  EXPECT_FALSE(detector.IsStall(Vec<2>(0, 0), f, m, target));
  m.closest = -1;  // no obstacle
  EXPECT_FALSE(detector.IsStall(Vec<2>(0, 0), f, m, target));
}

}  // namespace
}  // namespace dsavoid
