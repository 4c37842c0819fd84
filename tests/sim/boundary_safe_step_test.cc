#include "dsavoid/sim/boundary_safe_step.h"

#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "dsavoid/core/sphere.h"

namespace dsavoid {
namespace {

Modulator<2> UnitCircle() {
  std::vector<Obstacle<2>> obstacles;
  obstacles.emplace_back(std::make_unique<Sphere>(2, 1.0));
  return Modulator<2>(std::move(obstacles));
}

TEST(BoundarySafeStepTest, WholeStepWhenItStaysOutside) {
  const Modulator<2> modulator = UnitCircle();
  BoundarySafeStep<2> safe(1, 2);
  EXPECT_EQ(safe.Fraction(modulator, Vec<2>(-3, 0), Vec<2>(1, 0)), 1.0);
}

TEST(BoundarySafeStepTest, ShortenedToTheBoundary) {
  const Modulator<2> modulator = UnitCircle();
  BoundarySafeStep<2> safe(1, 2);
  // From x1 = -3 by 3 (to the centre): the boundary x1 = -1 is 2/3 along.
  const double s = safe.Fraction(modulator, Vec<2>(-3, 0), Vec<2>(3, 0));
  EXPECT_NEAR(s, 2.0 / 3.0, 1e-9);
  EXPECT_GE(modulator.obstacle(0).Gamma(Vec<2>(-3 + 3 * s, 0)), 1.0);
}

TEST(BoundarySafeStepTest, MidpointCatchesAJumpAcross) {
  const Modulator<2> modulator = UnitCircle();
  BoundarySafeStep<2> safe(1, 2);
  // From (-3, 0) to (3, 0): the end is outside, the midpoint is not.
  EXPECT_LT(safe.Fraction(modulator, Vec<2>(-3, 0), Vec<2>(6, 0)), 0.34);
}

TEST(BoundarySafeStepTest, AnObstacleContainingTheStartIsFree) {
  const Modulator<2> modulator = UnitCircle();
  BoundarySafeStep<2> safe(1, 2);
  safe.MarkOutside(modulator, Vec<2>(0.2, 0));
  EXPECT_TRUE(safe.StaysOutside(modulator, Vec<2>(0.1, 0)));
  EXPECT_EQ(safe.Fraction(modulator, Vec<2>(0.2, 0), Vec<2>(-0.3, 0)), 1.0);
  safe.MarkOutside(modulator, Vec<2>(2, 0));
  EXPECT_FALSE(safe.StaysOutside(modulator, Vec<2>(0.1, 0)));
}

}  // namespace
}  // namespace dsavoid
