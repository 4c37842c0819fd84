#include "dsavoid/perception/perception_config.h"

#include <cmath>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/temp_dir.h"
#include "dsavoid/io/yaml_error.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;

std::string ErrorOf(const std::string& yaml) {
  try {
    ParsePerceptionConfig(yaml, "p.yaml");
  } catch (const YamlError& e) {
    return e.what();
  }
  return "";
}

TEST(PerceptionConfigTest, EmptyDocumentGivesTheDefaults) {
  const PerceptionConfig config = ParsePerceptionConfig("", "p.yaml");
  EXPECT_TRUE(config.IsValid(nullptr));
  EXPECT_FALSE(config.filter.crop_box.has_value());
  EXPECT_EQ(config.filter.voxel_size, FilterConfig{}.voxel_size);
  EXPECT_EQ(config.plane.objects, ObjectRegion::kAboveFootprint);
}

// A config file named on purpose but empty is an error (`{}` is the way to
// ask for the defaults).
TEST(PerceptionConfigTest, EmptyFileIsAnError) {
  const testing::TempDir dir;
  for (const char* text : {"", "# only a comment\n"}) {
    const std::string path = dir.Write("empty.yaml", text);
    EXPECT_THAT([&] { LoadPerceptionConfig(path); },
                ::testing::ThrowsMessage<YamlError>(::testing::HasSubstr(
                    path + ": (document): must be a mapping, got nothing")));
  }
  const std::string path = dir.Write("defaults.yaml", "{}\n");
  EXPECT_TRUE(LoadPerceptionConfig(path).IsValid(nullptr));
}

