#pragma once
/// @file
/// Built-in solids as triangle meshes: the objects of stream scenes
/// (docs/stream.md) that need no mesh file. Every mesh is made of closed
/// (watertight, edge-manifold) parts, its triangles counter-clockwise seen
/// from outside; a shape of several parts (the mug's cup and handle, the
/// lamp's base, arm and shade) is their union, the parts overlapping where
/// they join, each part a connected component of its own (no shared
/// vertices), so that ground truth can treat each as a closed solid
/// (mesh_topology.h).
///
/// Frames and units: the object frame O, metres. The box, cylinder and
/// sphere are centred on the origin (the cylinder's axis is z); the mug and
/// the lamp stand on the plane z = 0, their axis z through the origin.

#include <string>

#include <Eigen/Core>

#include "dsavoid/geometry/mesh.h"

namespace dsavoid {

/// Box with edge lengths size = (sx, sy, sz) > 0 along x, y, z: 8 vertices,
/// 12 triangles.
/// @throws std::invalid_argument unless every size is finite and > 0.
Mesh BoxMesh(const Eigen::Vector3d& size);

/// Solid cylinder of `radius` > 0 and `height` > 0, axis z, from
/// z = -height/2 to height/2, its circle a regular polygon of `segments`
/// >= 3 sides (vertices on the circle).
/// @throws std::invalid_argument for a bad radius, height or segment count.
Mesh CylinderMesh(double radius, double height, int segments = 48);

/// Sphere of `radius` > 0: a latitude-longitude mesh of `rings` >= 2 bands
/// and `segments` >= 3 meridians, vertices on the sphere.
/// @throws std::invalid_argument for a bad radius, rings or segments.
Mesh SphereMesh(double radius, int rings = 16, int segments = 32);

/// Sizes of a mug (metres): an open cup with a flat bottom, optionally with
/// a handle (a torus segment on the +x side, in the xz plane). Without the
/// handle it is a glass.
struct MugSize {
  double radius = 0.04;  ///< Outer radius of the cup.
  double height = 0.10;  ///< Height of the cup (z from 0 to height).
  double wall = 0.005;   ///< Wall and bottom thickness, < radius, < height.
  bool handle = true;    ///< Whether the mug has its handle.
  double handle_radius = 0.03;      ///< Major radius of the torus segment.
  double handle_thickness = 0.008;  ///< Tube radius of the handle.
  int segments = 32;                ///< Around the axis, >= 3.

  /// True if the sizes make a mug (all finite and > 0, wall < radius,
  /// wall < height, handle_thickness < handle_radius, 2 (handle_radius +
  /// handle_thickness) < height when there is a handle, segments >= 3);
  /// otherwise `why` (if non-null) names the first bad field.
  bool IsValid(std::string* why) const;
};

/// The mug (or glass) of `size`: the cup is the solid of revolution of its
/// wall profile, so its inside is a hollow open at the top; the handle is a
/// closed tube (capped torus segment) whose ends sink into the wall.
/// @throws std::invalid_argument unless size.IsValid.
Mesh MugMesh(const MugSize& size);

/// Sizes of a desk lamp (metres): a round base on z = 0, an arm (a thin
/// cylinder) from the centre of the base, tilted towards +x, and a shade (a
/// closed truncated cone, wide end down) at the top of the arm.
struct LampSize {
  double base_radius = 0.08;
  double base_height = 0.02;
  double arm_radius = 0.008;
  double arm_length = 0.40;
  /// Tilt of the arm from the vertical towards +x, radians in [0, pi/2).
  double arm_tilt = 0.3;
  double shade_top_radius = 0.03;
  double shade_bottom_radius = 0.08;
  double shade_height = 0.10;
  int segments = 32;  ///< Around each axis, >= 3.

  /// True if every size is finite and > 0 (arm_tilt in [0, pi/2),
  /// arm_radius < base_radius, segments >= 3); otherwise `why` (if
  /// non-null) names the first bad field.
  bool IsValid(std::string* why) const;
};

/// The lamp of `size` (three closed parts).
/// @throws std::invalid_argument unless size.IsValid.
Mesh LampMesh(const LampSize& size);

/// Appends the vertices and triangles of `part` to `mesh` (indices
/// renumbered), keeping the parts separate components.
void AppendMesh(const Mesh& part, Mesh* mesh);

}  // namespace dsavoid
