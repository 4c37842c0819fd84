#include "dsavoid/sim/safety_soak.h"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace dsavoid {
namespace {

std::string Describe(const SoakCounts& c) {
  std::string out;
  for (const SoakFailure& f : c.failures) {
    out += "scene " + std::to_string(f.scene) + " start " +
           std::to_string(f.start) + " (" + std::to_string(f.dimension) +
           "-D): " + f.kind + ", " + f.status + " " + f.stall_reason +
           ", distance " + std::to_string(f.final_distance) + ", true Gamma " +
           std::to_string(f.min_true_gamma) + "\n";
  }
  return out;
}

void ExpectSameCounts(const SoakCounts& a, const SoakCounts& b) {
  EXPECT_EQ(a.scenes, b.scenes);
  EXPECT_EQ(a.empty_scenes, b.empty_scenes);
  EXPECT_EQ(a.trajectories, b.trajectories);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(a.by_dimension[i], b.by_dimension[i]);
  EXPECT_EQ(a.reached, b.reached);
  EXPECT_EQ(a.stalled, b.stalled);
  EXPECT_EQ(a.running, b.running);
  EXPECT_EQ(a.separated_reached, b.separated_reached);
  EXPECT_EQ(a.obstacles, b.obstacles);
  EXPECT_EQ(a.polytopes, b.polytopes);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.substeps, b.substeps);
  EXPECT_EQ(a.escapes, b.escapes);
  EXPECT_EQ(a.chord_cuts, b.chord_cuts);
  EXPECT_EQ(a.straight_chord_cuts, b.straight_chord_cuts);
  EXPECT_EQ(a.min_true_gamma, b.min_true_gamma);
  EXPECT_EQ(a.failure_count, b.failure_count);
  ASSERT_EQ(a.failures.size(), b.failures.size());
  for (std::size_t i = 0; i < a.failures.size(); ++i) {
    EXPECT_EQ(a.failures[i].scene, b.failures[i].scene);
    EXPECT_EQ(a.failures[i].start, b.failures[i].start);
  }
}

// The CI slice of the soak (scripts/soak.sh runs the full count): every
// property holds on every trajectory.
TEST(SafetySoakTest, SliceHasNoFailure) {
  SoakOptions options;
  options.scenes = 120;
  options.starts_per_scene = 10;
  options.seed = 1;
  const SoakCounts c = RunSoak(options);
  EXPECT_EQ(c.scenes, 120);
  EXPECT_EQ(c.trajectories + 10 * c.empty_scenes, 1200);
  for (int i = 0; i < 3; ++i) EXPECT_GT(c.by_dimension[i], 0);
  EXPECT_GT(c.euler, 0);
  EXPECT_GT(c.rk4, 0);
  EXPECT_GT(c.polytopes, 0);
  EXPECT_GT(c.superquadrics, 0);
  EXPECT_GT(c.asymmetric, 0);
  EXPECT_GT(c.separated, 0);
  EXPECT_LT(c.separated, c.trajectories);
  EXPECT_EQ(c.penetrations, 0);
  EXPECT_EQ(c.margin_violations, 0);
  EXPECT_EQ(c.straight_chord_cuts, 0);
  EXPECT_EQ(c.running, 0);
  EXPECT_EQ(c.non_finite, 0);
  EXPECT_EQ(c.separated_reached, c.separated);
  EXPECT_GE(c.min_true_gamma, 1.0);
  EXPECT_EQ(c.failure_count, 0) << Describe(c);
}

// Scene k of the million-trajectory run (scripts/soak.sh: seed 1, 100,000
// scenes of 10 trajectories), alone.
SoakCounts MillionScene(std::int64_t scene) {
  SoakOptions options;
  options.scenes = 100000;
  options.starts_per_scene = 10;
  options.seed = 1;
  return RunSoakScene(scene, options);
}

// Every trajectory of a separated scene reached, and none broke a property.
void ExpectSeparatedAllReached(std::int64_t scene) {
  const SoakCounts c = MillionScene(scene);
  EXPECT_EQ(c.separated, c.trajectories) << "scene " << scene;
  EXPECT_EQ(c.separated_reached, c.separated) << "scene " << scene << "\n"
                                              << Describe(c);
  EXPECT_TRUE(c.ok()) << "scene " << scene << "\n" << Describe(c);
}

// Scenes of the million-trajectory run where a trajectory entered a true
// polytope while staying outside its inflated envelope: Eq. 21's scaling
// with an anisotropic eta had left a corner of the polytope outside (now
// Shape::InflatedCopy). 39312 and 49824 have a single polytope.
TEST(SafetySoakTest, PolytopeCornersStayInsideTheirInflatedEnvelopes) {
  for (const std::int64_t scene : {9000, 39312, 49824, 67944}) {
    const SoakCounts c = MillionScene(scene);
    EXPECT_EQ(c.penetrations, 0) << "scene " << scene << "\n" << Describe(c);
    EXPECT_EQ(c.margin_violations, 0) << "scene " << scene;
  }
}

