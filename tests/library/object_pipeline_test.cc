// The frame-level composition on synthetic sequences (moving analytic
// obstacles sampled per frame): a known object is recognised and never
// refitted, an unknown one is fitted once and refitted only when it grows
// or its points leave the envelope, caches follow their tracks through a
// crossing and a missed frame, and the velocity is estimated.

#include "dsavoid/library/object_pipeline.h"

#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "dsavoid/core/sphere.h"
#include "dsavoid/core/superellipsoid.h"
#include "library/cloud_samples.h"

namespace dsavoid {
namespace {

constexpr double kDt = 1.0 / 30.0;
constexpr double kNoise = 0.001;  // m per coordinate

// Test double of a fit: the sphere about the centroid through the farthest
// point plus 5 mm. Counts its calls.
struct CountingSphereFit {
  int* calls;
  std::optional<Obstacle<3>> operator()(const Cluster& cluster) const {
    ++*calls;
    const Vec<3> c = cluster.points_W.rowwise().mean();
    const double r =
        (cluster.points_W.colwise() - c).colwise().norm().maxCoeff() + 0.005;
    Obstacle<3> ball(std::make_unique<Sphere>(3, r));
    ball.SetPose(c, Mat<3>::Identity());
    return ball;
  }
};

ObjectPipelineOptions Options() {
  ObjectPipelineOptions options;
  options.world.tracker.frames_to_confirm = 1;
  return options;
}

Cluster EllipsoidCluster(const Vec<3>& center, const Vec<3>& axes,
                         std::mt19937* rng, int n = 400) {
  Cluster cluster;
  cluster.points_W = testing_clouds::Ellipsoid(center, axes, n, kNoise, rng);
  cluster.sensor_W = Vec<3>(0.0, -1.0, 1.2);
  return cluster;
}

TEST(ObjectPipelineTest, UnknownObjectIsFittedOnceOver30Frames) {
  // The real fit (FitEnvelope), counted.
  int fits = 0;
  const FitFunction envelope_fit = EnvelopeFitFunction();
  ObjectPipeline pipeline(Options(), [&](const Cluster& cluster) {
    ++fits;
    return envelope_fit(cluster);
  });
  std::mt19937 rng(1);
  const Vec<3> start(0.4, -0.2, 0.8);
  const Vec<3> velocity(0.15, 0.1, 0.0);  // m/s
  const Vec<3> axes(0.05, 0.04, 0.07);
  int id = -1;
  for (int k = 0; k < 30; ++k) {
    const double t = k * kDt;
    const ObjectFrame frame = pipeline.Process(
        {EllipsoidCluster(start + t * velocity, axes, &rng)}, t);
    ASSERT_EQ(frame.clusters.size(), 1u);
    const ClusterOutcome& out = frame.clusters[0];
    if (k == 0) {
      id = out.track_id;
      EXPECT_EQ(out.source, EnvelopeSource::kFitted);
      EXPECT_EQ(out.reason, RefitReason::kNewTrack);
    } else {
      EXPECT_EQ(out.track_id, id) << k;
      EXPECT_EQ(out.source, EnvelopeSource::kCached) << k;
      EXPECT_EQ(out.reason, RefitReason::kNone) << k;
      EXPECT_LE(out.coverage_margin, 0.01) << k;
    }
    EXPECT_EQ(out.refits, 1) << k;
    EXPECT_TRUE(out.recognised_name.empty());
  }
  EXPECT_EQ(fits, 1);
  EXPECT_EQ(pipeline.refits(id), 1);
  // Velocity from the centroids of 400 noisy surface points per frame:
  // within 2 cm/s of the truth after 30 frames.
  const Track* track = pipeline.world().tracker().FindTrack(id);
  ASSERT_NE(track, nullptr);
  EXPECT_LT((track->velocity_W() - velocity).norm(), 0.02);
  // The published obstacle is the fitted envelope, moved with the object.
  const WorldQuery query =
      pipeline.world().Query(start + 29 * kDt * velocity + Vec<3>(0.3, 0, 0));
  EXPECT_EQ(query.closest_id, id);
}

TEST(ObjectPipelineTest, KnownObjectIsRecognisedAndNeverRefitted) {
  // Test double of a recognizer: knows a "mug" (half-sizes 4 x 4 x 6 cm)
  // and places the library envelope at the cluster's centroid.
  int recognitions = 0;
  const RecognizeFunction recognize =
      [&](const Cluster& cluster) -> std::optional<RecognisedObject> {
    ++recognitions;
    const Vec<3> lo = cluster.points_W.rowwise().minCoeff();
    const Vec<3> hi = cluster.points_W.rowwise().maxCoeff();
    if (((0.5 * (hi - lo)) - Vec<3>(0.04, 0.04, 0.06)).cwiseAbs().maxCoeff() >
        0.006) {
      return std::nullopt;
    }
    Obstacle<3> mug(std::make_unique<Superellipsoid>(
        std::vector<double>{0.05, 0.05, 0.07}, std::vector<double>{2, 4, 2}));
    mug.SetPose(0.5 * (hi + lo), Mat<3>::Identity());
    RecognisedObject object{"mug", std::move(mug), Vec<3>::Constant(1.2), 2.0,
                            0.93};
    return object;
  };
  int fits = 0;
  ObjectPipeline pipeline(Options(), CountingSphereFit{&fits}, recognize);
  std::mt19937 rng(2);
  for (int k = 0; k < 30; ++k) {
    const double t = k * kDt;
    const Vec<3> mug_at(0.5 + 0.2 * t, 0.0, 0.8);
    const Vec<3> box_at(0.0, 0.5, 0.8 - 0.1 * t);
    Cluster box;
    box.points_W =
        testing_clouds::Box(box_at, Vec<3>(0.1, 0.08, 0.05), 400, kNoise, &rng);
    const ObjectFrame frame = pipeline.Process(
        {EllipsoidCluster(mug_at, Vec<3>(0.04, 0.04, 0.06), &rng), box}, t);
    const ClusterOutcome& mug = frame.clusters[0];
    EXPECT_EQ(mug.source, EnvelopeSource::kRecognised) << k;
    EXPECT_EQ(mug.recognised_name, "mug");
    EXPECT_EQ(mug.fitness, 0.93);
    EXPECT_EQ(mug.refits, 0);
    EXPECT_EQ(frame.clusters[1].source,
              k == 0 ? EnvelopeSource::kFitted : EnvelopeSource::kCached);
    EXPECT_EQ(frame.num_recognised, 1);
    // The library preferences reach the inflation.
    ASSERT_EQ(frame.world.obstacles.size(), 2u);
    EXPECT_EQ(frame.world.obstacles[0].inflation.reactivity, 2.0);
    EXPECT_EQ(frame.world.obstacles[0].inflation.safety_factor,
              Vec<3>::Constant(1.2));
  }
  // Each cluster was offered to the recognizer once (when new), the box
  // fitted once, the mug never.
  EXPECT_EQ(recognitions, 2);
  EXPECT_EQ(fits, 1);
}

TEST(ObjectPipelineTest, RefitsWhenTheObjectGrows) {
  int fits = 0;
  ObjectPipeline pipeline(Options(), CountingSphereFit{&fits});
  std::mt19937 rng(3);
  for (int k = 0; k < 20; ++k) {
    const double size = k < 10 ? 0.05 : 0.065;  // grows by 30 % at frame 10
    const ObjectFrame frame = pipeline.Process(
        {EllipsoidCluster(Vec<3>(0.5, 0.0, 0.8), Vec<3>::Constant(size), &rng)},
        k * kDt);
    const ClusterOutcome& out = frame.clusters[0];
    if (k == 10) {
      EXPECT_EQ(out.source, EnvelopeSource::kFitted);
      EXPECT_EQ(out.reason, RefitReason::kExtentChanged);
    } else if (k > 0) {
      EXPECT_EQ(out.source, EnvelopeSource::kCached) << k;
    }
    EXPECT_EQ(out.refits, k < 10 ? 1 : 2);
  }
  EXPECT_EQ(fits, 2);
}

TEST(ObjectPipelineTest, RefitsWhenPointsLeaveTheEnvelope) {
  // A ball of radius 5 cm becomes a cube of half-side 5 cm: the same
  // bounding box, but the corners lie 3.7 cm outside the cached envelope.
  int fits = 0;
  ObjectPipeline pipeline(Options(), CountingSphereFit{&fits});
  std::mt19937 rng(4);
  const Vec<3> c(0.5, 0.0, 0.8);
  for (int k = 0; k < 12; ++k) {
    Cluster cluster;
    cluster.points_W = k < 6 ? testing_clouds::Ellipsoid(
                                   c, Vec<3>::Constant(0.05), 400, kNoise, &rng)
                             : testing_clouds::Box(c, Vec<3>::Constant(0.05),
                                                   400, kNoise, &rng);
    const ObjectFrame frame = pipeline.Process({cluster}, k * kDt);
    const ClusterOutcome& out = frame.clusters[0];
    if (k == 6) {
      EXPECT_EQ(out.source, EnvelopeSource::kFitted);
      EXPECT_EQ(out.reason, RefitReason::kNotCovered);
    } else if (k > 0) {
      EXPECT_EQ(out.source, EnvelopeSource::kCached) << k;
      EXPECT_LE(out.coverage_margin, 0.01);
    }
  }
  EXPECT_EQ(fits, 2);
}

TEST(ObjectPipelineTest, CachesFollowTheirTracksThroughACrossingAndAMiss) {
  // Two balls of different sizes cross (4 cm apart in z at t = 1 s); ball
  // a is not seen at frame 20. A swapped cache would fail the extent test
  // and refit: each is fitted exactly once.
  int fits = 0;
  ObjectPipeline pipeline(Options(), CountingSphereFit{&fits});
  std::mt19937 rng(5);
  int id_a = -1;
  int id_b = -1;
  for (int k = 0; k <= 60; ++k) {
    const double t = k * kDt;
    const Vec<3> a(1.0, -0.5 + 0.5 * t, 0.50);
    const Vec<3> b(1.0, 0.5 - 0.5 * t, 0.54);
    std::vector<Cluster> clusters = {
        EllipsoidCluster(b, Vec<3>::Constant(0.035), &rng)};
    if (k != 20) {
      clusters.push_back(EllipsoidCluster(a, Vec<3>::Constant(0.05), &rng));
    }
    const ObjectFrame frame = pipeline.Process(clusters, t);
    if (k == 0) {
      id_b = frame.clusters[0].track_id;
      id_a = frame.clusters[1].track_id;
      continue;
    }
    EXPECT_EQ(frame.clusters[0].track_id, id_b) << k;
    EXPECT_EQ(frame.clusters[0].source, EnvelopeSource::kCached) << k;
    if (k != 20) {
      EXPECT_EQ(frame.clusters[1].track_id, id_a) << k;
      EXPECT_EQ(frame.clusters[1].source, EnvelopeSource::kCached) << k;
    } else {
      EXPECT_EQ(frame.world.tracker.num_coasting, 1);
    }
  }
  EXPECT_EQ(fits, 2);
  EXPECT_EQ(pipeline.refits(id_a), 1);
  EXPECT_EQ(pipeline.refits(id_b), 1);
}

TEST(ObjectPipelineTest, NoFitMeansTheDefaultEnvelope) {
  ObjectPipeline pipeline(Options(),
                          [](const Cluster&) -> std::optional<Obstacle<3>> {
                            return std::nullopt;
                          });
  std::mt19937 rng(6);
  const ObjectFrame frame = pipeline.Process(
      {EllipsoidCluster(Vec<3>(0.5, 0, 0.8), Vec<3>::Constant(0.05), &rng)},
      0.0);
  EXPECT_EQ(frame.clusters[0].source, EnvelopeSource::kDefault);
  EXPECT_EQ(frame.num_default, 1);
  EXPECT_EQ(frame.world.obstacles.size(), 1u);
}

TEST(ObjectPipelineTest, ClustersOfAPerceptionResult) {
  PerceptionResult result;
  PerceivedObject object;
  object.points_C = Eigen::Matrix3Xd::Random(3, 10);
  result.objects.push_back(object);
  Eigen::Isometry3d T_WC = Eigen::Isometry3d::Identity();
  T_WC.translation() = Eigen::Vector3d(1.0, 2.0, 3.0);
  const std::vector<Cluster> clusters =
      ObjectPipeline::ClustersOf(result, T_WC, Vec<3>(0.0, 0.0, -1.0));
  ASSERT_EQ(clusters.size(), 1u);
  EXPECT_EQ(
      clusters[0].points_W,
      (object.points_C.colwise() + Eigen::Vector3d(1.0, 2.0, 3.0)).eval());
  EXPECT_EQ(clusters[0].sensor_W, Vec<3>(1.0, 2.0, 2.0));
}

TEST(ObjectPipelineTest, RejectsBadInputAndChangesNothing) {
  int fits = 0;
  ObjectPipeline pipeline(Options(), CountingSphereFit{&fits});
  std::mt19937 rng(7);
  Cluster good =
      EllipsoidCluster(Vec<3>(0.5, 0, 0.8), Vec<3>::Constant(0.05), &rng);
  pipeline.Process({good}, 0.0);
  Cluster bad = good;
  bad.points_W(2, 5) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(pipeline.Process({good, bad}, kDt), std::invalid_argument);
  EXPECT_THROW(pipeline.Process({Cluster{}}, kDt), std::invalid_argument);
  EXPECT_THROW(pipeline.Process({good}, 0.0), std::invalid_argument);  // time
  EXPECT_EQ(fits, 1);
  const ObjectFrame frame = pipeline.Process({good}, kDt);
  EXPECT_EQ(frame.clusters[0].source, EnvelopeSource::kCached);
  EXPECT_EQ(pipeline.world().tracker().tracks().size(), 1u);

  ObjectPipelineOptions options = Options();
  options.coverage_tolerance = -1.0;
  EXPECT_THROW(ObjectPipeline{options}, std::invalid_argument);
  options = Options();
  options.coverage_points = 0;
  EXPECT_THROW(ObjectPipeline{options}, std::invalid_argument);
  options = Options();
  options.extent_tolerance_ratio = std::nan("");
  EXPECT_THROW(ObjectPipeline{options}, std::invalid_argument);
  EnvelopeOptions fit;
  fit.noise_margin = -1.0;
  EXPECT_THROW(EnvelopeFitFunction(fit), std::invalid_argument);
  Eigen::Isometry3d T_WC = Eigen::Isometry3d::Identity();
  T_WC.translation().y() = std::numeric_limits<double>::infinity();
  EXPECT_THROW(ObjectPipeline::ClustersOf(PerceptionResult{}, T_WC),
               std::invalid_argument);
}

TEST(ObjectPipelineTest, BadRecognizerPreferencesChangeNothing) {
  int fits = 0;
  const RecognizeFunction bad =
      [](const Cluster& cluster) -> std::optional<RecognisedObject> {
    Obstacle<3> ball(std::make_unique<Sphere>(3, 0.1));
    ball.SetPose(cluster.points_W.rowwise().mean(), Mat<3>::Identity());
    return RecognisedObject{"bad", std::move(ball), Vec<3>(1.0, 0.5, 1.0),
                            std::nullopt, 0.5};
  };
  ObjectPipeline pipeline(Options(), CountingSphereFit{&fits}, bad);
  std::mt19937 rng(8);
  EXPECT_THROW(
      pipeline.Process(
          {EllipsoidCluster(Vec<3>(0.5, 0, 0.8), Vec<3>::Constant(0.05), &rng)},
          0.0),
      std::invalid_argument);
  EXPECT_TRUE(pipeline.world().tracker().tracks().empty());
}

}  // namespace
}  // namespace dsavoid
