#include "dsavoid/perception/single_object.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "dsavoid/perception/perception_config.h"
#include "envelope_coverage.h"
#include "superquadric_sampling.h"
#include "synthetic_shapes.h"

namespace dsavoid {
namespace {

using testing::Sampling;

using testing::Coverage;

struct Case {
  Eigen::Vector3d axes;
  double eps1, eps2;
};

std::vector<Case> Cases() {
  return {{{0.10, 0.07, 0.12}, 0.3, 0.3}, {{0.06, 0.09, 0.12}, 0.6, 1.0},
          {{0.08, 0.11, 0.07}, 1.0, 1.0}, {{0.12, 0.08, 0.10}, 1.5, 0.6},
          {{0.07, 0.10, 0.09}, 1.0, 1.5}, {{0.09, 0.06, 0.13}, 0.3, 1.0},
          {{0.11, 0.09, 0.06}, 0.6, 0.3}, {{0.08, 0.12, 0.10}, 1.5, 1.5}};
}

// A posed cloud: the true shape sampled, rotated and moved.
Eigen::Matrix3Xd Posed(const Superquadric& truth, int n, Sampling sampling,
                       const Eigen::Matrix3d& R, const Eigen::Vector3d& c,
                       std::mt19937* rng) {
  return (R * testing::SampleSuperquadric(truth, n, sampling, rng)).colwise() +
         c;
}

// Acceptance of issue 11: clean clouds, any sampling: eps within 0.05,
// volume within 15 %, one envelope with every point inside.
TEST(FitSingleObjectTest, RecoversEpsAndVolumeWithAnySampling) {
  std::mt19937 rng(1101);
  double worst_eps = 0.0, worst_volume = 0.0, total_ms = 0.0;
  int fits = 0;
  for (Sampling sampling : {Sampling::kAreaUniform, Sampling::kParametric}) {
    for (const Case& c : Cases()) {
      const Superquadric truth(c.axes, c.eps1, c.eps2);
      const Eigen::Matrix3Xd points =
          Posed(truth, 2000, sampling, testing::RandomRotation3(&rng),
                Eigen::Vector3d(0.3, -0.2, 1.0), &rng);
      const SingleObjectResult r = FitSingleObject(points);
      const EnvelopeResult& e = r.envelope;
      const std::string name = std::string(ToString(sampling)) + " e = (" +
                               std::to_string(c.eps1) + ", " +
                               std::to_string(c.eps2) + ")";
      EXPECT_EQ(r.status, SingleObjectStatus::kOk);
      EXPECT_EQ(r.view.mode, ViewMode::kFullView) << name << r.view.reason;
      EXPECT_EQ(r.outliers.count, 0) << name;
      EXPECT_EQ(r.num_kept, 2000);
      ASSERT_TRUE(e.superquadric.has_value()) << name << e.fallback_reason;
      EXPECT_NEAR(e.superquadric->eps1(), c.eps1, 0.05) << name;
      EXPECT_NEAR(e.superquadric->eps2(), c.eps2, 0.05) << name;
      const double ratio = e.volume / truth.Volume();
      EXPECT_NEAR(ratio, 1.0, 0.15) << name;
      EXPECT_EQ(Coverage(e, points), 1.0) << name;
      worst_eps =
          std::max({worst_eps, std::abs(e.superquadric->eps1() - c.eps1),
                    std::abs(e.superquadric->eps2() - c.eps2)});
      worst_volume = std::max(worst_volume, std::abs(ratio - 1.0));
      total_ms += r.timing.total_ms;
      ++fits;
    }
  }
  std::printf(
      "[ single ] clean: %d clouds, worst |eps error| %.4f, worst |volume "
      "error| %.3f, mean %.1f ms per fit\n",
      fits, worst_eps, worst_volume, total_ms / fits);
}

// Clouds denser along edges and corners than on faces (parametric
// sampling of box-like superquadrics) split into clusters in scene mode;
// here each is one envelope with every point inside.
TEST(FitSingleObjectTest, EdgeDenseCloudsGiveOneEnvelopeCoveringEveryPoint) {
  std::mt19937 rng(1107);
  std::uniform_real_distribution<double> axis(0.04, 0.15);
  const double eps[] = {0.2, 0.3, 0.5, 1.0};
  for (int k = 0; k < 12; ++k) {
    const Superquadric truth(Eigen::Vector3d(axis(rng), axis(rng), axis(rng)),
                             eps[k % 4], eps[(k / 4 + k) % 4]);
    const int n = 1000 + 250 * k;
    const Eigen::Matrix3Xd points =
        Posed(truth, n, Sampling::kParametric, testing::RandomRotation3(&rng),
              Eigen::Vector3d(0.0, 0.1, 0.9), &rng);
    const SingleObjectResult r = FitSingleObject(points);
    EXPECT_EQ(r.outliers.count, 0) << k;
    EXPECT_EQ(Coverage(r.envelope, points), 1.0) << k;
    EXPECT_EQ(r.view.mode, ViewMode::kFullView) << k << r.view.reason;
    EXPECT_LT(r.envelope.volume / truth.Volume(), 1.3) << k;
  }
}

// 20 % outliers uniform in the object's bounding box (axis-aligned, in C):
// the envelope stays near the object and every inlier is inside.
TEST(FitSingleObjectTest, OutliersAreLeftOutAndInliersKept) {
  std::mt19937 rng(1103);
  double worst = 0.0, worst_without = 1e300;
  int removed = 0, total = 0, inliers_removed = 0;
  for (Sampling sampling : {Sampling::kAreaUniform, Sampling::kParametric}) {
    for (const Case& c : Cases()) {
      const Superquadric truth(c.axes, c.eps1, c.eps2);
      const int n_in = 1600, n_out = 400;
      Eigen::Matrix3Xd points(3, n_in + n_out);
      points.leftCols(n_in) =
          Posed(truth, n_in, sampling, testing::RandomRotation3(&rng),
                Eigen::Vector3d(0.3, -0.2, 1.0), &rng);
      const Eigen::Vector3d lo = points.leftCols(n_in).rowwise().minCoeff();
      const Eigen::Vector3d hi = points.leftCols(n_in).rowwise().maxCoeff();
      std::uniform_real_distribution<double> u(0, 1);
      for (int i = n_in; i < n_in + n_out; ++i) {
        for (int k = 0; k < 3; ++k) {
          points(k, i) = lo[k] + (hi[k] - lo[k]) * u(rng);
        }
      }
      const SingleObjectResult r = FitSingleObject(points);
      const double ratio = r.envelope.volume / truth.Volume();
      EXPECT_LT(ratio, 1.3)
          << ToString(sampling) << " " << c.eps1 << " " << c.eps2;
      EXPECT_EQ(Coverage(r.envelope, points.leftCols(n_in)), 1.0);
      EXPECT_EQ(r.outliers.count, static_cast<int>(r.outliers.indices.size()));
      EXPECT_EQ(r.num_kept + r.outliers.count, n_in + n_out);
      EXPECT_THAT(r.outliers.rule, ::testing::HasSubstr("off the surface"));
      for (int i : r.outliers.indices) inliers_removed += i < n_in;
      SingleObjectOptions keep;
      keep.outliers.enabled = false;
      const SingleObjectResult all = FitSingleObject(points, keep);
      EXPECT_EQ(all.outliers.rule, "disabled");
      worst = std::max(worst, ratio);
      worst_without =
          std::min(worst_without, all.envelope.volume / truth.Volume());
      removed += r.outliers.count;
      total += n_out;
    }
  }
  std::printf(
      "[ single ] 20 %% outliers: left out %d of %d (%.0f %%), inliers left "
      "out %d, worst volume / true %.2f (without removal: at least %.2f)\n",
      removed, total, 100.0 * removed / total, inliers_removed, worst,
      worst_without);
}

// An ellipsoid sampled all around, the viewpoint the default origin 1 m
// away (a PCD written without VIEWPOINT): a full view. Completed as a
// single view (the behaviour before the decision) its eps came out
// (0.91, 0.83) and its volume 3.5 times the true one.
TEST(FitSingleObjectTest, CloudAllAroundIsAFullView) {
  std::mt19937 rng(1105);
  const Superquadric truth(Eigen::Vector3d(0.05, 0.06, 0.07), 1.0, 1.0);
  const Eigen::Matrix3Xd all =
      Posed(truth, 3000, Sampling::kAreaUniform, testing::RandomRotation3(&rng),
            Eigen::Vector3d(0.1, 0.0, 0.8), &rng);
  SingleObjectOptions forced;
  forced.view = ViewModeChoice::kSingle;
  // The mirror completion of that time (--single now completes along the
  // viewing rays).
  forced.completion = CompletionMode::kMirror;
  const SingleObjectResult before = FitSingleObject(all, forced);
  EXPECT_EQ(before.view.reason, "forced: single view");
  ASSERT_TRUE(before.envelope.superquadric.has_value());
  EXPECT_GT(std::abs(before.envelope.superquadric->eps2() - 1.0), 0.1);
  EXPECT_GT(before.envelope.volume / truth.Volume(), 2.0);
  for (const Eigen::Vector3d& o :
       {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.1, 0.0, 0.8),
        Eigen::Vector3d(0.1, 0.5, 2.0)}) {
    SingleObjectOptions options;
    options.viewpoint_C = o;
    const SingleObjectResult r = FitSingleObject(all, options);
    EXPECT_EQ(r.view.mode, ViewMode::kFullView) << r.view.reason;
    EXPECT_EQ(r.envelope.num_virtual_points, 0);
    ASSERT_TRUE(r.envelope.superquadric.has_value());
    EXPECT_NEAR(r.envelope.superquadric->eps1(), 1.0, 0.05);
    EXPECT_NEAR(r.envelope.superquadric->eps2(), 1.0, 0.05);
    EXPECT_NEAR(r.envelope.volume / truth.Volume(), 1.0, 0.15);
  }
  SingleObjectOptions inside;
  inside.viewpoint_C = Eigen::Vector3d(0.1, 0.0, 0.8);
  EXPECT_TRUE(FitSingleObject(all, inside).view.viewpoint_inside);
}

// The points an outside viewpoint sees (outward normal towards it): a
// single view, still completed behind its visible side.
TEST(FitSingleObjectTest, TrueSingleViewIsStillCompleted) {
  std::mt19937 rng(1109);
  const Superquadric truth(Eigen::Vector3d(0.05, 0.06, 0.07), 0.6, 1.0);
  const Eigen::Matrix3d R = testing::RandomRotation3(&rng);
  const Eigen::Vector3d center(0.1, 0.0, 0.8);
  const Eigen::Matrix3Xd all =
      Posed(truth, 4000, Sampling::kAreaUniform, R, center, &rng);
  for (const Eigen::Vector3d& o :
       {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.1, 0.6, 1.6)}) {
    std::vector<Eigen::Index> visible;
    Eigen::VectorXd g(3);
    for (Eigen::Index i = 0; i < all.cols(); ++i) {
      truth.GammaAndGradient(R.transpose() * (all.col(i) - center), g);
      if ((R * g).dot(o - all.col(i)) > 0) visible.push_back(i);
    }
    Eigen::Matrix3Xd view(3, static_cast<Eigen::Index>(visible.size()));
    for (std::size_t k = 0; k < visible.size(); ++k) {
      view.col(static_cast<Eigen::Index>(k)) = all.col(visible[k]);
    }
    SingleObjectOptions options;
    options.viewpoint_C = o;
    const SingleObjectResult r = FitSingleObject(view, options);
    EXPECT_EQ(r.view.mode, ViewMode::kSingleView) << r.view.reason;
    EXPECT_LT(r.view.occluded_fraction, 0.05);
    EXPECT_EQ(r.outliers.count, 0);
    EXPECT_GT(r.envelope.num_virtual_points, view.cols() / 2);
    EXPECT_EQ(Coverage(r.envelope, view), 1.0);
    EXPECT_GE(Coverage(r.envelope, all), 0.99);  // the hidden side too
  }
}

