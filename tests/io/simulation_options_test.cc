#include "dsavoid/io/simulation_options.h"

#include <string>

#include <gtest/gtest.h>

namespace dsavoid {
namespace {

// The limits and their messages are tested through the scene reader
// (tests/io/scene_test.cc, SceneFileErrorTest.SimulationValues).

TEST(SimulationOptionsTest, DefaultsAreValid) {
  std::string why = "untouched";
  EXPECT_TRUE(SimulationOptions{}.IsValid(&why));
  EXPECT_TRUE(EscapeOptions{}.IsValid(&why));
  EXPECT_EQ(why, "untouched");
  EXPECT_TRUE(SimulationOptions{}.IsValid(nullptr));
}

TEST(SimulationOptionsTest, WhyNamesTheFieldAndMayBeNull) {
  EscapeOptions escape;
  escape.alpha = -1.0;
  std::string why;
  EXPECT_FALSE(escape.IsValid(&why));
  EXPECT_EQ(why, "alpha: must be finite and > 0, got -1");
  EXPECT_FALSE(escape.IsValid(nullptr));
  SimulationOptions options;
  options.escape = escape;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_EQ(why, "escape.alpha: must be finite and > 0, got -1");
  EXPECT_FALSE(options.IsValid(nullptr));
}

TEST(SimulationOptionsTest, StepCountsRoundUpWithoutRoundOffSteps) {
  SimulationOptions options;
  options.dt = 0.1;
  options.duration = 0.3;  // 2.9999999999999996 steps of 0.1
  EXPECT_EQ(options.MaxSteps(), 3);
  options.duration = 0.35;
  EXPECT_EQ(options.MaxSteps(), 4);
  options.escape.stall_window = 0.5;
  EXPECT_EQ(options.WindowSteps(), 5);
  options.escape.stall_window = 0.15;
  EXPECT_EQ(options.WindowSteps(), 2);
  EXPECT_TRUE(options.IsValid(nullptr));
  options.escape.stall_window = 0.1;  // one step: no window
  EXPECT_FALSE(options.IsValid(nullptr));
}

}  // namespace
}  // namespace dsavoid
