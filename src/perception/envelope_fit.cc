#include "dsavoid/perception/envelope_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <Eigen/Dense>

#include "dsavoid/core/check.h"
#include "dsavoid/core/constants.h"
#include "dsavoid/core/finite_points.h"
#include "dsavoid/core/timer.h"
#include "perception/halton.h"

namespace dsavoid {
namespace {

// A fit gives the reflection centre of a partial view only if at least
// this fraction of the points are inliers of its surface.
constexpr double kHintInlierFraction = 0.9;

// Exponents below this give a superquadric flat faces (see FitEnvelope's
// reflection centre).
constexpr double kFlatFaceEps = 0.6;

// A tightened envelope over this times the hull is tightened again from
// the hull's minimum box.
constexpr double kBoxStartRatio = 1.3;

// Samples of the quasi-Monte-Carlo polytope volume.
constexpr int kVolumeSamples = 8192;

void CheckPoints(const Eigen::Ref<const Eigen::Matrix3Xd>& points,
                 const char* function) {
  if (points.cols() == 0) {
    throw std::invalid_argument(std::string(function) + ": no points");
  }
  CheckFinitePoints(points, function);
}

using internal::RadicalInverse;

// Gamma(x) <= 1 for a polytope envelope, deciding most points from the
// plane gauge h alone: h / (1 + r) <= gamma <= h (Polytope), so h <= 1 is
// inside and h > 1 + r outside (each with a 1e-9 relative band against
// rounding); only the points between evaluate Gamma.
class PolytopeInside {
 public:
  explicit PolytopeInside(const Polytope& polytope)
      : polytope_(polytope),
        outside_(polytope.inflation_bound() * (1.0 + 1e-9)) {
    c_.resize(3, polytope.num_planes());
    for (int j = 0; j < polytope.num_planes(); ++j) {
      c_.col(j) = polytope.normals().col(j) / polytope.offsets()[j];
    }
  }

  bool operator()(const Eigen::Vector3d& x) const {
    double h = -std::numeric_limits<double>::infinity();
    for (Eigen::Index j = 0; j < c_.cols(); ++j) {
      h = std::max(h, c_.col(j).dot(x));
      if (h > outside_) return false;
    }
    if (h <= 1.0 - 1e-9) return true;
    return polytope_.Gamma(x) <= 1.0;
  }

