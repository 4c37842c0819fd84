#pragma once
/// @file
/// Ground truth of a stream scene: the distance from a point to every true
/// object at time t, signed where the object is a closed solid, for the
/// penetration check of the closed loop. CGAL AABB trees (in the .cc only),
/// one per connected part of each object's mesh, in the object frame (the
/// query point is moved into it: X_WO^-1 p_W).
///
/// Distance of p to an object = min over its parts of the distance to the
/// part's triangles (exact for the mesh). Inside: p is inside a closed
/// part (mesh_topology.h) when a ray from p crosses its surface an odd
/// number of times, taken as the majority over three fixed, generic
/// directions (a ray grazing an edge miscounts in at most one). Then the
/// signed distance is minus the largest distance to the surface of a part
/// that contains p: a lower bound on the depth of p below the surface of
/// the union of the parts. Open parts (a mesh file that is not closed)
/// have no inside: their distance is unsigned.

#include <limits>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "dsavoid/io/stream_scene.h"

namespace dsavoid {

/// Distance from a point to one object.
struct ObjectDistance {
  /// Index of the object in the scene, -1 for none (no object present).
  int object = -1;
  /// Signed distance, m: > 0 outside, < 0 inside a closed part (see the
  /// file comment); +infinity for none.
  double distance = std::numeric_limits<double>::infinity();
  /// The nearest point of the object's surface, W.
  Eigen::Vector3d closest_W = Eigen::Vector3d::Zero();
  /// Whether p is inside the object.
  bool inside = false;
};

/// The true geometry of a stream scene (a copy of its objects).
class GroundTruth {
 public:
  /// Builds the trees of every object's parts (not a hot path).
  explicit GroundTruth(const StreamScene& scene);
  ~GroundTruth();
  GroundTruth(const GroundTruth&) = delete;
  GroundTruth& operator=(const GroundTruth&) = delete;

  /// Distance from p_W to each object present at time t (s), in the
  /// scene's order.
  /// @throws std::invalid_argument for a non-finite point or time.
  std::vector<ObjectDistance> Distances(const Eigen::Vector3d& p_W,
                                        double t) const;

  /// The object present at t nearest to p_W (smallest signed distance).
  /// @throws std::invalid_argument for a non-finite point or time.
  ObjectDistance Nearest(const Eigen::Vector3d& p_W, double t) const;

  /// Whether each object's parts are all closed (so its inside is known).
  /// @throws std::invalid_argument for an index outside the scene.
  bool IsClosed(int object) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dsavoid
