// The cost of each envelope shape in the avoidance hot path, against the
// sphere in the same run: Gamma and its gradient (what every modulation
// evaluation calls per obstacle, Table 1), and one modulated velocity for
// K = 10 obstacles of that shape (3-D).
//
//   build/bin/shape_bench --benchmark_repetitions=5 \
//       --benchmark_report_aggregates_only=true
//
// docs/performance.md keeps the table (ratios to the sphere rows).

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>
#include <Eigen/Dense>

#include "dsavoid/core/modulator.h"
#include "dsavoid/core/polytope.h"
#include "dsavoid/core/sphere.h"
#include "dsavoid/core/superellipsoid.h"
#include "dsavoid/core/superquadric.h"

namespace dsavoid {
namespace {

enum ShapeKind {
  kSphere,
  kEllipsoid,
  kSuperellipsoid4,
  kSuperquadric,
  kPolytope20,
  kPolytope100,
};

// `planes` unit normals spread over the sphere (a Fibonacci lattice), all
// at offset 0.2: a polytope like the hull fallback's.
std::unique_ptr<Shape> MakePolytope(int planes) {
  Eigen::MatrixXd normals(3, planes);
  const double golden = 3.14159265358979323846 * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < planes; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / planes;
    const double r = std::sqrt(1.0 - z * z);
    normals.col(i) << r * std::cos(golden * i), r * std::sin(golden * i), z;
  }
  return std::make_unique<Polytope>(
      normals, Eigen::VectorXd::Constant(planes, 0.2), 0.05);
}

std::unique_ptr<Shape> MakeShape(ShapeKind kind) {
  switch (kind) {
    case kSphere:
      return std::make_unique<Sphere>(3, 0.2);
    case kEllipsoid:
      return std::make_unique<Superellipsoid>(
          std::vector<double>{0.1, 0.2, 0.3}, std::vector<double>{1, 1, 1});
    case kSuperellipsoid4:
      return std::make_unique<Superellipsoid>(
          std::vector<double>{0.1, 0.2, 0.3}, std::vector<double>{4, 4, 4});
    case kSuperquadric:
      return std::make_unique<Superquadric>(Eigen::Vector3d(0.1, 0.2, 0.3), 0.3,
                                            0.5);
    case kPolytope20:
      return MakePolytope(20);
    case kPolytope100:
      return MakePolytope(100);
  }
  return nullptr;
}

// 64 points around the shape, between 1.1 and 3 times its size.
std::vector<Eigen::Vector3d> QueryPoints() {
  std::mt19937 rng(11);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> radius(0.35, 0.9);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 64; ++i) {
    const Eigen::Vector3d u =
        Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    points.push_back(radius(rng) * u);
  }
  return points;
}

void BM_GammaAndGradient(benchmark::State& state) {
  const std::unique_ptr<Shape> shape =
      MakeShape(static_cast<ShapeKind>(state.range(0)));
  const std::vector<Eigen::Vector3d> points = QueryPoints();
  Eigen::VectorXd gradient(3);
  size_t i = 0;
  for (auto _ : state) {
    const double gamma = shape->GammaAndGradient(points[i++ & 63], gradient);
    benchmark::DoNotOptimize(gamma);
    benchmark::DoNotOptimize(gradient.data());
  }
}

// K = 10 obstacles of one shape on a 4 x 3 grid (0.8 apart), rotated; the
// query points cycle over free points among them.
void BM_Modulate10(benchmark::State& state) {
  const ShapeKind kind = static_cast<ShapeKind>(state.range(0));
  std::vector<Obstacle<3>> obstacles;
  std::mt19937 rng(5);
  std::normal_distribution<double> normal;
  for (int k = 0; k < 10; ++k) {
    Obstacle<3> o(MakeShape(kind));
    const Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng),
                               normal(rng));
    o.SetPose(Eigen::Vector3d(0.8 * (k % 4), 0.8 * (k / 4), 0.0),
              q.normalized().toRotationMatrix());
    o.set_safety_factor(1.2);
    obstacles.push_back(std::move(o));
  }
  const Modulator<3> modulator(std::move(obstacles));
  std::uniform_real_distribution<double> x(-0.4, 2.8), y(-0.4, 2.0),
      z(-0.5, 0.5);
  std::vector<Eigen::Vector3d> points;
  while (points.size() < 64) {
    const Eigen::Vector3d p(x(rng), y(rng), z(rng));
    if (modulator.MinGamma(p) > 1.0) points.push_back(p);
  }
  const Eigen::Vector3d f(-0.5, 0.2, 0.1);
  size_t i = 0;
  for (auto _ : state) {
    const Modulated<3> out = modulator.Modulate(points[i++ & 63], f);
    benchmark::DoNotOptimize(out.velocity.data());
  }
}

// Arg: ShapeKind (0 sphere, 1 ellipsoid, 2 superellipsoid p = 4,
// 3 superquadric eps (0.3, 0.5), 4 polytope of 20 planes, 5 of 100).
BENCHMARK(BM_GammaAndGradient)->DenseRange(0, 5);
BENCHMARK(BM_Modulate10)->DenseRange(0, 5);

}  // namespace
}  // namespace dsavoid

BENCHMARK_MAIN();