 private:
  const Polytope& polytope_;
  double outside_;
  Eigen::Matrix3Xd c_;
};

// Volume of {Gamma <= 1} inside the box [lo, hi] (which must contain it).
double HaltonVolume(const Polytope& shape, const Eigen::Vector3d& lo,
                    const Eigen::Vector3d& hi) {
  const PolytopeInside is_inside(shape);
  const Eigen::Vector3d size = hi - lo;
  int inside = 0;
  for (int i = 1; i <= kVolumeSamples; ++i) {
    const Eigen::Vector3d u(RadicalInverse(i, 2), RadicalInverse(i, 3),
                            RadicalInverse(i, 5));
    inside += is_inside(lo + size.cwiseProduct(u));
  }
  return size.prod() * inside / kVolumeSamples;
}

// True if a 17 x 17 grid on each face of the box [lo, hi] (which contains
// the origin) is outside the shape.
bool BoxSurfaceOutside(const Polytope& shape, const Eigen::Vector3d& lo,
                       const Eigen::Vector3d& hi) {
  const PolytopeInside is_inside(shape);
  constexpr int kGrid = 16;
  for (int axis = 0; axis < 3; ++axis) {
    const int a = (axis + 1) % 3;
    const int b = (axis + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      for (int i = 0; i <= kGrid; ++i) {
        for (int j = 0; j <= kGrid; ++j) {
          Eigen::Vector3d x;
          x[axis] = side == 0 ? lo[axis] : hi[axis];
          x[a] = lo[a] + (hi[a] - lo[a]) * i / kGrid;
          x[b] = lo[b] + (hi[b] - lo[b]) * j / kGrid;
          if (is_inside(x)) return false;
        }
      }
    }
  }
  return true;
}

// Copies of the points shifted by +-thickness along each axis in `axes`.
Eigen::Matrix3Xd Thicken(const Eigen::Matrix3Xd& points,
                         const std::vector<Eigen::Vector3d>& axes,
                         double thickness) {
  Eigen::Matrix3Xd out = points;
  for (const Eigen::Vector3d& axis : axes) {
    const Eigen::Index n = out.cols();
    Eigen::Matrix3Xd grown(3, 3 * n);
    grown.leftCols(n) = out;
    grown.middleCols(n, n) = out.colwise() + thickness * axis;
    grown.rightCols(n) = out.colwise() - thickness * axis;
    out = std::move(grown);
  }
  return out;
}

std::string Format(double value) {
  std::ostringstream out;
  out.precision(3);
  out << value;
  return out.str();
}

}  // namespace

const char* ToString(CompletionMode mode) {
  return mode == CompletionMode::kRays ? "rays" : "mirror";
}

namespace {

// Smallest and largest width of `points` across the unit vector d, over 90
// directions (principal axes are arbitrary for a square outline).
void WidthsAcross(const Eigen::Matrix3Xd& centered, const Eigen::Vector3d& d,
                  double* width, double* length) {
  const Eigen::Vector3d e1 = d.unitOrthogonal();
  const Eigen::Vector3d e2 = d.cross(e1);
  const Eigen::RowVectorXd u = e1.transpose() * centered;
  const Eigen::RowVectorXd w = e2.transpose() * centered;
  *width = std::numeric_limits<double>::infinity();
  *length = 0.0;
  constexpr int kDirections = 90;
  for (int k = 0; k < kDirections; ++k) {
    const double angle = kPi * k / kDirections;
    const Eigen::RowVectorXd along = std::cos(angle) * u + std::sin(angle) * w;
    const double extent = along.maxCoeff() - along.minCoeff();
    *width = std::min(*width, extent);
    *length = std::max(*length, extent);
  }
}

// The virtual points of CompletionMode::kRays (see there); false if a point
// is not in front of the viewpoint.
bool RayCompletion(const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
                   const PartialViewOptions& options,
                   std::vector<Eigen::Vector3d>* extra, CompletedCloud* cloud) {
  const Eigen::Vector3d& o = options.viewpoint_C;
  const Eigen::Vector3d centroid = points_C.rowwise().mean();
  const bool given = options.back_depth > 0;
  const Eigen::Vector3d v = given
                                ? options.back_axis_C
                                : Eigen::Vector3d((centroid - o).normalized());
  const Eigen::Matrix3Xd rays = points_C.colwise() - o;
  const Eigen::RowVectorXd z = v.transpose() * rays;
  if (!(z.minCoeff() > 0)) return false;
  const double z_front = z.minCoeff();
  double z_back = options.back_depth;
  if (!given) {
    double width = 0.0, length = 0.0;
    WidthsAcross(points_C.colwise() - centroid, v, &width, &length);
    // The largest extent the view shows: across v, or along it (an object
    // seen along its length shows more depth than width; the bound then
    // scales with that depth instead of ending at the deepest visible
    // point).
    const double extent = std::max(length, z.maxCoeff() - z_front);
    z_back = z_front + options.ray_depth_ratio * extent;
  }
  z_back = std::max(z_back, z.maxCoeff());
  extra->reserve(2 * points_C.cols());
  for (Eigen::Index i = 0; i < points_C.cols(); ++i) {
    extra->push_back(o + rays.col(i) * (z_back / z[i]));
  }
  cloud->depth_direction_C = v;
  cloud->back_depth = z_back;
  cloud->center_C = o + v * (0.5 * (z_front + z_back));
  cloud->mode = CompletionMode::kRays;
  return true;
}

}  // namespace

namespace {

void MirrorCompletion(const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
                      const PartialViewOptions& options,
                      const Eigen::Vector3d* center_hint_C,
                      std::vector<Eigen::Vector3d>* extra_out,
                      CompletedCloud* out) {
  CompletedCloud& cloud = *out;
  std::vector<Eigen::Vector3d>& extra = *extra_out;
  cloud.mode = CompletionMode::kMirror;
  const Eigen::Index n = points_C.cols();
  const Eigen::Vector3d& o = options.viewpoint_C;
  const Eigen::Vector3d centroid = points_C.rowwise().mean();
  const double distance = (centroid - o).norm();
  // The depth direction: the least-variance axis of the visible points,
  // pointing away from the viewpoint (the normal of a face seen face-on,
  // the axis of a spherical cap, the depth of a box seen across an edge).
  const Eigen::Matrix3Xd centered = points_C.colwise() - centroid;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(
      centered * centered.transpose());
  Eigen::Vector3d d = eig.eigenvectors().col(0);
  if (d.dot(centroid - o) < 0) d = -d;
  cloud.depth_direction_C = d;

  // Depths along d (from the centroid) and positions across it.
  Eigen::VectorXd z(n);
  Eigen::Matrix2Xd lateral(2, n);
  const Eigen::Vector3d e1 = d.unitOrthogonal();
  const Eigen::Vector3d e2 = d.cross(e1);
  for (Eigen::Index i = 0; i < n; ++i) {
    z[i] = d.dot(centered.col(i));
    lateral.col(i) =
        Eigen::Vector2d(e1.dot(centered.col(i)), e2.dot(centered.col(i)));
  }
  // Smallest and largest width across d, over 90 directions (principal
  // axes are arbitrary for a square outline).
  double width = std::numeric_limits<double>::infinity();
  double length = 0.0;
  constexpr int kDirections = 90;
  for (int k = 0; k < kDirections; ++k) {
    const double angle = kPi * k / kDirections;
    const Eigen::RowVectorXd along =
        std::cos(angle) * lateral.row(0) + std::sin(angle) * lateral.row(1);
    const double extent = along.maxCoeff() - along.minCoeff();
    width = std::min(width, extent);
    length = std::max(length, extent);
  }
  const double rho = 0.5 * length;
  // The front: mean depth of the 5 % of the points nearest the axis through
  // the centroid (robust to a face seen slightly obliquely, whose nearest
  // corner would put the front too close).
  std::vector<std::pair<double, double>> by_radius(n);  // (radius, depth)
  for (Eigen::Index i = 0; i < n; ++i) {
    by_radius[i] = {lateral.col(i).norm(), z[i]};
  }
  const Eigen::Index k = std::max<Eigen::Index>(1, n / 20);
  std::nth_element(by_radius.begin(), by_radius.begin() + (k - 1),
                   by_radius.end());
  double z_front = 0.0;
  for (Eigen::Index i = 0; i < k; ++i) z_front += by_radius[i].second / k;
  const double z_rim = z.maxCoeff();

  Eigen::Vector3d center;
  if (center_hint_C != nullptr) {
    center = *center_hint_C;
  } else {
    // The rim, and for a sphere of radius R at distance D the rim lies
    // R^2 / D in front of the centre.
    center = centroid + d * (z_rim + rho * rho / distance);
  }
  // Assumption 2: the centre lies at least min_depth_ratio w / 2 behind the
  // front.
  const double depth_needed = z_front + 0.5 * options.min_depth_ratio * width;
  const double z_center = d.dot(center - centroid);
  if (z_center < depth_needed) center += d * (depth_needed - z_center);
  // Assumption 3 with assumption 1: an object standing on the support and
  // symmetric about its centre has the centre at half its height or
  // higher; a lower centre would mirror the top of the object below the
  // support (a mug seen from above at an angle). Raise it along the normal.
  if (options.extend_to_support_plane) {
    const Eigen::Vector3d normal = options.support_plane_C.head<3>();
    const double offset = options.support_plane_C[3];
    double top = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
      top = std::max(top, normal.dot(points_C.col(i)) + offset);
    }
    const double height = normal.dot(center) + offset;
    if (height < 0.5 * top) center += (0.5 * top - height) * normal;
  }
  cloud.center_C = center;

