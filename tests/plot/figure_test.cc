#include "dsavoid/plot/figure.h"

#include <cmath>
#include <memory>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "dsavoid/core/modulator.h"
#include "dsavoid/core/sphere.h"
#include "dsavoid/core/superellipsoid.h"

namespace dsavoid {
namespace plot {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// Fig. 1a: a sphere of radius 2 at the origin in the flow (1, sin x1).
Figure Fig1a(std::shared_ptr<Modulator<Eigen::Dynamic>>* keep) {
  Figure figure;
  figure.obstacles.emplace_back(std::make_unique<Sphere>(2, 2.0));
  figure.obstacles.back().set_safety_factor(1.2);
  auto modulator =
      std::make_shared<Modulator<Eigen::Dynamic>>(figure.obstacles);
  *keep = modulator;
  figure.field = [modulator](const Eigen::VectorXd& x, Eigen::VectorXd* v) {
    Vec<Eigen::Dynamic> f(2);
    f << 1.0, std::sin(x[0]);
    const Modulated<Eigen::Dynamic> m = modulator->Modulate(x, f);
    if (m.status != PointStatus::kFree) return false;
    *v = m.velocity;
    return true;
  };
  FigureTrajectory run;
  run.states.resize(2, 3);
  run.states << -8, -7, -6, 0.5, 0.6, 0.7;
  run.escaping = {false, true, false};
  figure.trajectories.push_back(run);
  figure.target = (Eigen::VectorXd(2) << 8, 0).finished();
  return figure;
}

int CountColour(const Image& image, const Rgb& colour) {
  int n = 0;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) n += image.At(x, y) == colour;
  }
  return n;
}

// Markers are hollow: white at their centre, a dark outline around it, on
// top of the obstacle fill.
TEST(RenderFigureTest, EquilibriumMarkersAreHollowOutlines) {
  Figure figure;
  figure.obstacles.emplace_back(std::make_unique<Sphere>(2, 2.0));
  for (const MarkerKind kind :
       {MarkerKind::kSaddle, MarkerKind::kMinimum, MarkerKind::kSource}) {
    figure.markers = {
        FigureMarker{(Eigen::VectorXd(2) << -2, 0).finished(), kind}};
    FigureOptions options;
    options.width = 400;
    options.height = 400;
    options.range = PlotRange{-4, 4, -4, 4};
    options.streamlines = false;
    const RenderedFigure out = RenderFigure(figure, options);
    const Eigen::Vector2d c = out.frame.ToPixel({-2.0, 0.0});
    const int cx = static_cast<int>(std::lround(c.x()));
    const int cy = static_cast<int>(std::lround(c.y()));
    EXPECT_EQ(out.image.At(cx, cy), kBackground);
    int dark = 0;
    for (int dy = -12; dy <= 12; ++dy) {
      for (int dx = -12; dx <= 12; ++dx) {
        const Rgb p = out.image.At(cx + dx, cy + dy);
        dark += p.r < 80 && p.g < 80 && p.b < 80;
      }
    }
    EXPECT_GT(dark, 20) << static_cast<int>(kind);
  }
  figure.markers = {
      FigureMarker{Eigen::VectorXd::Zero(3), MarkerKind::kSaddle}};
  EXPECT_THROW(RenderFigure(figure, FigureOptions{}), std::invalid_argument);
}

TEST(RenderFigureTest, RequestedSizeFillInsideAndWhiteMargins) {
  std::shared_ptr<Modulator<Eigen::Dynamic>> keep;
  const Figure figure = Fig1a(&keep);
  FigureOptions options;
  options.width = 640;
  options.height = 480;
  options.range = PlotRange{-10, 10, -7.5, 7.5};
  const RenderedFigure out = RenderFigure(figure, options);
  EXPECT_EQ(out.image.width, 640);
  EXPECT_EQ(out.image.height, 480);
  EXPECT_GT(out.num_streamlines, 10);
  // Pixels well inside the sphere (|x| < 1.7 < r = 2) are the fill colour.
  for (double a = 0; a < 6.28; a += 0.5) {
    for (const double r : {0.0, 0.8, 1.7}) {
      const Eigen::Vector2d px =
          out.frame.ToPixel({r * std::cos(a), r * std::sin(a)});
      EXPECT_EQ(
          out.image.At(static_cast<int>(px.x()), static_cast<int>(px.y())),
          kObstacleFill)
          << "at r = " << r << ", angle = " << a;
    }
  }
  EXPECT_EQ(out.image.At(1, 1), kBackground);
  EXPECT_EQ(out.image.At(639, 479), kBackground);
  // Streamlines, the trajectory and the escape segment are drawn.
  EXPECT_GT(CountColour(out.image, kStreamlineColour), 500);
  EXPECT_GT(CountColour(out.image, kModulatedColour) +
                CountColour(out.image, kEscapeColour),
            20);
  // The result encodes as a PNG of the same size.
  const Image back = DecodePng(EncodePng(out.image));
  EXPECT_EQ(back.rgb, out.image.rgb);
}

