// The option checks of the perception stage (the IsValid of every options
// struct that a perception config or `fit --single` fills in). They need
// only the option structs, which are plain (Eigen and core): kept apart from
// the fitting code, which needs PCL, CGAL and Ceres, so a program that only
// reads and checks options (the perception_config fuzz target,
// tests/fuzz/) links them without those libraries.

#include <cmath>
#include <sstream>
#include <string>

#include "dsavoid/core/polytope.h"
#include "dsavoid/core/superquadric.h"
#include "dsavoid/perception/convex_decomposition.h"
#include "dsavoid/perception/convex_hull.h"
#include "dsavoid/perception/envelope_fit.h"
#include "dsavoid/perception/single_object.h"
#include "dsavoid/perception/superquadric_fit.h"
#include "dsavoid/perception/view_mode.h"

namespace dsavoid {

bool ConvexHullOptions::IsValid(std::string* why) const {
  std::ostringstream out;
  if (!(std::isfinite(merge_angle_deg) && merge_angle_deg >= 0 &&
        merge_angle_deg <= 30)) {
    out << "merge_angle_deg must be in [0, 30], got " << merge_angle_deg;
  } else if (max_planes != 0 && max_planes < 4) {
    out << "max_planes must be 0 (no limit) or >= 4, got " << max_planes;
  } else {
    return true;
  }
  if (why != nullptr) *why = out.str();
  return false;
}

bool SuperquadricFitOptions::IsValid(std::string* why) const {
  std::ostringstream out;
  if (max_iterations < 1) {
    out << "max_iterations must be >= 1, got " << max_iterations;
  } else if (!(function_tolerance > 0 && function_tolerance < 1)) {
    out << "function_tolerance must be in (0, 1), got " << function_tolerance;
  } else if (!(parameter_tolerance > 0 && parameter_tolerance < 1)) {
    out << "parameter_tolerance must be in (0, 1), got " << parameter_tolerance;
  } else if (max_fit_points < 20) {
    out << "max_fit_points must be >= 20, got " << max_fit_points;
  } else if (axis_probe_iterations < 0) {
    out << "axis_probe_iterations must be >= 0, got " << axis_probe_iterations;
  } else if (axis_probe_points < 20) {
    out << "axis_probe_points must be >= 20, got " << axis_probe_points;
  } else if (!(std::isfinite(loss_scale) && loss_scale > 0)) {
    out << "loss_scale must be finite and > 0, got " << loss_scale;
  } else if (!(eps_min >= kSuperquadricEpsMin &&
               eps_max <= kSuperquadricEpsMax && eps_min < eps_max)) {
    out << "eps_min, eps_max must satisfy " << kSuperquadricEpsMin
        << " <= eps_min < eps_max <= " << kSuperquadricEpsMax << ", got "
        << eps_min << ", " << eps_max;
  } else if (!(std::isfinite(size_weight) && size_weight >= 0)) {
    out << "size_weight must be finite and >= 0, got " << size_weight;
  } else if (!(std::isfinite(max_axis_ratio) && max_axis_ratio > 1)) {
    out << "max_axis_ratio must be finite and > 1, got " << max_axis_ratio;
  } else if (!(std::isfinite(noise_margin) && noise_margin >= 0)) {
    out << "noise_margin must be finite and >= 0, got " << noise_margin;
  } else if (tighten_evaluations < 20) {
    out << "tighten_evaluations must be >= 20, got " << tighten_evaluations;
  } else {
    return true;
  }
  if (why != nullptr) *why = out.str();
  return false;
}

bool PartialViewOptions::IsValid(std::string* why) const {
  std::ostringstream out;
  if (!viewpoint_C.allFinite()) {
    out << "viewpoint must be finite";
  } else if (!(std::isfinite(min_depth_ratio) && min_depth_ratio >= 0)) {
    out << "min_depth_ratio must be finite and >= 0, got " << min_depth_ratio;
  } else if (!(std::isfinite(ray_depth_ratio) && ray_depth_ratio > 0)) {
    out << "ray_depth_ratio must be finite and > 0, got " << ray_depth_ratio;
  } else if (!(std::isfinite(back_depth) && back_depth >= 0)) {
    out << "back_depth must be finite and >= 0, got " << back_depth;
  } else if (back_depth > 0 && !(back_axis_C.allFinite() &&
                                 std::abs(back_axis_C.norm() - 1.0) < 1e-6)) {
    out << "back_axis must be finite and of unit length with a back_depth, "
           "got "
        << back_axis_C.transpose();
  } else if (extend_to_support_plane &&
             !(support_plane_C.allFinite() &&
               std::abs(support_plane_C.head<3>().norm() - 1.0) < 1e-6)) {
    out << "support_plane must be finite with a unit normal, got "
        << support_plane_C.transpose();
  } else {
    return true;
  }
  if (why != nullptr) *why = out.str();
  return false;
}

bool EnvelopeOptions::IsValid(std::string* why) const {
  std::string inner;
  std::ostringstream out;
  if (!superquadric.IsValid(&inner)) {
    out << "superquadric: " << inner;
  } else if (!hull.IsValid(&inner)) {
    out << "hull: " << inner;
  } else if (!partial_view.IsValid(&inner)) {
    out << "partial_view: " << inner;
  } else if (!(std::isfinite(noise_margin) && noise_margin >= 0)) {
    out << "noise_margin must be finite and >= 0, got " << noise_margin;
  } else if (!(std::isfinite(max_volume_ratio) && max_volume_ratio > 1)) {
    out << "max_volume_ratio must be finite and > 1, got " << max_volume_ratio;
  } else if (!(std::isfinite(superquadric_factor) &&
               superquadric_factor >= 1)) {
    out << "superquadric_factor must be finite and >= 1, got "
        << superquadric_factor;
  } else if (!(flat_ratio >= 0 && flat_ratio < 1)) {
    out << "flat_ratio must be in [0, 1), got " << flat_ratio;
  } else if (!(collinear_ratio >= 0 && collinear_ratio < 1)) {
    out << "collinear_ratio must be in [0, 1), got " << collinear_ratio;
  } else if (!(std::isfinite(min_thickness) && min_thickness > 0)) {
    out << "min_thickness must be finite and > 0, got " << min_thickness;
  } else if (!(std::isfinite(partial_view_size_weight) &&
               partial_view_size_weight >= 0)) {
    out << "partial_view_size_weight must be finite and >= 0, got "
        << partial_view_size_weight;
  } else if (min_points < 1) {
    out << "min_points must be >= 1, got " << min_points;
  } else if (!(polytope_smoothing >= kMinPolytopeSmoothing &&
               polytope_smoothing <= 1)) {
    out << "polytope_smoothing must be in [" << kMinPolytopeSmoothing
        << ", 1], got " << polytope_smoothing;
  } else {
    return true;
  }
  if (why != nullptr) *why = out.str();
  return false;
}

bool ViewModeOptions::IsValid(std::string* why) const {
  std::ostringstream out;
  if (!(full_view_fraction > 0 && full_view_fraction < 1)) {
    out << "full_view_fraction must be in (0, 1), got " << full_view_fraction;
  } else if (!(std::isfinite(occlusion_margin_ratio) &&
               occlusion_margin_ratio >= 0)) {
    out << "occlusion_margin_ratio must be finite and >= 0, got "
        << occlusion_margin_ratio;
  } else if (points_per_cell < 1) {
    out << "points_per_cell must be >= 1, got " << points_per_cell;
  } else {
    return true;
  }
  if (why != nullptr) *why = out.str();
  return false;
}

bool ObjectOutlierOptions::IsValid(std::string* why) const {
  std::ostringstream out;
  std::string inner;
  if (!(std::isfinite(residual_ratio) && residual_ratio > 0)) {
    out << "residual_ratio must be finite and > 0, got " << residual_ratio;
  } else if (!(std::isfinite(min_residual) && min_residual >= 0)) {
    out << "min_residual must be finite and >= 0, got " << min_residual;
  } else if (!(std::isfinite(link_ratio) && link_ratio > 0)) {
    out << "link_ratio must be finite and > 0, got " << link_ratio;
  } else if (face_candidates < 1 || face_candidates > 100) {
    out << "face_candidates must be in [1, 100], got " << face_candidates;
  } else if (face_support < 0 || face_support > face_candidates) {
    out << "face_support must be in [0, face_candidates], got " << face_support;
  } else if (!(std::isfinite(face_radius_ratio) && face_radius_ratio >= 1)) {
    out << "face_radius_ratio must be finite and >= 1, got "
        << face_radius_ratio;
  } else if (min_neighbours < 1) {
    out << "min_neighbours must be >= 1, got " << min_neighbours;
  } else if (min_group_points < 1) {
    out << "min_group_points must be >= 1, got " << min_group_points;
  } else if (min_points < 1) {
    out << "min_points must be >= 1, got " << min_points;
  } else if (!fit.IsValid(&inner)) {
    out << "fit: " << inner;
  } else {
    return true;
  }
  if (why != nullptr) *why = out.str();
  return false;
}

bool SingleObjectOptions::IsValid(std::string* why) const {
  std::ostringstream out;
  std::string inner;
  if (!viewpoint_C.allFinite()) {
    out << "viewpoint must be finite";
  } else if (!view_mode.IsValid(&inner)) {
    out << "view_mode: " << inner;
  } else if (!outliers.IsValid(&inner)) {
    out << "outliers: " << inner;
  } else if (!envelope.IsValid(&inner)) {
    out << "envelope: " << inner;
  } else if (!(std::isfinite(near_envelope_ratio) &&
               near_envelope_ratio >= 0)) {
    out << "near_envelope_ratio must be finite and >= 0, got "
        << near_envelope_ratio;
  } else if (near_envelope_rounds < 0 || near_envelope_rounds > 100) {
    out << "near_envelope_rounds must be in [0, 100], got "
        << near_envelope_rounds;
  } else {
    return true;
  }
  if (why != nullptr) *why = out.str();
  return false;
}

bool DecompositionOptions::IsValid(std::string* why) const {
  std::ostringstream out;
  if (max_parts < 1 || max_parts > kMaxDecompositionParts) {
    out << "max_parts must be in [1, " << kMaxDecompositionParts << "], got "
        << max_parts;
  } else if (!(std::isfinite(min_gain) && min_gain > 0 && min_gain < 1)) {
    out << "min_gain must be in (0, 1), got " << min_gain;
  } else if (!(std::isfinite(overlap_ratio) && overlap_ratio >= 0)) {
    out << "overlap_ratio must be >= 0, got " << overlap_ratio;
  } else if (min_part_points < 4) {
    out << "min_part_points must be >= 4, got " << min_part_points;
  } else if (positions < 1) {
    out << "positions must be >= 1, got " << positions;
  } else if (face_normals < 0) {
    out << "face_normals must be >= 0, got " << face_normals;
  } else if (max_search_points < 20) {
    out << "max_search_points must be >= 20, got " << max_search_points;
  } else {
    return true;
  }
  if (why != nullptr) *why = out.str();
  return false;
}

}  // namespace dsavoid