// The shipped configs/perception.yaml documents the built-in defaults: it
// must parse to exactly them.
TEST(PerceptionConfigTest, ShippedFileEqualsTheDefaults) {
  const PerceptionConfig file = LoadPerceptionConfig(
      std::string(DSAVOID_SOURCE_DIR) + "/configs/perception.yaml");
  const PerceptionConfig d;
  EXPECT_EQ(file.filter.crop_box.has_value(), d.filter.crop_box.has_value());
  EXPECT_EQ(file.filter.voxel_size, d.filter.voxel_size);
  EXPECT_EQ(file.filter.outlier_removal, d.filter.outlier_removal);
  EXPECT_EQ(file.filter.outlier_neighbours, d.filter.outlier_neighbours);
  EXPECT_EQ(file.filter.outlier_std_ratio, d.filter.outlier_std_ratio);
  EXPECT_EQ(file.plane.enabled, d.plane.enabled);
  EXPECT_EQ(file.plane.distance_threshold, d.plane.distance_threshold);
  EXPECT_EQ(file.plane.max_iterations, d.plane.max_iterations);
  EXPECT_EQ(file.plane.probability, d.plane.probability);
  EXPECT_EQ(file.plane.min_inliers, d.plane.min_inliers);
  EXPECT_EQ(file.plane.max_attempts, d.plane.max_attempts);
  EXPECT_EQ(file.plane.up.has_value(), d.plane.up.has_value());
  EXPECT_EQ(file.plane.max_tilt_deg, d.plane.max_tilt_deg);
  EXPECT_EQ(file.plane.max_behind_fraction, d.plane.max_behind_fraction);
  EXPECT_EQ(file.plane.objects, d.plane.objects);
  EXPECT_EQ(file.plane.footprint_margin, d.plane.footprint_margin);
  EXPECT_EQ(file.plane.fragment_bands, d.plane.fragment_bands);
  EXPECT_EQ(file.plane.envelope.thickness, d.plane.envelope.thickness);
  EXPECT_EQ(file.plane.envelope.in_plane_power,
            d.plane.envelope.in_plane_power);
  EXPECT_EQ(file.plane.envelope.across_power, d.plane.envelope.across_power);
  EXPECT_EQ(file.plane.envelope.margin, d.plane.envelope.margin);
  EXPECT_EQ(file.fit.decomposition.max_parts, d.fit.decomposition.max_parts);
  EXPECT_EQ(file.fit.decomposition.min_gain, d.fit.decomposition.min_gain);
  EXPECT_EQ(file.fit.decomposition.overlap_ratio,
            d.fit.decomposition.overlap_ratio);
  EXPECT_EQ(file.fit.decomposition.min_part_points,
            d.fit.decomposition.min_part_points);
  EXPECT_EQ(file.fit.decomposition.positions, d.fit.decomposition.positions);
  EXPECT_EQ(file.fit.decomposition.face_normals,
            d.fit.decomposition.face_normals);
  EXPECT_EQ(file.fit.decomposition.max_search_points,
            d.fit.decomposition.max_search_points);
  EXPECT_EQ(file.organized.enabled, d.organized.enabled);
  EXPECT_EQ(file.organized.block_size, d.organized.block_size);
  EXPECT_EQ(file.organized.max_block_size, d.organized.max_block_size);
  EXPECT_EQ(file.organized.normal_window, d.organized.normal_window);
  EXPECT_EQ(file.organized.normal_angle_deg, d.organized.normal_angle_deg);
  EXPECT_EQ(file.organized.min_plane_extent, d.organized.min_plane_extent);
  EXPECT_EQ(file.organized.axial_noise, d.organized.axial_noise);
  EXPECT_EQ(file.organized.threads, d.organized.threads);
  EXPECT_EQ(file.clustering.tolerance, d.clustering.tolerance);
  EXPECT_EQ(file.clustering.min_points, d.clustering.min_points);
  EXPECT_EQ(file.clustering.max_points, d.clustering.max_points);
  EXPECT_EQ(file.clustering.max_clusters, d.clustering.max_clusters);
  const EnvelopeOptions& e = file.fit.envelope;
  const EnvelopeOptions& h = d.fit.envelope;
  EXPECT_EQ(e.noise_margin, h.noise_margin);
  EXPECT_EQ(e.max_volume_ratio, h.max_volume_ratio);
  EXPECT_EQ(e.superquadric_factor, h.superquadric_factor);
  EXPECT_EQ(e.flat_ratio, h.flat_ratio);
  EXPECT_EQ(e.collinear_ratio, h.collinear_ratio);
  EXPECT_EQ(e.min_thickness, h.min_thickness);
  EXPECT_EQ(e.min_points, h.min_points);
  EXPECT_EQ(e.polytope_smoothing, h.polytope_smoothing);
  EXPECT_EQ(e.partial_view.enabled, h.partial_view.enabled);
  EXPECT_TRUE(e.partial_view.enabled);
  EXPECT_EQ(e.partial_view.min_depth_ratio, h.partial_view.min_depth_ratio);
  EXPECT_EQ(e.partial_view.extend_to_support_plane,
            h.partial_view.extend_to_support_plane);
  EXPECT_EQ(e.hull.merge_angle_deg, h.hull.merge_angle_deg);
  EXPECT_EQ(e.hull.max_planes, h.hull.max_planes);
  const SuperquadricFitOptions& f = e.superquadric;
  const SuperquadricFitOptions& g = h.superquadric;
  EXPECT_EQ(f.max_iterations, g.max_iterations);
  EXPECT_EQ(f.function_tolerance, g.function_tolerance);
  EXPECT_EQ(f.parameter_tolerance, g.parameter_tolerance);
  EXPECT_EQ(f.max_fit_points, g.max_fit_points);
  EXPECT_EQ(f.axis_probe_iterations, g.axis_probe_iterations);
  EXPECT_EQ(f.axis_probe_points, g.axis_probe_points);
  EXPECT_EQ(f.try_all_axes, g.try_all_axes);
  EXPECT_EQ(f.loss_scale, g.loss_scale);
  EXPECT_EQ(f.eps_min, g.eps_min);
  EXPECT_EQ(f.eps_max, g.eps_max);
  EXPECT_EQ(f.max_axis_ratio, g.max_axis_ratio);
  EXPECT_EQ(f.size_weight, g.size_weight);
  EXPECT_EQ(f.tighten_evaluations, g.tighten_evaluations);
  EXPECT_EQ(e.partial_view_size_weight, h.partial_view_size_weight);
  EXPECT_EQ(file.clustering.enclose_small, d.clustering.enclose_small);
  EXPECT_EQ(file.clustering.noise_points, d.clustering.noise_points);
  EXPECT_EQ(file.clustering.noise_extent, d.clustering.noise_extent);
  EXPECT_EQ(file.fit.detect_full_view, d.fit.detect_full_view);
  const ObjectOutlierOptions& o = file.fit.outliers;
  const ObjectOutlierOptions& p = d.fit.outliers;
  EXPECT_FALSE(o.enabled);
  EXPECT_EQ(o.enabled, p.enabled);
  EXPECT_EQ(o.residual_ratio, p.residual_ratio);
  EXPECT_EQ(o.min_residual, p.min_residual);
  EXPECT_EQ(o.link_ratio, p.link_ratio);
  EXPECT_EQ(o.min_neighbours, p.min_neighbours);
  EXPECT_EQ(o.min_group_points, p.min_group_points);
  EXPECT_EQ(o.min_points, p.min_points);
}

