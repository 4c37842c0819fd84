#include "dsavoid/sim/batch_field.h"

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/test_utils.h"
#include "dsavoid/io/scene.h"
#include "dsavoid/sim/expression_dynamics.h"
#include "dsavoid/sim/linear_dynamics.h"
#include "dsavoid/sim/scene_simulation.h"

namespace dsavoid {
namespace {

template <int D>
std::vector<Obstacle<D>> RandomObstacles(int d, int K, std::mt19937* rng) {
  std::vector<Obstacle<D>> obstacles;
  for (int k = 0; k < K; ++k) {
    obstacles.push_back(testing::RandomObstacle<D>(d, rng));
  }
  return obstacles;
}

// Points in [-5, 5]^d: free, inside and far from the obstacles.
Eigen::MatrixXd RandomPoints(int d, int n, std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  Eigen::MatrixXd points(d, n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < d; ++i) points(i, j) = u(*rng);
  }
  return points;
}

struct Field {
  Eigen::MatrixXd nominal, modulated;
  Eigen::VectorXd gamma;
  FieldBatchResult result;
};

template <int D>
Field Batch(const Modulator<D>& modulator, const Dynamics& dynamics,
            const Eigen::MatrixXd& points, int threads) {
  Field field{Eigen::MatrixXd(points.rows(), points.cols()),
              Eigen::MatrixXd(points.rows(), points.cols()),
              Eigen::VectorXd(points.cols()),
              {}};
  FieldBatchOptions options;
  options.max_threads = threads;
  field.result = EvaluateFieldBatch<D>(
      modulator, dynamics, 0.5, points,
      {field.modulated.data(), field.nominal.data(), field.gamma.data()},
      options);
  return field;
}

// Bit-for-bit equality, NaN equal to NaN.
bool Same(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    const double x = a.data()[i];
    const double y = b.data()[i];
    if (!(x == y || (std::isnan(x) && std::isnan(y)))) return false;
    if (x == y && std::signbit(x) != std::signbit(y)) return false;
  }
  return true;
}

template <int D>
void CheckAgainstSerialLoop(int d, int K, const Dynamics& dynamics) {
  std::mt19937 rng(12);
  const Modulator<D> modulator(RandomObstacles<D>(d, K, &rng));
  const Eigen::MatrixXd points = RandomPoints(d, 5000, &rng);
  Field serial{Eigen::MatrixXd(d, points.cols()),
               Eigen::MatrixXd(d, points.cols()),
               Eigen::VectorXd(points.cols()),
               {}};
  for (Eigen::Index j = 0; j < points.cols(); ++j) {
    const Vec<D> x = points.col(j);
    Eigen::VectorXd f(d);
    dynamics.Evaluate(0.5, points.col(j), f);
    const Modulated<D> m = modulator.Modulate(x, Vec<D>(f));
    serial.nominal.col(j) = f;
    serial.modulated.col(j) = Eigen::VectorXd(m.velocity);
    serial.gamma[j] = m.gamma_min;
  }
  for (int threads : {1, 2, 3, 0}) {
    const Field batch = Batch<D>(modulator, dynamics, points, threads);
    EXPECT_TRUE(batch.result.ok());
    EXPECT_TRUE(Same(batch.nominal, serial.nominal)) << threads;
    EXPECT_TRUE(Same(batch.modulated, serial.modulated)) << threads;
    EXPECT_TRUE(Same(batch.gamma, serial.gamma)) << threads;
  }
}

TEST(EvaluateFieldBatchTest, SameBitsAsASerialLoopWhateverTheThreads) {
  const Eigen::Vector3d target(4.0, 0.0, 1.0);
  const LinearDynamics linear3(Eigen::Matrix3d::Identity(), target);
  CheckAgainstSerialLoop<3>(3, 10, linear3);
  CheckAgainstSerialLoop<Eigen::Dynamic>(3, 10, linear3);
  const ExpressionDynamics swirl({"-x2 + 0.1 * t", "x1 - x2"},
                                 Eigen::Vector2d::Zero());
  CheckAgainstSerialLoop<2>(2, 3, swirl);
  const LinearDynamics linear5(Eigen::MatrixXd::Identity(5, 5),
                               Eigen::VectorXd::Zero(5));
  CheckAgainstSerialLoop<Eigen::Dynamic>(5, 4, linear5);
}

TEST(EvaluateFieldBatchTest, ReportsTheFirstNonFiniteNominalVelocity) {
  std::mt19937 rng(3);
  const Modulator<2> modulator(RandomObstacles<2>(2, 2, &rng));
  // sqrt of a negative x1 is NaN.
  const ExpressionDynamics root({"sqrt(x1)", "1"}, Eigen::Vector2d::Zero());
  Eigen::MatrixXd points = Eigen::MatrixXd::Constant(2, 3000, 7.0);
  points(0, 2500) = -1.0;
  points(0, 1700) = -2.0;
  for (int threads : {1, 2}) {
    const Field field = Batch<2>(modulator, root, points, threads);
    EXPECT_EQ(field.result.first_nonfinite_nominal, 1700);
    EXPECT_FALSE(field.result.ok());
    EXPECT_TRUE(std::isnan(field.modulated(0, 1700)));
    EXPECT_TRUE(std::isnan(field.gamma[2500]));
    EXPECT_TRUE(field.modulated.col(1699).allFinite());
  }
}

