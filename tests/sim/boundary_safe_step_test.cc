#include "dsavoid/sim/boundary_safe_step.h"

#include <cmath>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "dsavoid/core/polytope.h"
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

// The unit square |x_i| <= 1, rounded (smoothing 0.05, as the soak's
// polytopes) and turned by 30 degrees: its faces are flat to round-off in
// their middles, and off the axes Gamma's round-off is not zero.
Modulator<2> TurnedSquare() {
  Eigen::MatrixXd normals(2, 4);
  normals << 1, -1, 0, 0, 0, 0, 1, -1;
  const Eigen::VectorXd offsets = Eigen::VectorXd::Ones(4);
  std::vector<Obstacle<2>> obstacles;
  obstacles.emplace_back(std::make_unique<Polytope>(normals, offsets, 0.05));
  const double a = 30.0 * M_PI / 180.0;
  Eigen::Matrix2d rotation;
  rotation << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  obstacles[0].SetPose(Vec<2>(0.3, -0.2), rotation);
  return Modulator<2>(std::move(obstacles));
}

TEST(BoundarySafeStepTest, EndIsTheShortenedStep) {
  const Modulator<2> modulator = UnitCircle();
  BoundarySafeStep<2> safe(1, 2);
  const Vec<2> x(-3, 0), delta(3, 0);
  const double s = safe.Fraction(modulator, x, delta);
  EXPECT_EQ(safe.end(), Vec<2>(x + s * delta));
  EXPECT_EQ(safe.Fraction(modulator, x, Vec<2>(0.5, 0)), 1.0);
  EXPECT_EQ(safe.end(), Vec<2>(-2.5, 0));
}

// A state on a flat face to the last bit (where every clipped step ends)
// and a step along the face: exactly on the surface in exact arithmetic.
// Without the lift, round-off put many such steps "inside" and no fraction
// of them was taken, so the flow along the face stopped for good.
TEST(BoundarySafeStepTest, AStepAlongAFlatFaceIsNotBlockedByRoundOff) {
  const Modulator<2> modulator = TurnedSquare();
  const Obstacle<2>& square = modulator.obstacle(0);
  const Vec<2> normal = square.rotation().col(0);  // face x~_1 = 1
  const Vec<2> tangent = square.rotation().col(1);
  BoundarySafeStep<2> safe(1, 2);
  int inside_by_round_off = 0;
  for (int i = 0; i < 200; ++i) {
    // Onto the face from outside, bisected to the last bit: the outermost
    // point of the segment that is still outside, Gamma = 1 to an ulp.
    const double along = -0.9 + 0.009 * i;
    const Vec<2> from = square.center() + 1.5 * normal + along * tangent;
    double lo = 0.0, hi = 1.0;
    for (int k = 0; k < 200; ++k) {
      const double mid = 0.5 * (lo + hi);
      (square.Gamma(from - mid * normal) >= 1.0 ? lo : hi) = mid;
    }
    const Vec<2> on_face = from - lo * normal;
    ASSERT_GE(square.Gamma(on_face), 1.0);
    ASSERT_LT(square.Gamma(on_face), 1.0 + 1e-14);
    // Along the face, 2.5 mm.
    const Vec<2> step = 0.0025 * (i % 2 == 0 ? tangent : Vec<2>(-tangent));
    if (square.Gamma(on_face + step) < 1.0) ++inside_by_round_off;
    EXPECT_EQ(safe.Fraction(modulator, on_face, step), 1.0) << "i = " << i;
    EXPECT_GE(square.Gamma(safe.end()), 1.0) << "i = " << i;
    EXPECT_LT((safe.end() - (on_face + step)).norm(), 1e-10) << "i = " << i;
  }
  // The case happens (the test exercises the lift), not always.
  EXPECT_GT(inside_by_round_off, 0);
}

// A step that really goes in is still shortened, however short it is.
TEST(BoundarySafeStepTest, TheLiftIsForRoundOffOnly) {
  const Modulator<2> modulator = TurnedSquare();
  const Obstacle<2>& square = modulator.obstacle(0);
  const Vec<2> normal = square.rotation().col(0);
  BoundarySafeStep<2> safe(1, 2);
  const Vec<2> from = square.center() + 1.5 * normal;
  // Ends 1e-9 (in Gamma) inside: beyond round-off.
  const Vec<2> delta = -(0.5 + 1e-9) * normal;
  EXPECT_LT(safe.Fraction(modulator, from, delta), 1.0);
  EXPECT_GE(square.Gamma(safe.end()), 1.0);
}

}  // namespace
}  // namespace dsavoid
