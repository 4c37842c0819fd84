#include "dsavoid/library/validation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <limits>
#include <memory>
#include <numeric>
#include <random>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <Eigen/Geometry>

#include "dsavoid/core/check.h"
#include "dsavoid/core/polytope.h"
#include "dsavoid/core/timer.h"
#include "dsavoid/geometry/envelope_mesh.h"
#include "dsavoid/geometry/mesh_topology.h"
#include "dsavoid/geometry/surface_sampling.h"
#include "dsavoid/io/input_error.h"
#include "dsavoid/io/stream_scene.h"
#include "dsavoid/perception/bounding_volumes.h"
#include "dsavoid/perception/convex_hull.h"
#include "dsavoid/sensor/depth_camera.h"
#include "dsavoid/sensor/depth_renderer.h"
#include "dsavoid/sensor/ground_truth.h"

namespace dsavoid {
namespace {

// Seeds of the separate random draws of one mesh.
constexpr std::uint64_t kCloudStream = 0x9e3779b97f4a7c15ULL;
constexpr std::uint64_t kCoverageStream = 0xbf58476d1ce4e5b9ULL;

ValidationEnvelope OneObstacle(Obstacle<3> obstacle, double volume,
                               std::string note) {
  ValidationEnvelope envelope;
  envelope.parts.push_back(std::move(obstacle));
  envelope.volume = volume;
  envelope.note = std::move(note);
  return envelope;
}

// The vertices used by some triangle.
Eigen::Matrix3Xd UsedVertices(const Mesh& mesh) {
  std::vector<bool> used(mesh.vertices.cols(), false);
  for (Eigen::Index t = 0; t < mesh.triangles.cols(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const int i = mesh.triangles(k, t);
      if (i < 0 || i >= mesh.vertices.cols()) {
        throw std::invalid_argument("triangle " + std::to_string(t) +
                                    ": vertex index " + std::to_string(i) +
                                    " out of range");
      }
      used[i] = true;
    }
  }
  const Eigen::Index n = std::count(used.begin(), used.end(), true);
  Eigen::Matrix3Xd out(3, n);
  Eigen::Index j = 0;
  for (Eigen::Index i = 0; i < mesh.vertices.cols(); ++i) {
    if (used[i]) out.col(j++) = mesh.vertices.col(i);
  }
  return out;
}

bool Covered(const std::vector<Obstacle<3>>& parts, const Eigen::Vector3d& p) {
  for (const Obstacle<3>& part : parts) {
    if (part.Gamma(p) <= 1.0) return true;
  }
  return false;
}

// Roberts' R3 low-discrepancy sequence: x_n = frac(1/2 + n alpha), alpha =
// (1/g, 1/g^2, 1/g^3), g the real root of x^4 = x + 1.
double UnionVolume(const std::vector<Obstacle<3>>& parts, int samples) {
  Eigen::Vector3d lo =
      Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const Obstacle<3>& part : parts) {
    const Mesh mesh =
        SurfaceMesh(ConvertObstacle<Eigen::Dynamic>(part), 16, 32);
    lo = lo.cwiseMin(mesh.vertices.rowwise().minCoeff());
    hi = hi.cwiseMax(mesh.vertices.rowwise().maxCoeff());
  }
  // The grid's vertices lie on the surface but may miss a polytope's
  // corners between them: pad the box.
  const Eigen::Vector3d pad = 0.1 * (hi - lo);
  lo -= pad;
  hi += pad;
  const double g = 1.2207440846057596;
  const Eigen::Vector3d alpha(1.0 / g, 1.0 / (g * g), 1.0 / (g * g * g));
  int inside = 0;
  for (int n = 0; n < samples; ++n) {
    Eigen::Vector3d u;
    for (int k = 0; k < 3; ++k) {
      const double v = 0.5 + alpha(k) * n;
      u(k) = v - std::floor(v);
    }
    const Eigen::Vector3d p = lo + u.cwiseProduct(hi - lo);
    if (Covered(parts, p)) ++inside;
  }
  return (hi - lo).prod() * inside / samples;
}

// The largest distance from the surface of the union of `parts` to the
// mesh (see the file comment).
double OverReach(const std::vector<Obstacle<3>>& parts, const GroundTruth& gt,
                 int rings, int segments) {
  double worst = 0.0;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const Mesh mesh =
        SurfaceMesh(ConvertObstacle<Eigen::Dynamic>(parts[k]), rings, segments);
    for (Eigen::Index i = 0; i < mesh.vertices.cols(); ++i) {
      const Eigen::Vector3d p = mesh.vertices.col(i);
      bool hidden = false;
      for (std::size_t j = 0; j < parts.size() && !hidden; ++j) {
        hidden = j != k && parts[j].Gamma(p) < 1.0 - 1e-9;
      }
      if (hidden) continue;
      worst = std::max(worst, std::abs(gt.Nearest(p, 0.0).distance));
    }
  }
  return worst;
}