TEST(PerceptionConfigTest, ReadsTheSingleObjectFields) {
  const PerceptionConfig c = ParsePerceptionConfig(R"(
clustering:
  small: {enclose: false, noise_points: 3, noise_extent: 0.01}
fit:
  partial_view: {detect_full_view: false}
  outliers: {enabled: true, residual_ratio: 5, min_residual: 0.05,
             link_ratio: 2, min_neighbours: 3, min_group_points: 7,
             min_points: 30}
)",
                                                   "p.yaml");
  EXPECT_FALSE(c.clustering.enclose_small);
  EXPECT_EQ(c.clustering.noise_points, 3);
  EXPECT_EQ(c.clustering.noise_extent, 0.01);
  EXPECT_FALSE(c.fit.detect_full_view);
  EXPECT_TRUE(c.fit.outliers.enabled);
  EXPECT_EQ(c.fit.outliers.residual_ratio, 5.0);
  EXPECT_EQ(c.fit.outliers.min_residual, 0.05);
  EXPECT_EQ(c.fit.outliers.link_ratio, 2.0);
  EXPECT_EQ(c.fit.outliers.min_neighbours, 3);
  EXPECT_EQ(c.fit.outliers.min_group_points, 7);
  EXPECT_EQ(c.fit.outliers.min_points, 30);
  const auto fails = [](const std::string& text) {
    try {
      ParsePerceptionConfig(text, "p.yaml");
    } catch (const YamlError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(fails("clustering: {small: {noise_points: 0}}"),
              ::testing::HasSubstr("clustering.small.noise_points"));
  EXPECT_THAT(fails("clustering: {small: {noise_extent: -1}}"),
              ::testing::HasSubstr("clustering.small.noise_extent"));
  EXPECT_THAT(fails("clustering: {small: {typo: 1}}"),
              ::testing::HasSubstr("typo"));
  EXPECT_THAT(fails("fit: {outliers: {link_ratio: 0}}"),
              ::testing::HasSubstr("fit.outliers.link_ratio"));
  EXPECT_THAT(fails("fit: {outliers: {min_residual: .nan}}"),
              ::testing::HasSubstr("fit.outliers.min_residual"));
  EXPECT_THAT(fails("fit: {partial_view: {detect_full_view: 3}}"),
              ::testing::HasSubstr("fit.partial_view.detect_full_view"));
}

TEST(PerceptionConfigTest, ReadsEveryField) {
  const PerceptionConfig c = ParsePerceptionConfig(R"(
version: 1
filter:
  crop_box: {min: [-1, -2, 0], max: [1, 2, 1.5]}
  voxel_size: 0
  outliers: {enabled: false, neighbours: 8, std_ratio: 1.5}
plane:
  enabled: false
  distance_threshold: 0.02
  max_iterations: 50
  probability: 0.9
  min_inliers: 10
  max_attempts: 1
  up: [0, -2, 0]
  max_tilt_deg: 30
  max_behind_fraction: 0.5
  objects: all
  footprint_margin: 0
  fragment_bands: 1.5
  envelope: {thickness: 0.1, in_plane_power: 4, across_power: 1, margin: 0}
clustering: {tolerance: 0.05, min_points: 3, max_points: 30, max_clusters: 2}
fit:
  noise_margin: 0.003
  max_volume_ratio: 2.5
  superquadric_factor: 1.25
  flat_ratio: 0.1
  collinear_ratio: 0.2
  min_thickness: 0.004
  min_points: 9
  polytope_smoothing: 0.2
  partial_view: {enabled: false, min_depth_ratio: 0.5,
                 extend_to_support_plane: false, size_weight: 0.03}
  hull: {merge_angle_deg: 10, max_planes: 12}
  superquadric: {max_iterations: 7, function_tolerance: 0.001,
                 parameter_tolerance: 0.002, max_fit_points: 50,
                 axis_probe_iterations: 0, axis_probe_points: 30,
                 loss_scale: 0.1, eps_min: 0.2, eps_max: 1.5,
                 max_axis_ratio: 2.5, try_all_axes: true,
                 size_weight: 0.01, tighten_evaluations: 40}
)",
                                                   "p.yaml");
  ASSERT_TRUE(c.filter.crop_box.has_value());
  EXPECT_EQ(c.filter.crop_box->min, Eigen::Vector3d(-1, -2, 0));
  EXPECT_EQ(c.filter.crop_box->max, Eigen::Vector3d(1, 2, 1.5));
  EXPECT_EQ(c.filter.voxel_size, 0.0);
  EXPECT_FALSE(c.filter.outlier_removal);
  EXPECT_EQ(c.filter.outlier_neighbours, 8);
  EXPECT_EQ(c.filter.outlier_std_ratio, 1.5);
  EXPECT_FALSE(c.plane.enabled);
  EXPECT_EQ(c.plane.distance_threshold, 0.02);
  EXPECT_EQ(c.plane.max_iterations, 50);
  EXPECT_EQ(c.plane.probability, 0.9);
  EXPECT_EQ(c.plane.min_inliers, 10);
  EXPECT_EQ(c.plane.max_attempts, 1);
  ASSERT_TRUE(c.plane.up.has_value());
  EXPECT_EQ(*c.plane.up, Eigen::Vector3d(0, -2, 0));
  EXPECT_EQ(c.plane.max_tilt_deg, 30.0);
  EXPECT_EQ(c.plane.max_behind_fraction, 0.5);
  EXPECT_EQ(c.plane.objects, ObjectRegion::kAll);
  EXPECT_EQ(c.plane.footprint_margin, 0.0);
  EXPECT_EQ(c.plane.fragment_bands, 1.5);
  EXPECT_EQ(c.plane.envelope.thickness, 0.1);
  EXPECT_EQ(c.plane.envelope.in_plane_power, 4.0);
  EXPECT_EQ(c.plane.envelope.across_power, 1.0);
  EXPECT_EQ(c.plane.envelope.margin, 0.0);
  EXPECT_EQ(c.clustering.tolerance, 0.05);
  EXPECT_EQ(c.clustering.min_points, 3);
  EXPECT_EQ(c.clustering.max_points, 30);
  EXPECT_EQ(c.clustering.max_clusters, 2);
  const EnvelopeOptions& e = c.fit.envelope;
  EXPECT_EQ(e.noise_margin, 0.003);
  EXPECT_EQ(e.max_volume_ratio, 2.5);
  EXPECT_EQ(e.superquadric_factor, 1.25);
  EXPECT_EQ(e.flat_ratio, 0.1);
  EXPECT_EQ(e.collinear_ratio, 0.2);
  EXPECT_EQ(e.min_thickness, 0.004);
  EXPECT_EQ(e.min_points, 9);
  EXPECT_EQ(e.polytope_smoothing, 0.2);
  EXPECT_FALSE(e.partial_view.enabled);
  EXPECT_EQ(e.partial_view.min_depth_ratio, 0.5);
  EXPECT_FALSE(e.partial_view.extend_to_support_plane);
  EXPECT_EQ(e.hull.merge_angle_deg, 10.0);
  EXPECT_EQ(e.hull.max_planes, 12);
  EXPECT_EQ(e.superquadric.max_iterations, 7);
  EXPECT_EQ(e.superquadric.function_tolerance, 0.001);
  EXPECT_EQ(e.superquadric.parameter_tolerance, 0.002);
  EXPECT_EQ(e.superquadric.max_fit_points, 50);
  EXPECT_EQ(e.superquadric.axis_probe_iterations, 0);
  EXPECT_EQ(e.superquadric.axis_probe_points, 30);
  EXPECT_EQ(e.superquadric.loss_scale, 0.1);
  EXPECT_EQ(e.superquadric.eps_min, 0.2);
  EXPECT_EQ(e.superquadric.eps_max, 1.5);
  EXPECT_EQ(e.superquadric.max_axis_ratio, 2.5);
  EXPECT_TRUE(e.superquadric.try_all_axes);
  EXPECT_EQ(e.superquadric.size_weight, 0.01);
  EXPECT_EQ(e.superquadric.tighten_evaluations, 40);
  EXPECT_EQ(e.partial_view_size_weight, 0.03);
  // crop_box: null removes the box.
  EXPECT_FALSE(ParsePerceptionConfig("filter: {crop_box: null}", "p.yaml")
                   .filter.crop_box.has_value());
  EXPECT_EQ(
      ParsePerceptionConfig("plane: {objects: above}", "p.yaml").plane.objects,
      ObjectRegion::kAbove);
}