  extra.reserve(2 * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d p = points_C.col(i);
    if (d.dot(center - p) <= 0) continue;  // at or behind the centre
    extra.push_back(2.0 * center - p);
  }
}

}  // namespace

namespace {

// The virtual points of a completion: extra[0, support_begin) from the rays
// or the mirror, extra[support_begin, end) on the support plane.
struct CompletionParts {
  CompletedCloud cloud;  // without points_C
  std::vector<Eigen::Vector3d> extra;
  std::size_t support_begin = 0;
};

// CompletePartialView without building the cloud; false if disabled.
bool CompleteParts(const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
                   const PartialViewOptions& options,
                   const Eigen::Vector3d* center_hint_C,
                   CompletionParts* parts) {
  std::string why;
  if (!options.IsValid(&why)) {
    throw std::invalid_argument("CompletePartialView: options: " + why);
  }
  CheckPoints(points_C, "CompletePartialView");
  if (center_hint_C != nullptr && !center_hint_C->allFinite()) {
    throw std::invalid_argument(
        "CompletePartialView: the centre hint is not finite");
  }
  if (!options.enabled) return false;
  CompletedCloud& cloud = parts->cloud;
  const Eigen::Index n = points_C.cols();
  const Eigen::Vector3d& o = options.viewpoint_C;
  const Eigen::Vector3d centroid = points_C.rowwise().mean();
  const double distance = (centroid - o).norm();
  if (!(distance > 0)) {
    throw std::invalid_argument(
        "CompletePartialView: the points' centroid is at the viewpoint");
  }
  std::vector<Eigen::Vector3d>& extra = parts->extra;
  if (options.mode != CompletionMode::kRays ||
      !RayCompletion(points_C, options, &extra, &cloud)) {
    MirrorCompletion(points_C, options, center_hint_C, &extra, &cloud);
  }
  if (options.extend_to_support_plane) {
    const Eigen::Vector3d normal = options.support_plane_C.head<3>();
    const double offset = options.support_plane_C[3];
    const size_t mirrored = extra.size();
    parts->support_begin = mirrored;
    for (Eigen::Index i = 0; i < n + static_cast<Eigen::Index>(mirrored); ++i) {
      const Eigen::Vector3d p =
          i < n ? Eigen::Vector3d(points_C.col(i)) : extra[i - n];
      const double height = normal.dot(p) + offset;
      if (height > 0) extra.push_back(p - height * normal);
    }
  } else {
    parts->support_begin = extra.size();
  }
  cloud.num_virtual = static_cast<int>(extra.size());
  return true;
}

// points_C followed by `extra`.
Eigen::Matrix3Xd WithVirtualPoints(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
    const std::vector<Eigen::Vector3d>& extra) {
  const Eigen::Index n = points_C.cols();
  Eigen::Matrix3Xd out(3, n + static_cast<Eigen::Index>(extra.size()));
  out.leftCols(n) = points_C;
  for (std::size_t i = 0; i < extra.size(); ++i) {
    out.col(n + static_cast<Eigen::Index>(i)) = extra[i];
  }
  return out;
}

// The points of `points` (on one plane with unit normal `normal`, up to
// rounding) that are vertices of their 2-D convex hull (Andrew's monotone
// chain), appended to `out`. The hull of the kept points is that of all of
// them.
void AppendPlanarHullVertices(const std::vector<Eigen::Vector3d>& points,
                              std::size_t begin, std::size_t end,
                              const Eigen::Vector3d& normal,
                              std::vector<Eigen::Vector3d>* out) {
  const std::size_t n = end - begin;
  if (n <= 3) {
    out->insert(out->end(), points.begin() + begin, points.begin() + end);
    return;
  }
  const Eigen::Vector3d e1 = normal.unitOrthogonal();
  const Eigen::Vector3d e2 = normal.cross(e1);
  std::vector<std::pair<Eigen::Vector2d, std::size_t>> uv(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& p = points[begin + i];
    uv[i] = {Eigen::Vector2d(e1.dot(p), e2.dot(p)), begin + i};
  }
  std::sort(uv.begin(), uv.end(), [](const auto& a, const auto& b) {
    return a.first.x() < b.first.x() ||
           (a.first.x() == b.first.x() && a.first.y() < b.first.y());
  });
  const auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a,
                        const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<std::size_t> chain(2 * n);
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i) {  // lower chain
    while (k >= 2 && cross(uv[chain[k - 2]].first, uv[chain[k - 1]].first,
                           uv[i].first) <= 0) {
      --k;
    }
    chain[k++] = i;
  }
  for (std::size_t i = n - 1, lower = k + 1; i-- > 0;) {  // upper chain
    while (k >= lower && cross(uv[chain[k - 2]].first, uv[chain[k - 1]].first,
                               uv[i].first) <= 0) {
      --k;
    }
    chain[k++] = i;
  }
  for (std::size_t i = 0; i + 1 < k; ++i) {  // the last repeats the first
    out->push_back(points[uv[chain[i]].second]);
  }
}