// A right-handed optical frame at `position` looking at the origin.
Eigen::Isometry3d LookAtOrigin(const Eigen::Vector3d& position) {
  const Eigen::Vector3d z = (-position).normalized();
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  if (std::abs(z.dot(up)) > 0.9) up = Eigen::Vector3d::UnitY();
  const Eigen::Vector3d x = z.cross(up).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear().col(0) = x;
  X_WC.linear().col(1) = y;
  X_WC.linear().col(2) = z;
  X_WC.translation() = position;
  return X_WC;
}

// Direction k of n spread over the sphere (the Fibonacci lattice).
Eigen::Vector3d FibonacciDirection(int k, int n) {
  const double golden = 3.14159265358979323846 * (3.0 - std::sqrt(5.0));
  const double z = 1.0 - 2.0 * (k + 0.5) / n;
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  return Eigen::Vector3d(r * std::cos(golden * k), r * std::sin(golden * k), z);
}

// At most `max_points` of the columns of `points`, chosen at random (in
// their original order).
Eigen::Matrix3Xd Thin(const Eigen::Matrix3Xd& points, int max_points,
                      std::uint64_t seed) {
  if (points.cols() <= max_points) return points;
  std::vector<int> index(points.cols());
  std::iota(index.begin(), index.end(), 0);
  std::mt19937_64 rng(seed);
  std::shuffle(index.begin(), index.end(), rng);
  index.resize(max_points);
  std::sort(index.begin(), index.end());
  Eigen::Matrix3Xd out(3, max_points);
  for (int i = 0; i < max_points; ++i) out.col(i) = points.col(index[i]);
  return out;
}

struct ViewCloud {
  std::string name;
  Eigen::Matrix3Xd points;
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();
  bool full = true;
};

std::string FormatNumber(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (v == 0.0) return "0";
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.17g", v);
  return buffer;
}

std::string Quote(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c == '\n' ? ' ' : c;
  }
  return out + "\"";
}

const char* const kColumns[] = {
    "mesh",          "class",       "view",          "method",
    "points",        "parts",       "closed",        "volume",
    "hull_volume",   "mesh_volume", "volume_ratio",  "volume_ratio_mesh",
    "coverage",      "hausdorff",   "hausdorff_rel", "fit_ms",
    "volume_method", "note"};
constexpr int kColumnCount = sizeof(kColumns) / sizeof(kColumns[0]);

// Splits one CSV line (quotes as FormatValidationCsv writes them).
std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

}  // namespace

bool ValidationOptions::IsValid(std::string* why) const {
  const auto fail = [why](const char* field) {
    if (why != nullptr) *why = field;
    return false;
  };
  if (points < 100) return fail("points");
  if (views < 0) return fail("views");
  if (coverage_samples < 100) return fail("coverage_samples");
  if (!std::isfinite(size) || size < 0.0) return fail("size");
  if (volume_samples < 1000) return fail("volume_samples");
  if (hausdorff_rings < 2) return fail("hausdorff_rings");
  if (hausdorff_segments < 3) return fail("hausdorff_segments");
  if (image_size < 16 || image_size > 4096) return fail("image_size");
  if (!std::isfinite(camera_distance) || camera_distance <= 1.0) {
    return fail("camera_distance");
  }
  return true;
}

