#include "dsavoid/perception/convex_decomposition.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <unordered_map>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "dsavoid/core/check.h"
#include "dsavoid/core/finite_points.h"
#include "dsavoid/core/timer.h"
#include "dsavoid/perception/superquadric_fit.h"
#include "perception/canonical_hull.h"
#include "perception/cell_grid.h"
#include "perception/halton.h"
#include "perception/lexicographic_less.h"

namespace dsavoid {
namespace {

// Hull faces whose normals are within this angle (either sign) count as
// one candidate direction.
constexpr double kSameDirectionCos = 0.985;  // 10 degrees
// Offsets tried on each side of the best coarse offset, in quarters of the
// coarse step.
constexpr int kRefineSteps = 3;
// Samples of the union volume.
constexpr int kUnionSamples = 16384;

std::string Percent(double fraction) {
  std::ostringstream out;
  out.precision(3);
  out << 100.0 * fraction << " %";
  return out.str();
}

std::string Format(double value) {
  std::ostringstream out;
  out.precision(3);
  out << value;
  return out.str();
}

// Volume and area of the convex hull of points.col(indices), and (if
// `directions` is non-null) the unit normals of its largest faces, faces
// within 10 degrees of each other merged, by decreasing area.
struct HullMeasure {
  double volume = 0.0;
  double area = 0.0;
};

HullMeasure MeasureHull(const Eigen::Matrix3Xd& points,
                        const std::vector<int>& indices, int max_directions,
                        std::vector<Eigen::Vector3d>* directions) {
  HullMeasure measure;
  if (directions != nullptr) directions->clear();
  if (indices.size() < 4) return measure;
  // Relative to the smallest point (lexicographically): the same origin,
  // hence the same rounding, in any order of the points.
  Eigen::Vector3d origin = points.col(indices[0]);
  for (int i : indices) {
    const Eigen::Vector3d p = points.col(i);
    if (LexicographicLess()(p, origin)) origin = p;
  }
  std::vector<Eigen::Vector3d> relative;
  relative.reserve(indices.size());
  for (int i : indices) relative.push_back(points.col(i) - origin);
  // The canonical hull: CGAL's own triangles of a flat face (and their
  // order) follow memory addresses, and so would the face normals and
  // areas below, hence the split directions and the parts (PSB full views
  // with every mesh vertex: 2 of 71 meshes decomposed differently from run
  // to run; one of them with another malloc mmap threshold).
  std::vector<Eigen::Vector3d> corners;
  std::vector<Eigen::Vector3i> triangles;
  if (!internal::CanonicalHull(relative, &corners, &triangles)) return measure;
  std::vector<std::pair<double, Eigen::Vector3d>> faces;
  faces.reserve(triangles.size());
  // Summed in sorted order (the triangles are sorted by index, not area).
  std::vector<double> volumes, areas;
  volumes.reserve(triangles.size());
  areas.reserve(triangles.size());
  for (const Eigen::Vector3i& t : triangles) {
    const Eigen::Vector3d v[3] = {corners[t[0]], corners[t[1]], corners[t[2]]};
    const Eigen::Vector3d cross = (v[1] - v[0]).cross(v[2] - v[0]);
    volumes.push_back(v[0].dot(v[1].cross(v[2])) / 6.0);
    const double area = 0.5 * cross.norm();
    areas.push_back(area);
    if (directions != nullptr && area > 0) {
      faces.emplace_back(area, cross.normalized());
    }
  }
  std::sort(volumes.begin(), volumes.end());
  std::sort(areas.begin(), areas.end());
  for (double v : volumes) measure.volume += v;
  for (double a : areas) measure.area += a;
  measure.volume = std::abs(measure.volume);
  if (directions == nullptr || max_directions <= 0) return measure;
  // Canonical order (CGAL's face order depends on memory addresses).
  std::sort(faces.begin(), faces.end(), [](const auto& a, const auto& b) {
    if (a.first != b.first) return a.first > b.first;
    return LexicographicLess()(a.second, b.second);
  });
  std::vector<std::pair<double, Eigen::Vector3d>> groups;
  for (const auto& [area, normal] : faces) {
    bool merged = false;
    for (auto& group : groups) {
      if (std::abs(group.second.dot(normal)) > kSameDirectionCos) {
        group.first += area;
        merged = true;
        break;
      }
    }
    if (!merged) groups.emplace_back(area, normal);
  }
  std::stable_sort(
      groups.begin(), groups.end(),
      [](const auto& a, const auto& b) { return a.first > b.first; });
  for (std::size_t g = 0;
       g < groups.size() && static_cast<int>(g) < max_directions; ++g) {
    directions->push_back(groups[g].second);
  }
  return measure;
}

// A part and the best split found for it.
struct Part {
  std::vector<int> indices;
  double hull_volume = 0.0;
  // The best split (gain on all the part's points; -inf if none).
  double gain = -std::numeric_limits<double>::infinity();
  std::vector<int> a, b;
  double volume_a = 0.0, volume_b = 0.0;
};

// Splits `indices` by the plane d . x = c into a (d . x <= c) and b (the
// rest), both ascending. With h > 0 and `cut_points` non-null, the parts
// are closed across the cut: for every neighbour pair (i, j) on opposite
// sides, j one of the kCrossNeighbours nearest points of i within
// kNeighbourReach h (or within h of it), the point where the segment from
// i to j crosses the plane is appended to *cut_points (for both parts; the
// caller adds them). Between samples the surface is the triangles of
// nearby samples; a triangle across the cut is then split at the plane into
// a piece in the hull of a's points and cut points and a piece in the hull
// of b's, so the union of the parts' hulls covers it. A band of shared
// points did not (a triangle whose edge across the cut was longer than the
// band, at sparse samples, was in neither part: PSB coverage 0.9996) and
// cost volume beyond the plane (the shared points of one arm of an L widen
// the other arm's hull into a wedge). The cut points lie on the plane; the
// inner face of an L lies in its cutting plane too, but its points'
// neighbours are on the face, not across it, and add nothing.
constexpr int kCrossNeighbours = 12;
constexpr double kNeighbourReach = 4.0;

void SplitBy(const Eigen::Matrix3Xd& points, const std::vector<int>& indices,
             const Eigen::Vector3d& d, double c, double h, std::vector<int>* a,
             std::vector<int>* b, std::vector<Eigen::Vector3d>* cut_points) {
  a->clear();
  b->clear();
  if (cut_points != nullptr) cut_points->clear();
  const double reach = kNeighbourReach * h;
  // The points within 2 reach of the plane: the neighbours (and the
  // same-side points that rank them) of the points within reach; a pair
  // across the plane within reach has both points within reach of it.
  std::vector<int> band;
  for (int i : indices) {
    const double t = d.dot(points.col(i));
    (t <= c ? a : b)->push_back(i);
    if (h > 0 && cut_points != nullptr && std::abs(t - c) <= 2.0 * reach) {
      band.push_back(i);
    }
  }
  if (band.empty()) return;
  // The band points hashed into cells of edge `reach`.
  const auto cell = [&](int i) -> Eigen::Vector3i {
    return (points.col(i) / reach).array().floor().cast<int>();
  };
  const auto key = [](const Eigen::Vector3i& q) {
    return (std::uint64_t(std::uint32_t(q.x()) & 0x1FFFFF) << 42) |
           (std::uint64_t(std::uint32_t(q.y()) & 0x1FFFFF) << 21) |
           std::uint64_t(std::uint32_t(q.z()) & 0x1FFFFF);
  };
  std::unordered_map<std::uint64_t, std::vector<int>> cells;
  for (int i : band) cells[key(cell(i))].push_back(i);
  const double h2 = h * h, reach2 = reach * reach;
  // The pairs across the cut, (a side, b side), sorted and unique so that
  // the cut points come out in a fixed order.
  std::vector<std::pair<int, int>> pairs;
  std::vector<std::pair<double, int>> near;
  for (int i : band) {
    const double t_i = d.dot(points.col(i));
    if (std::abs(t_i - c) > reach) continue;
    const bool in_a = t_i <= c;
    const Eigen::Vector3i q = cell(i);
    near.clear();
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const auto found = cells.find(key(q + Eigen::Vector3i(dx, dy, dz)));
          if (found == cells.end()) continue;
          for (int j : found->second) {
            const double d2 = (points.col(j) - points.col(i)).squaredNorm();
            if (j != i && d2 <= reach2) near.emplace_back(d2, j);
          }
        }
      }
    }
    const std::size_t k =
        std::min(near.size(), static_cast<std::size_t>(kCrossNeighbours));
    // (distance, index) pairs: ties broken by index, deterministic.
    std::nth_element(near.begin(),
                     near.begin() + static_cast<std::ptrdiff_t>(k), near.end());
    for (std::size_t m = 0; m < near.size(); ++m) {
      if (m >= k && near[m].first > h2) continue;
      const int j = near[m].second;
      if ((d.dot(points.col(j)) <= c) == in_a) continue;
      pairs.emplace_back(in_a ? i : j, in_a ? j : i);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  cut_points->reserve(pairs.size());
  for (const auto& [i, j] : pairs) {
    const Eigen::Vector3d p = points.col(i), q = points.col(j);
    const double t_p = d.dot(p), t_q = d.dot(q);  // t_p <= c < t_q
    cut_points->push_back(p + (c - t_p) / (t_q - t_p) * (q - p));
  }
}

class Decomposer {
 public:
  Decomposer(const Eigen::Matrix3Xd& points, const DecompositionOptions& o,
             double overlap)
      : points_(points), options_(o), overlap_(overlap) {}