// The points of a completed cloud that decide its convex hull: the visible
// points, the mirrored ones, and only the 2-D hull vertices of the planar
// sets (the rays' back points, the support plane's points). Every convex
// envelope containing them contains the whole completed cloud.
Eigen::Matrix3Xd HullDecidingPoints(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
    const PartialViewOptions& options, const CompletionParts& parts) {
  std::vector<Eigen::Vector3d> kept;
  kept.reserve(parts.extra.size());
  if (parts.cloud.mode == CompletionMode::kRays) {
    AppendPlanarHullVertices(parts.extra, 0, parts.support_begin,
                             parts.cloud.depth_direction_C, &kept);
  } else {
    kept.insert(kept.end(), parts.extra.begin(),
                parts.extra.begin() + parts.support_begin);
  }
  if (options.extend_to_support_plane) {
    AppendPlanarHullVertices(parts.extra, parts.support_begin,
                             parts.extra.size(),
                             options.support_plane_C.head<3>(), &kept);
  }
  return WithVirtualPoints(points_C, kept);
}

}  // namespace

CompletedCloud CompletePartialView(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
    const PartialViewOptions& options, const Eigen::Vector3d* center_hint_C) {
  CompletionParts parts;
  if (!CompleteParts(points_C, options, center_hint_C, &parts)) {
    parts.cloud.points_C = points_C;
    return parts.cloud;
  }
  parts.cloud.points_C = WithVirtualPoints(points_C, parts.extra);
  return parts.cloud;
}

const char* ToString(EnvelopeType type) {
  return type == EnvelopeType::kSuperquadric ? "superquadric" : "polytope";
}

const Shape& EnvelopeResult::shape() const {
  if (superquadric.has_value()) return *superquadric;
  DSAVOID_DEMAND(polytope.has_value());
  return *polytope;
}

Eigen::Vector3d EnvelopeResult::Axes() const {
  if (superquadric) return superquadric->axes();
  Eigen::Vector3d axes = Eigen::Vector3d::Zero();
  for (Eigen::Index i = 0; i < hull.vertices_C.cols(); ++i) {
    axes = axes.cwiseMax((hull.vertices_C.col(i) - center_C).cwiseAbs());
  }
  return axes;
}

Obstacle<3> EnvelopeResult::MakeObstacle() const {
  Obstacle<3> obstacle(shape().Clone());
  obstacle.SetPose(center_C, R_CE);
  return obstacle;
}

