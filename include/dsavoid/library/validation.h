#pragma once
/// @file
/// Envelope tightness on meshes (issue 11, `dsavoid validate`): per mesh,
/// view and method, how much volume an envelope takes beyond the object and
/// whether it misses any of it.
///
/// A mesh is first centred on its bounding box and, if `size` > 0, scaled
/// so that the box's diagonal is `size` (benchmark meshes have arbitrary
/// units; the envelope fit's noise margin is in metres). Then:
/// - the cloud: P points drawn area-uniformly on the mesh and its vertices
///   (full view; every vertex, or the hull's, `mesh_vertices`), or
///   for each of N single views, the depth image the mesh gives a camera on
///   a sphere around it (sensor/depth_renderer.h, exact depth), as a cloud
///   in the mesh frame with the camera as viewpoint, thinned at random to at
///   most P points;
/// - every method fits an envelope to the cloud (a method returns a SET of
///   obstacles: a point is inside the envelope if it is inside any of
///   them, so a convex decomposition is one more method);
/// - the metrics, against Q further area-uniform samples of the whole mesh
///   (a separate seed): coverage, the fraction of them with Gamma <= 1 for
///   some part (for a single view, the fraction of the whole object
///   covered); volume and its ratio to the mesh's convex hull and, for a
///   closed mesh (mesh_topology.h IsClosed), to the mesh's own volume;
///   the one-sided Hausdorff distance from the envelope's surface to the
///   mesh (over-reach: the largest distance from a point on the surface of
///   the union to the nearest point of the mesh, sensor/ground_truth.h
///   AABB trees, over the vertices of each part's ShapeSurfaceMesh that lie
///   inside no other part); the fit's wall time.
///
/// Volumes: closed form where the method knows it (superquadric, box,
/// ellipsoid, sphere), otherwise (a polytope, several parts) a
/// quasi-Monte-Carlo estimate over the parts' bounding box (the Kronecker
/// sequence of the plastic number's powers, `volume_samples` points), as
/// each row's `volume_method` says.

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dsavoid/core/obstacle.h"
#include "dsavoid/geometry/mesh.h"
#include "dsavoid/perception/convex_decomposition.h"
#include "dsavoid/perception/single_object.h"

namespace dsavoid {

/// What a method fits to a cloud: a union of obstacles (in the mesh frame).
struct ValidationEnvelope {
  std::vector<Obstacle<3>> parts;
  /// The union's volume when the method knows it exactly (one part with a
  /// closed form); <= 0 asks for the quasi-Monte-Carlo estimate.
  double volume = 0.0;
  /// A short note for the results ("superquadric", "polytope: loose:
  /// ...", "3 outliers left out").
  std::string note;
};

/// One method: a name (the results' `method` column) and its fit.
struct ValidationMethod {
  std::string name;
  /// Fits the cloud `points` (3 x n, mesh frame) seen from `viewpoint`
  /// (single views; the origin, the mesh's centre, for a full view);
  /// `full_view` says which. May throw: the row is then reported with
  /// coverage 0 and the message as note.
  std::function<ValidationEnvelope(const Eigen::Matrix3Xd& points,
                                   const Eigen::Vector3d& viewpoint,
                                   bool full_view)>
      fit;
};

/// The methods of the issue, in this order: "ours" (FitSingleObject with
/// `options`: superquadric with hull fallback), "aabb", "pca_box",
/// "min_obb", "mvee", "sphere", "hull" (the smooth hull polytope alone:
/// HullPolytope of the cloud's hull with ours' noise_margin and
/// polytope_smoothing, i.e. ours' fallback alone). For a full view ours is
/// forced to a full view (ViewModeChoice::kFull, the cloud is mesh
/// samples) unless options.view says otherwise; for a single view it is
/// decided from the cloud (kAuto). The integrator adds "ours_decomposed"
/// by appending one more method.
std::vector<ValidationMethod> StandardValidationMethods(
    const SingleObjectOptions& options = {});

/// "ours_decomposed": ours (FitSingleObject with `options`, which decides
/// the view and the outliers), then the convex decomposition of the kept
/// points (FitDecomposedEnvelope with `decomposition`, the envelope options
/// ours used, the partial-view completion for single views): one obstacle
/// per part when the parts beat the single envelope, else the single
/// envelope. Volume: the union's estimate.
/// @throws std::invalid_argument if decomposition.max_parts < 2.
ValidationMethod DecomposedValidationMethod(
    const SingleObjectOptions& options,
    const DecompositionOptions& decomposition);

/// Options of ValidateMesh, with their defaults.
struct ValidationOptions {
  /// Points of the fitted cloud (full view: samples; single view: at most
  /// this many of the rendered points). >= 100.
  int points = 5000;
  /// 0: a full view; N >= 1: N single views from cameras at the Fibonacci
  /// directions of the unit sphere.
  int views = 0;
  /// Full view: add every vertex of the mesh (used by a triangle) to the
  /// samples, the hull's among them: the mesh's corners, which a scan all
  /// around would not miss. Off: the vertices of the mesh's convex hull
  /// only (without those, every bounding volume of the samples misses the
  /// slivers of the mesh beyond its extreme samples, and coverage falls
  /// short of 1 by about 1e-4). The corners of a convex part of the mesh that
  /// are not corners of its hull matter to a decomposition: a part's hull
  /// through the samples alone cuts inside them, beyond the noise margin
  /// (PSB, `--max-parts 8`, hull vertices only: 23 of 20,000 check samples
  /// on 6 meshes outside, 4-11 mm from the nearest sample; none with every
  /// vertex, docs/validation.md). On by default; `--hull-vertices-only`
  /// turns it off.
  bool mesh_vertices = true;
  /// Separate surface samples of the coverage. >= 100.
  int coverage_samples = 20000;
  /// Bounding-box diagonal after scaling, metres; 0 keeps the file's units.
  double size = 0.3;
  /// Seed of every random draw (sampling, thinning).
  std::uint64_t seed = 1;
  /// Quasi-Monte-Carlo points of a volume estimate. >= 1000.
  int volume_samples = 65536;
  /// Rings and segments of each part's surface mesh for the Hausdorff
  /// distance (rings x segments vertices).
  int hausdorff_rings = 32;
  int hausdorff_segments = 64;
  /// Single views: image size (square), pixels, and the camera's distance
  /// from the mesh centre in bounding-sphere radii (> 1).
  int image_size = 200;
  double camera_distance = 3.0;
  /// Keep the clouds and the first method's envelope meshes per view (for
  /// figures).
  bool keep_geometry = false;