namespace {

// Ours' options for one cloud: the viewpoint; a full view forced for mesh
// samples unless the options choose; a rendered view is a depth image
// (SingleObjectOptions::organized).
SingleObjectOptions OursOptions(const SingleObjectOptions& options,
                                const Eigen::Vector3d& viewpoint,
                                bool full_view) {
  SingleObjectOptions o = options;
  o.viewpoint_C = viewpoint;
  if (o.view == ViewModeChoice::kAuto && full_view) {
    o.view = ViewModeChoice::kFull;
  }
  o.organized = !full_view;
  return o;
}

}  // namespace

std::vector<ValidationMethod> StandardValidationMethods(
    const SingleObjectOptions& options) {
  std::vector<ValidationMethod> methods;
  methods.push_back(
      {"ours", [options](const Eigen::Matrix3Xd& points,
                         const Eigen::Vector3d& viewpoint, bool full_view) {
         const SingleObjectOptions o =
             OursOptions(options, viewpoint, full_view);
         const SingleObjectResult r = FitSingleObject(points, o);
         const EnvelopeResult& e = r.envelope;
         std::string note = ToString(e.type);
         if (!e.fallback_reason.empty()) note += ": " + e.fallback_reason;
         note += "; " + std::string(ToString(r.view.mode)) + " (" +
                 r.view.reason + ")";
         if (r.outliers.count > 0) {
           note += "; " + std::to_string(r.outliers.count) + " outliers";
         }
         return OneObstacle(
             e.MakeObstacle(),
             e.type == EnvelopeType::kSuperquadric ? e.volume : 0.0, note);
       }});
  using BoxFunction =
      BoundingBox (*)(const Eigen::Ref<const Eigen::Matrix3Xd>&);
  const std::pair<const char*, BoxFunction> boxes[] = {
      {"aabb", &AxisAlignedBox},
      {"pca_box", &PcaBox},
      {"min_obb", &MinimumVolumeBox}};
  for (const auto& [name, function] : boxes) {
    methods.push_back(
        {name, [function = function](const Eigen::Matrix3Xd& points,
                                     const Eigen::Vector3d&, bool) {
           const BoundingBox box = function(points);
           return OneObstacle(ToObstacle(box), box.Volume(), "");
         }});
  }
  methods.push_back(
      {"mvee",
       [](const Eigen::Matrix3Xd& points, const Eigen::Vector3d&, bool) {
         const BoundingEllipsoid e = MinimumVolumeEllipsoid(points);
         return OneObstacle(ToObstacle(e), e.Volume(),
                            std::to_string(e.iterations) + " iterations");
       }});
  methods.push_back({"sphere", [](const Eigen::Matrix3Xd& points,
                                  const Eigen::Vector3d&, bool) {
                       const BoundingSphere s = MinimumEnclosingSphere(points);
                       return OneObstacle(ToObstacle(s), s.Volume(), "");
                     }});
  // The hull with ours' margin and rounding: ours' fallback alone.
  const double margin = options.envelope.noise_margin;
  const double smoothing = options.envelope.polytope_smoothing;
  methods.push_back(
      {"hull", [margin, smoothing](const Eigen::Matrix3Xd& points,
                                   const Eigen::Vector3d&, bool) {
         const ConvexHull hull = ComputeConvexHull(points);
         if (!hull.ok()) throw std::invalid_argument(hull.message);
         Obstacle<3> obstacle(
             std::make_unique<Polytope>(HullPolytope(hull, margin, smoothing)));
         obstacle.SetPose(hull.interior_point_C, Eigen::Matrix3d::Identity());
         return OneObstacle(std::move(obstacle), 0.0,
                            std::to_string(hull.normals_C.cols()) + " planes");
       }});
  return methods;
}