namespace {

// The fit's envelope as the result's shape (pose, coverage, volume).
void SetSuperquadricEnvelope(const SuperquadricFitResult& fit,
                             EnvelopeResult* result) {
  result->type = EnvelopeType::kSuperquadric;
  result->center_C = fit.center_C;
  result->R_CE = fit.R_CS;
  result->superquadric = fit.envelope;
  result->coverage = fit.coverage;
  result->volume = fit.envelope->Volume();
}

// Why a cluster is degenerate ("" if it is not), and the axes to thicken.
std::string Degeneracy(const PrincipalAxes& pa, const EnvelopeOptions& options,
                       std::vector<Eigen::Vector3d>* thin_axes) {
  const Eigen::Vector3d& sigma = pa.sigma;
  if (!(sigma[0] > 0)) {
    *thin_axes = {pa.axes_C.col(0), pa.axes_C.col(1), pa.axes_C.col(2)};
    return "degenerate: all points coincide";
  }
  if (sigma[1] < options.collinear_ratio * sigma[0]) {
    *thin_axes = {pa.axes_C.col(1), pa.axes_C.col(2)};
    return "degenerate: collinear (sigma2/sigma1 = " +
           Format(sigma[1] / sigma[0]) + " < " +
           Format(options.collinear_ratio) + ")";
  }
  if (sigma[2] < options.flat_ratio * sigma[0]) {
    *thin_axes = {pa.axes_C.col(2)};
    return "degenerate: flat (sigma3/sigma1 = " + Format(sigma[2] / sigma[0]) +
           " < " + Format(options.flat_ratio) + ")";
  }
  thin_axes->clear();
  return "";
}

// The minimum-volume box around `vertices` (the hull's) with a face on one
// of the hull's planes (`normals`), nearly: for each plane, the turn about
// its normal is searched in 5-degree steps over 90 degrees, then in
// 0.5-degree steps around the best, on a subset of the vertices. Returns the
// frame (columns: box axes, right-handed) and sets the box centre and half
// extents.
Eigen::Matrix3d MinimumBox(const Eigen::Matrix3Xd& vertices,
                           const Eigen::Matrix3Xd& normals,
                           Eigen::Vector3d* center, Eigen::Vector3d* half) {
  double best = std::numeric_limits<double>::infinity();
  Eigen::Matrix3d best_R = Eigen::Matrix3d::Identity();
  const auto frame = [](const Eigen::Vector3d& n, double angle) {
    const Eigen::Vector3d u = n.unitOrthogonal();
    const Eigen::Vector3d w = n.cross(u);
    Eigen::Matrix3d R;
    R.col(0) = std::cos(angle) * u + std::sin(angle) * w;
    R.col(1) = n.cross(R.col(0));
    R.col(2) = n;
    return R;
  };
  // The search sees at most 64 of the vertices (a start for the
  // tightening, which is exact on every point); the extents use them all.
  const Eigen::Index stride = std::max<Eigen::Index>(1, vertices.cols() / 64);
  Eigen::Matrix3Xd sample(3, (vertices.cols() + stride - 1) / stride);
  for (Eigen::Index i = 0; i < sample.cols(); ++i) {
    sample.col(i) = vertices.col(i * stride);
  }
  // The box volume of frame(n, angle) from the sample's coordinates in
  // (u, w, n): its columns are cos u + sin w, cos w - sin u (n x u = w,
  // n x w = -u) and n, so the extent along n is the same for every angle
  // and the other two are linear in the projections (4 operations per point
  // and angle instead of a 3 x 3 product).
  Eigen::ArrayXd pu(sample.cols());
  Eigen::ArrayXd pw(sample.cols());
  const auto volume = [&](double extent_n, double angle) {
    const double c = std::cos(angle);
    const double s = std::sin(angle);
    double x_lo = std::numeric_limits<double>::infinity();
    double x_hi = -x_lo;
    double y_lo = x_lo;
    double y_hi = -x_lo;
    for (Eigen::Index i = 0; i < pu.size(); ++i) {
      const double x = c * pu[i] + s * pw[i];
      const double y = c * pw[i] - s * pu[i];
      x_lo = std::min(x_lo, x);
      x_hi = std::max(x_hi, x);
      y_lo = std::min(y_lo, y);
      y_hi = std::max(y_hi, y);
    }
    return (x_hi - x_lo) * (y_hi - y_lo) * extent_n;
  };
  for (Eigen::Index j = 0; j < normals.cols(); ++j) {
    const Eigen::Vector3d n = normals.col(j);
    const Eigen::Vector3d u = n.unitOrthogonal();
    const Eigen::Vector3d w = n.cross(u);
    double n_lo = std::numeric_limits<double>::infinity();
    double n_hi = -n_lo;
    for (Eigen::Index i = 0; i < sample.cols(); ++i) {
      pu[i] = u.dot(sample.col(i));
      pw[i] = w.dot(sample.col(i));
      const double pn = n.dot(sample.col(i));
      n_lo = std::min(n_lo, pn);
      n_hi = std::max(n_hi, pn);
    }
    const double extent_n = n_hi - n_lo;
    double best_angle = 0.0;
    double best_here = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 18; ++k) {
      const double angle = 0.5 * kPi * k / 18;
      const double v = volume(extent_n, angle);
      if (v < best_here) {
        best_here = v;
        best_angle = angle;
      }
    }
    for (int k = -9; k <= 9; ++k) {
      const double angle = best_angle + kPi / 360 * k;
      const double v = volume(extent_n, angle);
      if (v < best) {
        const Eigen::Matrix3d R = frame(n, angle);
        best = v;
        best_R = R;
      }
    }
  }
  const Eigen::Matrix3Xd local = best_R.transpose() * vertices;
  const Eigen::Vector3d lo = local.rowwise().minCoeff();
  const Eigen::Vector3d hi = local.rowwise().maxCoeff();
  *half = 0.5 * (hi - lo);
  *center = best_R * (0.5 * (hi + lo));
  return best_R;
}

