// Tracking across frames: stable ids through crossings and missed frames,
// births after N frames, velocity estimates.

#include "dsavoid/library/tracker.h"

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "dsavoid/core/superquadric.h"
#include "library/synthetic_scene.h"

namespace dsavoid {
namespace {

using testing_scene::MovingSphere;
using testing_scene::Observe;

constexpr double kDt = 1.0 / 30.0;
constexpr double kNoise = 0.003;  // m, centroid noise per axis

TEST(TrackerTest, ConfirmsAfterNFramesAndKeepsTheId) {
  TrackerOptions options;
  options.frames_to_confirm = 3;
  Tracker tracker(options);
  std::mt19937 rng(1);
  const MovingSphere ball{Vec<3>(1.0, 0.0, 0.5), Vec<3>(0.0, 0.2, 0.0), 0.1};
  for (int k = 0; k < 30; ++k) {
    const TrackerUpdate update =
        tracker.Update({Observe(ball, k * kDt, kNoise, &rng)}, k * kDt);
    ASSERT_EQ(tracker.tracks().size(), 1u);
    const Track& track = tracker.tracks()[0];
    EXPECT_EQ(track.id, 1);
    EXPECT_EQ(update.observation_track, std::vector<int>{1});
    EXPECT_EQ(track.confirmed(), k >= 2) << k;
    EXPECT_EQ(update.num_confirmed_now, k == 2 ? 1 : 0) << k;
    EXPECT_EQ(update.num_started, k == 0 ? 1 : 0);
  }
}

// Stated tolerance: after 1 s at 30 Hz with 3 mm centroid noise, each
// velocity component within 0.05 m/s.
TEST(TrackerTest, EstimatesVelocityWithinTolerance) {
  Tracker tracker;
  std::mt19937 rng(2);
  const MovingSphere a{Vec<3>(1.0, -0.5, 0.5), Vec<3>(0.0, 0.4, 0.0), 0.08};
  const MovingSphere b{Vec<3>(1.5, 0.5, 0.3), Vec<3>(-0.2, 0.0, 0.1), 0.12};
  for (int k = 0; k <= 30; ++k) {
    const double t = k * kDt;
    tracker.Update({Observe(a, t, kNoise, &rng), Observe(b, t, kNoise, &rng)},
                   t);
  }
  ASSERT_EQ(tracker.tracks().size(), 2u);
  const Track* ta = tracker.FindTrack(1);
  const Track* tb = tracker.FindTrack(2);
  ASSERT_NE(ta, nullptr);
  ASSERT_NE(tb, nullptr);
  EXPECT_LT((ta->velocity_W() - a.velocity_W).cwiseAbs().maxCoeff(), 0.05);
  EXPECT_LT((tb->velocity_W() - b.velocity_W).cwiseAbs().maxCoeff(), 0.05);
  EXPECT_LT((ta->position_W() - a.At(1.0)).norm(), 0.01);
  // The filter's own velocity sigma is larger than the error (it assumes
  // 1 cm centroid noise and hand-like accelerations): conservative.
  EXPECT_GT(std::sqrt(ta->filter.velocity_covariance()(0, 0)),
            (ta->velocity_W() - a.velocity_W).cwiseAbs().maxCoeff());
  // The envelope follows the filtered position.
  EXPECT_LT((ta->envelope.center() - a.At(1.0)).norm(), 0.01);
  EXPECT_NEAR(ta->envelope_half_sizes[0], 0.08, 1e-12);
}

// Two equal balls cross (closest approach 4 cm, radius 5 cm) with one frame
// near the crossing missing both: each keeps its id, and the velocities
// stay those of its own ball.
TEST(TrackerTest, IdsSurviveACrossingAndAMissedFrame) {
  Tracker tracker;
  std::mt19937 rng(4);
  const MovingSphere a{Vec<3>(1.0, -0.5, 0.50), Vec<3>(0.0, 0.5, 0.0), 0.05};
  const MovingSphere b{Vec<3>(1.0, 0.5, 0.54), Vec<3>(0.0, -0.5, 0.0), 0.05};
  const int frames = 60;  // crossing at t = 1 s, frame 30
  for (int k = 0; k <= frames; ++k) {
    const double t = k * kDt;
    std::vector<ObservedObject> observations;
    if (k != 29) {
      observations = {Observe(b, t, kNoise, &rng), Observe(a, t, kNoise, &rng)};
    }
    const TrackerUpdate update = tracker.Update(observations, t);
    if (k == 29) {
      EXPECT_EQ(update.num_coasting, 2);
      EXPECT_EQ(update.num_confirmed, 2);
      EXPECT_EQ(tracker.tracks().size(), 2u);
    } else if (k >= 3) {
      // Observation 0 is ball b (id 1: seen first), 1 is ball a.
      EXPECT_EQ(update.observation_track, (std::vector<int>{1, 2})) << k;
      EXPECT_EQ(update.num_started, 0) << k;
    }
  }
  const Track* tb = tracker.FindTrack(1);
  const Track* ta = tracker.FindTrack(2);
  ASSERT_NE(ta, nullptr);
  ASSERT_NE(tb, nullptr);
  EXPECT_LT((ta->velocity_W() - a.velocity_W).norm(), 0.1);
  EXPECT_LT((tb->velocity_W() - b.velocity_W).norm(), 0.1);
  EXPECT_EQ(tracker.tracks().size(), 2u);
}

TEST(TrackerTest, AssociateIsTheUpdatesPairingWithoutChangingAnything) {
  Tracker tracker;
  std::mt19937 rng(8);
  const MovingSphere a{Vec<3>(1.0, -0.5, 0.50), Vec<3>(0.0, 0.5, 0.0), 0.05};
  const MovingSphere b{Vec<3>(1.0, 0.5, 0.54), Vec<3>(0.0, -0.5, 0.0), 0.05};
  const MovingSphere c{Vec<3>(0.0, 0.0, 0.5), Vec<3>(0.0, 0.0, 0.0), 0.08};
  for (int k = 0; k <= 40; ++k) {
    const double t = k * kDt;
    std::vector<ObservedObject> observations = {Observe(a, t, kNoise, &rng),
                                                Observe(b, t, kNoise, &rng)};
    if (k >= 20) observations.push_back(Observe(c, t, kNoise, &rng));
    if (k % 7 == 3) observations.erase(observations.begin());
    const std::vector<Track> before = tracker.tracks();
    const std::vector<int> ids = tracker.Associate(observations, t);
    ASSERT_EQ(tracker.tracks().size(), before.size());
    for (size_t i = 0; i < before.size(); ++i) {
      EXPECT_EQ(tracker.tracks()[i].filter.state(), before[i].filter.state());
    }
    const TrackerUpdate update = tracker.Update(observations, t);
    for (size_t j = 0; j < observations.size(); ++j) {
      if (ids[j] >= 0) {
        EXPECT_EQ(update.observation_track[j], ids[j]) << k;
      } else {
        // A new track: its id did not exist before.
        for (const Track& track : before) {
          EXPECT_NE(track.id, update.observation_track[j]);
        }
      }
    }
  }
  EXPECT_THROW(tracker.Associate({}, 0.0), std::invalid_argument);
}

TEST(TrackerTest, CoastsWithTheLastEnvelopeThenDies) {
  TrackerOptions options;
  options.max_missed_frames = 3;
  Tracker tracker(options);
  std::mt19937 rng(5);
  const MovingSphere ball{Vec<3>(1.0, 0.0, 0.5), Vec<3>(0.3, 0.0, 0.0), 0.1};
  int k = 0;
  for (; k < 20; ++k) {
    tracker.Update({Observe(ball, k * kDt, kNoise, &rng)}, k * kDt);
  }
  for (int missed = 1; missed <= 4; ++missed, ++k) {
    const TrackerUpdate update = tracker.Update({}, k * kDt);
    if (missed <= 3) {
      ASSERT_EQ(tracker.tracks().size(), 1u);
      const Track& track = tracker.tracks()[0];
      EXPECT_EQ(track.status, TrackStatus::kCoasting);
      EXPECT_EQ(track.missed_frames, missed);
      EXPECT_EQ(track.envelope.shape().type_name(), "sphere");
      // Predicted on with the estimated velocity.
      EXPECT_LT((track.envelope.center() - ball.At(k * kDt)).norm(), 0.02);
    } else {
      EXPECT_EQ(update.num_deleted, 1);
      EXPECT_TRUE(tracker.tracks().empty());
    }
  }
}

TEST(TrackerTest, TentativeTrackDiesAtItsFirstMissAndIdsAreNotReused) {
  Tracker tracker;
  std::mt19937 rng(6);
  const MovingSphere ball{Vec<3>(1.0, 0.0, 0.5), Vec<3>::Zero(), 0.1};
  tracker.Update({Observe(ball, 0.0, kNoise, &rng)}, 0.0);
  const TrackerUpdate update = tracker.Update({}, kDt);
  EXPECT_EQ(update.num_deleted, 1);
  EXPECT_TRUE(tracker.tracks().empty());
  tracker.Update({Observe(ball, 2 * kDt, kNoise, &rng)}, 2 * kDt);
  ASSERT_EQ(tracker.tracks().size(), 1u);
  EXPECT_EQ(tracker.tracks()[0].id, 2);
}

// A far jump and a change of size start a new track instead of corrupting
// the old one.
TEST(TrackerTest, GatesRejectJumpsAndSizeChanges) {
  Tracker tracker;
  std::mt19937 rng(7);
  const MovingSphere ball{Vec<3>(1.0, 0.0, 0.5), Vec<3>::Zero(), 0.1};
  for (int k = 0; k < 5; ++k) {
    tracker.Update({Observe(ball, k * kDt, kNoise, &rng)}, k * kDt);
  }
  const MovingSphere jumped{Vec<3>(1.5, 0.0, 0.5), Vec<3>::Zero(), 0.1};
  TrackerUpdate update =
      tracker.Update({Observe(jumped, 5 * kDt, kNoise, &rng)}, 5 * kDt);
  EXPECT_EQ(update.num_associated, 0);
  EXPECT_EQ(update.num_started, 1);
  const MovingSphere grown{Vec<3>(1.0, 0.0, 0.5), Vec<3>::Zero(), 0.3};
  update = tracker.Update({Observe(grown, 6 * kDt, kNoise, &rng)}, 6 * kDt);
  EXPECT_EQ(update.num_associated, 0);
}

TEST(TrackerTest, HalfSizesOfNonQuadraticEnvelopes) {
  // A box-like superquadric: half-sizes are its semi-axes.
  const Superquadric box(Eigen::Vector3d(0.2, 0.1, 0.3), 0.3, 0.3);
  const Vec<3> half = EnvelopeHalfSizes(box);
  EXPECT_NEAR(half[0], 0.2, 1e-9);
  EXPECT_NEAR(half[1], 0.1, 1e-9);
  EXPECT_NEAR(half[2], 0.3, 1e-9);
}

TEST(TrackerTest, RejectsBadInput) {
  TrackerOptions options;
  options.frames_to_confirm = 0;
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("frames_to_confirm"), std::string::npos);
  EXPECT_THROW(Tracker{options}, std::invalid_argument);
  options = TrackerOptions();
  options.extent_sigma = -1.0;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("extent_sigma"), std::string::npos) << why;

