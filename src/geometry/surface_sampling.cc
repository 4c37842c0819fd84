#include "dsavoid/geometry/surface_sampling.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "dsavoid/core/check.h"

namespace dsavoid {
namespace {

// Random pilot directions that bound the area rejection weight.
constexpr int kPilotDraws = 512;

Eigen::Vector3d RandomUnit(std::mt19937_64* rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Vector3d u;
  do {
    u = Eigen::Vector3d(normal(*rng), normal(*rng), normal(*rng));
  } while (u.squaredNorm() < 1e-12);
  return u.normalized();
}

}  // namespace

double SurfaceAreaWeight(const Shape& shape, const Eigen::Vector3d& p_S,
                         Eigen::Vector3d* normal_S) {
  Eigen::VectorXd grad(3);
  shape.GammaAndGradient(p_S, grad);
  *normal_S = Eigen::Vector3d(grad).normalized();
  const double r = p_S.norm();
  const double cosine = std::max(p_S.dot(*normal_S) / r, 1e-6);
  return r * r / cosine;
}

SurfaceSamples SampleShapeSurface(const Shape& shape, int num_points,
                                  std::uint64_t seed) {
  if (shape.dimension() != 3) {
    throw std::invalid_argument(
        "SampleShapeSurface: needs a 3-D shape, got " +
        std::to_string(shape.dimension()) + "-D");
  }
  DSAVOID_THROW_UNLESS(num_points >= 0, num_points);
  std::mt19937_64 rng(seed);
  Eigen::Vector3d normal;
  double weight_max = 0.0;
  const auto visit = [&](const Eigen::Vector3d& u) {
    const Eigen::Vector3d p = shape.SurfacePoint(u);
    weight_max = std::max(weight_max, SurfaceAreaWeight(shape, p, &normal));
  };
  for (int axis = 0; axis < 3; ++axis) {
    visit(Eigen::Vector3d::Unit(axis));
    visit(-Eigen::Vector3d::Unit(axis));
  }
  for (int i = 0; i < kPilotDraws; ++i) visit(RandomUnit(&rng));
  weight_max *= 1.5;  // the pilot sees most of the surface, not all of it

  SurfaceSamples samples;
  samples.points.resize(3, num_points);
  samples.normals.resize(3, num_points);
  std::uniform_real_distribution<double> unit01(0.0, 1.0);
  for (int kept = 0; kept < num_points;) {
    const Eigen::Vector3d p = shape.SurfacePoint(RandomUnit(&rng));
    const double w = SurfaceAreaWeight(shape, p, &normal);
    if (unit01(rng) * weight_max > w) continue;
    samples.points.col(kept) = p;
    samples.normals.col(kept) = normal;
    ++kept;
  }
  return samples;
}

SurfaceSamples SampleMeshSurface(const Mesh& mesh, int num_points,
                                 std::uint64_t seed) {
  DSAVOID_THROW_UNLESS(num_points >= 0, num_points);
  const Eigen::Index nv = mesh.vertices.cols();
  for (Eigen::Index i = 0; i < nv; ++i) {
    if (!mesh.vertices.col(i).allFinite()) {
      throw std::invalid_argument("SampleMeshSurface: vertex " +
                                  std::to_string(i) + " is not finite");
    }
  }
  const Eigen::Index nt = mesh.triangles.cols();
  std::vector<double> areas(static_cast<std::size_t>(nt), 0.0);
  std::vector<Eigen::Vector3d> normals(static_cast<std::size_t>(nt));
  double total = 0.0;
  for (Eigen::Index t = 0; t < nt; ++t) {
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.triangles(k, t);
      if (v < 0 || v >= nv) {
        throw std::invalid_argument(
            "SampleMeshSurface: triangle " + std::to_string(t) +
            " has vertex index " + std::to_string(v) + " outside [0, " +
            std::to_string(nv) + ")");
      }
    }
    const Eigen::Vector3d a = mesh.vertices.col(mesh.triangles(0, t));
    const Eigen::Vector3d cross =
        (mesh.vertices.col(mesh.triangles(1, t)) - a)
            .cross(mesh.vertices.col(mesh.triangles(2, t)) - a);
    const double norm = cross.norm();
    if (norm > 0.0) {
      areas[static_cast<std::size_t>(t)] = 0.5 * norm;
      normals[static_cast<std::size_t>(t)] = cross / norm;
      total += 0.5 * norm;
    }
  }
  if (!(total > 0.0)) {
    throw std::invalid_argument(
        "SampleMeshSurface: the mesh has no triangle of positive area (" +
        std::to_string(nt) + " triangles)");
  }
  std::mt19937_64 rng(seed);
  std::discrete_distribution<Eigen::Index> pick(areas.begin(), areas.end());
  std::uniform_real_distribution<double> unit01(0.0, 1.0);
  SurfaceSamples samples;
  samples.points.resize(3, num_points);
  samples.normals.resize(3, num_points);
  for (int i = 0; i < num_points; ++i) {
    const Eigen::Index t = pick(rng);
    // Uniform in the triangle: reflect (s, r) with s + r > 1.
    double s = unit01(rng);
    double r = unit01(rng);
    if (s + r > 1.0) {
      s = 1.0 - s;
      r = 1.0 - r;
    }
    const Eigen::Vector3d a = mesh.vertices.col(mesh.triangles(0, t));
    const Eigen::Vector3d b = mesh.vertices.col(mesh.triangles(1, t));
    const Eigen::Vector3d c = mesh.vertices.col(mesh.triangles(2, t));
    samples.points.col(i) = a + s * (b - a) + r * (c - a);
    samples.normals.col(i) = normals[static_cast<std::size_t>(t)];
  }
  return samples;
}

}  // namespace dsavoid