TEST(RenderFigureTest, FitsTheRangeWhenNoneIsGiven) {
  std::shared_ptr<Modulator<Eigen::Dynamic>> keep;
  const Figure figure = Fig1a(&keep);
  FigureOptions options;
  options.streamlines = false;
  const RenderedFigure out = RenderFigure(figure, options);
  const PlotRange& r = out.frame.range();
  EXPECT_TRUE(r.Contains({-8, 0.5}));
  EXPECT_TRUE(r.Contains({8, 0}));
  EXPECT_TRUE(r.Contains({0, -2.4}));  // the safety margin, eta r = 2.4
  EXPECT_NEAR(out.frame.x_scale(), out.frame.y_scale(), 1e-9);
  EXPECT_EQ(out.num_streamlines, 0);
}

TEST(RenderFigureTest, SliceOfA3dScene) {
  Figure figure;
  figure.obstacles.emplace_back(std::make_unique<Superellipsoid>(
      std::vector<double>{1, 2, 3}, std::vector<double>{1, 1, 1}));
  figure.field = [](const Eigen::VectorXd& x, Eigen::VectorXd* v) {
    *v = Eigen::Vector3d(1.0, 0.0, std::sin(x[0]));
    return true;
  };
  FigureTrajectory run;
  run.states = Eigen::MatrixXd::Zero(3, 2);
  run.states(0, 0) = -4;
  run.states(0, 1) = 4;
  run.states(2, 1) = 3.5;
  run.kind = TrajectoryKind::kNominal;
  figure.trajectories.push_back(run);
  FigureOptions options;
  options.view.axis_x = 0;
  options.view.axis_y = 2;
  options.view.point = Eigen::VectorXd::Zero(3);
  options.axis_symbol = "x";
  options.title = "slice x2 = 0";
  const RenderedFigure out = RenderFigure(figure, options);
  // The slice through x2 = 0 is the ellipse x1^2 + (x3 / 3)^2 < 1.
  const Eigen::Vector2d inside = out.frame.ToPixel({0.0, 2.7});
  EXPECT_EQ(
      out.image.At(static_cast<int>(inside.x()), static_cast<int>(inside.y())),
      kObstacleFill);
  const Eigen::Vector2d outside = out.frame.ToPixel({1.3, 0.0});
  EXPECT_NE(out.image.At(static_cast<int>(outside.x()),
                         static_cast<int>(outside.y())),
            kObstacleFill);
}

