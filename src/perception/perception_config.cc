#include "dsavoid/perception/perception_config.h"

#include <cmath>

#include "dsavoid/io/text_file.h"
#include "dsavoid/io/yaml_field.h"

namespace dsavoid {
namespace {

// Collects the first failed check as `<field>: <problem>`.
class Checker {
 public:
  explicit Checker(std::string* why) : why_(why) {}

  bool ok() const { return ok_; }

  void Require(bool condition, const std::string& field,
               const std::string& problem) {
    if (!ok_ || condition) return;
    ok_ = false;
    if (why_ != nullptr) *why_ = field + ": " + problem;
  }
  void Above(double value, double bound, const std::string& field) {
    Require(
        std::isfinite(value) && value > bound, field,
        "must be > " + FormatNumber(bound) + ", got " + FormatNumber(value));
  }
  void AtLeast(double value, double bound, const std::string& field) {
    Require(
        std::isfinite(value) && value >= bound, field,
        "must be >= " + FormatNumber(bound) + ", got " + FormatNumber(value));
  }
  void Within(double value, double lo, double hi, const std::string& field) {
    Require(std::isfinite(value) && value >= lo && value <= hi, field,
            "must be in [" + FormatNumber(lo) + ", " + FormatNumber(hi) +
                "], got " + FormatNumber(value));
  }

