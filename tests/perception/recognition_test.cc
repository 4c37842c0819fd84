#include "dsavoid/perception/recognition.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/quantile.h"
#include "dsavoid/core/sphere.h"
#include "dsavoid/core/superellipsoid.h"
#include "perception/recognition_views.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;
using testing::LibraryObjects;
using testing::RandomViewPose;
using testing::TestObject;
using testing::UnknownObjects;
using testing::View;

constexpr int kModelPoints = 2000;
constexpr int kViewPoints = 1500;
constexpr double kNoise = 0.002;

// Samples of a model: 2000 for an object of diagonal <= 0.4 m, more (up to
// 12000) for larger ones, since the inlier test measures distances to the
// tangent planes of the samples.
int ModelPoints(const TestObject& o) {
  return static_cast<int>(std::min(
      12000.0, kModelPoints * std::max(1.0, std::pow(o.diagonal / 0.4, 2))));
}

std::vector<RecognitionModel> LibraryModels() {
  std::vector<RecognitionModel> models;
  unsigned seed = 100;
  for (const TestObject& o : LibraryObjects()) {
    models.push_back(testing::ModelOf(o, ModelPoints(o), seed++));
  }
  return models;
}

// The views of these tests have kNoise of depth noise at every range: the
// recognizer is told so (its default is the Kinect model).
RecognitionOptions ViewOptions() {
  RecognitionOptions o;
  o.noise_sigma = kNoise;
  o.noise_quadratic = 0.0;
  return o;
}

// The five-model library, trained once.
const Recognizer& Library() {
  static const Recognizer* recognizer =
      new Recognizer(LibraryModels(), ViewOptions());
  return *recognizer;
}

using testing::Quantile;

// Pose error tolerance (ADD-S against a dense copy of the model): 1 cm, or
// 1.5% of the diagonal for larger objects.
double PoseTolerance(const TestObject& o) {
  return std::max(0.01, 0.015 * o.diagonal);
}

TEST(RecognitionOptionsTest, DefaultsValidAndEachBadFieldNamed) {
  EXPECT_TRUE(RecognitionOptions{}.IsValid(nullptr));
  const auto why = [](RecognitionOptions o) {
    std::string text;
    EXPECT_FALSE(o.IsValid(&text));
    return text;
  };
  RecognitionOptions o;
  o.gate_max_size_ratio = 0.9;
  EXPECT_THAT(why(o), HasSubstr("gate_max_size_ratio"));
  o = {};
  o.sampling_step_relative = std::nan("");
  EXPECT_THAT(why(o), HasSubstr("sampling_step_relative"));
  o = {};
  o.ppf_sampling_step_relative = 0.5;
  EXPECT_THAT(why(o), HasSubstr("ppf_sampling_step_relative"));
  o = {};
  o.ppf_reference_fraction = 0.0;
  EXPECT_THAT(why(o), HasSubstr("ppf_reference_fraction"));
  o = {};
  o.inlier_distance = -1.0;
  EXPECT_THAT(why(o), HasSubstr("inlier_distance"));
  o = {};
  o.min_fitness = 1.5;
  EXPECT_THAT(why(o), HasSubstr("min_fitness"));
  o = {};
  o.max_rms = std::numeric_limits<double>::infinity();
  EXPECT_THAT(why(o), HasSubstr("max_rms"));
  o = {};
  o.min_points = 3;
  EXPECT_THAT(why(o), HasSubstr("min_points"));
  o = {};
  o.noise_quadratic = -0.1;
  EXPECT_THAT(why(o), HasSubstr("noise_quadratic"));
  o = {};
  o.noise_reference_range = std::nan("");
  EXPECT_THAT(why(o), HasSubstr("noise_reference_range"));
  o = {};
  o.max_cluster_points = 10;
  EXPECT_THAT(why(o), HasSubstr("max_cluster_points"));
  o = {};
  o.ppf_scene_step_relative = 0.01;
  EXPECT_THAT(why(o), HasSubstr("ppf_scene_step_relative"));
  o = {};
  o.rotation_starts = -1;
  EXPECT_THAT(why(o), HasSubstr("rotation_starts"));
  o = {};
  o.pose_hypotheses = 0;
  o.rotation_starts = 0;
  EXPECT_THAT(why(o), HasSubstr("pose_hypotheses + rotation_starts"));
  o = {};
  o.refined_hypotheses = 0;
  EXPECT_THAT(why(o), HasSubstr("refined_hypotheses"));
  o = {};
  o.inlier_sigmas = 0.0;
  EXPECT_THAT(why(o), HasSubstr("inlier_sigmas"));
  o = {};
  o.max_rms_sigmas = -1.0;
  EXPECT_THAT(why(o), HasSubstr("max_rms_sigmas"));
}