  /// True if usable; otherwise `why` (if non-null) names the field.
  bool IsValid(std::string* why) const;
};

/// One row of results.csv: a mesh x view x method.
struct ValidationRow {
  std::string mesh;     ///< The mesh's name (file stem).
  std::string label;    ///< Its class ("" if unknown; set by the caller).
  std::string view;     ///< "full" or "view<k>" (k from 0).
  std::string method;   ///< ValidationMethod::name.
  int points = 0;       ///< Points of the fitted cloud.
  int parts = 0;        ///< Obstacles of the envelope (0 if the fit failed).
  bool closed = false;  ///< Whether the mesh is closed.
  double volume = 0.0;  ///< Envelope volume, units^3 (after scaling).
  double hull_volume = 0.0;  ///< The mesh's convex hull, units^3.
  /// The closed mesh's volume, NaN if open.
  double mesh_volume = std::numeric_limits<double>::quiet_NaN();
  double volume_ratio = 0.0;  ///< volume / hull_volume.
  /// volume / mesh_volume, NaN if open.
  double volume_ratio_mesh = std::numeric_limits<double>::quiet_NaN();
  double coverage = 0.0;       ///< Fraction of the mesh samples inside.
  double hausdorff = 0.0;      ///< Over-reach, units (after scaling).
  double hausdorff_rel = 0.0;  ///< hausdorff / bounding-box diagonal.
  double fit_ms = 0.0;         ///< Wall time of the fit.
  std::string volume_method;   ///< "closed form" or "qmc".
  std::string note;
};

/// The geometry of one view (ValidationOptions::keep_geometry).
struct ValidationViewGeometry {
  std::string view;
  Eigen::Matrix3Xd points;  ///< The fitted cloud.
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();
  std::vector<Mesh> envelope_meshes;  ///< The first method's parts.
};

/// The outcome for one mesh.
struct MeshValidation {
  std::string mesh;
  bool closed = false;
  double diagonal = 0.0;  ///< Bounding-box diagonal after scaling.
  double scale = 1.0;     ///< Factor applied to the file's coordinates.
  std::vector<ValidationRow> rows;
  /// keep_geometry only: per view, the cloud and envelope meshes, and the
  /// mesh as measured (centred and scaled).
  std::vector<ValidationViewGeometry> geometry;
  Mesh measured_mesh;
};

/// Validates every method on `mesh` (any units; `name` names it in the
/// rows). Deterministic for given options (but fit_ms). Never prints.
/// @throws std::invalid_argument for invalid options, or a mesh that
///   cannot be measured, with the reason ("no triangle of positive area",
///   "flat: its convex hull has no volume", a non-finite vertex, an index
///   out of range): the caller skips it.
MeshValidation ValidateMesh(const Mesh& mesh, const std::string& name,
                            const std::vector<ValidationMethod>& methods,
                            const ValidationOptions& options = {});

/// The summary of one method over rows.
struct MethodSummary {
  int rows = 0;
  double median_volume_ratio = 0.0;
  double p90_volume_ratio = 0.0;
  double min_coverage = 0.0;
  double median_hausdorff = 0.0;  ///< Of hausdorff_rel.
  double median_fit_ms = 0.0;
  /// Median of volume_ratio_mesh over closed meshes (NaN if none).
  double median_volume_ratio_mesh = std::numeric_limits<double>::quiet_NaN();
  int closed_rows = 0;
};

/// Median (the mean of the two middle values for an even count) of the
/// finite values; NaN if there are none.
double Median(std::vector<double> values);

/// The q-quantile (q in [0, 1]) by linear interpolation between order
/// statistics; NaN if there are no finite values.
double Quantile(std::vector<double> values, double q);

/// The summary of `method` over `rows` (rows of other methods ignored).
/// Depends only on the set of rows, not their order.
MethodSummary SummarizeMethod(const std::vector<ValidationRow>& rows,
                              const std::string& method);

/// results.csv: a header, then one line per row (numbers with 17
/// significant digits, so that ParseValidationCsv reads them back exactly;
/// text fields quoted when they hold a comma or a quote).
std::string FormatValidationCsv(const std::vector<ValidationRow>& rows);

/// Parses FormatValidationCsv's text; `name` names the file in messages.
/// @throws InputError `<name>: line N: <problem>` on a wrong header, field
///   count or number.
std::vector<ValidationRow> ParseValidationCsv(const std::string& text,
                                              const std::string& name);

}  // namespace dsavoid