  int evaluations() const { return evaluations_; }
  // The input points followed by the cut points of the splits found.
  const Eigen::Matrix3Xd& points() const { return points_; }

  // Finds the best split of `part` (its indices and hull_volume set).
  void FindSplit(Part* part) {
    const std::vector<int>& all = part->indices;
    const int n = static_cast<int>(all.size());
    part->gain = -std::numeric_limits<double>::infinity();
    if (n < 2 * options_.min_part_points) return;
    // The search subsample and its hull (with the face directions).
    const int stride = std::max(
        1, (n + options_.max_search_points - 1) / options_.max_search_points);
    std::vector<int> search;
    search.reserve(static_cast<std::size_t>(n / stride + 1));
    for (int k = 0; k < n; k += stride) search.push_back(all[k]);
    const double scale = double(n) / double(search.size());
    std::vector<Eigen::Vector3d> directions;
    const double search_volume =
        MeasureHull(points_, search, options_.face_normals, &directions).volume;
    ++evaluations_;
    if (!(search_volume > 0)) return;
    Eigen::Matrix3Xd gathered(3, static_cast<Eigen::Index>(all.size()));
    for (int k = 0; k < n; ++k) gathered.col(k) = points_.col(all[k]);
    const PrincipalAxes pa = ComputePrincipalAxes(gathered);
    std::vector<Eigen::Vector3d> candidates;
    for (int j = 0; j < 3; ++j) candidates.push_back(pa.axes_C.col(j));
    for (const Eigen::Vector3d& d : directions) {
      bool known = false;
      for (const Eigen::Vector3d& c : candidates) {
        known = known || std::abs(c.dot(d)) > kSameDirectionCos;
      }
      if (!known) candidates.push_back(d);
    }

    std::vector<int> a, b;
    double best_gain = -std::numeric_limits<double>::infinity();
    Eigen::Vector3d best_d = Eigen::Vector3d::Zero();
    double best_c = 0.0, best_step = 0.0;
    const auto try_plane = [&](const Eigen::Vector3d& d, double c) {
      SplitBy(points_, search, d, c, 0.0, &a, &b, nullptr);
      if (a.size() * scale < options_.min_part_points ||
          b.size() * scale < options_.min_part_points) {
        return -std::numeric_limits<double>::infinity();
      }
      const double gain = search_volume -
                          MeasureHull(points_, a, 0, nullptr).volume -
                          MeasureHull(points_, b, 0, nullptr).volume;
      evaluations_ += 2;
      return gain;
    };
    for (const Eigen::Vector3d& d : candidates) {
      double lo = HUGE_VAL, hi = -HUGE_VAL;
      for (int i : search) {
        const double t = d.dot(points_.col(i));
        lo = std::min(lo, t);
        hi = std::max(hi, t);
      }
      const double step = (hi - lo) / (options_.positions + 1);
      for (int k = 1; k <= options_.positions; ++k) {
        const double c = lo + k * step;
        const double gain = try_plane(d, c);
        if (gain > best_gain) {
          best_gain = gain;
          best_d = d;
          best_c = c;
          best_step = step;
        }
      }
    }
    if (!std::isfinite(best_gain)) return;
    const Eigen::Vector3d d = best_d;
    const double coarse_c = best_c;
    for (int j = -kRefineSteps; j <= kRefineSteps; ++j) {
      if (j == 0) continue;
      const double c = coarse_c + j * best_step / (kRefineSteps + 1);
      const double gain = try_plane(d, c);
      if (gain > best_gain) {
        best_gain = gain;
        best_c = c;
      }
    }
    // The chosen plane on all the part's points, closed by its cut points
    // (appended to points_, so their indices follow every other and both
    // lists stay ascending).
    std::vector<Eigen::Vector3d> cut;
    SplitBy(points_, all, d, best_c, overlap_, &part->a, &part->b, &cut);
    // Each side gets every cut point; a split too small even so is not
    // made, and its cut points are not kept.
    const std::size_t min_points =
        static_cast<std::size_t>(options_.min_part_points);
    if (part->a.size() + cut.size() < min_points ||
        part->b.size() + cut.size() < min_points) {
      return;
    }
    if (!cut.empty()) {
      const Eigen::Index first = points_.cols();
      points_.conservativeResize(3,
                                 first + static_cast<Eigen::Index>(cut.size()));
      for (std::size_t k = 0; k < cut.size(); ++k) {
        const Eigen::Index index = first + static_cast<Eigen::Index>(k);
        points_.col(index) = cut[k];
        part->a.push_back(static_cast<int>(index));
        part->b.push_back(static_cast<int>(index));
      }
    }
    part->volume_a = MeasureHull(points_, part->a, 0, nullptr).volume;
    part->volume_b = MeasureHull(points_, part->b, 0, nullptr).volume;
    evaluations_ += 2;
    part->gain = part->hull_volume - part->volume_a - part->volume_b;
  }