// The hull's Polytope (planes moved out by noise_margin, more if rounding
// leaves a point outside) as the result's shape, with its coverage of
// `cloud` and its quasi-Monte-Carlo volume. result->hull must be ok.
void SetPolytopeEnvelope(const Eigen::Matrix3Xd& cloud,
                         const EnvelopeOptions& options, EnvelopeResult* out) {
  EnvelopeResult& result = *out;
  const int n = static_cast<int>(cloud.cols());
  result.hull_volume = result.hull.volume;
  result.type = EnvelopeType::kPolytope;
  result.center_C = result.hull.interior_point_C;
  result.R_CE.setIdentity();
  double margin = options.noise_margin;
  for (int attempt = 0;; ++attempt) {
    result.polytope.emplace(
        HullPolytope(result.hull, margin, options.polytope_smoothing));
    // gamma <= h (P is inside the envelope), so h(x) <= 1 proves
    // Gamma(x) <= 1 with one pass over the planes; Gamma decides the rest.
    const PolytopeInside is_inside(*result.polytope);
    int inside = 0;
    for (int i = 0; i < n; ++i) {
      inside += is_inside(cloud.col(i) - result.center_C);
    }
    result.coverage = double(inside) / n;
    if (inside == n || attempt == 20) break;
    margin += 1e-9 * std::ldexp(1.0, attempt) * std::sqrt(result.hull.area);
  }
  // The envelope lies in (1 + r) P_margin, P_margin in (1 + margin / b_min) P
  // and P (nearly: merged planes can reach slightly past the hull) in the
  // box of the hull vertices about the interior point. The box is grown
  // until its surface is outside the envelope.
  const Eigen::Matrix3Xd local =
      result.hull.vertices_C.colwise() - result.center_C;
  const double b_min = result.polytope->offsets().minCoeff() - margin;
  double grow = 1.05 * (1.0 + options.polytope_smoothing) *
                (1.0 + margin / std::max(b_min, 1e-300));
  Eigen::Vector3d lo = grow * local.rowwise().minCoeff();
  Eigen::Vector3d hi = grow * local.rowwise().maxCoeff();
  for (int attempt = 0;
       attempt < 10 && !BoxSurfaceOutside(*result.polytope, lo, hi);
       ++attempt) {
    lo *= 1.5;
    hi *= 1.5;
  }
  result.volume = HaltonVolume(*result.polytope, lo, hi);
  result.volume_ratio =
      result.hull_volume > 0 ? result.volume / result.hull_volume : 0.0;
}

}  // namespace

double PolytopeVolumeLowerBound(const ConvexHull& hull, double noise_margin) {
  DSAVOID_THROW_UNLESS(hull.ok(), hull.message);
  DSAVOID_THROW_UNLESS(std::isfinite(noise_margin) && noise_margin >= 0,
                       noise_margin);
  // The 1e-9 covers the rounding of the triangulated area; with no margin
  // the bound is the hull's volume, the bound FitEnvelope used before.
  return hull.volume + (1.0 - 1e-9) * noise_margin * hull.area;
}

