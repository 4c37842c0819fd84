#include "dsavoid/sim/escape_controller.h"

#include <memory>

#include <gtest/gtest.h>

#include "dsavoid/core/sphere.h"

namespace dsavoid {
namespace {

SimulationOptions Options() {
  SimulationOptions options;
  options.dt = 0.1;
  return options;  // alpha 0.5, stall_window 0.5
}

TEST(EscapeControllerTest, UnitNormalAndTangent) {
  const Obstacle<2> circle(std::make_unique<Sphere>(2, 1.0));
  const Vec<2> n = UnitNormal(circle, Vec<2>(-2, 0));
  EXPECT_NEAR((n - Vec<2>(-1, 0)).norm(), 0.0, 1e-12);
  Vec<2> e;
  EXPECT_TRUE(TangentDirection<2>(n, Vec<2>(1, 1), &e));
  EXPECT_NEAR((e - Vec<2>(0, 1)).norm(), 0.0, 1e-12);
  EXPECT_FALSE(TangentDirection<2>(n, Vec<2>(1, 0), &e));  // along n
}

TEST(EscapeControllerTest, StartsTowardTheTargetAndEndsByLine7) {
  EscapeController<2> escape(Options(), 2);
  const Vec<2> n(-1, 0);  // on the left of an obstacle
  escape.Start(10, Vec<2>(-1, 0), n, Vec<2>(3, 0.5));
  EXPECT_TRUE(escape.active());
  EXPECT_EQ(escape.escapes(), 1);
  const Vec<2> v = escape.Velocity(n);
  EXPECT_NEAR((v - Vec<2>(0, 0.5)).norm(), 0.0, 1e-12);  // alpha e, e = +x2
  const Vec<2> x(-1, 0.05);                              // one escape step on
  // Still pushed into the obstacle, slowly: goes on.
  EXPECT_FALSE(escape.ShouldEnd(x, n, Vec<2>(0.5, -0.01), 1.0, 1.01));
  // The flow carries on along e, fast enough: ends.
  EXPECT_TRUE(escape.ShouldEnd(x, n, Vec<2>(0.1, 0.5), 1.0, 1.01));
  // Left the boundary layer, the flow not leading back: ends.
  EXPECT_TRUE(escape.ShouldEnd(x, n, Vec<2>(0.5, 0.01), 1.0, 1.2));
}

// The escape keeps the obstacle it follows and the Gamma level it began at,
// in the caller's numbering, until the next Start; Reset forgets them.
TEST(EscapeControllerTest, KeepsTheFollowedObstacleAndItsLevel) {
  EscapeController<2> escape(Options(), 2);
  EXPECT_EQ(escape.obstacle(), -1);
  EXPECT_EQ(escape.level(), 1.0);
  const Vec<2> n(-1, 0);
  escape.Start(10, Vec<2>(-1, 0), n, Vec<2>(3, 0.5), nullptr, 7, 1.004);
  EXPECT_EQ(escape.obstacle(), 7);
  EXPECT_EQ(escape.level(), 1.004);
  escape.End();  // the last escape's, until the next start
  EXPECT_EQ(escape.obstacle(), 7);
  escape.Start(20, Vec<2>(-1, 0.2), n, Vec<2>(3, 0.5), nullptr, 2, 1.01);
  EXPECT_EQ(escape.obstacle(), 2);
  EXPECT_EQ(escape.level(), 1.01);
  escape.Reset();
  EXPECT_EQ(escape.obstacle(), -1);
  EXPECT_EQ(escape.level(), 1.0);
}

// Round the rounded corner of a flat face: the escape flies off along the
// face and leaves the boundary layer, while the flow still leads back along
// the face into the basin the escape left. It goes on (ending there made
// the run cycle between the face's two corners).
TEST(EscapeControllerTest, LeavingTheLayerWhereTheFlowLeadsBackGoesOn) {
  EscapeController<2> escape(Options(), 2);
  const Vec<2> n(-1, 0);
  escape.Start(20, Vec<2>(-1, 0), n, Vec<2>(3, 0.5));  // e = +x2
  const Vec<2> corner(-1.02, 0.8);
  const Vec<2> back(0.2, -1.0);  // down the face, towards the start
  EXPECT_FALSE(escape.ShouldEnd(corner, n, back, 1.0, 1.2));
  // Still inside the layer, the paper's test decides alone: n . xdot > 0.
  EXPECT_TRUE(escape.ShouldEnd(corner, n, Vec<2>(-0.5, -1.0), 1.0, 1.01));
  // Past it, the flow going on along e: ends.
  EXPECT_TRUE(escape.ShouldEnd(corner, n, Vec<2>(0.2, 1.0), 1.0, 1.2));
}

TEST(EscapeControllerTest, FollowingNeedsTheResumeSpeedAlongEOrOutward) {
  EscapeController<2> escape(Options(), 2);
  const Vec<2> n(-1, 0);
  escape.Start(30, Vec<2>(-1, 0), n, Vec<2>(3, 0.5));  // e = +x2
  // Fast, but nearly across e and into the obstacle (as along a second
  // envelope at a crease): goes on.
  EXPECT_FALSE(escape.ShouldEndFollowing(Vec<2>(-1, 0.1), n, Vec<2>(0.5, 0.001),
                                         1.0, 1.01, 1.0, 0.0));
  // (The paper's literal test ends there.)
  EXPECT_TRUE(
      escape.ShouldEnd(Vec<2>(-1, 0.1), n, Vec<2>(0.5, 0.001), 1.0, 1.01));
  // Away from the obstacle at the resume speed (0.1 |f|): ends.
  EXPECT_TRUE(escape.ShouldEndFollowing(Vec<2>(-1, 0.1), n, Vec<2>(-0.1, 0.0),
                                        1.0, 1.01, 1.0, 0.0));
  // Inside the envelope (it moved over the state): goes on.
  EXPECT_FALSE(escape.ShouldEndFollowing(Vec<2>(-1, 0.1), n, Vec<2>(0.1, 0.5),
                                         1.0, 0.99, 1.0, 0.0));
}

TEST(EscapeControllerTest, FollowingKeepsToAMetricBoundaryLayer) {
  EscapeController<2> escape(Options(), 2);
  const Vec<2> n(-1, 0);
  escape.Start(40, Vec<2>(-1, 0), n, Vec<2>(3, 0.5));  // e = +x2
  const Vec<2> back(0.5, -0.01);  // the flow leads back, into the obstacle
  // Gamma above 1 + stall_gamma, but 1 mm off the surface, inside a 1 cm
  // layer (a boxy envelope's face after a frame's jitter): goes on.
  EXPECT_FALSE(escape.ShouldEndFollowing(Vec<2>(-1, 0.1), n, back, 1.0, 1.2,
                                         0.001, 0.01));
  // 2 cm off: it has left the layer.
  EXPECT_TRUE(escape.ShouldEndFollowing(Vec<2>(-1, 0.1), n, back, 1.0, 1.2,
                                        0.02, 0.01));
  // Layer 0: the Gamma layer alone.
  EXPECT_TRUE(escape.ShouldEndFollowing(Vec<2>(-1, 0.1), n, back, 1.0, 1.2,
                                        0.001, 0.0));
  // Inside the Gamma layer, whatever the distance.
  EXPECT_FALSE(escape.ShouldEndFollowing(Vec<2>(-1, 0.1), n, back, 1.0, 1.05,
                                         0.02, 0.01));
}

TEST(EscapeControllerTest, StartsTheShortWayRoundGivenTheCentre) {
  // On the left face of an obstacle centred at the origin, above its
  // middle; the target lies below: the tangent part of (x - centre) (+x2,
  // the nearer edge) wins over the target's (-x2).
  const Vec<2> n(-1, 0);
  const Vec<2> x(-1, 0.3);
  const Vec<2> target(3, -0.5);
  const Vec<2> centre(0, 0);
  EscapeController<2> away(Options(), 2);
  away.Start(50, x, n, target, &centre);
  EXPECT_NEAR((away.Velocity(n) - Vec<2>(0, 0.5)).norm(), 0.0, 1e-12);
  // Without the centre (the simulator's Start): toward the target.
  EscapeController<2> toward(Options(), 2);
  toward.Start(60, x, n, target);
  EXPECT_NEAR((toward.Velocity(n) - Vec<2>(0, -0.5)).norm(), 0.0, 1e-12);
  // At the foot of the centre (x - centre along n): the target decides.
  EscapeController<2> foot(Options(), 2);
  foot.Start(70, Vec<2>(-1, 0), n, target, &centre);
  EXPECT_NEAR((foot.Velocity(n) - Vec<2>(0, -0.5)).norm(), 0.0, 1e-12);
}

TEST(EscapeControllerTest, TurnedRoundItGoesBackThroughTheBasinFirst) {
  EscapeController<2> escape(Options(), 2);
  const Vec<2> n(-1, 0);
  escape.Start(80, Vec<2>(-1, 0), n, Vec<2>(3, 0.5));  // e = +x2
  EXPECT_FALSE(escape.OnClipped(0.0, 4, 5));           // blocked: e = -x2
  // Below where it began, the flow along -x2 leads back into the basin:
  // line 7 does not count yet ...
  EXPECT_FALSE(escape.ShouldEndFollowing(Vec<2>(-1, 0.2), n, Vec<2>(0.0, -0.5),
                                         1.0, 1.01, 1.0, 0.0));
  // ... it does once the state is past the start along e.
  EXPECT_TRUE(escape.ShouldEndFollowing(Vec<2>(-1, -0.2), n, Vec<2>(0.0, -0.5),
                                        1.0, 1.01, 1.0, 0.0));
  // Leaving the boundary layer ends it anywhere.
  EXPECT_TRUE(escape.ShouldEndFollowing(Vec<2>(-1, 0.2), n, Vec<2>(0.0, 0.0),
                                        1.0, 1.2, 1.0, 0.0));
}

TEST(EscapeControllerTest, TurnsRoundWhenBlockedAndGivesUpBothWays) {
  EscapeController<2> escape(Options(), 2);
  const Vec<2> n(-1, 0);
  escape.Start(90, Vec<2>(-1, 0), n, Vec<2>(3, 0.5));
  EXPECT_FALSE(escape.OnClipped(0.5, 3, 5));  // shortened, not blocked
  EXPECT_GT(escape.Velocity(n)[1], 0.0);
  EXPECT_FALSE(escape.OnClipped(0.0, 4, 5));  // blocked: turns round
  EXPECT_LT(escape.Velocity(n)[1], 0.0);
  EXPECT_TRUE(escape.OnClipped(0.0, 5, 5));  // blocked again: gives up
  EXPECT_FALSE(escape.active());
  EXPECT_TRUE(escape.Suspended(10));
  EXPECT_FALSE(escape.Suspended(11));
}

TEST(EscapeControllerTest, ABasinThatLedBackTurnsTheNextEscapeRound) {
  EscapeController<2> escape(Options(), 2);
  const Vec<2> n(-1, 0);
  escape.Start(100, Vec<2>(-1, 0), n, Vec<2>(3, 0.5));
  escape.End();
  // Stalled again where the first began: this time the other way.
  escape.Start(110, Vec<2>(-1, 0.01), n, Vec<2>(3, 0.5));
  EXPECT_LT(escape.Velocity(n)[1], 0.0);
  escape.End();
  EXPECT_FALSE(escape.Cycling(Vec<2>(-1, 0)));  // two repeats needed
  escape.Start(120, Vec<2>(-1, 0.02), n, Vec<2>(3, 0.5));
  EXPECT_TRUE(escape.Cycling(Vec<2>(-1, 0)));
  EXPECT_FALSE(escape.Cycling(Vec<2>(-1, 5)));  // away from the spots
  escape.Reset();
  EXPECT_EQ(escape.escapes(), 0);
  EXPECT_FALSE(escape.Cycling(Vec<2>(-1, 0)));
}

TEST(EscapeControllerTest, AnOrbitLastsOnePeriodAfterItsLastStart) {
  EscapeController<2> escape(Options(), 2);
  const Vec<2> n(-1, 0);
  escape.Start(100, Vec<2>(-1, 0), n, Vec<2>(3, 0.5));
  escape.End();
  escape.Start(130, Vec<2>(-1, 0.01), n, Vec<2>(3, 0.5));
  escape.End();
  EXPECT_FALSE(escape.InOrbit(140));  // two starts in the box: not yet
  escape.Start(150, Vec<2>(-1, 0.02), n, Vec<2>(3, 0.5));
  escape.End();
  // Periods 30 and 20 steps: the orbit holds up to 30 steps after 150.
  EXPECT_TRUE(escape.InOrbit(150));
  EXPECT_TRUE(escape.InOrbit(180));
  EXPECT_FALSE(escape.InOrbit(181));
  // A start away from the spots breaks the orbit.
  escape.Start(190, Vec<2>(-1, 5), n, Vec<2>(3, 0.5));
  EXPECT_FALSE(escape.InOrbit(191));
  escape.Reset();
  EXPECT_FALSE(escape.InOrbit(150));
}

}  // namespace
}  // namespace dsavoid
