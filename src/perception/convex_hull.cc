#include "dsavoid/perception/convex_hull.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/convex_hull_3.h>

#include <Eigen/Dense>

#include "dsavoid/core/check.h"
#include "dsavoid/core/constants.h"
#include "dsavoid/core/finite_points.h"
#include "dsavoid/geometry/disjoint_sets.h"
#include "perception/canonical_hull.h"
#include "perception/lexicographic_less.h"

namespace dsavoid {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;

ConvexHull Degenerate(std::string message) {
  ConvexHull hull;
  hull.status = ConvexHullStatus::kDegenerate;
  hull.message = std::move(message);
  return hull;
}

// The faces of `mesh` (a triangulated convex hull) as unique polygons,
// fanned into triangles (see ComputeConvexHull): `vertices` the corners
// sorted lexicographically, `triangles` counter-clockwise from outside,
// sorted. False if the mesh is not a closed triangle mesh (coplanar
// points give one triangulated polygon).
bool CanonicalFaces(const Mesh& mesh, std::vector<Eigen::Vector3d>* vertices,
                    std::vector<Eigen::Vector3i>* triangles) {
  using Face = Mesh::Face_index;
  using Halfedge = Mesh::Halfedge_index;
  for (Face f : mesh.faces()) {
    if (mesh.degree(f) != 3) return false;
  }
  for (Halfedge h : mesh.halfedges()) {
    if (mesh.is_border(h)) return false;
  }
  // Faces: union-find over the triangles, joined across coplanar edges.
  DisjointSets faces(static_cast<int>(mesh.num_faces()));
  const auto far_point = [&](Halfedge h) {
    return mesh.point(mesh.target(mesh.next(h)));
  };
  for (Mesh::Edge_index e : mesh.edges()) {
    const Halfedge h = mesh.halfedge(e);
    const Halfedge o = mesh.opposite(h);
    if (CGAL::coplanar(mesh.point(mesh.source(h)), mesh.point(mesh.target(h)),
                       far_point(h), far_point(o))) {
      faces.Join(static_cast<int>(mesh.face(h).idx()),
                 static_cast<int>(mesh.face(o).idx()));
    }
  }
  const auto group = [&](Halfedge h) {
    return faces.Find(static_cast<int>(mesh.face(h).idx()));
  };
  // Each face's boundary loop (counter-clockwise from outside), from any
  // of its boundary halfedges, keeping the vertices where it turns.
  std::vector<bool> walked(mesh.num_faces(), false);
  std::vector<std::vector<Mesh::Vertex_index>> polygons;
  for (Halfedge h : mesh.halfedges()) {
    const int g = group(h);
    if (walked[static_cast<std::size_t>(g)] || group(mesh.opposite(h)) == g) {
      continue;
    }
    walked[static_cast<std::size_t>(g)] = true;
    std::vector<Mesh::Vertex_index> loop;
    Halfedge b = h;
    do {
      loop.push_back(mesh.source(b));
      // The next boundary halfedge of the face, out of b's target.
      Halfedge next = mesh.next(b);
      while (group(mesh.opposite(next)) == g) {
        next = mesh.next(mesh.opposite(next));
      }
      b = next;
    } while (b != h);
    std::vector<Mesh::Vertex_index> corners;
    const std::size_t n = loop.size();
    for (std::size_t i = 0; i < n; ++i) {
      if (!CGAL::collinear(mesh.point(loop[(i + n - 1) % n]),
                           mesh.point(loop[i]),
                           mesh.point(loop[(i + 1) % n]))) {
        corners.push_back(loop[i]);
      }
    }
    polygons.push_back(std::move(corners));
  }
  // The corners, sorted; the faces fanned from their smallest corner.
  std::vector<int> index(mesh.num_vertices(), -1);
  std::vector<Mesh::Vertex_index> used;
  for (const auto& polygon : polygons) {
    for (Mesh::Vertex_index v : polygon) {
      if (index[v.idx()] < 0) {
        index[v.idx()] = 0;
        used.push_back(v);
      }
    }
  }
  const auto position = [&](Mesh::Vertex_index v) {
    const Point& p = mesh.point(v);
    return Eigen::Vector3d(p.x(), p.y(), p.z());
  };
  std::sort(used.begin(), used.end(),
            [&](Mesh::Vertex_index a, Mesh::Vertex_index b) {
              return LexicographicLess()(position(a), position(b));
            });
  vertices->clear();
  for (std::size_t r = 0; r < used.size(); ++r) {
    index[used[r].idx()] = static_cast<int>(r);
    vertices->push_back(position(used[r]));
  }
  triangles->clear();
  for (const auto& polygon : polygons) {
    const std::size_t n = polygon.size();
    std::size_t first = 0;
    for (std::size_t i = 1; i < n; ++i) {
      if (index[polygon[i].idx()] < index[polygon[first].idx()]) first = i;
    }
    for (std::size_t i = 1; i + 1 < n; ++i) {
      triangles->emplace_back(index[polygon[first].idx()],
                              index[polygon[(first + i) % n].idx()],
                              index[polygon[(first + i + 1) % n].idx()]);
    }
  }
  std::sort(triangles->begin(), triangles->end(), LexicographicLess());
  return true;
}

}  // namespace