EnvelopeResult FitEnvelope(const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
                           const EnvelopeOptions& options) {
  const Timer timer;
  std::string why;
  if (!options.IsValid(&why)) {
    throw std::invalid_argument("FitEnvelope: options: " + why);
  }
  CheckPoints(points_C, "FitEnvelope");
  EnvelopeResult result;
  result.num_points = static_cast<int>(points_C.cols());
  const bool partial = options.partial_view.enabled;

  // Degenerate (or tiny) clusters go to the (thickened) hull directly. The
  // test is on the visible points: a face-on box is flat there.
  std::vector<Eigen::Vector3d> thin_axes;
  std::string reason =
      Degeneracy(ComputePrincipalAxes(points_C), options, &thin_axes);
  if (result.num_points < options.min_points) {
    reason = "too few points: " + std::to_string(result.num_points) + " < " +
             std::to_string(options.min_points);
  }

  // The surface is fitted to the real points only: the virtual points of
  // a partial view are a guess, built from the fitted centre.
  if (reason.empty()) {
    SuperquadricFitOptions fit_options = options.superquadric;
    fit_options.noise_margin = options.noise_margin;
    if (partial) fit_options.size_weight = options.partial_view_size_weight;
    result.fit = FitSuperquadric(points_C, fit_options);
  } else {
    result.fit.message = "skipped: " + reason;
  }
  // Only a good fit gives a trustworthy centre.
  const bool good_fit = result.fit.IsUsable() &&
                        result.fit.inlier_fraction >= kHintInlierFraction;
  // The fitted centre, except along the axes where the fitted shape has
  // flat faces (the exponents that shape that axis below
  // kFlatFaceEps): there the points' extent bounds the object, and the
  // centre is the middle of that extent (the centre of the smallest
  // symmetric object containing them). The fitted centre slides along such
  // axes, which the surface does not pin: a box seen across an edge shows
  // its two front faces, and its fitted back faces, hence its centre, can
  // lie anywhere behind them. Along round axes the curvature places the
  // centre. CompletePartialView then enforces the minimum depth.
  Eigen::Vector3d hint_C = result.fit.center_C;
  if (good_fit) {
    const Superquadric& s = *result.fit.surface;
    const bool flat[3] = {std::max(s.eps1(), s.eps2()) < kFlatFaceEps,
                          std::max(s.eps1(), s.eps2()) < kFlatFaceEps,
                          s.eps1() < kFlatFaceEps};
    const Eigen::Matrix3d& R = result.fit.R_CS;
    const Eigen::Matrix3Xd local =
        R.transpose() * (points_C.colwise() - result.fit.center_C);
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
      if (flat[k]) {
        offset[k] = 0.5 * (local.row(k).minCoeff() + local.row(k).maxCoeff());
      }
    }
    hint_C += R * offset;
  }
  const Eigen::Vector3d* hint = good_fit ? &hint_C : nullptr;
  // The completed cloud (its principal axes decide the thin axes) and the
  // points of it that decide its hull: every envelope below is convex, so
  // containing these contains the whole completed cloud.
  CompletionParts parts;
  Eigen::Matrix3Xd cloud;
  PrincipalAxes pa;
  if (CompleteParts(points_C, options.partial_view, hint, &parts)) {
    pa = ComputePrincipalAxes(WithVirtualPoints(points_C, parts.extra));
    cloud = HullDecidingPoints(points_C, options.partial_view, parts);
  } else {
    cloud = points_C;
    pa = ComputePrincipalAxes(cloud);
  }
  result.num_virtual_points = parts.cloud.num_virtual;
  if (!reason.empty()) {
    // Thicken the completed cloud along its own thin axes, if any are left
    // (a face-on box is 3-D once completed).
    std::vector<Eigen::Vector3d> axes;
    Degeneracy(pa, options, &axes);
    thin_axes = partial ? axes : thin_axes;
    if (thin_axes.empty() && result.num_points < options.min_points) {
      thin_axes = {pa.axes_C.col(2)};  // few points: make the hull 3-D
    }
  }
  const double thickness =
      std::max(options.noise_margin, options.min_thickness);

  if (reason.empty()) {
    result.hull = ComputeConvexHull(cloud, options.hull);
    if (!result.hull.ok()) {
      reason = "degenerate: " + result.hull.message;
      thin_axes = {pa.axes_C.col(2)};
    }
  }
  if (reason.empty()) {
    SuperquadricFitResult& fit = result.fit;
    if (fit.surface.has_value() && partial &&
        !EncloseSuperquadric(cloud, options.noise_margin, &fit)) {
      fit.status = SuperquadricFitStatus::kFailed;
      fit.message = "degenerate enclosing scale";
    }
    // The smallest enclosing envelope near the fit, on the hull vertices
    // (the envelope is convex: they decide containment).
    // The same from the hull's minimum box (a box-like start, e = 0.3) if
    // the result is still over kBoxStartRatio times the hull: the fit's
    // orientation comes from the visible points only.
    if (fit.IsUsable()) {
      TightenSuperquadric(result.hull.vertices_C, cloud, options.noise_margin,
                          options.superquadric, &fit);
    }
    if (fit.IsUsable() &&
        fit.envelope->Volume() > kBoxStartRatio * result.hull.volume) {
      const Timer box_timer;
      const double time_before_box = fit.time_ms;
      SuperquadricFitResult boxed = fit;
      Eigen::Vector3d box_center, box_half;
      boxed.R_CS = MinimumBox(result.hull.vertices_C, result.hull.normals_C,
                              &box_center, &box_half);
      boxed.center_C = box_center;
      const double e0 = std::clamp(0.3, options.superquadric.eps_min,
                                   options.superquadric.eps_max);
      boxed.surface.emplace(box_half.cwiseMax(1e-9), e0, e0);
      if (EncloseSuperquadric(cloud, options.noise_margin, &boxed)) {
        TightenSuperquadric(result.hull.vertices_C, cloud, options.noise_margin,
                            options.superquadric, &boxed);
        if (boxed.envelope->Volume() < fit.envelope->Volume()) {
          fit = std::move(boxed);
        }
      }
      // The fit's time includes both starts.
      fit.time_ms = time_before_box + box_timer.ElapsedMs();
    }
    result.hull_volume = result.hull.volume;
    if (fit.status == SuperquadricFitStatus::kFailed) {
      reason = "fit failed: " + fit.message;
    } else if (fit.status == SuperquadricFitStatus::kNoConvergence) {
      reason = "fit did not converge: " + fit.message;
    } else {
      const double sq_volume = fit.envelope->Volume();
      const double ratio = sq_volume / result.hull_volume;
      if (ratio > options.max_volume_ratio) {
        reason = "loose: volume ratio " + Format(ratio) + " > " +
                 Format(options.max_volume_ratio);
      } else if (sq_volume <= options.superquadric_factor *
                                  PolytopeVolumeLowerBound(
                                      result.hull, options.noise_margin)) {
        // The polytope envelope cannot be smaller than superquadric_factor
        // times the superquadric here: its volume is not needed.
        SetSuperquadricEnvelope(fit, &result);
        result.volume_ratio = ratio;
        result.time_ms = timer.ElapsedMs();
        return result;
      } else {
        // The polytope envelope the fallback builds, against the
        // superquadric.
        SetPolytopeEnvelope(cloud, options, &result);
        if (sq_volume <= options.superquadric_factor * result.volume) {
          result.polytope.reset();
          SetSuperquadricEnvelope(fit, &result);
          result.volume_ratio = ratio;
          result.time_ms = timer.ElapsedMs();
          return result;
        }
        result.fallback_reason = "larger than the polytope: volume ratio " +
                                 Format(ratio) + " > " +
                                 Format(options.superquadric_factor) + " x " +
                                 Format(result.volume_ratio);
        result.time_ms = timer.ElapsedMs();
        return result;
      }
    }
  }

  // Fallback: the hull envelope.
  result.fallback_reason = reason;
  if (!result.hull.ok() && result.num_points >= options.min_points) {
    // A flat but solid cluster (a door, a knife) is thickened only along
    // the thin axes where its hull has less width than the copies would
    // give it (2 thickness): where it is wider, its hull has volume and
    // the polytope's margin is all it needs.
    std::vector<Eigen::Vector3d> still_thin;
    for (const Eigen::Vector3d& axis : thin_axes) {
      const Eigen::VectorXd h = axis.transpose() * cloud;
      if (h.maxCoeff() - h.minCoeff() < 2.0 * thickness) {
        still_thin.push_back(axis);
      }
    }
    if (still_thin.empty()) {
      result.hull = ComputeConvexHull(cloud, options.hull);
    }
    if (!result.hull.ok() && !still_thin.empty()) thin_axes = still_thin;
  }
  if (!result.hull.ok()) {
    result.hull =
        ComputeConvexHull(Thicken(cloud, thin_axes, thickness), options.hull);
    if (!result.hull.ok()) {
      // Still flat after one thickening (e.g. a cluster of few points):
      // thicken along every axis.
      result.hull = ComputeConvexHull(
          Thicken(cloud, {pa.axes_C.col(0), pa.axes_C.col(1), pa.axes_C.col(2)},
                  thickness),
          options.hull);
    }
    DSAVOID_DEMAND(result.hull.ok());
  }
  SetPolytopeEnvelope(cloud, options, &result);
  result.time_ms = timer.ElapsedMs();
  return result;
}