 private:
  std::string* why_;
  bool ok_ = true;
};

// Throws the problem IsValid found (`<field path>: <problem>`) as a
// YamlError of the file.
[[noreturn]] void FailAt(const YamlField& root, const std::string& why) {
  const std::size_t colon = why.find(": ");
  throw YamlError(root.file(), why.substr(0, colon),
                  colon == std::string::npos ? why : why.substr(colon + 2));
}

int IntegerAtLeast(const YamlField& field, int bound) {
  const int value = field.Integer();
  if (value < bound) {
    field.Fail("must be >= " + std::to_string(bound) + ", got " +
               std::to_string(value));
  }
  return value;
}

double NumberIn(const YamlField& field, double lo, double hi) {
  const double value = field.Number();
  if (value < lo || value > hi) {
    field.Fail("must be in [" + FormatNumber(lo) + ", " + FormatNumber(hi) +
               "], got " + FormatNumber(value));
  }
  return value;
}

// A number in [lo, hi).
double NumberBelow(const YamlField& field, double lo, double hi) {
  const double value = field.Number();
  if (!(value >= lo && value < hi)) {
    field.Fail("must be in [" + FormatNumber(lo) + ", " + FormatNumber(hi) +
               "), got " + FormatNumber(value));
  }
  return value;
}

double NumberOpen(const YamlField& field, double lo, double hi) {
  const double value = field.Number();
  if (!(value > lo && value < hi)) {
    field.Fail("must be in (" + FormatNumber(lo) + ", " + FormatNumber(hi) +
               "), got " + FormatNumber(value));
  }
  return value;
}

bool IsNull(const YamlField& field) {
  return field.IsDefined() && field.node().IsNull();
}

void ReadFilter(const YamlField& field, FilterConfig* config) {
  field.ExpectMap({"crop_box", "voxel_size", "outliers"});
  const YamlField crop = field.Child("crop_box");
  if (crop.IsDefined() && !IsNull(crop)) {
    crop.ExpectMap({"min", "max"});
    CropBox box;
    box.min = crop.Required("min").Vector(3);
    box.max = crop.Required("max").Vector(3);
    for (int i = 0; i < 3; ++i) {
      if (!(box.min[i] < box.max[i])) {
        crop.Required("max").Element(i).Fail(
            "must be > min[" + std::to_string(i) + "] = " +
            FormatNumber(box.min[i]) + ", got " + FormatNumber(box.max[i]));
      }
    }
    config->crop_box = box;
  } else if (IsNull(crop)) {
    config->crop_box.reset();
  }
  const YamlField voxel = field.Child("voxel_size");
  if (voxel.IsDefined()) config->voxel_size = voxel.NumberAtLeast(0.0);
  const YamlField outliers = field.Child("outliers");
  if (outliers.IsDefined()) {
    outliers.ExpectMap({"enabled", "neighbours", "std_ratio"});
    const YamlField enabled = outliers.Child("enabled");
    if (enabled.IsDefined()) config->outlier_removal = enabled.Boolean();
    const YamlField k = outliers.Child("neighbours");
    if (k.IsDefined()) config->outlier_neighbours = IntegerAtLeast(k, 1);
    const YamlField ratio = outliers.Child("std_ratio");
    if (ratio.IsDefined()) config->outlier_std_ratio = ratio.NumberAbove(0.0);
  }
}

ObjectRegion ReadObjectRegion(const YamlField& field) {
  const std::string name = field.String();
  for (ObjectRegion region : {ObjectRegion::kAll, ObjectRegion::kAbove,
                              ObjectRegion::kAboveFootprint}) {
    if (name == ToString(region)) return region;
  }
  field.Fail("unknown value '" + name +
             "' (expected one of: all, above, above_footprint)");
}

void ReadPlane(const YamlField& field, PlaneConfig* config) {
  field.ExpectMap({"enabled", "distance_threshold", "max_iterations",
                   "probability", "min_inliers", "max_attempts", "up",
                   "max_tilt_deg", "max_behind_fraction", "objects",
                   "footprint_margin", "fragment_bands", "envelope"});
  const YamlField enabled = field.Child("enabled");
  if (enabled.IsDefined()) config->enabled = enabled.Boolean();
  const YamlField threshold = field.Child("distance_threshold");
  if (threshold.IsDefined()) {
    config->distance_threshold = threshold.NumberAbove(0.0);
  }
  const YamlField iterations = field.Child("max_iterations");
  if (iterations.IsDefined()) {
    config->max_iterations = IntegerAtLeast(iterations, 1);
  }
  const YamlField probability = field.Child("probability");
  if (probability.IsDefined()) {
    config->probability = NumberOpen(probability, 0.0, 1.0);
  }
  const YamlField min_inliers = field.Child("min_inliers");
  if (min_inliers.IsDefined()) {
    config->min_inliers = IntegerAtLeast(min_inliers, 3);
  }
  const YamlField attempts = field.Child("max_attempts");
  if (attempts.IsDefined()) config->max_attempts = IntegerAtLeast(attempts, 1);
  const YamlField up = field.Child("up");
  if (up.IsDefined() && !IsNull(up)) {
    const Eigen::Vector3d direction = up.Vector(3);
    if (!(direction.norm() > 0)) up.Fail("must not be the zero vector");
    config->up = direction;
  } else if (IsNull(up)) {
    config->up.reset();
  }
  const YamlField tilt = field.Child("max_tilt_deg");
  if (tilt.IsDefined()) {
    config->max_tilt_deg = tilt.NumberAbove(0.0);
    if (config->max_tilt_deg > 90.0) {
      tilt.Fail("must be <= 90, got " + FormatNumber(config->max_tilt_deg));
    }
  }
  const YamlField behind = field.Child("max_behind_fraction");
  if (behind.IsDefined()) {
    config->max_behind_fraction = NumberIn(behind, 0.0, 1.0);
  }
  const YamlField objects = field.Child("objects");
  if (objects.IsDefined()) config->objects = ReadObjectRegion(objects);
  const YamlField footprint = field.Child("footprint_margin");
  if (footprint.IsDefined()) {
    config->footprint_margin = footprint.NumberAtLeast(0.0);
  }
  const YamlField bands = field.Child("fragment_bands");
  if (bands.IsDefined()) config->fragment_bands = bands.NumberAtLeast(0.0);
  const YamlField envelope = field.Child("envelope");
  if (envelope.IsDefined()) {
    envelope.ExpectMap(
        {"thickness", "in_plane_power", "across_power", "margin"});
    PlaneEnvelopeConfig& e = config->envelope;
    const YamlField thickness = envelope.Child("thickness");
    if (thickness.IsDefined()) e.thickness = thickness.NumberAbove(0.0);
    const YamlField in_plane = envelope.Child("in_plane_power");
    if (in_plane.IsDefined()) e.in_plane_power = in_plane.NumberAbove(0.5);
    const YamlField across = envelope.Child("across_power");
    if (across.IsDefined()) e.across_power = across.NumberAbove(0.5);
    const YamlField margin = envelope.Child("margin");
    if (margin.IsDefined()) e.margin = margin.NumberAtLeast(0.0);
  }
}

void ReadClustering(const YamlField& field, ClusteringConfig* config) {
  field.ExpectMap(
      {"tolerance", "min_points", "max_points", "max_clusters", "small"});
  const YamlField small = field.Child("small");
  if (small.IsDefined()) {
    small.ExpectMap({"enclose", "noise_points", "noise_extent"});
    const YamlField enclose = small.Child("enclose");
    if (enclose.IsDefined()) config->enclose_small = enclose.Boolean();
    const YamlField points = small.Child("noise_points");
    if (points.IsDefined()) config->noise_points = IntegerAtLeast(points, 1);
    const YamlField extent = small.Child("noise_extent");
    if (extent.IsDefined()) config->noise_extent = extent.NumberAtLeast(0.0);
  }
  const YamlField tolerance = field.Child("tolerance");
  if (tolerance.IsDefined()) config->tolerance = tolerance.NumberAbove(0.0);
  const YamlField min_points = field.Child("min_points");
  if (min_points.IsDefined()) {
    config->min_points = IntegerAtLeast(min_points, 1);
  }
  const YamlField max_points = field.Child("max_points");
  if (max_points.IsDefined()) {
    config->max_points = IntegerAtLeast(max_points, 1);
  }
  const YamlField max_clusters = field.Child("max_clusters");
  if (max_clusters.IsDefined()) {
    config->max_clusters = IntegerAtLeast(max_clusters, 1);
  }
}

void ReadSuperquadric(const YamlField& field, SuperquadricFitOptions* o) {
  field.ExpectMap({"max_iterations", "function_tolerance",
                   "parameter_tolerance", "max_fit_points",
                   "axis_probe_iterations", "axis_probe_points", "try_all_axes",
                   "loss_scale", "size_weight", "eps_min", "eps_max",
                   "max_axis_ratio", "tighten_evaluations"});
  const YamlField iterations = field.Child("max_iterations");
  if (iterations.IsDefined()) o->max_iterations = IntegerAtLeast(iterations, 1);
  const YamlField tolerance = field.Child("function_tolerance");
  if (tolerance.IsDefined()) {
    o->function_tolerance = NumberOpen(tolerance, 0.0, 1.0);
  }
  const YamlField parameter = field.Child("parameter_tolerance");
  if (parameter.IsDefined()) {
    o->parameter_tolerance = NumberOpen(parameter, 0.0, 1.0);
  }
  const YamlField fit_points = field.Child("max_fit_points");
  if (fit_points.IsDefined()) {
    o->max_fit_points = IntegerAtLeast(fit_points, 20);
  }
  const YamlField probe_iterations = field.Child("axis_probe_iterations");
  if (probe_iterations.IsDefined()) {
    o->axis_probe_iterations = IntegerAtLeast(probe_iterations, 0);
  }
  const YamlField probe_points = field.Child("axis_probe_points");
  if (probe_points.IsDefined()) {
    o->axis_probe_points = IntegerAtLeast(probe_points, 20);
  }
  const YamlField all_axes = field.Child("try_all_axes");
  if (all_axes.IsDefined()) o->try_all_axes = all_axes.Boolean();
  const YamlField loss = field.Child("loss_scale");
  if (loss.IsDefined()) o->loss_scale = loss.NumberAbove(0.0);
  const YamlField size_weight = field.Child("size_weight");
  if (size_weight.IsDefined()) o->size_weight = size_weight.NumberAtLeast(0.0);
  const YamlField tighten = field.Child("tighten_evaluations");
  if (tighten.IsDefined()) {
    o->tighten_evaluations = IntegerAtLeast(tighten, 20);
  }
  const YamlField eps_min = field.Child("eps_min");
  if (eps_min.IsDefined()) {
    o->eps_min = NumberIn(eps_min, kSuperquadricEpsMin, kSuperquadricEpsMax);
  }
  const YamlField eps_max = field.Child("eps_max");
  if (eps_max.IsDefined()) {
    o->eps_max = NumberIn(eps_max, kSuperquadricEpsMin, kSuperquadricEpsMax);
  }
  const YamlField axis_ratio = field.Child("max_axis_ratio");
  if (axis_ratio.IsDefined()) o->max_axis_ratio = axis_ratio.NumberAbove(1.0);
}

void ReadObjectOutliers(const YamlField& field, ObjectOutlierOptions* o) {
  field.ExpectMap({"enabled", "residual_ratio", "min_residual", "link_ratio",
                   "min_neighbours", "min_group_points", "min_points"});
  const YamlField enabled = field.Child("enabled");
  if (enabled.IsDefined()) o->enabled = enabled.Boolean();
  const YamlField residual = field.Child("residual_ratio");
  if (residual.IsDefined()) o->residual_ratio = residual.NumberAbove(0.0);
  const YamlField min_residual = field.Child("min_residual");
  if (min_residual.IsDefined()) {
    o->min_residual = min_residual.NumberAtLeast(0.0);
  }
  const YamlField link = field.Child("link_ratio");
  if (link.IsDefined()) o->link_ratio = link.NumberAbove(0.0);
  const YamlField neighbours = field.Child("min_neighbours");
  if (neighbours.IsDefined()) {
    o->min_neighbours = IntegerAtLeast(neighbours, 1);
  }
  const YamlField group = field.Child("min_group_points");
  if (group.IsDefined()) o->min_group_points = IntegerAtLeast(group, 1);
  const YamlField points = field.Child("min_points");
  if (points.IsDefined()) o->min_points = IntegerAtLeast(points, 1);
}

void ReadDecomposition(const YamlField& field, DecompositionOptions* o) {
  field.ExpectMap({"max_parts", "min_gain", "overlap_ratio", "min_part_points",
                   "positions", "face_normals", "max_search_points"});
  const YamlField parts = field.Child("max_parts");
  if (parts.IsDefined()) {
    o->max_parts = parts.IntegerIn(1, kMaxDecompositionParts);
  }
  const YamlField gain = field.Child("min_gain");
  if (gain.IsDefined()) o->min_gain = NumberOpen(gain, 0.0, 1.0);
  const YamlField overlap = field.Child("overlap_ratio");
  if (overlap.IsDefined()) o->overlap_ratio = overlap.NumberAtLeast(0.0);
  const YamlField points = field.Child("min_part_points");
  if (points.IsDefined()) o->min_part_points = IntegerAtLeast(points, 4);
  const YamlField positions = field.Child("positions");
  if (positions.IsDefined()) o->positions = IntegerAtLeast(positions, 1);
  const YamlField normals = field.Child("face_normals");
  if (normals.IsDefined()) o->face_normals = IntegerAtLeast(normals, 0);
  const YamlField search = field.Child("max_search_points");
  if (search.IsDefined()) o->max_search_points = IntegerAtLeast(search, 20);
}

void ReadFit(const YamlField& field, FitConfig* config) {
  field.ExpectMap({"noise_margin", "max_volume_ratio", "superquadric_factor",
                   "flat_ratio", "collinear_ratio", "min_thickness",
                   "min_points", "polytope_smoothing", "partial_view", "hull",
                   "superquadric", "outliers", "decomposition"});
  const YamlField decomposition = field.Child("decomposition");
  if (decomposition.IsDefined()) {
    ReadDecomposition(decomposition, &config->decomposition);
  }
  const YamlField outliers = field.Child("outliers");
  if (outliers.IsDefined()) ReadObjectOutliers(outliers, &config->outliers);
  EnvelopeOptions& e = config->envelope;
  const YamlField margin = field.Child("noise_margin");
  if (margin.IsDefined()) e.noise_margin = margin.NumberAtLeast(0.0);
  const YamlField ratio = field.Child("max_volume_ratio");
  if (ratio.IsDefined()) e.max_volume_ratio = ratio.NumberAbove(1.0);
  const YamlField factor = field.Child("superquadric_factor");
  if (factor.IsDefined()) e.superquadric_factor = factor.NumberAtLeast(1.0);
  const YamlField flat = field.Child("flat_ratio");
  if (flat.IsDefined()) e.flat_ratio = NumberBelow(flat, 0.0, 1.0);
  const YamlField collinear = field.Child("collinear_ratio");
  if (collinear.IsDefined()) {
    e.collinear_ratio = NumberBelow(collinear, 0.0, 1.0);
  }
  const YamlField thickness = field.Child("min_thickness");
  if (thickness.IsDefined()) e.min_thickness = thickness.NumberAbove(0.0);
  const YamlField min_points = field.Child("min_points");
  if (min_points.IsDefined()) e.min_points = IntegerAtLeast(min_points, 1);
  const YamlField smoothing = field.Child("polytope_smoothing");
  if (smoothing.IsDefined()) {
    e.polytope_smoothing = NumberIn(smoothing, kMinPolytopeSmoothing, 1.0);
  }
  const YamlField partial = field.Child("partial_view");
  if (partial.IsDefined()) {
    partial.ExpectMap({"enabled", "min_depth_ratio", "extend_to_support_plane",
                       "size_weight", "detect_full_view"});
    const YamlField detect = partial.Child("detect_full_view");
    if (detect.IsDefined()) config->detect_full_view = detect.Boolean();
    const YamlField partial_size = partial.Child("size_weight");
    if (partial_size.IsDefined()) {
      e.partial_view_size_weight = partial_size.NumberAtLeast(0.0);
    }
    const YamlField enabled = partial.Child("enabled");
    if (enabled.IsDefined()) e.partial_view.enabled = enabled.Boolean();
    const YamlField depth = partial.Child("min_depth_ratio");
    if (depth.IsDefined()) {
      e.partial_view.min_depth_ratio = depth.NumberAtLeast(0.0);
    }
    const YamlField extend = partial.Child("extend_to_support_plane");
    if (extend.IsDefined()) {
      e.partial_view.extend_to_support_plane = extend.Boolean();
    }
  }
  const YamlField hull = field.Child("hull");
  if (hull.IsDefined()) {
    hull.ExpectMap({"merge_angle_deg", "max_planes"});
    const YamlField angle = hull.Child("merge_angle_deg");
    if (angle.IsDefined()) e.hull.merge_angle_deg = NumberIn(angle, 0.0, 30.0);
    const YamlField planes = hull.Child("max_planes");
    if (planes.IsDefined()) {
      e.hull.max_planes = IntegerAtLeast(planes, 0);
      if (e.hull.max_planes > 0 && e.hull.max_planes < 4) {
        planes.Fail("must be 0 (no limit) or >= 4, got " +
                    std::to_string(e.hull.max_planes));
      }
    }
  }
  const YamlField superquadric = field.Child("superquadric");
  if (superquadric.IsDefined()) ReadSuperquadric(superquadric, &e.superquadric);
}

void ReadOrganized(const YamlField& field, OrganizedConfig* config) {
  field.ExpectMap({"enabled", "block_size", "max_block_size", "normal_window",
                   "normal_angle_deg", "min_plane_extent", "axial_noise",
                   "threads"});
  const YamlField enabled = field.Child("enabled");
  if (enabled.IsDefined()) config->enabled = enabled.Boolean();
  const YamlField block = field.Child("block_size");
  if (block.IsDefined()) config->block_size = IntegerAtLeast(block, 0);
  const YamlField max_block = field.Child("max_block_size");
  if (max_block.IsDefined()) {
    config->max_block_size = IntegerAtLeast(max_block, 1);
  }
  const YamlField window = field.Child("normal_window");
  if (window.IsDefined()) config->normal_window = window.NumberAbove(0.0);
  const YamlField angle = field.Child("normal_angle_deg");
  if (angle.IsDefined()) config->normal_angle_deg = NumberOpen(angle, 0, 90);
  const YamlField extent = field.Child("min_plane_extent");
  if (extent.IsDefined()) config->min_plane_extent = extent.NumberAbove(0.0);
  const YamlField noise = field.Child("axial_noise");
  if (noise.IsDefined()) {
    const Eigen::VectorXd ab = noise.Vector(2);
    for (int i = 0; i < 2; ++i) {
      if (!(ab[i] >= 0.0)) {
        noise.Element(i).Fail("must be >= 0, got " + FormatNumber(ab[i]));
      }
    }
    config->axial_noise = ab;
  }
  const YamlField threads = field.Child("threads");
  if (threads.IsDefined()) config->threads = IntegerAtLeast(threads, 1);
}

}  // namespace

const char* ToString(ObjectRegion region) {
  switch (region) {
    case ObjectRegion::kAll:
      return "all";
    case ObjectRegion::kAbove:
      return "above";
    case ObjectRegion::kAboveFootprint:
      return "above_footprint";
  }
  return "all";
}

bool FilterConfig::IsValid(std::string* why) const {
  Checker check(why);
  if (crop_box) {
    for (int i = 0; i < 3; ++i) {
      const std::string index = "[" + std::to_string(i) + "]";
      const double lo = crop_box->min[i];
      const double hi = crop_box->max[i];
      check.Require(std::isfinite(lo), "filter.crop_box.min" + index,
                    "must be finite, got " + FormatNumber(lo));
      check.Require(std::isfinite(hi) && hi > lo, "filter.crop_box.max" + index,
                    "must be finite and > min" + index + " = " +
                        FormatNumber(lo) + ", got " + FormatNumber(hi));
    }
  }
  check.AtLeast(voxel_size, 0.0, "filter.voxel_size");
  check.AtLeast(outlier_neighbours, 1, "filter.outliers.neighbours");
  check.Above(outlier_std_ratio, 0.0, "filter.outliers.std_ratio");
  return check.ok();
}

bool PlaneConfig::IsValid(std::string* why) const {
  Checker check(why);
  check.Above(distance_threshold, 0.0, "plane.distance_threshold");
  check.AtLeast(max_iterations, 1, "plane.max_iterations");
  check.Require(probability > 0 && probability < 1, "plane.probability",
                "must be in (0, 1), got " + FormatNumber(probability));
  check.AtLeast(min_inliers, 3, "plane.min_inliers");
  check.AtLeast(max_attempts, 1, "plane.max_attempts");
  if (up) {
    check.Require(up->allFinite() && up->norm() > 0, "plane.up",
                  "must be finite and non-zero");
  }
  check.Within(max_tilt_deg, 1e-300, 90.0, "plane.max_tilt_deg");
  check.Within(max_behind_fraction, 0.0, 1.0, "plane.max_behind_fraction");
  check.AtLeast(footprint_margin, 0.0, "plane.footprint_margin");
  check.AtLeast(fragment_bands, 0.0, "plane.fragment_bands");
  check.Above(envelope.thickness, 0.0, "plane.envelope.thickness");
  check.Above(envelope.in_plane_power, 0.5, "plane.envelope.in_plane_power");
  check.Above(envelope.across_power, 0.5, "plane.envelope.across_power");
  check.AtLeast(envelope.margin, 0.0, "plane.envelope.margin");
  return check.ok();
}

bool ClusteringConfig::IsValid(std::string* why) const {
  Checker check(why);
  check.Above(tolerance, 0.0, "clustering.tolerance");
  check.AtLeast(min_points, 1, "clustering.min_points");
  check.Require(
      max_points >= min_points, "clustering.max_points",
      "must be >= clustering.min_points = " + std::to_string(min_points) +
          ", got " + std::to_string(max_points));
  check.AtLeast(max_clusters, 1, "clustering.max_clusters");
  check.AtLeast(noise_points, 1, "clustering.small.noise_points");
  check.AtLeast(noise_extent, 0.0, "clustering.small.noise_extent");
  return check.ok();
}

bool OrganizedConfig::IsValid(std::string* why) const {
  Checker check(why);
  check.AtLeast(block_size, 0, "organized.block_size");
  check.AtLeast(max_block_size, 1, "organized.max_block_size");
  check.Above(normal_window, 0.0, "organized.normal_window");
  check.Require(std::isfinite(normal_angle_deg) && normal_angle_deg > 0 &&
                    normal_angle_deg < 90,
                "organized.normal_angle_deg",
                "must be in (0, 90), got " + FormatNumber(normal_angle_deg));
  check.Above(min_plane_extent, 0.0, "organized.min_plane_extent");
  check.AtLeast(axial_noise[0], 0.0, "organized.axial_noise[0]");
  check.AtLeast(axial_noise[1], 0.0, "organized.axial_noise[1]");
  check.AtLeast(threads, 1, "organized.threads");
  return check.ok();
}

bool FitConfig::IsValid(std::string* why) const {
  Checker check(why);
  std::string problem;
  check.Require(envelope.IsValid(&problem), "fit", problem);
  check.Require(view_mode.IsValid(&problem), "fit.view_mode", problem);
  check.Require(outliers.IsValid(&problem), "fit.outliers", problem);
  check.Require(decomposition.IsValid(&problem), "fit.decomposition", problem);
  return check.ok();
}

bool PerceptionConfig::IsValid(std::string* why) const {
  return filter.IsValid(why) && plane.IsValid(why) && clustering.IsValid(why) &&
         fit.IsValid(why) && organized.IsValid(why);
}

PerceptionConfig ParsePerceptionConfig(const std::string& yaml_text,
                                       const std::string& source_name) {
  const YamlField root(ParseYamlDocument(yaml_text, source_name), source_name,
                       "");
  PerceptionConfig config;
  if (!root.IsDefined() || root.node().IsNull()) return config;  // empty
  root.ExpectMap(
      {"version", "filter", "plane", "clustering", "fit", "organized"});
  const YamlField version = root.Child("version");
  if (version.IsDefined() && version.Integer() != 1) {
    version.Fail("unsupported version " + version.String() + " (expected 1)");
  }
  const YamlField filter = root.Child("filter");
  if (filter.IsDefined()) ReadFilter(filter, &config.filter);
  const YamlField plane = root.Child("plane");
  if (plane.IsDefined()) ReadPlane(plane, &config.plane);
  const YamlField clustering = root.Child("clustering");
  if (clustering.IsDefined()) {
    ReadClustering(clustering, &config.clustering);
  }
  const YamlField fit = root.Child("fit");
  if (fit.IsDefined()) ReadFit(fit, &config.fit);
  const YamlField organized = root.Child("organized");
  if (organized.IsDefined()) ReadOrganized(organized, &config.organized);
  // Checks that involve several keys (e.g. eps_min < eps_max).
  std::string why;
  if (!config.IsValid(&why)) FailAt(root, why);
  return config;
}

PerceptionConfig LoadPerceptionConfig(const std::string& path) {
  std::string text;
  try {
    text = ReadTextFile(path);
  } catch (const InputError& e) {
    throw YamlError(e.file(), e.field(), e.problem());
  }
  // A file named on purpose but empty (or only comments) is a mistake, not
  // a request for the defaults: `{}` asks for those.
  const YamlField root(ParseYamlDocument(text, path), path, "");
  if (!root.IsDefined() || root.node().IsNull()) {
    root.Fail(
        "must be a mapping, got nothing ({} selects the built-in "
        "defaults)");
  }
  return ParsePerceptionConfig(text, path);
}

}  // namespace dsavoid