// An organized cloud (one depth image) is a single view by construction:
// the occlusion test is not asked. Points all around an ellipsoid, which
// the test calls a full view, show the difference.
TEST(FitSingleObjectTest, AnOrganizedCloudIsASingleView) {
  std::mt19937 rng(1110);
  const Superquadric truth(Eigen::Vector3d(0.05, 0.06, 0.07), 1.0, 1.0);
  const Eigen::Matrix3Xd all =
      Posed(truth, 3000, Sampling::kAreaUniform, Eigen::Matrix3d::Identity(),
            Eigen::Vector3d(0.0, 0.0, 0.8), &rng);
  SingleObjectOptions options;
  options.outliers.enabled = false;
  const SingleObjectResult unknown = FitSingleObject(all, options);
  EXPECT_EQ(unknown.view.mode, ViewMode::kFullView) << unknown.view.reason;
  options.organized = true;
  const SingleObjectResult organized = FitSingleObject(all, options);
  EXPECT_EQ(organized.view.mode, ViewMode::kSingleView);
  EXPECT_EQ(organized.view.reason, "organized: one depth image");
  EXPECT_EQ(Coverage(organized.envelope, all), 1.0);
  // A forced choice still wins.
  options.view = ViewModeChoice::kFull;
  EXPECT_EQ(FitSingleObject(all, options).view.mode, ViewMode::kFullView);
}

