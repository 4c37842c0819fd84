#include "dsavoid/geometry/mesh_topology.h"

#include <algorithm>
#include <cstdint>
#include <unordered_map>
#include <utility>

#include <Eigen/Geometry>

#include "dsavoid/geometry/disjoint_sets.h"

namespace dsavoid {
namespace {

std::uint64_t EdgeKey(int from, int to) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(from)) << 32) |
         static_cast<std::uint32_t>(to);
}

}  // namespace

bool IsClosed(const Mesh& mesh) {
  const int n = static_cast<int>(mesh.triangles.cols());
  if (n == 0) return false;
  // Directed edge -> uses; closed and oriented iff each directed edge is
  // used once and its reverse once.
  std::unordered_map<std::uint64_t, int> uses;
  uses.reserve(3 * n);
  for (int t = 0; t < n; ++t) {
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.triangles(k, t);
      const int b = mesh.triangles((k + 1) % 3, t);
      if (a == b) return false;
      if (++uses[EdgeKey(a, b)] > 1) return false;
    }
  }
  for (const auto& [key, count] : uses) {
    const int a = static_cast<int>(key >> 32);
    const int b = static_cast<int>(key & 0xffffffffu);
    if (uses.find(EdgeKey(b, a)) == uses.end()) return false;
  }
  return true;
}

std::vector<Mesh> SplitComponents(const Mesh& mesh) {
  const int nv = static_cast<int>(mesh.vertices.cols());
  const int nt = static_cast<int>(mesh.triangles.cols());
  DisjointSets sets(nv);
  for (int t = 0; t < nt; ++t) {
    for (int k = 1; k < 3; ++k) {
      sets.Join(mesh.triangles(k, t), mesh.triangles(0, t));
    }
  }
  std::unordered_map<int, int> component_of_root;
  std::vector<std::vector<int>> triangles_of;
  for (int t = 0; t < nt; ++t) {
    const int root = sets.Find(mesh.triangles(0, t));
    const auto [it, inserted] =
        component_of_root.emplace(root, static_cast<int>(triangles_of.size()));
    if (inserted) triangles_of.emplace_back();
    triangles_of[it->second].push_back(t);
  }
  std::vector<Mesh> parts;
  parts.reserve(triangles_of.size());
  std::vector<int> new_index(nv, -1);
  for (const std::vector<int>& tris : triangles_of) {
    std::vector<int> used;
    Mesh part;
    part.triangles.resize(3, static_cast<int>(tris.size()));
    for (size_t i = 0; i < tris.size(); ++i) {
      for (int k = 0; k < 3; ++k) {
        const int v = mesh.triangles(k, tris[i]);
        if (new_index[v] < 0) {
          new_index[v] = static_cast<int>(used.size());
          used.push_back(v);
        }
        part.triangles(k, static_cast<int>(i)) = new_index[v];
      }
    }
    part.vertices.resize(3, static_cast<int>(used.size()));
    for (size_t i = 0; i < used.size(); ++i) {
      part.vertices.col(static_cast<int>(i)) = mesh.vertices.col(used[i]);
      new_index[used[i]] = -1;
    }
    parts.push_back(std::move(part));
  }
  return parts;
}

double SignedVolume(const Mesh& mesh) {
  double six_volume = 0.0;
  for (int t = 0; t < mesh.triangles.cols(); ++t) {
    const Eigen::Vector3d a = mesh.vertices.col(mesh.triangles(0, t));
    const Eigen::Vector3d b = mesh.vertices.col(mesh.triangles(1, t));
    const Eigen::Vector3d c = mesh.vertices.col(mesh.triangles(2, t));
    six_volume += a.dot(b.cross(c));
  }
  return six_volume / 6.0;
}

void FlipTriangles(Mesh* mesh) {
  for (int t = 0; t < mesh->triangles.cols(); ++t) {
    std::swap(mesh->triangles(1, t), mesh->triangles(2, t));
  }
}

}  // namespace dsavoid
