#include "dsavoid/geometry/primitive_mesh.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "dsavoid/core/constants.h"
#include "dsavoid/geometry/mesh_topology.h"

namespace dsavoid {
namespace {

std::string Str(double value) { return std::to_string(value); }

void RequirePositive(const char* function, const char* name, double value) {
  if (!(std::isfinite(value) && value > 0.0)) {
    throw std::invalid_argument(std::string(function) + ": " + name +
                                " must be finite and > 0, got " + Str(value));
  }
}

void RequireSegments(const char* function, const char* name, int value,
                     int min) {
  if (value < min) {
    throw std::invalid_argument(std::string(function) + ": " + name +
                                " must be >= " + std::to_string(min) +
                                ", got " + std::to_string(value));
  }
}

// Makes a closed part counter-clockwise seen from outside: its triangles are
// built consistently, so only the global sense can be wrong.
void OrientOutward(Mesh* part) {
  if (SignedVolume(*part) < 0.0) FlipTriangles(part);
}

// The solid of revolution about z of the profile (r_i, z_i), i = 0..n-1,
// which starts and ends on the axis (r = 0) and has r > 0 in between: the
// end points become single pole vertices.
Mesh RevolveProfile(const std::vector<Eigen::Vector2d>& profile, int segments) {
  const int n = static_cast<int>(profile.size());
  const int rings = n - 2;
  Mesh mesh;
  mesh.vertices.resize(3, rings * segments + 2);
  mesh.vertices.col(0) = Eigen::Vector3d(0.0, 0.0, profile[0].y());
  for (int i = 0; i < rings; ++i) {
    const Eigen::Vector2d& p = profile[i + 1];
    for (int j = 0; j < segments; ++j) {
      const double phi = 2.0 * kPi * j / segments;
      mesh.vertices.col(1 + i * segments + j) =
          Eigen::Vector3d(p.x() * std::cos(phi), p.x() * std::sin(phi), p.y());
    }
  }
  const int last = rings * segments + 1;
  mesh.vertices.col(last) = Eigen::Vector3d(0.0, 0.0, profile[n - 1].y());
  const auto at = [&](int ring, int j) {
    return 1 + ring * segments + j % segments;
  };
  mesh.triangles.resize(3, 2 * segments * rings);
  int t = 0;
  for (int j = 0; j < segments; ++j) {
    mesh.triangles.col(t++) = Eigen::Vector3i(0, at(0, j + 1), at(0, j));
  }
  for (int i = 0; i + 1 < rings; ++i) {
    for (int j = 0; j < segments; ++j) {
      mesh.triangles.col(t++) =
          Eigen::Vector3i(at(i, j), at(i + 1, j + 1), at(i + 1, j));
      mesh.triangles.col(t++) =
          Eigen::Vector3i(at(i, j), at(i, j + 1), at(i + 1, j + 1));
    }
  }
  for (int j = 0; j < segments; ++j) {
    mesh.triangles.col(t++) =
        Eigen::Vector3i(at(rings - 1, j), at(rings - 1, j + 1), last);
  }
  OrientOutward(&mesh);
  return mesh;
}

// A capped tube along the arc c + R (cos a, 0, sin a), a in [a0, a1], of
// tube radius `tube`.
Mesh TubeArc(const Eigen::Vector3d& center, double major, double tube,
             double a0, double a1, int arc_steps, int segments) {
  Mesh mesh;
  const int rings = arc_steps + 1;
  mesh.vertices.resize(3, rings * segments + 2);
  const auto at = [&](int k, int m) { return k * segments + m % segments; };
  for (int k = 0; k < rings; ++k) {
    const double a = a0 + (a1 - a0) * k / arc_steps;
    const Eigen::Vector3d u(std::cos(a), 0.0, std::sin(a));
    for (int m = 0; m < segments; ++m) {
      const double phi = 2.0 * kPi * m / segments;
      mesh.vertices.col(at(k, m)) =
          center + (major + tube * std::cos(phi)) * u +
          tube * std::sin(phi) * Eigen::Vector3d::UnitY();
    }
  }
  const int cap0 = rings * segments;
  const int cap1 = cap0 + 1;
  mesh.vertices.col(cap0) =
      center + major * Eigen::Vector3d(std::cos(a0), 0.0, std::sin(a0));
  mesh.vertices.col(cap1) =
      center + major * Eigen::Vector3d(std::cos(a1), 0.0, std::sin(a1));
  mesh.triangles.resize(3, 2 * segments * arc_steps + 2 * segments);
  int t = 0;
  for (int k = 0; k < arc_steps; ++k) {
    for (int m = 0; m < segments; ++m) {
      mesh.triangles.col(t++) =
          Eigen::Vector3i(at(k, m), at(k + 1, m), at(k + 1, m + 1));
      mesh.triangles.col(t++) =
          Eigen::Vector3i(at(k, m), at(k + 1, m + 1), at(k, m + 1));
    }
  }
  for (int m = 0; m < segments; ++m) {
    mesh.triangles.col(t++) = Eigen::Vector3i(cap0, at(0, m), at(0, m + 1));
    mesh.triangles.col(t++) =
        Eigen::Vector3i(cap1, at(arc_steps, m + 1), at(arc_steps, m));
  }
  OrientOutward(&mesh);
  return mesh;
}

// The frustum of a cone about z from z = 0 (radius r0) to z = h (r1).
Mesh Frustum(double r0, double r1, double h, int segments) {
  return RevolveProfile({{0.0, 0.0}, {r0, 0.0}, {r1, h}, {0.0, h}}, segments);
}

void Transform(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, Mesh* mesh) {
  mesh->vertices = (R * mesh->vertices).colwise() + t;
}

}  // namespace

Mesh BoxMesh(const Eigen::Vector3d& size) {
  RequirePositive("BoxMesh", "size.x", size.x());
  RequirePositive("BoxMesh", "size.y", size.y());
  RequirePositive("BoxMesh", "size.z", size.z());
  Mesh mesh;
  mesh.vertices.resize(3, 8);
  // Vertex i = x + 2 y + 4 z (bits: which side of each axis).
  for (int i = 0; i < 8; ++i) {
    mesh.vertices.col(i) =
        0.5 * Eigen::Vector3d((i & 1) ? size.x() : -size.x(),
                              (i & 2) ? size.y() : -size.y(),
                              (i & 4) ? size.z() : -size.z());
  }
  // Faces -z, +z, -y, +y, -x, +x, each counter-clockwise seen from outside.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  mesh.triangles.resize(3, 12);
  for (int f = 0; f < 6; ++f) {
    const int* q = quads[f];
    mesh.triangles.col(2 * f) = Eigen::Vector3i(q[0], q[1], q[2]);
    mesh.triangles.col(2 * f + 1) = Eigen::Vector3i(q[0], q[2], q[3]);
  }
  return mesh;
}

Mesh CylinderMesh(double radius, double height, int segments) {
  RequirePositive("CylinderMesh", "radius", radius);
  RequirePositive("CylinderMesh", "height", height);
  RequireSegments("CylinderMesh", "segments", segments, 3);
  const double h = 0.5 * height;
  return RevolveProfile({{0.0, -h}, {radius, -h}, {radius, h}, {0.0, h}},
                        segments);
}

Mesh SphereMesh(double radius, int rings, int segments) {
  RequirePositive("SphereMesh", "radius", radius);
  RequireSegments("SphereMesh", "rings", rings, 2);
  RequireSegments("SphereMesh", "segments", segments, 3);
  std::vector<Eigen::Vector2d> profile;
  for (int k = 0; k <= rings; ++k) {
    const double theta = kPi * k / rings;  // from the south pole
    profile.emplace_back(k == 0 || k == rings ? 0.0 : radius * std::sin(theta),
                         -radius * std::cos(theta));
  }
  return RevolveProfile(profile, segments);
}

bool MugSize::IsValid(std::string* why) const {
  const auto fail = [&](const std::string& text) {
    if (why != nullptr) *why = text;
    return false;
  };
  const std::pair<const char*, double> positive[] = {
      {"radius", radius},
      {"height", height},
      {"wall", wall},
      {"handle_radius", handle_radius},
      {"handle_thickness", handle_thickness}};
  for (const auto& [name, value] : positive) {
    if (!(std::isfinite(value) && value > 0.0)) {
      return fail(std::string(name) + " must be finite and > 0, got " +
                  Str(value));
    }
  }
  if (wall >= radius) {
    return fail("wall must be < radius (" + Str(radius) + "), got " +
                Str(wall));
  }
  if (wall >= height) {
    return fail("wall must be < height (" + Str(height) + "), got " +
                Str(wall));
  }
  if (handle) {
    if (handle_thickness >= handle_radius) {
      return fail("handle_thickness must be < handle_radius (" +
                  Str(handle_radius) + "), got " + Str(handle_thickness));
    }
    if (2.0 * (handle_radius + handle_thickness) >= height) {
      return fail("handle_radius + handle_thickness must be < height / 2 (" +
                  Str(0.5 * height) + "), got " +
                  Str(handle_radius + handle_thickness));
    }
  }
  if (segments < 3) {
    return fail("segments must be >= 3, got " + std::to_string(segments));
  }
  return true;
}

Mesh MugMesh(const MugSize& size) {
  std::string why;
  if (!size.IsValid(&why)) throw std::invalid_argument("MugMesh: " + why);
  const double r = size.radius;
  const double h = size.height;
  const double w = size.wall;
  // Bottom outwards, up the outer wall, over the rim, down the inner wall,
  // across the inner bottom back to the axis.
  Mesh mesh = RevolveProfile(
      {{0.0, 0.0}, {r, 0.0}, {r, h}, {r - w, h}, {r - w, w}, {0.0, w}},
      size.segments);
  if (size.handle) {
    // The arc is centred on the outer wall; its ends go on past +-90
    // degrees until they sit in the middle of the wall.
    const double reach = std::asin(std::min(1.0, 0.5 * w / size.handle_radius));
    AppendMesh(TubeArc(Eigen::Vector3d(r, 0.0, 0.5 * h), size.handle_radius,
                       size.handle_thickness, -0.5 * kPi - reach,
                       0.5 * kPi + reach, 24, std::max(8, size.segments / 2)),
               &mesh);
  }
  return mesh;
}

bool LampSize::IsValid(std::string* why) const {
  const auto fail = [&](const std::string& text) {
    if (why != nullptr) *why = text;
    return false;
  };
  const std::pair<const char*, double> positive[] = {
      {"base_radius", base_radius},
      {"base_height", base_height},
      {"arm_radius", arm_radius},
      {"arm_length", arm_length},
      {"shade_top_radius", shade_top_radius},
      {"shade_bottom_radius", shade_bottom_radius},
      {"shade_height", shade_height}};
  for (const auto& [name, value] : positive) {
    if (!(std::isfinite(value) && value > 0.0)) {
      return fail(std::string(name) + " must be finite and > 0, got " +
                  Str(value));
    }
  }
  if (!(std::isfinite(arm_tilt) && arm_tilt >= 0.0 && arm_tilt < 0.5 * kPi)) {
    return fail("arm_tilt must be in [0, pi/2), got " + Str(arm_tilt));
  }
  if (arm_radius >= base_radius) {
    return fail("arm_radius must be < base_radius (" + Str(base_radius) +
                "), got " + Str(arm_radius));
  }
  if (segments < 3) {
    return fail("segments must be >= 3, got " + std::to_string(segments));
  }
  return true;
}

Mesh LampMesh(const LampSize& size) {
  std::string why;
  if (!size.IsValid(&why)) throw std::invalid_argument("LampMesh: " + why);
  const int n = size.segments;
  Mesh mesh = Frustum(size.base_radius, size.base_radius, size.base_height, n);
  // The arm starts inside the base and ends inside the shade.
  const Eigen::Matrix3d R_tilt =
      Eigen::AngleAxisd(size.arm_tilt, Eigen::Vector3d::UnitY())
          .toRotationMatrix();
  const Eigen::Vector3d arm_start(0.0, 0.0, 0.5 * size.base_height);
  Mesh arm = Frustum(size.arm_radius, size.arm_radius, size.arm_length, n);
  Transform(R_tilt, arm_start, &arm);
  AppendMesh(arm, &mesh);
  const Eigen::Vector3d arm_end =
      arm_start + R_tilt * Eigen::Vector3d(0.0, 0.0, size.arm_length);
  // Shade: wide end down, its top at the end of the arm.
  Mesh shade = Frustum(size.shade_bottom_radius, size.shade_top_radius,
                       size.shade_height, n);
  Transform(Eigen::Matrix3d::Identity(),
            arm_end - Eigen::Vector3d(0.0, 0.0, 0.8 * size.shade_height),
            &shade);
  AppendMesh(shade, &mesh);
  return mesh;
}

void AppendMesh(const Mesh& part, Mesh* mesh) {
  const int nv = static_cast<int>(mesh->vertices.cols());
  const int nt = static_cast<int>(mesh->triangles.cols());
  mesh->vertices.conservativeResize(3, nv + part.vertices.cols());
  mesh->vertices.rightCols(part.vertices.cols()) = part.vertices;
  mesh->triangles.conservativeResize(3, nt + part.triangles.cols());
  mesh->triangles.rightCols(part.triangles.cols()) =
      part.triangles.array() + nv;
}

}  // namespace dsavoid