TEST(PerceptionConfigTest, ErrorsNameTheFileAndTheField) {
  EXPECT_EQ(ErrorOf("filters: {}"),
            "p.yaml: filters: unknown key (expected one of: version, filter, "
            "plane, clustering, fit, organized)");
  EXPECT_EQ(ErrorOf("version: 2"),
            "p.yaml: version: unsupported version 2 (expected 1)");
  EXPECT_EQ(ErrorOf("filter: {voxel_size: -1}"),
            "p.yaml: filter.voxel_size: must be >= 0, got -1");
  EXPECT_EQ(ErrorOf("fit: {superquadric: {tighten_evaluations: 10}}"),
            "p.yaml: fit.superquadric.tighten_evaluations: must be >= 20, "
            "got 10");
  EXPECT_EQ(ErrorOf("fit: {partial_view: {size_weight: -0.1}}"),
            "p.yaml: fit.partial_view.size_weight: must be >= 0, got -0.1");
  EXPECT_EQ(ErrorOf("filter: {voxel_size: .nan}"),
            "p.yaml: filter.voxel_size: must be a finite number, got '.nan'");
  EXPECT_EQ(ErrorOf("filter: {crop_box: {min: [0, 0, 0], max: [1, 0, 1]}}"),
            "p.yaml: filter.crop_box.max[1]: must be > min[1] = 0, got 0");
  EXPECT_EQ(ErrorOf("filter: {crop_box: {min: [0, 0], max: [1, 1, 1]}}"),
            "p.yaml: filter.crop_box.min: must have 3 numbers, got 2");
  EXPECT_EQ(ErrorOf("filter: {outliers: {neighbours: 0}}"),
            "p.yaml: filter.outliers.neighbours: must be >= 1, got 0");
  EXPECT_EQ(ErrorOf("filter: {outliers: {neighbours: 2.5}}"),
            "p.yaml: filter.outliers.neighbours: must be an integer, got "
            "'2.5'");
  EXPECT_EQ(ErrorOf("filter: {outliers: {enabled: yes}}"),
            "p.yaml: filter.outliers.enabled: must be true or false, got "
            "'yes'");
  EXPECT_EQ(ErrorOf("plane: {distance_threshold: 0}"),
            "p.yaml: plane.distance_threshold: must be > 0, got 0");
  EXPECT_EQ(ErrorOf("plane: {probability: 1}"),
            "p.yaml: plane.probability: must be in (0, 1), got 1");
  EXPECT_EQ(ErrorOf("plane: {min_inliers: 2}"),
            "p.yaml: plane.min_inliers: must be >= 3, got 2");
  EXPECT_EQ(ErrorOf("plane: {max_attempts: 0}"),
            "p.yaml: plane.max_attempts: must be >= 1, got 0");
  EXPECT_EQ(ErrorOf("plane: {up: [0, 0, 0]}"),
            "p.yaml: plane.up: must not be the zero vector");
  EXPECT_EQ(ErrorOf("plane: {max_tilt_deg: 91}"),
            "p.yaml: plane.max_tilt_deg: must be <= 90, got 91");
  EXPECT_EQ(ErrorOf("plane: {max_behind_fraction: 1.5}"),
            "p.yaml: plane.max_behind_fraction: must be in [0, 1], got 1.5");
  EXPECT_EQ(ErrorOf("plane: {fragment_bands: -1}"),
            "p.yaml: plane.fragment_bands: must be >= 0, got -1");
  EXPECT_EQ(ErrorOf("plane: {fragment_bands: .nan}"),
            "p.yaml: plane.fragment_bands: must be a finite number, got "
            "'.nan'");
  EXPECT_EQ(ErrorOf("plane: {objects: below}"),
            "p.yaml: plane.objects: unknown value 'below' (expected one of: "
            "all, above, above_footprint)");
  EXPECT_EQ(ErrorOf("plane: {envelope: {in_plane_power: 0.5}}"),
            "p.yaml: plane.envelope.in_plane_power: must be > 0.5, got 0.5");
  EXPECT_EQ(ErrorOf("plane: {envelope: {depth: 1}}"),
            "p.yaml: plane.envelope.depth: unknown key (expected one of: "
            "thickness, in_plane_power, across_power, margin)");
  EXPECT_EQ(ErrorOf("clustering: {min_points: 10, max_points: 5}"),
            "p.yaml: clustering.max_points: must be >= clustering.min_points "
            "= 10, got 5");
  EXPECT_EQ(ErrorOf("fit: {superquadric: {eps_min: 0.05}}"),
            "p.yaml: fit.superquadric.eps_min: must be in [0.1, 1.9], got "
            "0.05");
  EXPECT_THAT(ErrorOf("fit: {superquadric: {eps_min: 1.5, eps_max: 1.2}}"),
              ::testing::StartsWith("p.yaml: fit: superquadric: eps_min"));
  EXPECT_EQ(ErrorOf("fit: {max_volume_ratio: 1}"),
            "p.yaml: fit.max_volume_ratio: must be > 1, got 1");
  EXPECT_THAT(
      ErrorOf("fit: {superquadric_factor: 0.5}"),
      ::testing::StartsWith("p.yaml: fit.superquadric_factor: must be"));
  EXPECT_EQ(ErrorOf("fit: {flat_ratio: 1}"),
            "p.yaml: fit.flat_ratio: must be in [0, 1), got 1");
  EXPECT_EQ(ErrorOf("fit: {hull: {merge_angle_deg: 45}}"),
            "p.yaml: fit.hull.merge_angle_deg: must be in [0, 30], got 45");
  EXPECT_EQ(ErrorOf("fit: {hull: {max_planes: 3}}"),
            "p.yaml: fit.hull.max_planes: must be 0 (no limit) or >= 4, got 3");
  EXPECT_EQ(ErrorOf("fit: {partial_view: {mirror: true}}"),
            "p.yaml: fit.partial_view.mirror: unknown key (expected one of: "
            "enabled, min_depth_ratio, extend_to_support_plane, "
            "size_weight, detect_full_view)");
  EXPECT_EQ(ErrorOf("fit: {superquadric: {noise_margin: 0.1}}"),
            "p.yaml: fit.superquadric.noise_margin: unknown key (expected "
            "one of: max_iterations, function_tolerance, "
            "parameter_tolerance, max_fit_points, axis_probe_iterations, "
            "axis_probe_points, try_all_axes, loss_scale, size_weight, "
            "eps_min, eps_max, max_axis_ratio, tighten_evaluations)");
  EXPECT_THAT(ErrorOf("plane: [1, 2"),
              ::testing::StartsWith("p.yaml: line 1, column"));
  EXPECT_EQ(ErrorOf("plane: {enabled: true, enabled: false}"),
            "p.yaml: plane.enabled: key given twice");
}