namespace internal {

bool CanonicalHull(const std::vector<Eigen::Vector3d>& points,
                   std::vector<Eigen::Vector3d>* vertices,
                   std::vector<Eigen::Vector3i>* triangles) {
  vertices->clear();
  triangles->clear();
  std::vector<Point> cgal_points;
  cgal_points.reserve(points.size());
  for (const Eigen::Vector3d& p : points) {
    cgal_points.emplace_back(p.x(), p.y(), p.z());
  }
  Mesh mesh;
  CGAL::convex_hull_3(cgal_points.begin(), cgal_points.end(), mesh);
  if (mesh.number_of_faces() < 4) return false;
  // CGAL's output depends on memory addresses (its quickhull keys the
  // border of each visible region by vertex handles, pointers): the vertex
  // order, and for coplanar input points (box faces, the back of a
  // ray-completed view) which diagonals triangulate a flat face. The hull's
  // faces as polygons are unique (exact predicates), so they are rebuilt:
  // triangles joined across edges whose far vertices are coplanar form one
  // face; its corners are the vertices of its boundary loop where the loop
  // turns; the corners, sorted lexicographically, are the vertices; each
  // face is fanned from its smallest corner (orientation kept); triangles
  // sorted.
  if (!CanonicalFaces(mesh, vertices, triangles)) {
    vertices->clear();
    triangles->clear();
    return false;
  }
  return true;
}

}  // namespace internal