// Step 4 of the outlier rule (issue 13, docs/reliability.md "The fit at
// scale"): single views of pinched superquadrics (eps1 1.4-1.8, diamond
// sections) with 20 % outliers, like the soak's clouds 3372 and 4011. The
// robust superquadric does not follow the pinched rim, so rules 1-3 leave
// out rim points, and some lie (just) outside the envelope of the rest;
// putting back the outliers within tau of the envelope covers them.
TEST(FitSingleObjectTest, SingleViewRimPointsNearTheEnvelopeArePutBack) {
  std::mt19937 rng(1301);
  int uncovered_without = 0, put_back = 0, removed = 0, injected = 0;
  for (const double eps1 : {1.4, 1.6, 1.8}) {
    for (const double eps2 : {1.5, 1.7}) {
      for (int pose = 0; pose < 3; ++pose) {
        const Superquadric truth(Eigen::Vector3d(0.05, 0.19, 0.13), eps1, eps2);
        const Eigen::Matrix3d R = testing::RandomRotation3(&rng);
        const Eigen::Vector3d center(0.1, -0.1, 1.0);
        const Eigen::Matrix3Xd all =
            Posed(truth, 1500, Sampling::kAreaUniform, R, center, &rng);
        std::vector<Eigen::Index> visible;
        Eigen::VectorXd g(3);
        for (Eigen::Index i = 0; i < all.cols(); ++i) {
          truth.GammaAndGradient(R.transpose() * (all.col(i) - center), g);
          if ((R * g).dot(-all.col(i)) > 0) visible.push_back(i);
        }
        const auto n_in = static_cast<Eigen::Index>(visible.size());
        const Eigen::Index n_out = n_in / 5;
        Eigen::Matrix3Xd points(3, n_in + n_out);
        for (Eigen::Index k = 0; k < n_in; ++k) {
          points.col(k) = all.col(visible[static_cast<std::size_t>(k)]);
        }
        const Eigen::Vector3d lo = points.leftCols(n_in).rowwise().minCoeff();
        const Eigen::Vector3d hi = points.leftCols(n_in).rowwise().maxCoeff();
        std::uniform_real_distribution<double> u(-0.6, 0.6);
        for (Eigen::Index i = n_in; i < n_in + n_out; ++i) {
          for (int k = 0; k < 3; ++k) {
            points(k, i) = 0.5 * (lo[k] + hi[k]) + (hi[k] - lo[k]) * u(rng);
          }
        }
        const SingleObjectResult r = FitSingleObject(points);
        ASSERT_EQ(r.view.mode, ViewMode::kSingleView) << r.view.reason;
        EXPECT_EQ(Coverage(r.envelope, points.leftCols(n_in)), 1.0)
            << eps1 << " " << eps2 << " " << pose << ": " << r.outliers.rule;
        EXPECT_EQ(r.outliers.count,
                  static_cast<int>(r.outliers.indices.size()));
        EXPECT_EQ(r.num_kept + r.outliers.count, n_in + n_out);
        for (int i : r.outliers.indices) {
          EXPECT_TRUE(r.outliers.mask[static_cast<std::size_t>(i)]);
          removed += i >= n_in;
        }
        if (r.outliers.kept_near_envelope > 0) {
          EXPECT_THAT(r.outliers.rule, ::testing::HasSubstr("of the envelope"));
        }
        put_back += r.outliers.kept_near_envelope;
        injected += static_cast<int>(n_out);
        SingleObjectOptions without;
        without.near_envelope_ratio = 0;
        const SingleObjectResult w = FitSingleObject(points, without);
        EXPECT_EQ(w.outliers.kept_near_envelope, 0);
        if (Coverage(w.envelope, points.leftCols(n_in)) < 1.0) {
          ++uncovered_without;
        }
      }
    }
  }
  std::printf(
      "[ single ] pinched single views: %d of 18 not covered without step "
      "4; %d points put back; outliers left out %d of %d (%.0f %%)\n",
      uncovered_without, put_back, removed, injected,
      100.0 * removed / injected);
  EXPECT_GT(uncovered_without, 0);  // the step is what covers them
}