TEST(EvaluateFieldBatchTest, NullOptionalOutputsAndNoPoints) {
  const Modulator<2> modulator({});
  const LinearDynamics linear(Eigen::Matrix2d::Identity(),
                              Eigen::Vector2d(1.0, 2.0));
  Eigen::MatrixXd points(2, 1);
  points << 3.0, 2.0;
  Eigen::Vector2d v;
  EXPECT_TRUE(
      EvaluateFieldBatch<2>(modulator, linear, 0.0, points, {v.data()}).ok());
  EXPECT_EQ(v, Eigen::Vector2d(-2.0, 0.0));
  EXPECT_TRUE(EvaluateFieldBatch<2>(modulator, linear, 0.0,
                                    Eigen::MatrixXd(2, 0), {v.data()})
                  .ok());
}

// Strided outputs: the three arrays as columns of one (3d + 1) x N table
// (the row layout of `dsavoid field`'s .npy output) hold the packed bits.
TEST(EvaluateFieldBatchTest, StridedOutputsIntoOneTable) {
  std::mt19937 rng(3);
  const Modulator<3> modulator(RandomObstacles<3>(3, 4, &rng));
  const LinearDynamics linear(Eigen::Matrix3d::Identity(),
                              Eigen::Vector3d::Zero());
  const Eigen::MatrixXd points = 4.0 * Eigen::MatrixXd::Random(3, 3000);
  Eigen::MatrixXd v(3, 3000), f(3, 3000);
  Eigen::VectorXd gamma(3000);
  ASSERT_TRUE(EvaluateFieldBatch<3>(modulator, linear, 0.0, points,
                                    {v.data(), f.data(), gamma.data()})
                  .ok());
  Eigen::MatrixXd table = Eigen::MatrixXd::Zero(10, 3000);
  ASSERT_TRUE(EvaluateFieldBatch<3>(
                  modulator, linear, 0.0, points,
                  {table.data() + 6, table.data() + 3, table.data() + 9, 10})
                  .ok());
  EXPECT_EQ(table.middleRows(6, 3), v);
  EXPECT_EQ(table.middleRows(3, 3), f);
  EXPECT_EQ(table.row(9).transpose(), gamma);
  EXPECT_TRUE(table.topRows(3).isZero());  // untouched
}

std::string ErrorOf(const Eigen::MatrixXd& points, double* modulated,
                    int threads = 0) {
  const Modulator<2> modulator({});
  const LinearDynamics linear(Eigen::Matrix2d::Identity(),
                              Eigen::Vector2d::Zero());
  FieldBatchOptions options;
  options.max_threads = threads;
  try {
    EvaluateFieldBatch<2>(modulator, linear, 0.0, points, {modulated}, options);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(EvaluateFieldBatchTest, Throws) {
  Eigen::MatrixXd v(3, 4);
  EXPECT_EQ(ErrorOf(Eigen::MatrixXd::Zero(3, 2), v.data()),
            "EvaluateFieldBatch: points have 3 coordinates, the scene 2");
  EXPECT_EQ(ErrorOf(Eigen::MatrixXd::Zero(2, 2), nullptr),
            "EvaluateFieldBatch: no modulated output");
  {
    const Modulator<2> modulator({});
    const LinearDynamics linear(Eigen::Matrix2d::Identity(),
                                Eigen::Vector2d::Zero());
    EXPECT_THROW(EvaluateFieldBatch<2>(modulator, linear, 0.0,
                                       Eigen::MatrixXd::Zero(2, 2),
                                       {v.data(), nullptr, nullptr, 1}),
                 std::invalid_argument);
  }
  EXPECT_EQ(ErrorOf(Eigen::MatrixXd::Zero(2, 2), v.data(), -1),
            "EvaluateFieldBatch: max_threads must be >= 0, got -1");
  Eigen::MatrixXd bad = Eigen::MatrixXd::Zero(2, 4);
  bad(1, 2) = std::nan("");
  EXPECT_EQ(ErrorOf(bad, v.data()),
            "EvaluateFieldBatch: point 2 is not finite");
  std::mt19937 rng(1);
  const Modulator<Eigen::Dynamic> modulator3(
      RandomObstacles<Eigen::Dynamic>(3, 1, &rng));
  const LinearDynamics linear2(Eigen::Matrix2d::Identity(),
                               Eigen::Vector2d::Zero());
  try {
    EvaluateFieldBatch<Eigen::Dynamic>(modulator3, linear2, 0.0,
                                       Eigen::MatrixXd::Zero(2, 1), {v.data()});
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "EvaluateFieldBatch: obstacles of dimension 3 with a DS of "
                 "dimension 2");
  }
}

TEST(EvaluateSceneFieldTest, UsesTheSceneObstaclesAndOptions) {
  const Scene scene = ParseScene(R"(dimension: 2
ds: {type: linear, target: [3, 0], gain: [1, 1]}
obstacles:
  - {name: ball, center: [0, 0], shape: {type: sphere, radius: 1}}
)",
                                 "scene.yaml");
  const std::unique_ptr<Dynamics> dynamics = MakeSceneDynamics(scene);
  Eigen::MatrixXd points(2, 1);
  points << 0.0, 2.0;
  Eigen::Vector2d v, f;
  double gamma = 0.0;
  EXPECT_TRUE(EvaluateSceneField(scene, *dynamics, 0.0, points,
                                 {v.data(), f.data(), &gamma})
                  .ok());
  // Gamma = 4, lambda = (3/4, 5/4) (Eq. 6), f = (3, -2).
  EXPECT_EQ(f, Eigen::Vector2d(3.0, -2.0));
  EXPECT_EQ(v, Eigen::Vector2d(3.75, -1.5));
  EXPECT_EQ(gamma, 4.0);
}

}  // namespace
}  // namespace dsavoid
