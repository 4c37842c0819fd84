#include "dsavoid/geometry/mesh_sampling.h"

#include <algorithm>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "dsavoid/core/check.h"

namespace dsavoid {
namespace {

// A uniform double in [0, 1) from the top 53 bits (portable, unlike
// std::uniform_real_distribution).
double Uniform(std::mt19937_64* random) {
  return static_cast<double>((*random)() >> 11) * 0x1.0p-53;
}

}  // namespace

MeshSamples SampleMeshSurface(const Mesh& mesh, int count, std::uint64_t seed) {
  DSAVOID_THROW_UNLESS(count >= 1, count);
  DSAVOID_THROW_UNLESS(mesh.vertices.allFinite());
  const Eigen::Index num_vertices = mesh.vertices.cols();
  const Eigen::Index num_triangles = mesh.triangles.cols();
  DSAVOID_THROW_UNLESS(num_triangles > 0, num_triangles);
  DSAVOID_THROW_UNLESS(
      (mesh.triangles.array() >= 0).all() &&
          (mesh.triangles.array() < num_vertices).all(),
      num_vertices);
  // Cumulative areas (times 2) for the area-weighted choice of a triangle.
  std::vector<double> cumulative(static_cast<std::size_t>(num_triangles));
  Eigen::Matrix3Xd normals(3, num_triangles);
  double total = 0.0;
  for (Eigen::Index t = 0; t < num_triangles; ++t) {
    const Eigen::Vector3d a = mesh.vertices.col(mesh.triangles(0, t));
    const Eigen::Vector3d b = mesh.vertices.col(mesh.triangles(1, t));
    const Eigen::Vector3d c = mesh.vertices.col(mesh.triangles(2, t));
    const Eigen::Vector3d cross = (b - a).cross(c - a);
    const double area2 = cross.norm();
    normals.col(t) = area2 > 0 ? Eigen::Vector3d(cross / area2)
                               : Eigen::Vector3d::Zero();
    total += area2;
    cumulative[static_cast<std::size_t>(t)] = total;
  }
  DSAVOID_THROW_UNLESS(total > 0, total);

  std::mt19937_64 random(seed);
  MeshSamples samples;
  samples.points.resize(3, count);
  samples.normals.resize(3, count);
  for (int k = 0; k < count; ++k) {
    const double pick = Uniform(&random) * total;
    // The first triangle whose cumulative area exceeds `pick` (never a
    // zero-area one: its cumulative value equals its predecessor's).
    const auto it =
        std::upper_bound(cumulative.begin(), cumulative.end(), pick);
    const Eigen::Index t = std::min<Eigen::Index>(
        it - cumulative.begin(), num_triangles - 1);
    double u = Uniform(&random);
    double v = Uniform(&random);
    if (u + v > 1.0) {
      u = 1.0 - u;
      v = 1.0 - v;
    }
    const Eigen::Vector3d a = mesh.vertices.col(mesh.triangles(0, t));
    const Eigen::Vector3d b = mesh.vertices.col(mesh.triangles(1, t));
    const Eigen::Vector3d c = mesh.vertices.col(mesh.triangles(2, t));
    samples.points.col(k) = a + u * (b - a) + v * (c - a);
    samples.normals.col(k) = normals.col(t);
  }
  return samples;
}

}  // namespace dsavoid
