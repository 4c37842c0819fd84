// The option checks of the perception stage (src/perception/
// perception_options.cc): every default is valid, each struct names its
// first bad field, and the nested structs prefix their field's name. The
// checks of single fields are also covered by each stage's own test
// (convex_hull_test, superquadric_fit_test, envelope_fit_test, ...).

#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "dsavoid/perception/convex_decomposition.h"
#include "dsavoid/perception/convex_hull.h"
#include "dsavoid/perception/envelope_fit.h"
#include "dsavoid/perception/single_object.h"
#include "dsavoid/perception/superquadric_fit.h"
#include "dsavoid/perception/view_mode.h"

namespace dsavoid {
namespace {

// The message of an invalid options struct ("(valid)" if it is valid).
template <typename Options>
std::string Why(const Options& options) {
  std::string why;
  if (options.IsValid(&why)) return "(valid)";
  EXPECT_FALSE(options.IsValid(nullptr));
  return why;
}

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

TEST(PerceptionOptionsTest, EveryDefaultIsValid) {
  EXPECT_EQ(Why(ConvexHullOptions{}), "(valid)");
  EXPECT_EQ(Why(SuperquadricFitOptions{}), "(valid)");
  EXPECT_EQ(Why(PartialViewOptions{}), "(valid)");
  EXPECT_EQ(Why(EnvelopeOptions{}), "(valid)");
  EXPECT_EQ(Why(ViewModeOptions{}), "(valid)");
  EXPECT_EQ(Why(ObjectOutlierOptions{}), "(valid)");
  EXPECT_EQ(Why(SingleObjectOptions{}), "(valid)");
  EXPECT_EQ(Why(DecompositionOptions{}), "(valid)");
}

TEST(PerceptionOptionsTest, LeafStructsNameTheirFirstBadField) {
  ViewModeOptions view;
  view.full_view_fraction = 1.0;
  EXPECT_EQ(Why(view), "full_view_fraction must be in (0, 1), got 1");
  PartialViewOptions partial;
  partial.viewpoint_C.x() = kNan;
  EXPECT_EQ(Why(partial), "viewpoint must be finite");
  partial = PartialViewOptions{};
  partial.ray_depth_ratio = 0;
  EXPECT_EQ(Why(partial), "ray_depth_ratio must be finite and > 0, got 0");
  partial = PartialViewOptions{};
  partial.back_depth = -1;
  EXPECT_EQ(Why(partial), "back_depth must be finite and >= 0, got -1");
  partial.back_depth = 2;  // without a unit axis
  EXPECT_EQ(Why(partial),
            "back_axis must be finite and of unit length with a back_depth, "
            "got 0 0 0");
  partial.back_axis_C = Eigen::Vector3d(0, 0, 1);
  EXPECT_EQ(Why(partial), "(valid)");
  DecompositionOptions decomposition;
  decomposition.max_parts = 0;
  EXPECT_EQ(Why(decomposition), "max_parts must be in [1, 64], got 0");
  ObjectOutlierOptions outliers;
  outliers.min_points = 0;
  EXPECT_EQ(Why(outliers), "min_points must be >= 1, got 0");
}

TEST(PerceptionOptionsTest, NestedStructsPrefixTheirField) {
  EnvelopeOptions envelope;
  envelope.hull.max_planes = 3;
  EXPECT_EQ(Why(envelope),
            "hull: max_planes must be 0 (no limit) or >= 4, got 3");
  envelope = EnvelopeOptions{};
  envelope.superquadric.max_iterations = 0;
  EXPECT_EQ(Why(envelope), "superquadric: max_iterations must be >= 1, got 0");
  envelope = EnvelopeOptions{};
  envelope.partial_view.min_depth_ratio = -1;
  EXPECT_EQ(Why(envelope),
            "partial_view: min_depth_ratio must be finite and >= 0, got -1");

  ObjectOutlierOptions outliers;
  outliers.fit.loss_scale = 0;
  EXPECT_EQ(Why(outliers), "fit: loss_scale must be finite and > 0, got 0");

  SingleObjectOptions single;
  single.envelope.hull.merge_angle_deg = 45;
  EXPECT_EQ(Why(single),
            "envelope: hull: merge_angle_deg must be in [0, 30], got 45");
  single = SingleObjectOptions{};
  single.view_mode.points_per_cell = 0;
  EXPECT_EQ(Why(single), "view_mode: points_per_cell must be >= 1, got 0");
  single = SingleObjectOptions{};
  single.outliers.min_neighbours = 0;
  EXPECT_EQ(Why(single), "outliers: min_neighbours must be >= 1, got 0");
}

}  // namespace
}  // namespace dsavoid