ConvexHull ComputeConvexHull(const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
                             const ConvexHullOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) {
    throw std::invalid_argument("ComputeConvexHull: options: " + why);
  }
  const Eigen::Index n = points_C.cols();
  CheckFinitePoints(points_C, "ComputeConvexHull");
  if (n < 4) {
    return Degenerate("fewer than 4 points (" + std::to_string(n) + ")");
  }
  // Work relative to the first point for accuracy far from the origin.
  const Eigen::Vector3d origin = points_C.col(0);
  std::vector<Eigen::Vector3d> points;
  points.reserve(n);
  for (Eigen::Index i = 0; i < n; ++i)
    points.push_back(points_C.col(i) - origin);
  ConvexHull hull;
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;
  if (!internal::CanonicalHull(points, &vertices, &triangles)) {
    return Degenerate("the points are collinear or coplanar");
  }
  const int nv = static_cast<int>(vertices.size());
  const int nt = static_cast<int>(triangles.size());
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& v : vertices) centroid += v / nv;

  // Volume (divergence theorem about the centroid) and facet normals.
  std::vector<Eigen::Vector3d> normals(nt);
  std::vector<double> areas(nt);
  double volume = 0.0;
  double area = 0.0;
  for (int t = 0; t < nt; ++t) {
    const Eigen::Vector3d a = vertices[triangles[t][0]] - centroid;
    const Eigen::Vector3d b = vertices[triangles[t][1]] - centroid;
    const Eigen::Vector3d c = vertices[triangles[t][2]] - centroid;
    const Eigen::Vector3d cross = (b - a).cross(c - a);
    volume += a.dot(b.cross(c)) / 6.0;
    areas[t] = 0.5 * cross.norm();
    area += areas[t];
    normals[t] = areas[t] > 0 ? Eigen::Vector3d(cross.normalized())
                              : Eigen::Vector3d::Zero();
  }
  if (volume < 0) {  // CGAL orients outwards; be safe anyway
    volume = -volume;
    for (int t = 0; t < nt; ++t) {
      std::swap(triangles[t][1], triangles[t][2]);
      normals[t] = -normals[t];
    }
  }
  Eigen::Vector3d lo = vertices[0], hi = vertices[0];
  for (const Eigen::Vector3d& v : vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const double diagonal = (hi - lo).norm();
  if (!(volume > 1e-12 * diagonal * diagonal * diagonal)) {
    std::ostringstream out;
    out << "the points are nearly coplanar (hull volume " << volume
        << " for a bounding-box diagonal of " << diagonal << ")";
    return Degenerate(out.str());
  }

  // Merge facets with close normals, largest first; widen the angle until
  // there are at most max_planes planes.
  std::vector<int> order(nt);
  for (int t = 0; t < nt; ++t) order[t] = t;
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return areas[a] > areas[b]; });
  std::vector<Eigen::Vector3d> group_sum;   // area-weighted normal sums
  std::vector<Eigen::Vector3d> group_unit;  // their directions
  double angle = std::max(options.merge_angle_deg * kPi / 180.0, 1e-6);
  for (;;) {
    const double cos_merge = std::cos(angle);
    group_sum.clear();
    group_unit.clear();
    for (int t : order) {
      if (areas[t] <= 0) continue;
      int found = -1;
      for (size_t g = 0; g < group_unit.size() && found < 0; ++g) {
        if (group_unit[g].dot(normals[t]) >= cos_merge) {
          found = static_cast<int>(g);
        }
      }
      if (found < 0) {
        group_sum.push_back(areas[t] * normals[t]);
        group_unit.push_back(normals[t]);
      } else {
        group_sum[found] += areas[t] * normals[t];
        group_unit[found] = group_sum[found].normalized();
      }
    }
    if (options.max_planes == 0 ||
        static_cast<int>(group_unit.size()) <= options.max_planes ||
        angle >= kPi / 4) {
      break;
    }
    angle = std::min(1.25 * std::max(angle, 1.0 * kPi / 180.0), kPi / 4);
  }
  hull.merge_angle_deg = angle * 180.0 / kPi;
  const int m = static_cast<int>(group_unit.size());
  hull.normals_C.resize(3, m);
  hull.offsets_C.resize(m);
  for (int g = 0; g < m; ++g) {
    const Eigen::Vector3d& u = group_unit[g];
    double support = -std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& v : vertices)
      support = std::max(support, u.dot(v));
    hull.normals_C.col(g) = u;
    hull.offsets_C[g] = support + u.dot(origin);
  }
  hull.vertices_C.resize(3, nv);
  for (int i = 0; i < nv; ++i) hull.vertices_C.col(i) = vertices[i] + origin;
  hull.triangles.resize(3, nt);
  for (int t = 0; t < nt; ++t) hull.triangles.col(t) = triangles[t];
  hull.interior_point_C = centroid + origin;
  hull.volume = volume;
  hull.area = area;
  hull.status = ConvexHullStatus::kOk;
  return hull;
}

Polytope HullPolytope(const ConvexHull& hull, double margin, double smoothing) {
  DSAVOID_THROW_UNLESS(hull.ok(), hull.message);
  DSAVOID_THROW_UNLESS(std::isfinite(margin) && margin >= 0, margin);
  const Eigen::Vector3d& c = hull.interior_point_C;
  double size = 0.0;
  for (Eigen::Index i = 0; i < hull.vertices_C.cols(); ++i) {
    size = std::max(size, (hull.vertices_C.col(i) - c).norm());
  }
  const int m = static_cast<int>(hull.offsets_C.size());
  Eigen::VectorXd offsets(m);
  for (int j = 0; j < m; ++j) {
    // Support of the vertices in E, recomputed there (no cancellation with
    // n . c far from the origin).
    const Eigen::Vector3d n = hull.normals_C.col(j);
    double support = -std::numeric_limits<double>::infinity();
    for (Eigen::Index i = 0; i < hull.vertices_C.cols(); ++i) {
      support = std::max(support, n.dot(hull.vertices_C.col(i) - c));
    }
    offsets[j] = support + margin + 1e-12 * size;
  }
  return Polytope(hull.normals_C, offsets, smoothing);
}

}  // namespace dsavoid