TEST(RecognizerTest, ConstructorRejectsBadModelsAndOptions) {
  const RecognitionModel good = testing::ModelOf(LibraryObjects()[0], 500, 1);
  EXPECT_THAT([] { Recognizer r({}); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("at least one")));
  RecognitionOptions bad;
  bad.icp_iterations = 0;
  EXPECT_THAT([&] { Recognizer r({good}, bad); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("options: icp_iterations")));
  RecognitionModel few = good;
  few.points_O.conservativeResize(3, 10);
  few.normals_O.conservativeResize(3, 10);
  EXPECT_THAT([&] { Recognizer r({few}); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("needs >= 50 points, got 10")));
  RecognitionModel nan_point = good;
  nan_point.points_O(1, 7) = std::nan("");
  EXPECT_THAT([&] { Recognizer r({nan_point}); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("point 7 is not finite")));
  RecognitionModel mismatch = good;
  mismatch.normals_O.conservativeResize(3, 20);
  EXPECT_THAT([&] { Recognizer r({mismatch}); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("normals_O has 20 columns")));
  RecognitionModel zero = good;
  zero.normals_O.col(3).setZero();
  EXPECT_THAT([&] { Recognizer r({zero}); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("normal 3 is zero")));
  const Recognizer r({good});
  EXPECT_EQ(r.num_models(), 1);
  EXPECT_EQ(r.model(0).name, "box");
  EXPECT_THROW(r.model(1), std::out_of_range);
}

TEST(RecognizerTest, NonFiniteInputThrowsTooFewPointsIsAStatus) {
  const Recognizer& recognizer = Library();
  Eigen::Matrix3Xd points = Eigen::Matrix3Xd::Random(3, 200) * 0.05;
  points(2, 11) = std::numeric_limits<double>::infinity();
  EXPECT_THAT([&] { recognizer.Recognize(points); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("Recognizer::Recognize: point 11 is not finite")));
  points(2, 11) = 0.0;
  EXPECT_THAT(
      [&] {
        recognizer.Recognize(points, Eigen::Vector3d(0, std::nan(""), 0));
      },
      ::testing::ThrowsMessage<std::invalid_argument>(
          HasSubstr("viewpoint is not finite")));
  const RecognitionResult few = recognizer.Recognize(points.leftCols(20));
  EXPECT_EQ(few.status, RecognitionStatus::kTooFewPoints);
  EXPECT_EQ(few.model_index, -1);
  EXPECT_THAT(few.reason, HasSubstr("20 points < min_points 50"));
  // Enough points, but all in one voxel.
  const Eigen::Matrix3Xd clump = Eigen::Matrix3Xd::Constant(3, 100, 0.3) +
                                 1e-9 * Eigen::Matrix3Xd::Random(3, 100);
  EXPECT_NE(recognizer.Recognize(clump).status, RecognitionStatus::kRecognised);
  EXPECT_STREQ(ToString(RecognitionStatus::kTooFewPoints), "too_few_points");
  EXPECT_STREQ(ToString(RecognitionStatus::kRecognised), "recognised");
}

// One view of each library object: recognised as itself, pose within
// tolerance.
TEST(RecognizerTest, RecognisesEachLibraryObject) {
  const std::vector<TestObject> objects = LibraryObjects();
  const Recognizer& recognizer = Library();
  for (int k = 0; k < static_cast<int>(objects.size()); ++k) {
    SCOPED_TRACE(objects[k].name);
    const RecognitionModel dense = testing::ModelOf(objects[k], 20000, 5);
    std::mt19937 rng(40 + k);
    // The best of three views (single views can be refused, see the
    // accuracy test): at least one must be recognised, and none confused
    // (but see the handle mug below).
    int recognised = 0;
    for (int t = 0; t < 3; ++t) {
      const Eigen::Isometry3d pose = RandomViewPose(objects[k], &rng);
      const RecognitionResult r =
          recognizer.Recognize(View(objects[k], pose, Eigen::Vector3d::Zero(),
                                    kViewPoints, kNoise, &rng));
      EXPECT_GE(r.candidates, 1);
      if (r.status != RecognitionStatus::kRecognised) continue;
      // The handle mug and the Fig. 9 mug (similar size, both rounded) are
      // a known confusion, measured in the accuracy test.
      if (objects[k].name == "handle_mug" && r.model_index != k) continue;
      EXPECT_EQ(r.model_index, k);
      EXPECT_GE(r.fitness, recognizer.options().min_fitness);
      EXPECT_LE(r.rms, recognizer.options().max_rms);
      EXPECT_TRUE(r.reason.empty());
      EXPECT_LT(SurfaceDistance(dense, r.pose_CO, pose),
                PoseTolerance(objects[k]));
      ++recognised;
    }
    EXPECT_GE(recognised, 1);
  }
}