 private:
  Eigen::Matrix3Xd points_;
  const DecompositionOptions& options_;
  double overlap_;
  int evaluations_ = 0;
};

// An axis-aligned box in C that contains the envelope {Gamma <= 1}.
void EnvelopeBox(const EnvelopeResult& e, Eigen::Vector3d* lo,
                 Eigen::Vector3d* hi) {
  Eigen::Vector3d half;
  if (e.superquadric) {
    half = e.R_CE.cwiseAbs() * e.superquadric->axes();
  } else {
    // The polytope lies within (1 + r) of its (margin-moved) planes; the
    // planes within the hull's box grown by the margin. 10 % on top; the
    // union volume checks the box surface anyway.
    const Eigen::Vector3d axes = e.Axes();
    half = 1.1 * (1.0 + e.polytope->smoothing()) *
           (axes.array() + axes.maxCoeff() * 0.05).matrix();
  }
  *lo = e.center_C - half;
  *hi = e.center_C + half;
}

bool InsideAny(const std::vector<EnvelopeResult>& parts,
               const std::vector<Eigen::Vector3d>& lo,
               const std::vector<Eigen::Vector3d>& hi,
               const Eigen::Vector3d& x_C) {
  for (std::size_t k = 0; k < parts.size(); ++k) {
    if ((x_C.array() < lo[k].array()).any() ||
        (x_C.array() > hi[k].array()).any()) {
      continue;
    }
    const EnvelopeResult& e = parts[k];
    if (e.shape().Gamma(e.R_CE.transpose() * (x_C - e.center_C)) <= 1.0) {
      return true;
    }
  }
  return false;
}

using internal::RadicalInverse;

// Volume of the union of the envelopes (Halton points in the bounding box
// of their boxes; each box is grown until no envelope reaches its surface,
// checked on a 17 x 17 grid per face).
double UnionVolume(const std::vector<EnvelopeResult>& parts) {
  std::vector<Eigen::Vector3d> lo(parts.size()), hi(parts.size());
  for (std::size_t k = 0; k < parts.size(); ++k) {
    EnvelopeBox(parts[k], &lo[k], &hi[k]);
    for (int attempt = 0; attempt < 10; ++attempt) {
      bool outside = true;
      constexpr int kGrid = 16;
      for (int axis = 0; axis < 3 && outside; ++axis) {
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        for (int side = 0; side < 2 && outside; ++side) {
          for (int i = 0; i <= kGrid && outside; ++i) {
            for (int j = 0; j <= kGrid && outside; ++j) {
              Eigen::Vector3d x;
              x[axis] = side == 0 ? lo[k][axis] : hi[k][axis];
              x[u] = lo[k][u] + (hi[k][u] - lo[k][u]) * i / kGrid;
              x[v] = lo[k][v] + (hi[k][v] - lo[k][v]) * j / kGrid;
              const EnvelopeResult& e = parts[k];
              outside =
                  e.shape().Gamma(e.R_CE.transpose() * (x - e.center_C)) > 1.0;
            }
          }
        }
      }
      if (outside) break;
      const Eigen::Vector3d c = 0.5 * (lo[k] + hi[k]);
      lo[k] = c + 1.25 * (lo[k] - c);
      hi[k] = c + 1.25 * (hi[k] - c);
    }
  }
  Eigen::Vector3d box_lo = lo[0], box_hi = hi[0];
  for (std::size_t k = 1; k < parts.size(); ++k) {
    box_lo = box_lo.cwiseMin(lo[k]);
    box_hi = box_hi.cwiseMax(hi[k]);
  }
  const Eigen::Vector3d size = box_hi - box_lo;
  int inside = 0;
  for (int i = 1; i <= kUnionSamples; ++i) {
    const Eigen::Vector3d u(RadicalInverse(i, 2), RadicalInverse(i, 3),
                            RadicalInverse(i, 5));
    inside += InsideAny(parts, lo, hi, box_lo + size.cwiseProduct(u));
  }
  return size.prod() * inside / kUnionSamples;
}

Eigen::Matrix3Xd Gather(const Eigen::Ref<const Eigen::Matrix3Xd>& points,
                        const std::vector<int>& indices) {
  Eigen::Matrix3Xd out(3, static_cast<Eigen::Index>(indices.size()));
  for (std::size_t k = 0; k < indices.size(); ++k) {
    out.col(static_cast<Eigen::Index>(k)) = points.col(indices[k]);
  }
  return out;
}

// For a ray-completed view (see FitDecomposedEnvelope) decomposed into
// `parts` of `points_C` (3 x n, each point in one part): per part, the
// points of other parts (ascending indices) its cloud also takes so that the
// parts' shadows meet across the depth steps between them. Two visible
// points p and q whose rays are neighbours (seen from o, the lateral offset
// of q's ray at the nearer depth z_p, z_p |u_q - u_p| with u = (x - o) / z
// the point on the plane at unit depth along v, is at most h) bound the wedge
// hull(p, p', q, q') of the whole view's shadow (p', q' their ray ends). A cut
// point closes it when p and q are 3-D neighbours (it lies on the segment pq,
// its ray end on p'q'); across a depth step
// (|p - q| > kNeighbourReach h, q behind a silhouette edge of p's part) no
// cut point is made and the wedge belonged to neither part. The deeper
// point, q, then joins p's part: its hull holds p, p', q and q'. The part
// grows by at most h sideways, behind its own silhouette edge (q lies in
// its shadow's depth range, z_p <= z_q <= z_back). Only rays within h: the
// 3-D rule's reach (the kCrossNeighbours nearest within kNeighbourReach h)
// widened the front parts by up to 4 h for the same coverage (PSB single
// views with up to 8 parts: mean union 7.085 x the mesh hull, 7.069 with
// rays within h, 7.028 without either; docs/validation.md).
std::vector<std::vector<int>> AcrossDepthSteps(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
    const std::vector<std::vector<int>>& parts, const Eigen::Vector3d& o,
    const Eigen::Vector3d& v, double h) {
  std::vector<std::vector<int>> extra(parts.size());
  const Eigen::Index n = points_C.cols();
  if (!(h > 0) || n == 0) return extra;
  std::vector<int> part_of(static_cast<std::size_t>(n), -1);
  for (std::size_t k = 0; k < parts.size(); ++k) {
    for (int i : parts[k]) part_of[static_cast<std::size_t>(i)] = int(k);
  }
  const Eigen::Vector3d e1 = v.unitOrthogonal();
  const Eigen::Vector3d e2 = v.cross(e1);
  Eigen::Matrix2Xd u(2, n);
  Eigen::VectorXd z(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d ray = points_C.col(i) - o;
    z[i] = v.dot(ray);
    // > 0: the whole view was completed along its rays.
    DSAVOID_THROW_UNLESS(z[i] > 0.0, "a visible point behind the viewpoint",
                         z[i]);
    u.col(i) = Eigen::Vector2d(e1.dot(ray), e2.dot(ray)) / z[i];
  }
  // Cells of the unit-depth plane as wide as h at the front depth, the
  // largest angle a neighbour's ray can be at (the plane's points as the
  // grid's points with a third coordinate 0).
  std::vector<Eigen::Vector3f> plane(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    plane[static_cast<std::size_t>(i)] =
        Eigen::Vector3f(float(u(0, i)), float(u(1, i)), 0.0f);
  }
  const internal::CellGrid grid(plane, h / z.minCoeff());
  const double h2 = h * h;
  const double reach = kNeighbourReach * h, reach2 = reach * reach;
  for (Eigen::Index i = 0; i < n; ++i) {
    const int a = part_of[static_cast<std::size_t>(i)];
    const Eigen::Vector3i q = grid.Cell(plane[static_cast<std::size_t>(i)]);
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        grid.ForEachIn(q + Eigen::Vector3i(dx, dy, 0), [&](int j) {
          const int b = part_of[static_cast<std::size_t>(j)];
          // Each pair once, from its nearer point (ties: the lower index).
          if (b == a || z[j] < z[i] || (z[j] == z[i] && j < i)) return;
          if (z[i] * z[i] * (u.col(j) - u.col(i)).squaredNorm() > h2 ||
              (points_C.col(j) - points_C.col(i)).squaredNorm() <= reach2) {
            return;
          }
          extra[static_cast<std::size_t>(a)].push_back(j);
        });
      }
    }
  }
  for (std::vector<int>& e : extra) {
    std::sort(e.begin(), e.end());
    e.erase(std::unique(e.begin(), e.end()), e.end());
  }
  return extra;
}

}  // namespace

