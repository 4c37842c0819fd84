#include "dsavoid/sensor/ground_truth.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include "dsavoid/geometry/mesh_topology.h"

namespace dsavoid {
namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using Triangle = Kernel::Triangle_3;
using Ray = Kernel::Ray_3;
using Direction = Kernel::Vector_3;
using TriangleList = std::vector<Triangle>;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, TriangleList::iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

// Generic directions for the parity test (no axis or diagonal alignment).
const Direction kRayDirections[3] = {Direction(0.5773, 0.6113, 0.5412),
                                     Direction(-0.7071, 0.1234, 0.6963),
                                     Direction(0.2021, -0.9348, -0.2925)};

struct Part {
  TriangleList triangles;
  std::unique_ptr<Tree> tree;
  bool closed = false;
};

struct Object {
  StreamObject spec;
  std::vector<Part> parts;
  bool closed = true;
};

Point ToPoint(const Eigen::Vector3d& p) { return Point(p.x(), p.y(), p.z()); }

bool Inside(const Part& part, const Point& p) {
  int odd = 0;
  for (const Direction& d : kRayDirections) {
    odd += part.tree->number_of_intersected_primitives(Ray(p, d)) % 2;
  }
  return odd >= 2;
}

}  // namespace

struct GroundTruth::Impl {
  std::vector<Object> objects;

  ObjectDistance Distance(int index, const Eigen::Vector3d& p_W,
                          double t) const {
    const Object& object = objects[index];
    const Eigen::Isometry3d X_WO = ObjectPose(object.spec, t);
    const Point p = ToPoint(X_WO.inverse() * p_W);
    ObjectDistance result;
    result.object = index;
    double deepest = -1.0;
    for (const Part& part : object.parts) {
      const Point closest = part.tree->closest_point(p);
      const double d = std::sqrt(CGAL::squared_distance(p, closest));
      if (d < result.distance) {
        result.distance = d;
        result.closest_W =
            X_WO * Eigen::Vector3d(closest.x(), closest.y(), closest.z());
      }
      if (part.closed && Inside(part, p) && d > deepest) deepest = d;
    }
    if (deepest >= 0.0) {
      result.inside = true;
      result.distance = -deepest;
    }
    return result;
  }
};

GroundTruth::GroundTruth(const StreamScene& scene)
    : impl_(std::make_unique<Impl>()) {
  for (const StreamObject& spec : scene.objects) {
    Object object;
    object.spec = spec;
    for (const Mesh& mesh : SplitComponents(spec.mesh)) {
      Part part;
      part.closed = dsavoid::IsClosed(mesh);
      object.closed = object.closed && part.closed;
      part.triangles.reserve(mesh.triangles.cols());
      for (int t = 0; t < mesh.triangles.cols(); ++t) {
        part.triangles.emplace_back(
            ToPoint(mesh.vertices.col(mesh.triangles(0, t))),
            ToPoint(mesh.vertices.col(mesh.triangles(1, t))),
            ToPoint(mesh.vertices.col(mesh.triangles(2, t))));
      }
      part.tree =
          std::make_unique<Tree>(part.triangles.begin(), part.triangles.end());
      part.tree->accelerate_distance_queries();
      object.parts.push_back(std::move(part));
    }
    impl_->objects.push_back(std::move(object));
  }
}

GroundTruth::~GroundTruth() = default;

std::vector<ObjectDistance> GroundTruth::Distances(const Eigen::Vector3d& p_W,
                                                   double t) const {
  if (!p_W.allFinite() || !std::isfinite(t)) {
    throw std::invalid_argument(
        "GroundTruth::Distances: the point and time must be finite");
  }
  std::vector<ObjectDistance> distances;
  for (int i = 0; i < static_cast<int>(impl_->objects.size()); ++i) {
    if (!IsPresent(impl_->objects[i].spec, t)) continue;
    distances.push_back(impl_->Distance(i, p_W, t));
  }
  return distances;
}

ObjectDistance GroundTruth::Nearest(const Eigen::Vector3d& p_W,
                                    double t) const {
  if (!p_W.allFinite() || !std::isfinite(t)) {
    throw std::invalid_argument(
        "GroundTruth::Nearest: the point and time must be finite");
  }
  // As Distances, without its vector: the loop calls this every control
  // step.
  ObjectDistance nearest;
  for (int i = 0; i < static_cast<int>(impl_->objects.size()); ++i) {
    if (!IsPresent(impl_->objects[i].spec, t)) continue;
    const ObjectDistance d = impl_->Distance(i, p_W, t);
    if (d.distance < nearest.distance) nearest = d;
  }
  return nearest;
}

bool GroundTruth::IsClosed(int object) const {
  if (object < 0 || object >= static_cast<int>(impl_->objects.size())) {
    throw std::invalid_argument("GroundTruth::IsClosed: no object " +
                                std::to_string(object));
  }
  return impl_->objects[object].closed;
}

}  // namespace dsavoid
