#include "dsavoid/plot/fit_figure.h"

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "dsavoid/core/sphere.h"
#include "dsavoid/geometry/envelope_mesh.h"

namespace dsavoid {
namespace plot {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

int CountPixels(const Image& image, const Rgb& colour) {
  int n = 0;
  for (std::size_t i = 0; i + 2 < image.rgb.size(); i += 3) {
    n += image.rgb[i] == colour.r && image.rgb[i + 1] == colour.g &&
         image.rgb[i + 2] == colour.b;
  }
  return n;
}

Rgb Darker(const Rgb& c) {
  return {static_cast<std::uint8_t>(c.r * 0.6),
          static_cast<std::uint8_t>(c.g * 0.6),
          static_cast<std::uint8_t>(c.b * 0.6)};
}

// A ball of radius 0.1 at (0.3, 0, 0.1) with points on it (object 4), a
// few table points around it and one unassigned point.
FitFigureData Scene() {
  FitFigureData data;
  Obstacle<Eigen::Dynamic> ball(std::make_unique<Sphere>(3, 0.1));
  ball.SetPose(Vec<Eigen::Dynamic>(Eigen::Vector3d(0.3, 0.0, 0.1)),
               Mat<Eigen::Dynamic>::Identity(3, 3));
  data.meshes_C.push_back(SurfaceMesh(ball, 8, 12));
  data.colours.push_back(ObjectColour(4));
  const Mesh& mesh = data.meshes_C[0];
  data.points_C.resize(3, mesh.vertices.cols() + 3);
  data.points_C.leftCols(mesh.vertices.cols()) = mesh.vertices;
  data.labels.assign(static_cast<std::size_t>(mesh.vertices.cols()), 4);
  const Eigen::Index n = mesh.vertices.cols();
  data.points_C.col(n) = Eigen::Vector3d(0.15, -0.05, 0.0);
  data.points_C.col(n + 1) = Eigen::Vector3d(0.45, 0.05, 0.0);
  data.points_C.col(n + 2) = Eigen::Vector3d(0.3, 0.0, 0.0);
  data.labels.push_back(kFitLabelPlane);
  data.labels.push_back(kFitLabelPlane);
  data.labels.push_back(kFitLabelUnassigned);
  data.title = "ball";
  return data;
}

TEST(FitFigureTest, DrawsTwoPanelsWithPointsAndOutlines) {
  const Image image = RenderFitFigure(Scene(), 300, 240);
  EXPECT_EQ(image.width, 600);
  EXPECT_EQ(image.height, 240);
  // Object points in the object colour (3 x 3 dots), the outline darker,
  // table points in the table colour.
  EXPECT_GT(CountPixels(image, ObjectColour(4)), 20);
  EXPECT_GT(CountPixels(image, Darker(ObjectColour(4))), 100);
  EXPECT_GE(CountPixels(image, kTableColour), 2);
}

TEST(FitFigureTest, PlaneFrameChangesTheView) {
  FitFigureData data = Scene();
  const Image cloud_frame = RenderFitFigure(data, 300, 240);
  data.plane = FitFigurePlane{
      Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix(),
      Eigen::Vector3d(0.1, 0.0, 0.0)};
  const Image plane_frame = RenderFitFigure(data, 300, 240);
  EXPECT_NE(cloud_frame.rgb, plane_frame.rgb);
  EXPECT_GT(CountPixels(plane_frame, Darker(ObjectColour(4))), 100);
}

TEST(FitFigureTest, ObjectColoursCycleThroughTenAndAcceptNegativeIds) {
  EXPECT_EQ(ObjectColour(0), ObjectColour(10));
  EXPECT_EQ(ObjectColour(3), ObjectColour(-7));
  EXPECT_NE(ObjectColour(0), ObjectColour(1));
}

TEST(FitFigureTest, RejectsBadSizesAndMismatchedData) {
  EXPECT_THAT([] { RenderFitFigure(Scene(), 199, 300); },
              ThrowsMessage<std::invalid_argument>(
                  "RenderFitFigure: panel size out of range [200, 4000]: "
                  "199 x 300"));
  EXPECT_THAT([] { RenderFitFigure(Scene(), 300, 4001); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("300 x 4001")));
  FitFigureData data = Scene();
  data.labels.pop_back();
  EXPECT_THAT([&] { RenderFitFigure(data); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("RenderFitFigure: 88 labels for 89 points")));
  data = Scene();
  data.colours.clear();
  EXPECT_THAT([&] { RenderFitFigure(data); },
              ThrowsMessage<std::invalid_argument>(
                  "RenderFitFigure: 0 colours for 1 meshes"));
}

}  // namespace
}  // namespace plot
}  // namespace dsavoid