TEST(FitSingleObjectTest, RejectsBadOptionsAndPoints) {
  const Eigen::Matrix3Xd points = Eigen::Matrix3Xd::Random(3, 100);
  EXPECT_THAT([&] { FitSingleObject(Eigen::Matrix3Xd(3, 0)); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("FitSingleObject: no points")));
  Eigen::Matrix3Xd bad = points;
  bad(1, 7) = std::nan("");
  EXPECT_THAT([&] { FitSingleObject(bad); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("FitSingleObject")));
  const auto fails = [&](const SingleObjectOptions& o) {
    try {
      FitSingleObject(points, o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  SingleObjectOptions o;
  o.viewpoint_C.x() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(fails(o), "FitSingleObject: options: viewpoint must be finite");
  o = {};
  o.outliers.link_ratio = 0;
  EXPECT_EQ(fails(o),
            "FitSingleObject: options: outliers: link_ratio must be finite "
            "and > 0, got 0");
  o = {};
  o.outliers.face_radius_ratio = 0.5;
  EXPECT_EQ(fails(o),
            "FitSingleObject: options: outliers: face_radius_ratio must be "
            "finite and >= 1, got 0.5");
  o = {};
  o.near_envelope_ratio = -1;
  EXPECT_EQ(fails(o),
            "FitSingleObject: options: near_envelope_ratio must be finite "
            "and >= 0, got -1");
  o = {};
  o.near_envelope_rounds = 101;
  EXPECT_EQ(fails(o),
            "FitSingleObject: options: near_envelope_rounds must be in "
            "[0, 100], got 101");
  o = {};
  o.outliers.min_group_points = 0;
  EXPECT_THAT(fails(o), ::testing::HasSubstr("min_group_points"));
  o = {};
  o.view_mode.full_view_fraction = 1.0;
  EXPECT_THAT(fails(o), ::testing::HasSubstr("view_mode: full_view_fraction"));
  o = {};
  o.envelope.noise_margin = -1;
  EXPECT_THAT(fails(o), ::testing::HasSubstr("envelope: noise_margin"));
  EXPECT_THAT([&] { FindObjectOutliers(Eigen::Matrix3Xd(3, 0)); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("FindObjectOutliers: no points")));
  // Few points: nothing removed, and the reason.
  const ObjectOutliers few = FindObjectOutliers(points.leftCols(10));
  EXPECT_EQ(few.count, 0);
  EXPECT_EQ(few.rule, "too few points: 10 < 50");
}

}  // namespace
}  // namespace dsavoid
