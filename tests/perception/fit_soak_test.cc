#include "dsavoid/perception/fit_soak.h"

#include <cstdint>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace dsavoid {
namespace {

std::string Describe(const FitSoakCounts& c) {
  std::string out;
  for (const FitSoakFailure& f : c.failures) {
    out += "cloud " + std::to_string(f.cloud) + ": " + f.kind + ": " +
           f.detail + "\n";
  }
  return out;
}

// The CI slice of the fit soak (scripts/soak.sh runs the full count).
TEST(FitSoakTest, SliceKeepsTheFitProperties) {
  FitSoakOptions options;
  options.clouds = 48;
  options.points = 800;
  const FitSoakCounts c = RunFitSoak(options);
  EXPECT_EQ(c.clouds, 48);
  EXPECT_GT(c.superquadric_objects, 0);
  EXPECT_GT(c.polytope_objects, 0);
  EXPECT_GT(c.edge_dense, 0);
  EXPECT_GT(c.partial_views, 0);
  EXPECT_GT(c.with_outliers, 0);
  EXPECT_GT(c.outliers_removed, 0);
  // Step 4 (outliers within tau of a single view's envelope put back) must
  // not give away the removal: 2,247 of 3,231 (69.5 %) with it, 2,286
  // (70.8 %) without (docs/reliability.md).
  EXPECT_GE(c.outliers_removed, 0.65 * c.outliers_injected);
  EXPECT_EQ(c.exceptions, 0);
  EXPECT_EQ(c.non_finite, 0);
  EXPECT_EQ(c.no_envelope, 0);
  EXPECT_EQ(c.uncovered_superquadric_clouds, 0) << Describe(c);
  // The outlier rule's face rule once left out a corner point of a sharp
  // polytope in 3 of these 48 clouds (candidates within e only; now 3 e:
  // docs/reliability.md).
  EXPECT_EQ(c.uncovered_polytope_clouds, 0) << Describe(c);
  EXPECT_EQ(c.uncovered_points, 0) << Describe(c);
  EXPECT_EQ(c.failure_count, 0) << Describe(c);
}

// Clouds of the 10,000-cloud run (seed 1, 1,500 points) whose object
// points the outlier rule left out and the envelope did not contain, before
// step 4 (outliers within 3 tau of a single view's envelope put back):
// partial views of sharp polytopes and pinched superquadrics
// (docs/reliability.md). 6367 and 9962 (sharp polytopes, no outliers)
// needed 3 tau: their points on tiny facets lie 1.2-2.3 tau outside.
TEST(FitSoakTest, CloudsOnceUncoveredAreCovered) {
  const FitSoakOptions options;  // seed 1, 1,500 points
  for (const std::int64_t k : {289, 802, 1756, 2856, 3372, 4011, 6367, 6799,
                               7852, 9081, 9460, 9962}) {
    const FitSoakCounts c = RunFitSoakCloud(k, options);
    EXPECT_EQ(c.uncovered_points, 0) << Describe(c);
    EXPECT_EQ(c.failure_count, 0) << Describe(c);
  }
  // Seed 2's cloud 141: a 9-plane polytope, no noise, no outliers.
  FitSoakOptions seed2;
  seed2.seed = 2;
  const FitSoakCounts c = RunFitSoakCloud(141, seed2);
  EXPECT_EQ(c.uncovered_points, 0) << Describe(c);
}

TEST(FitSoakTest, ShardsAddUpToTheSingleRun) {
  FitSoakOptions options;
  options.clouds = 9;
  options.points = 300;
  const FitSoakCounts whole = RunFitSoak(options);
  FitSoakCounts merged;
  options.shard_count = 2;
  for (int i = 0; i < 2; ++i) {
    options.shard_index = i;
    merged.Add(RunFitSoak(options));
  }
  EXPECT_EQ(whole.clouds, merged.clouds);
  EXPECT_EQ(whole.object_points, merged.object_points);
  EXPECT_EQ(whole.outliers_removed, merged.outliers_removed);
  EXPECT_EQ(whole.object_points_removed, merged.object_points_removed);
  EXPECT_EQ(whole.superquadric_envelopes, merged.superquadric_envelopes);
  EXPECT_EQ(whole.max_object_gamma, merged.max_object_gamma);
  EXPECT_EQ(whole.failure_count, merged.failure_count);
}

TEST(FitSoakTest, RejectsBadOptions) {
  FitSoakOptions options;
  options.clouds = -1;
  EXPECT_THROW(RunFitSoak(options), std::invalid_argument);
  options = FitSoakOptions();
  options.points = 10;
  EXPECT_THROW(RunFitSoak(options), std::invalid_argument);
  options = FitSoakOptions();
  options.shard_index = -1;
  EXPECT_THROW(RunFitSoak(options), std::invalid_argument);
  EXPECT_THROW(RunFitSoakCloud(-1, FitSoakOptions()), std::invalid_argument);
}

}  // namespace
}  // namespace dsavoid

namespace dsavoid {
namespace {
TEST(FitSoakTest, SameCloudSameResult) {
  FitSoakOptions options;
  options.points = 300;
  for (int k = 0; k < 9; ++k) {
    const FitSoakCounts a = RunFitSoakCloud(k, options);
    const FitSoakCounts b = RunFitSoakCloud(k, options);
    EXPECT_EQ(a.object_points_removed, b.object_points_removed) << k;
    EXPECT_EQ(a.outliers_removed, b.outliers_removed) << k;
    EXPECT_EQ(a.max_object_gamma, b.max_object_gamma) << k;
  }
}
}  // namespace
}  // namespace dsavoid