TEST(RenderPanelsTest, TilesPanelsRowByRow) {
  std::shared_ptr<Modulator<Eigen::Dynamic>> keep;
  const Figure figure = Fig1a(&keep);
  FigureOptions panel;
  panel.width = 300;
  panel.height = 200;
  panel.streamlines = false;
  panel.range = PlotRange{-3, 3, -2, 2};
  const Image image = RenderPanels(figure, {panel, panel, panel}, 2);
  EXPECT_EQ(image.width, 600);
  EXPECT_EQ(image.height, 400);
  // The sphere's centre in each of the three panels, white in the fourth.
  const Eigen::Vector2d c = RenderFigure(figure, panel).frame.ToPixel({0, 0});
  const int cx = static_cast<int>(c.x());
  const int cy = static_cast<int>(c.y());
  EXPECT_EQ(image.At(cx, cy), kObstacleFill);
  EXPECT_EQ(image.At(cx + 300, cy), kObstacleFill);
  EXPECT_EQ(image.At(cx, cy + 200), kObstacleFill);
  EXPECT_EQ(image.At(cx + 300, cy + 200), kBackground);
  EXPECT_THAT(
      [&] { RenderPanels(figure, {}, 2); },
      ThrowsMessage<std::invalid_argument>(HasSubstr("!panels.empty()")));
  EXPECT_THAT([&] { RenderPanels(figure, {panel}, 0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("columns >= 1")));
}

TEST(RenderSeriesTest, DrawsSeriesAndLevelAgainstTime) {
  SeriesFigure figure;
  TimeSeries modulated;
  TimeSeries nominal;
  nominal.kind = TrajectoryKind::kNominal;
  for (int i = 0; i <= 100; ++i) {
    const double t = 0.1 * i;
    modulated.t.push_back(t);
    modulated.value.push_back(2.0 + std::sin(t));
    nominal.t.push_back(t);
    nominal.value.push_back(1.5 + std::sin(t));
  }
  figure.series = {modulated, nominal};
  figure.level = 1.0;
  SeriesOptions options;
  options.width = 500;
  options.height = 300;
  const RenderedFigure out = RenderSeries(figure, options);
  EXPECT_EQ(out.image.width, 500);
  EXPECT_EQ(out.image.height, 300);
  const PlotRange& r = out.frame.range();
  EXPECT_LE(r.x_min, 0.0);
  EXPECT_GE(r.x_max, 10.0);
  EXPECT_LE(r.y_min, 0.5);
  EXPECT_GE(r.y_max, 3.0);
  EXPECT_GT(CountColour(out.image, kModulatedColour), 50);
  EXPECT_GT(CountColour(out.image, kNominalColour), 20);
}

TEST(RenderSeriesTest, RejectsBadInput) {
  SeriesFigure figure;
  figure.series.push_back({{0.0, 1.0}, {1.0}, TrajectoryKind::kModulated});
  EXPECT_THAT([&] { RenderSeries(figure, SeriesOptions{}); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("series 0 has 2 times but 1 values")));
  figure.series[0] = {{1.0, 0.0}, {1.0, 1.0}, TrajectoryKind::kModulated};
  EXPECT_THAT(
      [&] { RenderSeries(figure, SeriesOptions{}); },
      ThrowsMessage<std::invalid_argument>(HasSubstr("goes back in time")));
  SeriesOptions options;
  options.height = 50;
  EXPECT_THAT([&] { RenderSeries(SeriesFigure{}, options); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("within 200..4000 pixels")));
}

TEST(RenderFigureTest, RejectsBadOptions) {
  std::shared_ptr<Modulator<Eigen::Dynamic>> keep;
  const Figure figure = Fig1a(&keep);
  FigureOptions options;
  options.width = 100;
  EXPECT_THAT([&] { RenderFigure(figure, options); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("within 200..4000 pixels, got 100x600")));
  options = {};
  options.range = PlotRange{0, 1, 1, 0};
  EXPECT_THAT([&] { RenderFigure(figure, options); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("ymin < ymax")));
  options = {};
  options.view.axis_y = 2;
  EXPECT_THAT([&] { RenderFigure(figure, options); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("axes 1,3 out of range 1..2")));
  options = {};
  options.title = "bad\ttitle";
  EXPECT_THAT(
      [&] { RenderFigure(figure, options); },
      ThrowsMessage<std::invalid_argument>(HasSubstr("printable ASCII")));
}

TEST(RenderFigureTest, RejectsMismatchedData) {
  std::shared_ptr<Modulator<Eigen::Dynamic>> keep;
  Figure figure = Fig1a(&keep);
  FigureOptions options;
  options.view.point = Eigen::VectorXd::Zero(3);
  EXPECT_THAT([&] { RenderFigure(figure, options); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("has dimension 2, the view has 3")));
  figure = Fig1a(&keep);
  figure.trajectories[0].escaping.push_back(true);
  EXPECT_THAT(
      [&] { RenderFigure(figure, FigureOptions{}); },
      ThrowsMessage<std::invalid_argument>(HasSubstr("one entry per state")));
  figure = Fig1a(&keep);
  figure.target = (Eigen::VectorXd(2) << NAN, 0).finished();
  EXPECT_THAT(
      [&] { RenderFigure(figure, FigureOptions{}); },
      ThrowsMessage<std::invalid_argument>(HasSubstr("target is not finite")));
}

TEST(RenderFigureTest, PlotAreaIsWhereTheFigureDraws) {
  for (const std::string title : {"", "with a title"}) {
    FigureOptions options;
    options.width = 640;
    options.height = 420;
    options.streamlines = false;
    options.title = title;
    options.range = PlotRange{-1.0, 1.0, -1.0, 1.0};
    const PixelRect area = FigurePlotArea(options);
    const PixelRect drawn = RenderFigure(Figure{}, options).frame.rect();
    EXPECT_EQ(area.left, drawn.left) << title;
    EXPECT_EQ(area.top, drawn.top) << title;
    EXPECT_EQ(area.width, drawn.width) << title;
    EXPECT_EQ(area.height, drawn.height) << title;
  }
}

}  // namespace
}  // namespace plot
}  // namespace dsavoid