  Tracker tracker;
  tracker.Update({}, 1.0);
  EXPECT_THAT([&] { tracker.Update({}, 1.0); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("time_s > last_time_")));
  ObservedObject bad;
  bad.fit_residual = -1.0;
  EXPECT_THAT([&] { tracker.Update({bad}, 2.0); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("o.fit_residual >= 0.0")));
  ObservedObject manual;
  manual.safety_factor = Vec<3>(1.0, 0.5, 1.0);
  EXPECT_THROW(tracker.Update({manual}, 3.0), std::invalid_argument);
  ObservedObject sizes;
  sizes.envelope_half_sizes = Vec<3>(0.1, 0.0, 0.1);
  EXPECT_THAT([&] { tracker.Update({sizes}, 4.0); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("envelope_half_sizes")));
}

TEST(TrackerTest, GivenEnvelopeHalfSizesAreUsed) {
  Tracker tracker;
  std::mt19937 rng(9);
  const MovingSphere a{Vec<3>(1.0, 0.0, 0.5), Vec<3>(0.0, 0.0, 0.0), 0.05};
  ObservedObject o = Observe(a, 0.0, 0.0, &rng);
  tracker.Update({o}, 0.0);
  EXPECT_LT(
      (tracker.tracks()[0].envelope_half_sizes - Vec<3>::Constant(0.05)).norm(),
      1e-12);
  o.envelope_half_sizes = Vec<3>(0.05, 0.05, 0.05 + 1e-9);
  tracker.Update({o}, kDt);
  EXPECT_EQ(tracker.tracks()[0].envelope_half_sizes, *o.envelope_half_sizes);
}

}  // namespace
}  // namespace dsavoid