// Objects not in the library are never recognised as an entry.
TEST(RecognizerTest, UnknownObjectsRefused) {
  const Recognizer& recognizer = Library();
  for (const TestObject& o : UnknownObjects()) {
    SCOPED_TRACE(o.name);
    std::mt19937 rng(7);
    for (int t = 0; t < 10; ++t) {
      const Eigen::Isometry3d pose = RandomViewPose(o, &rng);
      const RecognitionResult r = recognizer.Recognize(
          View(o, pose, Eigen::Vector3d::Zero(), kViewPoints, kNoise, &rng));
      EXPECT_NE(r.status, RecognitionStatus::kRecognised)
          << "as " << r.model_index << ", fitness " << r.fitness;
      EXPECT_EQ(r.model_index, -1);
      EXPECT_FALSE(r.reason.empty());
    }
  }
}

TEST(RecognizerTest, GateRefusesClustersOfAnotherSize) {
  const Recognizer recognizer({testing::ModelOf(LibraryObjects()[0], 1000, 3)},
                              ViewOptions());
  std::mt19937 rng(9);
  const TestObject huge = testing::BoxObject("huge", Eigen::Vector3d(1, 1, 1));
  const RecognitionResult r =
      recognizer.Recognize(View(huge, RandomViewPose(huge, &rng),
                                Eigen::Vector3d::Zero(), 800, kNoise, &rng));
  EXPECT_EQ(r.status, RecognitionStatus::kNoCandidate);
  EXPECT_EQ(r.candidates, 0);
  EXPECT_THAT(r.reason, HasSubstr("no model matches the cluster's extents"));
}

// The handle mug seen from the side opposite its handle looks like a
// cylinder of its body's size: when both fit, refused as ambiguous (they are
// different surfaces). Two copies of one cylinder are not ambiguous.
TEST(RecognizerTest, AmbiguousUnlessSameSurface) {
  const TestObject mug = testing::HandleMugObject("handle_mug");
  const TestObject body = testing::CylinderObject("body", 0.04, 0.05);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(0.6, 0.0, 0.0);  // handle along +x
  std::mt19937 rng(11);
  const Eigen::Matrix3Xd view =
      View(mug, pose, Eigen::Vector3d::Zero(), kViewPoints, kNoise, &rng);
  {
    // The mug model's coverage of this view is lower than the cylinder's
    // (grazing handle samples), so the margin and the bounds are widened to
    // make both count as fitting about equally: the same-surface test then
    // decides.
    RecognitionOptions options = ViewOptions();
    options.ambiguity_margin = 1.0;
    options.min_fitness = 0.5;
    options.max_rms_sigmas = 10.0;
    const Recognizer r(
        {testing::ModelOf(mug, 2000, 1), testing::ModelOf(body, 2000, 2)},
        options);
    const RecognitionResult result = r.Recognize(view);
    EXPECT_EQ(result.status, RecognitionStatus::kAmbiguous)
        << result.reason << " best " << result.best_model_index << " fit "
        << result.fitness << " inl " << result.inlier_fraction << " cov "
        << result.coverage;
    EXPECT_EQ(result.model_index, -1);
    EXPECT_NE(result.second_model_index, -1);
    EXPECT_THAT(result.reason, HasSubstr("fit about equally"));
  }
  {
    RecognitionOptions options = ViewOptions();
    options.ambiguity_margin = 1.0;
    options.min_fitness = 0.5;
    const Recognizer r(
        {testing::ModelOf(body, 2000, 1), testing::ModelOf(body, 2000, 2)},
        options);
    const RecognitionResult result = r.Recognize(view);
    EXPECT_EQ(result.status, RecognitionStatus::kRecognised) << result.reason;
    EXPECT_EQ(result.candidates, 2);
  }
}

