#include "dsavoid/plot/stream_overview.h"

#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "dsavoid/core/sphere.h"
#include "dsavoid/geometry/primitive_mesh.h"

namespace dsavoid {
namespace plot {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

Mesh Moved(Mesh mesh, const Eigen::Vector3d& offset) {
  mesh.vertices.colwise() += offset;
  return mesh;
}

Obstacle<3> Ball(const Eigen::Vector3d& center, double radius,
                 double eta = 1.0) {
  Obstacle<3> ball(std::make_unique<Sphere>(3, radius));
  ball.SetPose(center, Eigen::Matrix3d::Identity());
  ball.set_safety_factor(eta);
  return ball;
}

// A straight robot path from (-0.5, y, z) to (0.5, y, z), n points, one
// clearance everywhere; the target at its end.
StreamOverviewInput Straight(double y, double z, double clearance,
                             int n = 101) {
  StreamOverviewInput input;
  input.robot_W.resize(3, n);
  for (int i = 0; i < n; ++i) {
    const double s = n == 1 ? 0.0 : static_cast<double>(i) / (n - 1);
    input.robot_W.col(i) = Eigen::Vector3d(-0.5 + s, y, z);
  }
  input.clearance_m.assign(static_cast<std::size_t>(n), clearance);
  input.target_W = input.robot_W.rightCols(1);
  input.snapshots.emplace_back();
  return input;
}

int Distance(const Rgb& a, const Rgb& b) {
  return std::abs(a.r - b.r) + std::abs(a.g - b.g) + std::abs(a.b - b.b);
}

// The pixel (column, row) holding the point (a, b) of a panel's plane.
Rgb PixelAt(const Image& image, const PlotFrame& frame, double a, double b) {
  const Eigen::Vector2d px = frame.ToPixel({a, b});
  return image.At(static_cast<int>(std::floor(px.x())),
                  static_cast<int>(std::floor(px.y())));
}

const Rgb kWhite{255, 255, 255};

TEST(ClearanceColourTest, MapsClearanceToRedYellowGreen) {
  EXPECT_EQ(ClearanceColour(0.0, 0.1), (Rgb{215, 25, 28}));
  EXPECT_EQ(ClearanceColour(0.05, 0.1), (Rgb{240, 200, 30}));
  EXPECT_EQ(ClearanceColour(0.1, 0.1), (Rgb{26, 150, 65}));
  EXPECT_EQ(ClearanceColour(5.0, 0.1), (Rgb{26, 150, 65}));
  EXPECT_EQ(ClearanceColour(0.025, 0.1), (Rgb{228, 113, 29}));
  EXPECT_EQ(ClearanceColour(-1e-9, 0.1), kPenetrationColour);
  EXPECT_THROW(ClearanceColour(std::nan(""), 0.1), std::invalid_argument);
  EXPECT_THROW(ClearanceColour(0.0, 0.0), std::invalid_argument);
  EXPECT_THROW(ClearanceColour(0.0, std::numeric_limits<double>::infinity()),
               std::invalid_argument);
}

TEST(StreamOverviewTest, PanelsShareOneMetricScale) {
  StreamOverviewInput input = Straight(0.3, 0.2, 0.05);
  input.snapshots[0].true_meshes_W.push_back(
      Moved(BoxMesh({0.2, 0.4, 0.1}), {0.0, -0.2, 0.05}));
  const StreamOverviewLayout layout = LayoutStreamOverview(input);
  EXPECT_DOUBLE_EQ(layout.top.x_scale(), layout.top.y_scale());
  EXPECT_DOUBLE_EQ(layout.side.x_scale(), layout.side.y_scale());
  EXPECT_DOUBLE_EQ(layout.top.x_scale(), layout.side.x_scale());
  EXPECT_DOUBLE_EQ(layout.top.range().x_min, layout.side.range().x_min);
  // The side panel is right of the top one, same rows.
  EXPECT_GT(layout.side.rect().left, layout.top.rect().left);
  EXPECT_EQ(layout.side.rect().top, layout.top.rect().top);
  // Everything is inside both windows.
  for (const PlotRange& range : {layout.top.range(), layout.side.range()}) {
    EXPECT_LE(range.x_min, -0.5);
    EXPECT_GE(range.x_max, 0.5);
  }
  EXPECT_LE(layout.top.range().y_min, -0.4);
  EXPECT_GE(layout.top.range().y_max, 0.3);
  EXPECT_LE(layout.side.range().y_min, 0.0);
  EXPECT_GE(layout.side.range().y_max, 0.2);
}

// A non-convex object (an L of two boxes, one mesh) fills its projection,
// not its hull, in both views.
TEST(StreamOverviewTest, FillsTrueObjectSilhouettes) {
  StreamOverviewInput input = Straight(0.4, 0.5, 0.05);
  Mesh l_shape = Moved(BoxMesh({0.4, 0.1, 0.1}), {0.0, 0.0, 0.05});
  const Mesh upright = Moved(BoxMesh({0.1, 0.1, 0.3}), {-0.15, 0.0, 0.15});
  const Eigen::Index nv = l_shape.vertices.cols();
  l_shape.vertices.conservativeResize(3, nv + upright.vertices.cols());
  l_shape.vertices.rightCols(upright.vertices.cols()) = upright.vertices;
  const Eigen::Index nt = l_shape.triangles.cols();
  l_shape.triangles.conservativeResize(3, nt + upright.triangles.cols());
  l_shape.triangles.rightCols(upright.triangles.cols()) =
      upright.triangles.array() + static_cast<int>(nv);
  input.snapshots[0].true_meshes_W.push_back(l_shape);
  const Image image = DrawStreamOverview(input);
  const StreamOverviewLayout layout = LayoutStreamOverview(input);
  ASSERT_EQ(image.width, 1600);
  ASSERT_EQ(image.height, 800);
  // Top view: the bar spans x in [-0.2, 0.2], y in [-0.05, 0.05].
  EXPECT_EQ(PixelAt(image, layout.top, 0.1, 0.0), kTrueObjectFill);
  EXPECT_EQ(PixelAt(image, layout.top, -0.15, 0.0), kTrueObjectFill);
  EXPECT_EQ(PixelAt(image, layout.top, 0.1, 0.1), kWhite);
  EXPECT_EQ(PixelAt(image, layout.top, 0.3, 0.0), kWhite);
  // Side view: the L; its concave corner (x = 0.1, z = 0.2) is empty.
  EXPECT_EQ(PixelAt(image, layout.side, 0.1, 0.05), kTrueObjectFill);
  EXPECT_EQ(PixelAt(image, layout.side, -0.15, 0.25), kTrueObjectFill);
  EXPECT_EQ(PixelAt(image, layout.side, 0.1, 0.2), kWhite);
  EXPECT_EQ(PixelAt(image, layout.side, -0.15, 0.35), kWhite);
  // The edge is drawn darker.
  const Eigen::Vector2d edge = layout.top.ToPixel({0.2, 0.0});
  int darkest = 255;
  for (int dx = -2; dx <= 2; ++dx) {
    darkest = std::min<int>(
        darkest,
        image.At(static_cast<int>(edge.x()) + dx, static_cast<int>(edge.y()))
            .r);
  }
  EXPECT_LT(darkest, kTrueObjectFill.r - 30);
}

TEST(StreamOverviewTest, ColoursThePathByClearance) {
  for (const double clearance : {0.0, 0.025, 0.07, 0.5, -0.01}) {
    StreamOverviewInput input = Straight(0.1, 0.3, clearance);
    input.clearance_scale_m = 0.1;
    input.target_W = Eigen::Vector3d(0.5, -0.3, 0.0);  // out of the way
    const Image image = DrawStreamOverview(input);
    const StreamOverviewLayout layout = LayoutStreamOverview(input);
    const Rgb expected = ClearanceColour(clearance, 0.1);
    for (const double x : {-0.2, 0.0, 0.25}) {
      EXPECT_LE(Distance(PixelAt(image, layout.top, x, 0.1), expected), 3)
          << clearance << " at x = " << x;
      EXPECT_LE(Distance(PixelAt(image, layout.side, x, 0.3), expected), 3)
          << clearance << " at x = " << x;
    }
  }
}

TEST(StreamOverviewTest, PenetratingPiecesStandOut) {
  StreamOverviewInput input = Straight(0.0, 0.2, 0.08, 201);
  for (int i = 90; i <= 110; ++i) input.clearance_m[i] = -0.002;
  const Image image = DrawStreamOverview(input);
  const StreamOverviewLayout layout = LayoutStreamOverview(input);
  EXPECT_LE(Distance(PixelAt(image, layout.top, 0.0, 0.0), kPenetrationColour),
            3);
  EXPECT_LE(Distance(PixelAt(image, layout.top, -0.3, 0.0),
                     ClearanceColour(0.08, 0.1)),
            3);
}

TEST(StreamOverviewTest, OutlinesInflatedEnvelopesOlderFainter) {
  StreamOverviewInput input = Straight(0.45, 0.45, 0.1);
  // Radius 0.1, eta 1.5: the controller's boundary is a sphere of 0.15.
  input.snapshots[0].time_s = 0.0;
  input.snapshots[0].envelopes_W.push_back(Ball({-0.2, 0.0, 0.0}, 0.1, 1.5));
  input.snapshots.emplace_back();
  input.snapshots[1].time_s = 1.0;
  input.snapshots[1].envelopes_W.push_back(Ball({0.2, 0.0, 0.0}, 0.1, 1.5));
  const Image image = DrawStreamOverview(input);
  const StreamOverviewLayout layout = LayoutStreamOverview(input);
  for (const PlotFrame* frame : {&layout.top, &layout.side}) {
    // The newest outline crosses the x axis at 0.2 +- 0.15 in the newest
    // colour; the centre is empty.
    for (const double x : {0.05, 0.35}) {
      const Eigen::Vector2d px = frame->ToPixel({x, 0.0});
      int best = 1000;
      for (int dx = -2; dx <= 2; ++dx) {
        best = std::min(best, Distance(image.At(static_cast<int>(px.x()) + dx,
                                                static_cast<int>(px.y())),
                                       kEnvelopeColour));
      }
      EXPECT_LE(best, 40) << x;
    }
    EXPECT_EQ(PixelAt(image, *frame, 0.2, 0.0), kWhite);
    // The older one at -0.2 is fainter: lighter than the newest colour.
    const Eigen::Vector2d px = frame->ToPixel({-0.35, 0.0});
    int lightest_blue = 0;
    for (int dx = -2; dx <= 2; ++dx) {
      const Rgb p =
          image.At(static_cast<int>(px.x()) + dx, static_cast<int>(px.y()));
      if (p.b > p.r + 20) lightest_blue = std::max<int>(lightest_blue, p.r);
    }
    EXPECT_GT(lightest_blue, kEnvelopeColour.r + 60);
  }
}

TEST(StreamOverviewTest, DrawsMarkersTitleAndLegend) {
  StreamOverviewInput input = Straight(0.0, 0.2, 0.05);
  input.title = "desk run";
  const Image image = DrawStreamOverview(input, 1200, 600);
  ASSERT_EQ(image.width, 1200);
  ASSERT_EQ(image.height, 600);
  const StreamOverviewLayout layout = LayoutStreamOverview(input, 1200, 600);
  // Start disc and end square are black.
  EXPECT_EQ(PixelAt(image, layout.top, -0.5, 0.0), (Rgb{0, 0, 0}));
  EXPECT_EQ(PixelAt(image, layout.side, 0.5, 0.2), (Rgb{0, 0, 0}));
  // Title text above the panels; the legend's colour bar on the right
  // holds the map's ends and the penetration swatch.
  int dark = 0;
  for (int r = 0; r < 30; ++r) {
    for (int c = 500; c < 700; ++c) dark += image.At(c, r).r < 100;
  }
  EXPECT_GT(dark, 20);
  int bar_red = 0, bar_green = 0, pen = 0;
  for (int r = 0; r < image.height; ++r) {
    for (int c = image.width - 210; c < image.width; ++c) {
      const Rgb p = image.At(c, r);
      bar_red += p == ClearanceColour(0.0, 0.1);
      bar_green += p == ClearanceColour(0.1, 0.1);
      pen += p == kPenetrationColour;
    }
  }
  EXPECT_GT(bar_red, 10);
  EXPECT_GT(bar_green, 10);
  EXPECT_GT(pen, 100);
}

TEST(StreamOverviewTest, OnePointPathsAndManySnapshots) {
  StreamOverviewInput input = Straight(0.0, 0.2, 0.05, 1);
  for (int k = 1; k < 300; ++k) {
    OverviewSnapshot snapshot;
    snapshot.time_s = k / 30.0;
    snapshot.envelopes_W.push_back(Ball({0.001 * k, 0.0, 0.0}, 0.1));
    input.snapshots.push_back(std::move(snapshot));
  }
  const Image image = DrawStreamOverview(input);
  EXPECT_EQ(image.width, 1600);
}

TEST(StreamOverviewTest, RejectsBadInput) {
  const auto fails = [](const StreamOverviewInput& input, const char* what,
                        int width = 1600, int height = 800) {
    EXPECT_THAT([&] { DrawStreamOverview(input, width, height); },
                ThrowsMessage<std::invalid_argument>(HasSubstr(what)))
        << what;
    EXPECT_THROW(LayoutStreamOverview(input, width, height),
                 std::invalid_argument)
        << what;
  };
  const StreamOverviewInput good = Straight(0.0, 0.2, 0.05);
  fails(good, "size", 639, 800);
  fails(good, "size", 1600, 319);
  fails(good, "size", 4001, 800);
  StreamOverviewInput input = good;
  input.snapshots.clear();
  fails(input, "no snapshot");
  input = good;
  input.robot_W.resize(3, 0);
  input.clearance_m.clear();
  fails(input, "empty robot path");
  input = good;
  input.robot_W(1, 3) = std::numeric_limits<double>::quiet_NaN();
  fails(input, "robot path is not finite");
  input = good;
  input.clearance_m.pop_back();
  fails(input, "100 clearances for 101 robot points");
  input = good;
  input.clearance_m[7] = std::numeric_limits<double>::infinity();
  fails(input, "clearance_m[7]");
  input = good;
  input.target_W.resize(3, 0);
  fails(input, "empty target path");
  input = good;
  input.target_W(0, 0) = std::numeric_limits<double>::quiet_NaN();
  fails(input, "target path is not finite");
  input = good;
  input.clearance_scale_m = 0.0;
  fails(input, "clearance_scale_m");
  input = good;
  input.title = "tab\there";
  fails(input, "printable ASCII");
  input = good;
  input.snapshots.emplace_back();
  input.snapshots[0].time_s = 2.0;
  input.snapshots[1].time_s = 1.0;
  fails(input, "snapshot 1: time_s 1 is before");
  input = good;
  input.snapshots[0].time_s = std::numeric_limits<double>::quiet_NaN();
  fails(input, "snapshot 0: time_s is not finite");
  input = good;
  input.snapshots[0].true_meshes_W.push_back(BoxMesh({0.1, 0.1, 0.1}));
  input.snapshots[0].true_meshes_W[0].vertices(2, 3) =
      std::numeric_limits<double>::infinity();
  fails(input, "true mesh 0 has a non-finite vertex");
  input = good;
  input.snapshots[0].true_meshes_W.push_back(BoxMesh({0.1, 0.1, 0.1}));
  input.snapshots[0].true_meshes_W[0].triangles(0, 0) = 8;
  fails(input, "triangle index out of range");
}

}  // namespace
}  // namespace plot
}  // namespace dsavoid