ValidationMethod DecomposedValidationMethod(
    const SingleObjectOptions& options,
    const DecompositionOptions& decomposition) {
  DSAVOID_THROW_UNLESS(decomposition.max_parts >= 2, decomposition.max_parts);
  return {
      "ours_decomposed", [options, decomposition](
                             const Eigen::Matrix3Xd& points,
                             const Eigen::Vector3d& viewpoint, bool full_view) {
        const SingleObjectOptions o =
            OursOptions(options, viewpoint, full_view);
        const SingleObjectResult r = FitSingleObject(points, o);
        Eigen::Matrix3Xd kept(3, points.cols() - r.outliers.count);
        for (Eigen::Index i = 0, k = 0; i < points.cols(); ++i) {
          if (r.outliers.mask.empty() ||
              !r.outliers.mask[static_cast<std::size_t>(i)]) {
            kept.col(k++) = points.col(i);
          }
        }
        // A ray-completed view: its parts are completed to the whole view's
        // back plane (FitDecomposedEnvelope).
        const DecomposedEnvelope d = FitDecomposedEnvelope(
            kept, decomposition, SingleObjectEnvelopeOptions(o, r.view.mode));
        ValidationEnvelope out;
        out.parts = DecomposedObstacles(d, "ours");
        out.note = d.decomposed ? std::to_string(d.parts.size()) + " parts"
                                : "one part: " + d.reason;
        return out;
      }};
}

MeshValidation ValidateMesh(const Mesh& input, const std::string& name,
                            const std::vector<ValidationMethod>& methods,
                            const ValidationOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) {
    throw std::invalid_argument("ValidateMesh: invalid option " + why);
  }
  if (input.triangles.cols() == 0) {
    throw std::invalid_argument("no triangles");
  }
  if (!input.vertices.allFinite()) {
    throw std::invalid_argument("a vertex is not finite");
  }
  Eigen::Matrix3Xd used = UsedVertices(input);
  MeshValidation result;
  result.mesh = name;
  // Centre on the bounding box, scale its diagonal to `size`.
  const Eigen::Vector3d lo = used.rowwise().minCoeff();
  const Eigen::Vector3d hi = used.rowwise().maxCoeff();
  const double diagonal = (hi - lo).norm();
  if (!(diagonal > 0.0)) throw std::invalid_argument("all vertices coincide");
  result.scale = options.size > 0.0 ? options.size / diagonal : 1.0;
  Mesh mesh = input;
  mesh.vertices = (mesh.vertices.colwise() - 0.5 * (lo + hi)) * result.scale;
  used = (used.colwise() - 0.5 * (lo + hi)) * result.scale;
  result.diagonal = diagonal * result.scale;
  result.closed = IsClosed(mesh);
  if (options.keep_geometry) result.measured_mesh = mesh;

  const ConvexHull mesh_hull = ComputeConvexHull(used);
  if (!mesh_hull.ok()) {
    throw std::invalid_argument("flat: its convex hull has no volume (" +
                                mesh_hull.message + ")");
  }
  const double mesh_volume = result.closed
                                 ? std::abs(SignedVolume(mesh))
                                 : std::numeric_limits<double>::quiet_NaN();
  const Eigen::Matrix3Xd check =
      SampleMeshSurface(mesh, options.coverage_samples,
                        options.seed ^ kCoverageStream)
          .points;

  std::vector<ViewCloud> clouds;
  if (options.views == 0) {
    ViewCloud full;
    full.name = "full";
    full.points =
        SampleMeshSurface(mesh, options.points, options.seed ^ kCloudStream)
            .points;
    // The mesh's vertices (all, or its hull's) after the samples.
    const Eigen::Matrix3Xd& corners =
        options.mesh_vertices ? used : mesh_hull.vertices_C;
    const Eigen::Index n = full.points.cols();
    full.points.conservativeResize(3, n + corners.cols());
    full.points.rightCols(corners.cols()) = corners;
    clouds.push_back(std::move(full));
  } else {
    CameraIntrinsics intrinsics;
    intrinsics.width = intrinsics.height = options.image_size;
    const double half_angle = std::asin(1.0 / options.camera_distance);
    intrinsics.fx = intrinsics.fy =
        0.5 * options.image_size / std::tan(half_angle);
    intrinsics.cx = intrinsics.cy = 0.5 * (options.image_size - 1);
    DepthRenderOptions render;
    render.threads = 1;
    DepthRenderer renderer(intrinsics, render);
    renderer.AddInstance(renderer.AddMesh(mesh));
    const double distance = options.camera_distance * 0.5 * result.diagonal;
    for (int k = 0; k < options.views; ++k) {
      const Eigen::Isometry3d X_WC =
          LookAtOrigin(distance * FibonacciDirection(k, options.views));
      const DepthImage image = renderer.Render(X_WC);
      ViewCloud view;
      view.name = "view" + std::to_string(k);
      view.points = Thin(DepthImageToCloud(image, intrinsics, X_WC).points,
                         options.points, options.seed ^ kCloudStream ^ k);
      view.viewpoint = X_WC.translation();
      view.full = false;
      clouds.push_back(std::move(view));
    }
  }

  StreamScene scene;
  StreamObject object;
  object.kind = ObjectShapeKind::kMesh;
  object.mesh = mesh;
  scene.objects.push_back(std::move(object));
  const GroundTruth truth(scene);

  for (const ViewCloud& cloud : clouds) {
    ValidationViewGeometry geometry;
    geometry.view = cloud.name;
    geometry.points = cloud.points;
    geometry.viewpoint = cloud.viewpoint;
    for (std::size_t m = 0; m < methods.size(); ++m) {
      ValidationRow row;
      row.mesh = name;
      row.view = cloud.name;
      row.method = methods[m].name;
      row.points = static_cast<int>(cloud.points.cols());
      row.closed = result.closed;
      row.hull_volume = mesh_hull.volume;
      row.mesh_volume = mesh_volume;
      row.volume_ratio = row.volume_ratio_mesh =
          std::numeric_limits<double>::quiet_NaN();
      row.hausdorff = row.hausdorff_rel =
          std::numeric_limits<double>::quiet_NaN();
      ValidationEnvelope envelope;
      try {
        if (cloud.points.cols() < 4) {
          throw std::invalid_argument("the view shows " +
                                      std::to_string(cloud.points.cols()) +
                                      " points");
        }
        const Timer timer;
        envelope = methods[m].fit(cloud.points, cloud.viewpoint, cloud.full);
        row.fit_ms = timer.ElapsedMs();
        if (envelope.parts.empty()) {
          throw std::invalid_argument("the method gave no envelope");
        }
      } catch (const std::exception& e) {
        row.note = std::string("fit failed: ") + e.what();
        result.rows.push_back(std::move(row));
        continue;
      }
      row.parts = static_cast<int>(envelope.parts.size());
      row.note = envelope.note;
      if (envelope.volume > 0.0 && envelope.parts.size() == 1) {
        row.volume = envelope.volume;
        row.volume_method = "closed form";
      } else {
        row.volume = UnionVolume(envelope.parts, options.volume_samples);
        row.volume_method = "qmc";
      }
      row.volume_ratio = row.volume / row.hull_volume;
      row.volume_ratio_mesh = row.volume / mesh_volume;
      int covered = 0;
      for (Eigen::Index i = 0; i < check.cols(); ++i) {
        if (Covered(envelope.parts, check.col(i))) ++covered;
      }
      row.coverage = static_cast<double>(covered) / check.cols();
      row.hausdorff = OverReach(envelope.parts, truth, options.hausdorff_rings,
                                options.hausdorff_segments);
      row.hausdorff_rel = row.hausdorff / result.diagonal;
      if (options.keep_geometry && m == 0) {
        for (const Obstacle<3>& part : envelope.parts) {
          geometry.envelope_meshes.push_back(
              SurfaceMesh(ConvertObstacle<Eigen::Dynamic>(part)));
        }
      }
      result.rows.push_back(std::move(row));
    }
    if (options.keep_geometry) result.geometry.push_back(std::move(geometry));
  }
  return result;
}