const char* ToString(DecompositionStatus status) {
  return status == DecompositionStatus::kDecomposed ? "decomposed"
                                                    : "single_part";
}

DecompositionResult DecomposeCluster(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
    const DecompositionOptions& options) {
  const Timer timer;
  std::string why;
  if (!options.IsValid(&why)) {
    throw std::invalid_argument("DecomposeCluster: options: " + why);
  }
  if (points_C.cols() == 0) {
    throw std::invalid_argument("DecomposeCluster: no points");
  }
  CheckFinitePoints(points_C, "DecomposeCluster");
  const Eigen::Matrix3Xd points = points_C;
  const int n = static_cast<int>(points.cols());
  DecompositionResult result;
  std::vector<int> all(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) all[static_cast<std::size_t>(i)] = i;
  const auto single = [&](std::string reason) {
    result.status = DecompositionStatus::kSinglePart;
    result.reason = std::move(reason);
    result.parts.assign(1, all);
    result.cut_points.assign(1, Eigen::Matrix3Xd(3, 0));
    result.metrics.part_hull_volumes.assign(1, result.metrics.hull_volume);
    result.metrics.part_hull_ratio = 1.0;
    result.metrics.time_ms = timer.ElapsedMs();
    return result;
  };
  if (options.max_parts == 1) return single("max_parts = 1");
  const HullMeasure hull = MeasureHull(points, all, 0, nullptr);
  result.metrics.hull_volume = hull.volume;
  if (n < 2 * options.min_part_points) {
    return single("too few points: " + std::to_string(n) + " < 2 x " +
                  std::to_string(options.min_part_points));
  }
  if (!(hull.volume > 0)) {
    return single("degenerate: the points are coplanar or collinear");
  }
  result.metrics.spacing = std::sqrt(hull.area / n);
  result.metrics.overlap = options.overlap_ratio * result.metrics.spacing;

  Decomposer decomposer(points, options, result.metrics.overlap);
  std::vector<Part> parts(1);
  parts[0].indices = all;
  parts[0].hull_volume = hull.volume;
  decomposer.FindSplit(&parts[0]);
  result.metrics.first_gain = std::isfinite(parts[0].gain)
                                  ? std::max(0.0, parts[0].gain) / hull.volume
                                  : 0.0;
  const double threshold = options.min_gain * hull.volume;
  while (static_cast<int>(parts.size()) < options.max_parts) {
    std::size_t best = parts.size();
    for (std::size_t k = 0; k < parts.size(); ++k) {
      if (parts[k].gain >= threshold &&
          (best == parts.size() || parts[k].gain > parts[best].gain)) {
        best = k;
      }
    }
    if (best == parts.size()) break;
    Part a, b;
    a.indices = std::move(parts[best].a);
    a.hull_volume = parts[best].volume_a;
    b.indices = std::move(parts[best].b);
    b.hull_volume = parts[best].volume_b;
    decomposer.FindSplit(&a);
    decomposer.FindSplit(&b);
    parts[best] = std::move(a);
    parts.insert(parts.begin() + static_cast<std::ptrdiff_t>(best) + 1,
                 std::move(b));
  }
  result.metrics.hull_evaluations = decomposer.evaluations();
  if (parts.size() == 1) {
    return single("not loose: the best split removes " +
                  Percent(result.metrics.first_gain) +
                  " of the hull volume < " + Percent(options.min_gain));
  }
  result.status = DecompositionStatus::kDecomposed;
  double sum = 0.0;
  const Eigen::Matrix3Xd& augmented = decomposer.points();
  for (Part& part : parts) {
    result.metrics.part_hull_volumes.push_back(part.hull_volume);
    sum += part.hull_volume;
    // Indices below n are input points, the rest cut points.
    const auto split =
        std::lower_bound(part.indices.begin(), part.indices.end(), n);
    Eigen::Matrix3Xd cut(3, part.indices.end() - split);
    for (auto it = split; it != part.indices.end(); ++it) {
      cut.col(it - split) = augmented.col(*it);
    }
    result.cut_points.push_back(std::move(cut));
    part.indices.erase(split, part.indices.end());
    result.parts.push_back(std::move(part.indices));
  }
  result.metrics.part_hull_ratio = sum / hull.volume;
  result.metrics.time_ms = timer.ElapsedMs();
  return result;
}

