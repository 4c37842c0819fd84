#pragma once
// Concave test objects for the convex decomposition (tests and
// bench/perception_decomposition_bench.cc): unions of boxes (an L-shaped
// block, a U, a table) sampled on their outer surface only, and the mug and
// lamp of geometry/primitive_mesh.h sampled on their meshes. Metres.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dsavoid/geometry/primitive_mesh.h"
#include "dsavoid/geometry/surface_sampling.h"

namespace dsavoid {
namespace testing {

struct Box {
  Eigen::Vector3d lo;
  Eigen::Vector3d hi;
  double Volume() const { return (hi - lo).prod(); }
};

// A concave object as a union of boxes, its true volume (the boxes must
// not overlap) and a name.
struct BoxUnion {
  std::string name;
  std::vector<Box> boxes;
  double Volume() const {
    double v = 0.0;
    for (const Box& b : boxes) v += b.Volume();
    return v;
  }
};

// L: two 0.3 x 0.1 arms, 0.1 high (true volume 0.005 m^3, hull 0.007).
inline BoxUnion LShape() {
  return {
      "L",
      {{{0.0, 0.0, 0.0}, {0.3, 0.1, 0.1}}, {{0.0, 0.1, 0.0}, {0.1, 0.3, 0.1}}}};
}

// U: a 0.4 x 0.1 x 0.1 base and two 0.1 x 0.1 x 0.3 uprights.
inline BoxUnion UShape() {
  return {"U",
          {{{0.0, 0.0, 0.0}, {0.4, 0.1, 0.1}},
           {{0.0, 0.0, 0.1}, {0.1, 0.1, 0.4}},
           {{0.3, 0.0, 0.1}, {0.4, 0.1, 0.4}}}};
}

// A table: a 0.6 x 0.4 x 0.04 top on four 0.05 x 0.05 x 0.36 legs.
inline BoxUnion TableShape() {
  BoxUnion table{"table", {{{0.0, 0.0, 0.36}, {0.6, 0.4, 0.4}}}};
  for (double x : {0.0, 0.55}) {
    for (double y : {0.0, 0.35}) {
      table.boxes.push_back({{x, y, 0.0}, {x + 0.05, y + 0.05, 0.36}});
    }
  }
  return table;
}

// About n points area-uniformly on the union's outer surface: each box's
// surface sampled in proportion to its area, the points inside another
// box (the faces the boxes share) dropped.
inline Eigen::Matrix3Xd SampleBoxUnion(const BoxUnion& shape, int n,
                                       std::uint64_t seed) {
  std::vector<double> areas;
  double total = 0.0;
  for (const Box& b : shape.boxes) {
    const Eigen::Vector3d s = b.hi - b.lo;
    areas.push_back(2.0 * (s.x() * s.y() + s.y() * s.z() + s.z() * s.x()));
    total += areas.back();
  }
  std::vector<Eigen::Vector3d> kept;
  for (std::size_t k = 0; k < shape.boxes.size(); ++k) {
    const Box& b = shape.boxes[k];
    const int m = static_cast<int>(n * areas[k] / total + 0.5);
    const SurfaceSamples s =
        SampleMeshSurface(BoxMesh(b.hi - b.lo), m, seed + k);
    const Eigen::Vector3d center = 0.5 * (b.lo + b.hi);
    for (Eigen::Index i = 0; i < s.points.cols(); ++i) {
      const Eigen::Vector3d p = s.points.col(i) + center;
      // In another box's closed box: a face the two share (inside the
      // union) or inside it; outer faces meet other boxes only on edges.
      bool inside = false;
      for (std::size_t j = 0; j < shape.boxes.size(); ++j) {
        const Box& o = shape.boxes[j];
        inside = inside || (j != k && ((p - o.lo).array() >= -1e-9).all() &&
                            ((o.hi - p).array() >= -1e-9).all());
      }
      if (!inside) kept.push_back(p);
    }
  }
  Eigen::Matrix3Xd out(3, static_cast<Eigen::Index>(kept.size()));
  for (std::size_t i = 0; i < kept.size(); ++i) {
    out.col(static_cast<Eigen::Index>(i)) = kept[i];
  }
  return out;
}

// The default mug (with its handle) and lamp of primitive_mesh.h.
inline Eigen::Matrix3Xd SampleMug(int n, std::uint64_t seed) {
  return SampleMeshSurface(MugMesh(MugSize{}), n, seed).points;
}
inline Eigen::Matrix3Xd SampleLamp(int n, std::uint64_t seed) {
  return SampleMeshSurface(LampMesh(LampSize{}), n, seed).points;
}

}  // namespace testing
}  // namespace dsavoid