double Quantile(std::vector<double> values, double q) {
  values.erase(std::remove_if(values.begin(), values.end(),
                              [](double v) { return !std::isfinite(v); }),
               values.end());
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const double at = std::clamp(q, 0.0, 1.0) * (values.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(at));
  if (i + 1 >= values.size()) return values.back();
  return values[i] + (at - i) * (values[i + 1] - values[i]);
}

double Median(std::vector<double> values) {
  return Quantile(std::move(values), 0.5);
}

MethodSummary SummarizeMethod(const std::vector<ValidationRow>& rows,
                              const std::string& method) {
  MethodSummary s;
  std::vector<double> ratio, ratio_mesh, coverage, hausdorff, ms;
  for (const ValidationRow& row : rows) {
    if (row.method != method) continue;
    ++s.rows;
    ratio.push_back(row.volume_ratio);
    coverage.push_back(row.coverage);
    hausdorff.push_back(row.hausdorff_rel);
    ms.push_back(row.fit_ms);
    if (row.closed && std::isfinite(row.volume_ratio_mesh)) {
      ratio_mesh.push_back(row.volume_ratio_mesh);
      ++s.closed_rows;
    }
  }
  if (s.rows == 0) return s;
  s.median_volume_ratio = Median(ratio);
  s.p90_volume_ratio = Quantile(ratio, 0.9);
  s.min_coverage = *std::min_element(coverage.begin(), coverage.end());
  s.median_hausdorff = Median(hausdorff);
  s.median_fit_ms = Median(ms);
  s.median_volume_ratio_mesh = Median(ratio_mesh);
  return s;
}