TEST(PerceptionConfigTest, DecompositionIsReadAndChecked) {
  EXPECT_EQ(PerceptionConfig{}.fit.decomposition.max_parts, 1);
  const PerceptionConfig c = ParsePerceptionConfig(R"(
fit:
  decomposition: {max_parts: 8, min_gain: 0.1, overlap_ratio: 2,
                  min_part_points: 40, positions: 10, face_normals: 2,
                  max_search_points: 500}
)",
                                                   "p.yaml");
  const DecompositionOptions& d = c.fit.decomposition;
  EXPECT_EQ(d.max_parts, 8);
  EXPECT_EQ(d.min_gain, 0.1);
  EXPECT_EQ(d.overlap_ratio, 2.0);
  EXPECT_EQ(d.min_part_points, 40);
  EXPECT_EQ(d.positions, 10);
  EXPECT_EQ(d.face_normals, 2);
  EXPECT_EQ(d.max_search_points, 500);
  EXPECT_THAT(ErrorOf("fit: {decomposition: {max_parts: 0}}"),
              HasSubstr("p.yaml: fit.decomposition.max_parts: must be "
                        "between 1 and 64, got 0"));
  EXPECT_THAT(ErrorOf("fit: {decomposition: {max_parts: 65}}"),
              HasSubstr("fit.decomposition.max_parts: must be between 1 and "
                        "64, got 65"));
  EXPECT_THAT(ErrorOf("fit: {decomposition: {max_parts: 2.5}}"),
              HasSubstr("p.yaml: fit.decomposition.max_parts"));
  EXPECT_THAT(ErrorOf("fit: {decomposition: {min_gain: 1}}"),
              HasSubstr("p.yaml: fit.decomposition.min_gain"));
  EXPECT_THAT(ErrorOf("fit: {decomposition: {overlap_ratio: .nan}}"),
              HasSubstr("p.yaml: fit.decomposition.overlap_ratio"));
  EXPECT_THAT(ErrorOf("fit: {decomposition: {min_part_points: 3}}"),
              HasSubstr("p.yaml: fit.decomposition.min_part_points"));
  EXPECT_THAT(ErrorOf("fit: {decomposition: {max_search_points: 19}}"),
              HasSubstr("p.yaml: fit.decomposition.max_search_points"));
  EXPECT_THAT(ErrorOf("fit: {decomposition: {parts: 2}}"),
              HasSubstr("p.yaml: fit.decomposition.parts"));
  PerceptionConfig bad;
  bad.fit.decomposition.max_parts = 0;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_EQ(why, "fit.decomposition: max_parts must be in [1, 64], got 0");
}