// Separated 2-D scenes of the million-trajectory run where a trajectory
// stalled for good on a flat face of a polytope: the state sat on the
// surface (Gamma = 1 to the last bit), every step along the face came out
// "inside" by an ulp or two, so the flow and Algorithm 1's escape were
// blocked both ways (now BoundarySafeStep's round-off lift).
TEST(SafetySoakTest, FlatFacesDoNotBlockTheFlowAlongThem) {
  for (const std::int64_t scene : {30552, 63840, 70752, 79488}) {
    ExpectSeparatedAllReached(scene);
  }
}

// Scenes of the million-trajectory run (shard 2) with touching margins
// whose trajectories ended "running": each was in a periodic orbit (the
// same escape start every 1.5-3 s: an escape, then the flow back into the
// same basin) and the run ended mid-way, outside the box of the escape
// starts. Now stalled (cycling): no trajectory ends neither reached nor
// stalled.
TEST(SafetySoakTest, AnOrbitSeenMidWayIsCycling) {
  for (const std::int64_t scene : {49338, 70554, 79770, 88986, 93594}) {
    const SoakCounts c = MillionScene(scene);
    EXPECT_EQ(c.separated, 0) << "scene " << scene;
    EXPECT_EQ(c.running, 0) << "scene " << scene << "\n" << Describe(c);
    EXPECT_TRUE(c.ok()) << "scene " << scene << "\n" << Describe(c);
  }
}

// A separated 2-D scene of the million-trajectory run (shard 2) where a
// trajectory stalled behind a polytope: each escape ran along the flat
// back face, flew off at its rounded corner and ended on leaving the
// boundary layer while the flow still led back along the face; the next
// went the other way, for good. Now an escape goes on round the corner.
TEST(SafetySoakTest, AnEscapeGoesOnRoundTheCornerOfAFlatFace) {
  ExpectSeparatedAllReached(23058);
}

// Separated 2-D scenes of the million-trajectory run (dt 0.05 s) where an
// escape went on outside the layer with straight tangent steps: in 57642
// it flew off a rounded corner out to Gamma 1.77, towards a neighbour, and
// the run stalled; in 8469 (which the escape-end change of 874e19d broke)
// it ran out to Gamma 5.8 and back, an orbit of 2.5 s for good. Outside
// the layer an escape now keeps to its obstacle's level set, and ends
// where that obstacle's tangent plane no longer holds its direction.
TEST(SafetySoakTest, AnEscapeOutsideTheLayerKeepsToItsLevelSet) {
  for (const std::int64_t scene : {57642, 8469}) {
    ExpectSeparatedAllReached(scene);
  }
}

TEST(SafetySoakTest, ShardsAddUpToTheSingleRun) {
  SoakOptions options;
  options.scenes = 30;
  options.starts_per_scene = 2;
  options.seed = 7;
  const SoakCounts whole = RunSoak(options);
  SoakCounts merged;
  options.shard_count = 4;
  for (int i = 0; i < 4; ++i) {
    options.shard_index = i;
    merged.Add(RunSoak(options));
  }
  ExpectSameCounts(whole, merged);
}

TEST(SafetySoakTest, CountsDoNotDependOnThreads) {
  SoakOptions options;
  options.scenes = 12;
  options.starts_per_scene = 3;
  options.max_threads = 1;
  const SoakCounts one = RunSoak(options);
  options.max_threads = 2;
  ExpectSameCounts(one, RunSoak(options));
}

TEST(SafetySoakTest, OneSceneIsThatSceneOfTheRun) {
  SoakOptions options;
  options.scenes = 6;
  options.starts_per_scene = 2;
  SoakCounts merged;
  for (int k = 0; k < 6; ++k) merged.Add(RunSoakScene(k, options));
  ExpectSameCounts(RunSoak(options), merged);
}

TEST(SafetySoakTest, RejectsBadOptions) {
  SoakOptions options;
  options.scenes = -1;
  EXPECT_THROW(RunSoak(options), std::invalid_argument);
  options = SoakOptions();
  options.starts_per_scene = 0;
  EXPECT_THROW(RunSoak(options), std::invalid_argument);
  options = SoakOptions();
  options.shard_index = 3;
  options.shard_count = 3;
  EXPECT_THROW(RunSoak(options), std::invalid_argument);
  options = SoakOptions();
  options.duration = std::nan("");
  EXPECT_THROW(RunSoak(options), std::invalid_argument);
  options = SoakOptions();
  EXPECT_THROW(RunSoakScene(-1, options), std::invalid_argument);
  options.max_threads = -2;
  EXPECT_THROW(RunSoakScene(0, options), std::invalid_argument);
}

}  // namespace
}  // namespace dsavoid