std::string FormatValidationCsv(const std::vector<ValidationRow>& rows) {
  std::ostringstream out;
  for (int c = 0; c < kColumnCount; ++c) {
    out << (c ? "," : "") << kColumns[c];
  }
  out << '\n';
  for (const ValidationRow& r : rows) {
    out << Quote(r.mesh) << ',' << Quote(r.label) << ',' << Quote(r.view) << ','
        << Quote(r.method) << ',' << r.points << ',' << r.parts << ','
        << (r.closed ? 1 : 0) << ',' << FormatNumber(r.volume) << ','
        << FormatNumber(r.hull_volume) << ',' << FormatNumber(r.mesh_volume)
        << ',' << FormatNumber(r.volume_ratio) << ','
        << FormatNumber(r.volume_ratio_mesh) << ',' << FormatNumber(r.coverage)
        << ',' << FormatNumber(r.hausdorff) << ','
        << FormatNumber(r.hausdorff_rel) << ',' << FormatNumber(r.fit_ms) << ','
        << Quote(r.volume_method) << ',' << Quote(r.note) << '\n';
  }
  return out.str();
}

std::vector<ValidationRow> ParseValidationCsv(const std::string& text,
                                              const std::string& name) {
  std::vector<ValidationRow> rows;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  const auto fail = [&](const std::string& problem) {
    throw InputError(name, "line " + std::to_string(number), problem);
  };
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::vector<std::string> f = SplitCsvLine(line);
    if (number == 1) {
      bool header = static_cast<int>(f.size()) == kColumnCount;
      for (int c = 0; header && c < kColumnCount; ++c) {
        header = f[c] == kColumns[c];
      }
      if (!header) fail("expected the results.csv header");
      continue;
    }
    if (line.empty()) continue;
    if (static_cast<int>(f.size()) != kColumnCount) {
      fail("expected " + std::to_string(kColumnCount) + " fields, found " +
           std::to_string(f.size()));
    }
    const auto number_at = [&](int c) {
      char* end = nullptr;
      const double v = std::strtod(f[c].c_str(), &end);
      if (f[c].empty() || end != f[c].c_str() + f[c].size()) {
        fail(std::string(kColumns[c]) + ": expected a number, found '" + f[c] +
             "'");
      }
      return v;
    };
    const auto int_at = [&](int c) {
      const double v = number_at(c);
      if (v != std::floor(v) || std::abs(v) > 1e9) {
        fail(std::string(kColumns[c]) + ": expected a whole number, found '" +
             f[c] + "'");
      }
      return static_cast<int>(v);
    };
    ValidationRow r;
    r.mesh = f[0];
    r.label = f[1];
    r.view = f[2];
    r.method = f[3];
    r.points = int_at(4);
    r.parts = int_at(5);
    r.closed = int_at(6) != 0;
    r.volume = number_at(7);
    r.hull_volume = number_at(8);
    r.mesh_volume = number_at(9);
    r.volume_ratio = number_at(10);
    r.volume_ratio_mesh = number_at(11);
    r.coverage = number_at(12);
    r.hausdorff = number_at(13);
    r.hausdorff_rel = number_at(14);
    r.fit_ms = number_at(15);
    r.volume_method = f[16];
    r.note = f[17];
    rows.push_back(std::move(r));
  }
  if (number == 0) fail("empty file: expected the results.csv header");
  return rows;
}

}  // namespace dsavoid