TEST(PerceptionConfigTest, MissingFile) {
  EXPECT_THAT([] { LoadPerceptionConfig("/no/such/perception.yaml"); },
              ::testing::ThrowsMessage<YamlError>(
                  ::testing::StartsWith("/no/such/perception.yaml: (file): ")));
}

TEST(PerceptionConfigTest, IsValidNamesTheField) {
  PerceptionConfig config;
  std::string why;
  config.clustering.tolerance = -1;
  EXPECT_FALSE(config.IsValid(&why));
  EXPECT_EQ(why, "clustering.tolerance: must be > 0, got -1");
  config = PerceptionConfig{};
  config.filter.crop_box = CropBox{};
  config.filter.crop_box->max.z() = -2;
  EXPECT_FALSE(config.IsValid(&why));
  EXPECT_EQ(why,
            "filter.crop_box.max[2]: must be finite and > min[2] = -1, "
            "got -2");
  config = PerceptionConfig{};
  config.plane.fragment_bands = std::nan("");
  EXPECT_FALSE(config.IsValid(&why));
  EXPECT_THAT(why, ::testing::StartsWith("plane.fragment_bands: must be"));
  config = PerceptionConfig{};
  config.fit.envelope.superquadric.max_iterations = 0;
  EXPECT_FALSE(config.IsValid(&why));
  EXPECT_THAT(why, ::testing::StartsWith("fit: superquadric: max_iterations"));
  EXPECT_TRUE(PerceptionConfig{}.IsValid(nullptr));
}

}  // namespace
TEST(PerceptionConfigTest, OrganizedSectionIsReadAndChecked) {
  const PerceptionConfig config = ParsePerceptionConfig(
      "organized: {enabled: false, block_size: 2, max_block_size: 3, "
      "normal_window: 0.02, normal_angle_deg: 10, min_plane_extent: 0.5, "
      "axial_noise: [0.001, 0], threads: 1}",
      "p.yaml");
  EXPECT_FALSE(config.organized.enabled);
  EXPECT_EQ(config.organized.block_size, 2);
  EXPECT_EQ(config.organized.max_block_size, 3);
  EXPECT_EQ(config.organized.normal_window, 0.02);
  EXPECT_EQ(config.organized.normal_angle_deg, 10.0);
  EXPECT_EQ(config.organized.min_plane_extent, 0.5);
  EXPECT_EQ(config.organized.axial_noise, Eigen::Vector2d(0.001, 0.0));
  EXPECT_EQ(config.organized.threads, 1);
  EXPECT_THAT(ErrorOf("organized: {block_size: -1}"),
              HasSubstr("organized.block_size"));
  EXPECT_THAT(ErrorOf("organized: {max_block_size: 0}"),
              HasSubstr("organized.max_block_size"));
  EXPECT_THAT(ErrorOf("organized: {normal_window: 0}"),
              HasSubstr("organized.normal_window"));
  EXPECT_THAT(ErrorOf("organized: {normal_angle_deg: 90}"),
              HasSubstr("organized.normal_angle_deg"));
  EXPECT_THAT(ErrorOf("organized: {min_plane_extent: .nan}"),
              HasSubstr("organized.min_plane_extent"));
  EXPECT_THAT(ErrorOf("organized: {axial_noise: [0.001, -1]}"),
              HasSubstr("organized.axial_noise"));
  EXPECT_THAT(ErrorOf("organized: {axial_noise: [0.001]}"),
              HasSubstr("organized.axial_noise"));
  EXPECT_THAT(ErrorOf("organized: {threads: 0}"),
              HasSubstr("organized.threads"));
  EXPECT_THAT(ErrorOf("organized: {blocks: 2}"), HasSubstr("blocks"));
  OrganizedConfig bad;
  bad.normal_angle_deg = 0.0;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("organized.normal_angle_deg"));
}

}  // namespace dsavoid