DecomposedEnvelope FitDecomposedEnvelope(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
    const DecompositionOptions& options,
    const EnvelopeOptions& envelope_options) {
  const Timer timer;
  DecomposedEnvelope result;
  // A view completed along its rays (see the header): its parts are
  // completed to the whole view's back plane.
  const PartialViewOptions& view = envelope_options.partial_view;
  CompletedCloud completed;
  if (view.enabled && view.mode == CompletionMode::kRays) {
    completed = CompletePartialView(points_C, view);
  }
  const bool along_rays =
      view.enabled && completed.mode == CompletionMode::kRays;
  EnvelopeOptions part_options = envelope_options;
  if (along_rays) {
    part_options.partial_view.back_depth = completed.back_depth;
    part_options.partial_view.back_axis_C = completed.depth_direction_C;
  }
  result.decomposition = DecomposeCluster(points_C, options);
  result.whole = FitEnvelope(points_C, envelope_options);
  if (result.decomposition.status == DecompositionStatus::kDecomposed) {
    // A ray-completed view: the points across the depth steps each part
    // also takes (AcrossDepthSteps).
    std::vector<std::vector<int>> steps(result.decomposition.parts.size());
    if (along_rays) {
      steps = AcrossDepthSteps(points_C, result.decomposition.parts,
                               view.viewpoint_C, completed.depth_direction_C,
                               result.decomposition.metrics.overlap);
    }
    for (std::size_t k = 0; k < result.decomposition.parts.size(); ++k) {
      const Eigen::Matrix3Xd own =
          Gather(points_C, result.decomposition.parts[k]);
      const Eigen::Matrix3Xd across = Gather(points_C, steps[k]);
      const Eigen::Matrix3Xd& cut = result.decomposition.cut_points[k];
      Eigen::Matrix3Xd cloud(3, own.cols() + across.cols() + cut.cols());
      cloud << own, across, cut;
      result.parts.push_back(FitEnvelope(cloud, part_options));
    }
    result.union_volume = UnionVolume(result.parts);
    const double ratio = result.union_volume / result.whole.volume;
    if (ratio <= 1.0 - options.min_gain) {
      result.decomposed = true;
    } else {
      result.reason = "union " + Format(ratio) + " of the single envelope > " +
                      Format(1.0 - options.min_gain);
    }
  } else {
    result.reason = result.decomposition.reason;
  }
  if (!result.decomposed) {
    result.parts.assign(1, result.whole);
    result.union_volume = result.whole.volume;
  }
  std::vector<Eigen::Vector3d> lo(result.parts.size()), hi(result.parts.size());
  for (std::size_t k = 0; k < result.parts.size(); ++k) {
    lo[k] = Eigen::Vector3d::Constant(-HUGE_VAL);
    hi[k] = Eigen::Vector3d::Constant(HUGE_VAL);
  }
  int inside = 0;
  for (Eigen::Index i = 0; i < points_C.cols(); ++i) {
    inside += InsideAny(result.parts, lo, hi, points_C.col(i));
  }
  result.coverage = double(inside) / double(points_C.cols());
  result.time_ms = timer.ElapsedMs();
  return result;
}

std::vector<Obstacle<3>> DecomposedObstacles(const DecomposedEnvelope& envelope,
                                             const std::string& name) {
  std::vector<Obstacle<3>> obstacles;
  for (std::size_t k = 0; k < envelope.parts.size(); ++k) {
    Obstacle<3> obstacle = envelope.parts[k].MakeObstacle();
    obstacle.set_name(envelope.decomposed ? name + "_part" + std::to_string(k)
                                          : name);
    obstacles.push_back(std::move(obstacle));
  }
  return obstacles;
}

}  // namespace dsavoid