EnvelopeResult EnclosingEllipsoid(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_C, double noise_margin,
    double min_thickness) {
  const Timer timer;
  CheckPoints(points_C, "EnclosingEllipsoid");
  DSAVOID_THROW_UNLESS(std::isfinite(noise_margin) && noise_margin >= 0,
                       noise_margin);
  DSAVOID_THROW_UNLESS(std::isfinite(min_thickness) && min_thickness > 0,
                       min_thickness);
  const PrincipalAxes pa = ComputePrincipalAxes(points_C);
  SuperquadricFitResult fit;
  fit.status = SuperquadricFitStatus::kConverged;
  fit.message = "enclosing ellipsoid of a small cluster";
  fit.center_C = pa.box_center_C;
  fit.R_CS = pa.axes_C;
  fit.surface.emplace(pa.box_half_extents.cwiseMax(min_thickness), 1.0, 1.0);
  // The scale is finite (every semi-axis is at least min_thickness); it is
  // 0 only for points all at the centre without a margin, which the
  // unscaled surface contains.
  if (!EncloseSuperquadric(points_C, noise_margin, &fit)) {
    fit.envelope = fit.surface;
    fit.enclosing_scale = 1.0;
    fit.coverage = 1.0;
  }
  EnvelopeResult result;
  SetSuperquadricEnvelope(fit, &result);
  result.num_points = static_cast<int>(points_C.cols());
  result.fit = std::move(fit);
  result.time_ms = timer.ElapsedMs();
  return result;
}

}  // namespace dsavoid