TEST(RecognizerTest, ConcurrentCallsAgreeWithSerial) {
  const Recognizer& recognizer = Library();
  const std::vector<TestObject> objects = LibraryObjects();
  std::vector<Eigen::Matrix3Xd> views;
  std::mt19937 rng(21);
  for (int k = 0; k < 4; ++k) {
    const TestObject& o = objects[static_cast<std::size_t>(k % 3)];
    views.push_back(View(o, RandomViewPose(o, &rng), Eigen::Vector3d::Zero(),
                         800, kNoise, &rng));
  }
  std::vector<RecognitionResult> serial, parallel(views.size());
  for (const Eigen::Matrix3Xd& v : views)
    serial.push_back(recognizer.Recognize(v));
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < views.size(); ++i) {
    threads.emplace_back(
        [&, i] { parallel[i] = recognizer.Recognize(views[i]); });
  }
  for (std::thread& t : threads) t.join();
  for (std::size_t i = 0; i < views.size(); ++i) {
    EXPECT_EQ(parallel[i].status, serial[i].status);
    EXPECT_EQ(parallel[i].model_index, serial[i].model_index);
    EXPECT_NEAR(parallel[i].fitness, serial[i].fitness, 1e-12);
  }
}

TEST(MakeModelTest, FromShapeSamplesTheSurfaceWithOutwardNormals) {
  const RecognitionModel m =
      MakeModelFromShape("fig9_mug", *testing::Fig9Mug(), 600, 3);
  EXPECT_EQ(m.name, "fig9_mug");
  ASSERT_EQ(m.points_O.cols(), 600);
  ASSERT_EQ(m.normals_O.cols(), 600);
  Eigen::VectorXd grad(3);
  for (Eigen::Index i = 0; i < m.points_O.cols(); ++i) {
    const double gamma =
        testing::Fig9Mug()->GammaAndGradient(m.points_O.col(i), grad);
    EXPECT_NEAR(gamma, 1.0, 1e-6);
    EXPECT_NEAR(m.normals_O.col(i).norm(), 1.0, 1e-9);
    EXPECT_GT(m.normals_O.col(i).dot(grad.normalized()), 1.0 - 1e-9);
  }
  EXPECT_THAT([] { MakeModelFromShape("few", *testing::Fig9Mug(), 10, 1); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr(
                  "num_points >= kMinModelPoints failed (num_points = 10)")));
  const Sphere circle(2, 1.0);
  EXPECT_THAT([&] { MakeModelFromShape("2d", circle, 100, 1); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("needs a 3-D shape")));
}

// A model from a box mesh (12 triangles), and one whose normals are
// estimated (normals_O empty): both recognise a box view.
TEST(MakeModelTest, FromMeshAndWithEstimatedNormalsRecognise) {
  const Eigen::Vector3d h(0.15, 0.10, 0.05);
  Mesh box;
  box.vertices.resize(3, 8);
  for (int i = 0; i < 8; ++i) {
    box.vertices.col(i) =
        Eigen::Vector3d((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(),
                        (i & 4) ? h.z() : -h.z());
  }
  box.triangles.resize(3, 12);
  // Counter-clockwise seen from outside: faces -z, +z, -y, +y, -x, +x.
  box.triangles << 0, 0, 4, 4, 0, 0, 2, 2, 0, 0, 1, 1,  //
      2, 3, 5, 7, 1, 5, 7, 6, 4, 6, 7, 3,               //
      3, 1, 7, 6, 5, 4, 3, 7, 6, 2, 5, 7;
  const RecognitionModel from_mesh = MakeModelFromMesh("box", box, 2000, 4);
  for (Eigen::Index i = 0; i < from_mesh.points_O.cols(); ++i) {
    const Eigen::Vector3d p = from_mesh.points_O.col(i);
    EXPECT_NEAR((p.cwiseAbs() - h).maxCoeff(), 0.0, 1e-12);
    // Outward: the normal points along the face the point lies on.
    EXPECT_GT(from_mesh.normals_O.col(i).dot(p), 0.0);
  }
  RecognitionModel estimated = from_mesh;
  estimated.normals_O.resize(3, 0);
  const TestObject object = LibraryObjects()[0];
  std::mt19937 rng(13);
  std::vector<Eigen::Matrix3Xd> views;
  std::vector<Eigen::Isometry3d> poses;
  for (int t = 0; t < 4; ++t) {
    poses.push_back(RandomViewPose(object, &rng));
    views.push_back(View(object, poses.back(), Eigen::Vector3d::Zero(),
                         kViewPoints, kNoise, &rng));
  }
  for (const RecognitionModel& model : {from_mesh, estimated}) {
    const Recognizer recognizer({model}, ViewOptions());
    int recognised = 0;
    for (std::size_t t = 0; t < views.size(); ++t) {
      const RecognitionResult r = recognizer.Recognize(views[t]);
      if (r.status != RecognitionStatus::kRecognised) continue;
      EXPECT_LT(SurfaceDistance(from_mesh, r.pose_CO, poses[t]), 0.01);
      ++recognised;
    }
    EXPECT_GE(recognised, 1);
  }
  Mesh degenerate = box;
  degenerate.triangles.setZero();
  EXPECT_THAT([&] { MakeModelFromMesh("flat", degenerate, 100, 1); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("no triangle of positive area")));
}

TEST(SurfaceDistanceTest, ZeroAtSymmetricPosesPositiveOtherwise) {
  const RecognitionModel can =
      testing::ModelOf(testing::CylinderObject("can", 0.05, 0.1), 4000, 2);
  const Eigen::Isometry3d identity = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d spun = identity;
  spun.linear() = Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()).matrix();
  Eigen::Isometry3d shifted = identity;
  shifted.translation() = Eigen::Vector3d(0.02, 0, 0);
  EXPECT_EQ(SurfaceDistance(can, identity, identity), 0.0);
  EXPECT_LT(SurfaceDistance(can, identity, spun), 0.004);  // sample spacing
  EXPECT_GT(SurfaceDistance(can, identity, shifted), 0.008);
}

// Accuracy over random poses, the table of docs/perception.md
// ("Recognition"): 20 views per library object in ctest, 50 for the table
// (RECOGNITION_TRIALS=50); success = recognised as itself with ADD-S below
// PoseTolerance. Prints the table.
TEST(RecognizerTest, AccuracyOverRandomPoses) {
  const char* env = std::getenv("RECOGNITION_TRIALS");
  const int trials = env != nullptr ? std::max(1, std::atoi(env)) : 20;
  const std::vector<TestObject> objects = LibraryObjects();
  const Recognizer& recognizer = Library();
  std::printf("%-12s %6s %8s %8s %8s %8s %9s %9s %7s %7s\n", "object", "views",
              "success", "wrong", "refused", "tol_m", "adds_med", "adds_p90",
              "ms_med", "ms_p90");
  int total_ok = 0;
  int total_wrong = 0;
  for (int k = 0; k < static_cast<int>(objects.size()); ++k) {
    const RecognitionModel dense = testing::ModelOf(objects[k], 20000, 5);
    std::mt19937 rng(1000 + k);
    int ok = 0;
    int wrong = 0;
    std::vector<double> errors, times;
    for (int t = 0; t < trials; ++t) {
      const Eigen::Isometry3d pose = RandomViewPose(objects[k], &rng);
      const Eigen::Matrix3Xd view = View(
          objects[k], pose, Eigen::Vector3d::Zero(), kViewPoints, kNoise, &rng);
      const RecognitionResult r = recognizer.Recognize(view);
      times.push_back(r.time_ms);
      if (r.status != RecognitionStatus::kRecognised) continue;
      if (r.model_index != k) {
        ++wrong;
        continue;
      }
      const double e = SurfaceDistance(dense, r.pose_CO, pose);
      errors.push_back(e);
      if (e < PoseTolerance(objects[k])) ++ok;
    }
    std::printf("%-12s %6d %8.2f %8.2f %8.2f %8.4f %9.4f %9.4f %7.1f %7.1f\n",
                objects[k].name.c_str(), trials, double(ok) / trials,
                double(wrong) / trials, double(trials - ok - wrong) / trials,
                PoseTolerance(objects[k]), Quantile(errors, 0.5),
                Quantile(errors, 0.9), Quantile(times, 0.5),
                Quantile(times, 0.9));
    total_ok += ok;
    total_wrong += wrong;
  }
  // Unknown objects: the share of views accepted as some entry.
  std::printf("%-12s %6s %8s\n", "unknown", "views", "accepted");
  for (const TestObject& o : UnknownObjects()) {
    std::mt19937 rng(2000);
    int accepted = 0;
    for (int t = 0; t < trials; ++t) {
      const Eigen::Isometry3d pose = RandomViewPose(o, &rng);
      const RecognitionResult r = recognizer.Recognize(
          View(o, pose, Eigen::Vector3d::Zero(), kViewPoints, kNoise, &rng));
      if (r.status == RecognitionStatus::kRecognised) ++accepted;
    }
    std::printf("%-12s %6d %8.2f\n", o.name.c_str(), trials,
                double(accepted) / trials);
  }
  const int total = trials * static_cast<int>(objects.size());
  // Measured (50 views each): see docs/perception.md. The bounds leave
  // room for the few views that change with floating-point details.
  EXPECT_GE(double(total_ok) / total, 0.9);
  EXPECT_LE(double(total_wrong) / total, 0.02);
}

}  // namespace
}  // namespace dsavoid
