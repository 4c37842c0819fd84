#include "dsavoid/plot/stream_overview.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <stdexcept>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "dsavoid/geometry/envelope_mesh.h"
#include "dsavoid/io/yaml_field.h"
#include "dsavoid/plot/figure.h"
#include "plot/silhouette.h"

namespace dsavoid {
namespace plot {
namespace {

// Envelope surfaces are meshed this finely for their outlines (a chord of
// 1/24 turn strays 0.9 % of the radius from a sphere).
constexpr int kRings = 12;
constexpr int kSegments = 24;
// Width of the legend and colour bar strip on the right (pixels).
constexpr int kLegendWidth = 210;
// Height of the title strip above the panels when there is a title.
constexpr int kTitleHeight = 34;
// Sub-pixel bits of OpenCV drawing calls.
constexpr int kShift = 4;
constexpr double kFont = 0.45;

[[noreturn]] void Bad(const std::string& problem) {
  throw std::invalid_argument("DrawStreamOverview: " + problem);
}

cv::Scalar Colour(const Rgb& c) { return cv::Scalar(c.r, c.g, c.b); }

// `colour` moved towards white by `amount` in [0, 1].
Rgb Lighter(const Rgb& colour, double amount) {
  const auto mix = [amount](std::uint8_t c) {
    return static_cast<std::uint8_t>(std::lround(c + amount * (255 - c)));
  };
  return {mix(colour.r), mix(colour.g), mix(colour.b)};
}

Rgb Mix(const Rgb& a, const Rgb& b, double t) {
  const auto mix = [t](std::uint8_t x, std::uint8_t y) {
    return static_cast<std::uint8_t>(std::lround(x + t * (y - x)));
  };
  return {mix(a.r, b.r), mix(a.g, b.g), mix(a.b, b.b)};
}

void CheckInput(const StreamOverviewInput& input, int width, int height) {
  if (width < 640 || width > 4000 || height < 320 || height > 4000) {
    Bad("size must be within 640..4000 x 320..4000 pixels, got " +
        std::to_string(width) + " x " + std::to_string(height));
  }
  for (const char c : input.title) {
    if (c < 32 || c > 126) Bad("the title must be printable ASCII");
  }
  if (input.snapshots.empty()) Bad("no snapshot");
  if (!std::isfinite(input.clearance_scale_m) ||
      !(input.clearance_scale_m > 0.0)) {
    Bad("clearance_scale_m must be finite and > 0, got " +
        FormatNumber(input.clearance_scale_m));
  }
  if (input.robot_W.cols() == 0) Bad("empty robot path");
  if (!input.robot_W.allFinite()) Bad("robot path is not finite");
  if (input.clearance_m.size() !=
      static_cast<std::size_t>(input.robot_W.cols())) {
    Bad(std::to_string(input.clearance_m.size()) + " clearances for " +
        std::to_string(input.robot_W.cols()) + " robot points");
  }
  for (std::size_t i = 0; i < input.clearance_m.size(); ++i) {
    if (!std::isfinite(input.clearance_m[i])) {
      Bad("clearance_m[" + std::to_string(i) + "] is not finite");
    }
  }
  if (input.target_W.cols() == 0) Bad("empty target path");
  if (!input.target_W.allFinite()) Bad("target path is not finite");
  for (std::size_t s = 0; s < input.snapshots.size(); ++s) {
    const OverviewSnapshot& snapshot = input.snapshots[s];
    const std::string where = "snapshot " + std::to_string(s);
    if (!std::isfinite(snapshot.time_s)) Bad(where + ": time_s is not finite");
    if (s > 0 && snapshot.time_s < input.snapshots[s - 1].time_s) {
      Bad(where + ": time_s " + FormatNumber(snapshot.time_s) +
          " is before the previous snapshot's " +
          FormatNumber(input.snapshots[s - 1].time_s));
    }
    for (std::size_t k = 0; k < snapshot.true_meshes_W.size(); ++k) {
      const Mesh& mesh = snapshot.true_meshes_W[k];
      const std::string name = where + ": true mesh " + std::to_string(k);
      if (!mesh.vertices.allFinite()) Bad(name + " has a non-finite vertex");
      if (mesh.triangles.size() > 0 &&
          (mesh.triangles.minCoeff() < 0 ||
           mesh.triangles.maxCoeff() >= mesh.vertices.cols())) {
        Bad(name + " has a triangle index out of range");
      }
    }
    for (std::size_t k = 0; k < snapshot.envelopes_W.size(); ++k) {
      if (snapshot.envelopes_W[k].dimension() != 3) {
        Bad(where + ": envelope " + std::to_string(k) + " is not 3-D");
      }
    }
  }
}

// The snapshots drawn: at most kOverviewMaxSnapshots, evenly spread over
// the list, the first and the last among them.
std::vector<std::size_t> DrawnSnapshots(std::size_t n) {
  std::vector<std::size_t> drawn;
  const std::size_t m = std::min<std::size_t>(n, kOverviewMaxSnapshots);
  for (std::size_t i = 0; i < m; ++i) {
    const std::size_t k =
        m == 1 ? n - 1
               : static_cast<std::size_t>(
                     std::lround(static_cast<double>(i) * (n - 1) / (m - 1)));
    if (drawn.empty() || drawn.back() != k) drawn.push_back(k);
  }
  return drawn;
}

// The drawn snapshots' envelope surfaces (inflated, in W). Obstacles of
// one revision share their shape (obstacle.h), so its mesh is made once.
std::vector<std::vector<Mesh>> EnvelopeMeshes(
    const StreamOverviewInput& input, const std::vector<std::size_t>& drawn) {
  std::map<std::uint64_t, Mesh> shape_meshes;
  std::vector<std::vector<Mesh>> meshes;
  for (const std::size_t s : drawn) {
    meshes.emplace_back();
    for (const Obstacle<3>& envelope : input.snapshots[s].envelopes_W) {
      auto it = shape_meshes.find(envelope.revision());
      if (it == shape_meshes.end()) {
        it = shape_meshes
                 .emplace(envelope.revision(),
                          ShapeSurfaceMesh(envelope.shape(), kRings, kSegments))
                 .first;
      }
      meshes.back().push_back(InflatedSurfaceMesh(envelope, it->second));
    }
  }
  return meshes;
}

FigureOptions PanelOptions(int panel, int panel_width, int panel_height) {
  FigureOptions options;
  options.width = panel_width;
  options.height = panel_height;
  options.streamlines = false;
  options.view.axis_x = 0;
  options.view.axis_y = panel == 0 ? 1 : 2;
  options.view.point = Eigen::VectorXd::Zero(3);
  options.axis_symbol = "x";
  options.axis_unit = "m";
  options.title = panel == 0 ? "top view (x1-x2)" : "side view (x1-x3)";
  return options;
}

struct Panels {
  int panel_width = 0;
  int panel_height = 0;
  int top_offset = 0;  // rows above the panels (the title strip)
  PlotRange range[2];
};

Panels Arrange(const StreamOverviewInput& input,
               const std::vector<std::size_t>& drawn,
               const std::vector<std::vector<Mesh>>& envelopes, int width,
               int height) {
  Panels panels;
  panels.top_offset = input.title.empty() ? 0 : kTitleHeight;
  panels.panel_width = (width - kLegendWidth) / 2;
  panels.panel_height = height - panels.top_offset;
  std::vector<Eigen::Vector3d> anchors;
  const auto add = [&anchors](const Eigen::Matrix3Xd& points) {
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
      anchors.push_back(points.col(i));
    }
  };
  add(input.robot_W);
  add(input.target_W);
  for (std::size_t i = 0; i < drawn.size(); ++i) {
    for (const Mesh& mesh : input.snapshots[drawn[i]].true_meshes_W) {
      add(mesh.vertices);
    }
    for (const Mesh& mesh : envelopes[i]) add(mesh.vertices);
  }
  const PixelRect area =
      FigurePlotArea(PanelOptions(0, panels.panel_width, panels.panel_height));
  const double aspect = area.width / area.height;
  double span = 0.0;
  for (int panel = 0; panel < 2; ++panel) {
    std::vector<Eigen::Vector2d> projected;
    projected.reserve(anchors.size());
    for (const Eigen::Vector3d& p : anchors) {
      projected.emplace_back(p.x(), p[panel == 0 ? 1 : 2]);
    }
    panels.range[panel] = FitRange(projected, 0.04, aspect);
    span = std::max(span, panels.range[panel].width());
  }
  // One scale: both windows as wide as the wider one, about their centres
  // (both hold the same x1 values, so their x1 centres agree).
  for (PlotRange& range : panels.range) {
    const double cx = 0.5 * (range.x_min + range.x_max);
    const double cy = 0.5 * (range.y_min + range.y_max);
    range = {cx - 0.5 * span, cx + 0.5 * span, cy - 0.5 * span / aspect,
             cy + 0.5 * span / aspect};
  }
  return panels;
}

PlotFrame FrameOf(const Panels& panels, int panel) {
  const PixelRect area = FigurePlotArea(
      PanelOptions(panel, panels.panel_width, panels.panel_height));
  return PlotFrame(panels.range[panel],
                   {area.left + panel * panels.panel_width,
                    area.top + panels.top_offset, area.width, area.height});
}

// Draws in the plot area of one panel: `roi` is the plot area's part of
// the image, `frame` maps W to image pixels.
class PanelPainter {
 public:
  PanelPainter(cv::Mat image, const PlotFrame& frame, int axis_y)
      : frame_(frame), axis_y_(axis_y) {
    const PixelRect& r = frame.rect();
    origin_ = cv::Point(static_cast<int>(r.left), static_cast<int>(r.top));
    roi_ = image(cv::Rect(origin_.x, origin_.y, static_cast<int>(r.width),
                          static_cast<int>(r.height)));
  }

  // OpenCV pixel coordinates in the plot area of the point p_W.
  Eigen::Vector2d Pixel(const Eigen::Vector3d& p_W) const {
    const Eigen::Vector2d px =
        frame_.ToPixel(Eigen::Vector2d(p_W.x(), p_W[axis_y_]));
    return {px.x() - 0.5 - origin_.x, px.y() - 0.5 - origin_.y};
  }

  static cv::Point Fixed(const Eigen::Vector2d& p) {
    const double limit = 1e6;
    return cv::Point(
        static_cast<int>(std::lround(std::clamp(p.x(), -limit, limit) * 16)),
        static_cast<int>(std::lround(std::clamp(p.y(), -limit, limit) * 16)));
  }

  // The projection of `mesh`: filled with `fill` (if not null) and
  // outlined with `edge` (thickness in pixels, 0: none). `closed`: the mesh
  // is closed and oriented (an envelope surface), so the triangles facing
  // the viewer suffice.
  void MeshSilhouette(const Mesh& mesh, bool closed, const Rgb* fill,
                      const Rgb& edge, int thickness) {
    Eigen::Vector3d towards_viewer = Eigen::Vector3d::Zero();
    towards_viewer[axis_y_ == 1 ? 2 : 1] = axis_y_ == 1 ? 1.0 : -1.0;
    std::vector<Eigen::Vector2d> pixels(
        static_cast<std::size_t>(mesh.vertices.cols()));
    for (Eigen::Index i = 0; i < mesh.vertices.cols(); ++i) {
      pixels[static_cast<std::size_t>(i)] = Pixel(mesh.vertices.col(i));
    }
    Silhouette silhouette(roi_.size());
    std::vector<Eigen::Vector2d> triangle(3);
    for (Eigen::Index t = 0; t < mesh.triangles.cols(); ++t) {
      if (closed && !FacesViewer(mesh.vertices.col(mesh.triangles(0, t)),
                                 mesh.vertices.col(mesh.triangles(1, t)),
                                 mesh.vertices.col(mesh.triangles(2, t)),
                                 towards_viewer)) {
        continue;
      }
      for (int j = 0; j < 3; ++j) {
        triangle[j] = pixels[static_cast<std::size_t>(mesh.triangles(j, t))];
      }
      silhouette.AddConvex(triangle);
    }
    if (!silhouette.Rasterise()) return;
    if (fill != nullptr) {
      roi_(silhouette.roi()).setTo(Colour(*fill), silhouette.mask());
    }
    if (thickness > 0) {
      cv::polylines(roi_, silhouette.Outlines(), true, Colour(edge), thickness,
                    cv::LINE_AA);
    }
  }

  void Line(const std::vector<cv::Point>& points, const Rgb& colour,
            int thickness) {
    if (points.size() < 2) return;
    cv::polylines(roi_, std::vector<std::vector<cv::Point>>{points}, false,
                  Colour(colour), thickness, cv::LINE_AA, kShift);
  }

  // The path through `points` (3 x n), dashed: `on` pixels drawn, `off`
  // pixels left out, along its length in the panel.
  void Dashed(const Eigen::Matrix3Xd& points, const Rgb& colour, int thickness,
              double on, double off) {
    double along = 0.0;  // arc length so far (pixels)
    std::vector<cv::Point> dash;
    const auto drawn = [&](double s) { return std::fmod(s, on + off) < on; };
    for (Eigen::Index i = 0; i + 1 < points.cols(); ++i) {
      const Eigen::Vector2d a = Pixel(points.col(i));
      const Eigen::Vector2d b = Pixel(points.col(i + 1));
      const double length = (b - a).norm();
      if (!(length > 0.0) || length > 1e6) continue;
      // Walk the segment in steps of at most a pixel.
      const int steps = std::max(1, static_cast<int>(std::ceil(length)));
      for (int k = 0; k <= steps; ++k) {
        const double s = along + length * k / steps;
        if (drawn(s)) {
          dash.push_back(Fixed(a + (b - a) * (static_cast<double>(k) / steps)));
        } else {
          Line(dash, colour, thickness);
          dash.clear();
        }
      }
      along += length;
    }
    Line(dash, colour, thickness);
  }

  void Disc(const Eigen::Vector3d& p_W, int radius, const Rgb& colour,
            const Rgb& edge) {
    const cv::Point c = Fixed(Pixel(p_W));
    cv::circle(roi_, c, radius * 16, Colour(colour), cv::FILLED, cv::LINE_AA,
               kShift);
    cv::circle(roi_, c, radius * 16, Colour(edge), 1, cv::LINE_AA, kShift);
  }

  void Square(const Eigen::Vector3d& p_W, int half, const Rgb& colour,
              const Rgb& edge) {
    const Eigen::Vector2d c = Pixel(p_W);
    const cv::Point a = Fixed(c - Eigen::Vector2d(half, half));
    const cv::Point b = Fixed(c + Eigen::Vector2d(half, half));
    cv::rectangle(roi_, a, b, Colour(colour), cv::FILLED, cv::LINE_AA, kShift);
    cv::rectangle(roi_, a, b, Colour(edge), 1, cv::LINE_AA, kShift);
  }

  void Cross(const Eigen::Vector3d& p_W, int half, const Rgb& colour) {
    const Eigen::Vector2d c = Pixel(p_W);
    for (const double sign : {-1.0, 1.0}) {
      Line({Fixed(c + Eigen::Vector2d(-half, -sign * half)),
            Fixed(c + Eigen::Vector2d(half, sign * half))},
           colour, 3);
    }
  }

 private:
  PlotFrame frame_;
  int axis_y_;
  cv::Point origin_;
  cv::Mat roi_;
};

// The robot path, each piece in the colour of the smaller clearance at its
// ends; pieces of one colour are joined, points closer than half a pixel
// to the previous one skipped. Penetrating pieces are drawn last, thicker.
void DrawRobotPath(const StreamOverviewInput& input, PanelPainter* painter) {
  const Eigen::Matrix3Xd& path = input.robot_W;
  for (const bool penetration : {false, true}) {
    std::vector<cv::Point> run;
    Rgb run_colour;
    Eigen::Vector2d last(1e300, 1e300);
    const auto flush = [&]() {
      painter->Line(run, run_colour, penetration ? 5 : 3);
      run.clear();
    };
    for (Eigen::Index i = 0; i + 1 < path.cols(); ++i) {
      const double clearance =
          std::min(input.clearance_m[static_cast<std::size_t>(i)],
                   input.clearance_m[static_cast<std::size_t>(i + 1)]);
      if ((clearance < 0.0) != penetration) {
        flush();
        continue;
      }
      const Rgb colour = ClearanceColour(clearance, input.clearance_scale_m);
      const Eigen::Vector2d a = painter->Pixel(path.col(i));
      const Eigen::Vector2d b = painter->Pixel(path.col(i + 1));
      if (!run.empty() && colour != run_colour) {
        const cv::Point joint = run.back();
        flush();
        run.push_back(joint);
      }
      if (run.empty()) {
        run.push_back(PanelPainter::Fixed(a));
        last = a;
      }
      run_colour = colour;
      if ((b - last).norm() >= 0.5 || i + 2 == path.cols()) {
        run.push_back(PanelPainter::Fixed(b));
        last = b;
      }
    }
    flush();
  }
  if (path.cols() == 1) {
    // One point: a dot in its colour (under the start marker).
    painter->Disc(
        path.col(0), 2,
        ClearanceColour(input.clearance_m[0], input.clearance_scale_m),
        ClearanceColour(input.clearance_m[0], input.clearance_scale_m));
  }
}

void Text(cv::Mat* image, const std::string& text, int x, int y, double scale,
          int thickness = 1) {
  cv::putText(*image, text, cv::Point(x, y), cv::FONT_HERSHEY_SIMPLEX, scale,
              cv::Scalar(0, 0, 0), thickness, cv::LINE_AA);
}

// Legend and colour bar in the strip right of the panels, from row `top`.
void DrawLegend(cv::Mat* image, const StreamOverviewInput& input,
                std::size_t drawn, int left, int top) {
  const int x = left + 10;
  int y = top + 56;
  const int swatch = 30;
  const auto entry = [&](const std::string& label) {
    Text(image, label, x + swatch + 8, y + 5, kFont);
    y += 24;
  };
  Text(image, "legend", x, y - 16, kFont * 1.1, 1);
  // True object: a filled grey box.
  cv::rectangle(*image, cv::Rect(x, y - 6, swatch, 12), Colour(kTrueObjectFill),
                cv::FILLED);
  cv::rectangle(*image, cv::Rect(x, y - 6, swatch, 12), Colour(kTrueObjectEdge),
                1);
  entry("true object");
  // Envelopes: one strong and one faint outline.
  cv::line(*image, cv::Point(x, y - 3), cv::Point(x + swatch, y - 3),
           Colour(kEnvelopeColour), 2, cv::LINE_AA);
  cv::line(*image, cv::Point(x, y + 3), cv::Point(x + swatch, y + 3),
           Colour(Lighter(kEnvelopeColour, 0.7)), 1, cv::LINE_AA);
  entry("envelope (older:");
  Text(image, "fainter)", x + swatch + 8, y - 2, kFont);
  y += 20;
  // Robot path: a clearance gradient.
  for (int i = 0; i < swatch; ++i) {
    const Rgb c = ClearanceColour(input.clearance_scale_m * i / (swatch - 1),
                                  input.clearance_scale_m);
    cv::line(*image, cv::Point(x + i, y - 1), cv::Point(x + i, y + 1),
             Colour(c), 1);
  }
  entry("robot path");
  for (int i = 0; i < swatch; i += 10) {
    cv::line(*image, cv::Point(x + i, y), cv::Point(x + i + 6, y),
             Colour(kTargetColour), 2, cv::LINE_AA);
  }
  entry("target path");
  cv::circle(*image, cv::Point(x + swatch / 2, y), 5, cv::Scalar(0, 0, 0),
             cv::FILLED, cv::LINE_AA);
  entry("robot start");
  cv::rectangle(*image, cv::Rect(x + swatch / 2 - 4, y - 4, 9, 9),
                cv::Scalar(0, 0, 0), cv::FILLED);
  entry("robot end");
  cv::line(*image, cv::Point(x + swatch / 2 - 5, y - 5),
           cv::Point(x + swatch / 2 + 5, y + 5), Colour(kTargetColour), 2,
           cv::LINE_AA);
  cv::line(*image, cv::Point(x + swatch / 2 - 5, y + 5),
           cv::Point(x + swatch / 2 + 5, y - 5), Colour(kTargetColour), 2,
           cv::LINE_AA);
  entry("target (end)");
  char times[96];
  std::snprintf(times, sizeof(times), "%zu of %zu snapshots,", drawn,
                input.snapshots.size());
  Text(image, times, x, y + 4, kFont * 0.9);
  std::snprintf(times, sizeof(times), "t = %.2f .. %.2f s",
                input.snapshots.front().time_s, input.snapshots.back().time_s);
  Text(image, times, x, y + 22, kFont * 0.9);
  y += 60;

  // Colour bar: clearance 0 (bottom) .. scale (top), penetration below.
  Text(image, "clearance (m)", x, y, kFont * 1.1, 1);
  const int bar_top = y + 14;
  const int bar_height =
      std::max(60, std::min(220, image->rows - bar_top - 70));
  const int bar_x = x;
  const int bar_w = 18;
  const double scale = input.clearance_scale_m;
  for (int r = 0; r < bar_height; ++r) {
    const double value = scale * (bar_height - 1 - r) / (bar_height - 1);
    cv::line(*image, cv::Point(bar_x, bar_top + r),
             cv::Point(bar_x + bar_w - 1, bar_top + r),
             Colour(ClearanceColour(value, scale)), 1);
  }
  cv::rectangle(*image,
                cv::Rect(bar_x - 1, bar_top - 1, bar_w + 2, bar_height + 2),
                cv::Scalar(0, 0, 0), 1);
  const std::vector<double> ticks = NiceTicks(0.0, scale, 5);
  const double step = ticks.size() > 1 ? ticks[1] - ticks[0] : scale;
  for (const double v : ticks) {
    const int r =
        bar_top +
        static_cast<int>(std::lround((bar_height - 1) * (1.0 - v / scale)));
    cv::line(*image, cv::Point(bar_x + bar_w, r),
             cv::Point(bar_x + bar_w + 5, r), cv::Scalar(0, 0, 0), 1);
    std::string label = TickLabel(v, step);
    if (std::abs(v - scale) < 1e-9 * scale) label += " and more";
    Text(image, label, bar_x + bar_w + 9, r + 5, kFont * 0.9);
  }
  const int pen_top = bar_top + bar_height + 10;
  cv::rectangle(*image, cv::Rect(bar_x, pen_top, bar_w, 14),
                Colour(kPenetrationColour), cv::FILLED);
  cv::rectangle(*image, cv::Rect(bar_x - 1, pen_top - 1, bar_w + 2, 16),
                cv::Scalar(0, 0, 0), 1);
  Text(image, "< 0: penetration", bar_x + bar_w + 9, pen_top + 11, kFont * 0.9);
}

}  // namespace

Rgb ClearanceColour(double clearance_m, double scale_m) {
  if (std::isnan(clearance_m)) {
    throw std::invalid_argument("ClearanceColour: clearance is NaN");
  }
  if (!std::isfinite(scale_m) || !(scale_m > 0.0)) {
    throw std::invalid_argument(
        "ClearanceColour: scale must be finite and > 0, got " +
        FormatNumber(scale_m));
  }
  if (clearance_m < 0.0) return kPenetrationColour;
  static constexpr Rgb kRed{215, 25, 28};
  static constexpr Rgb kYellow{240, 200, 30};
  static constexpr Rgb kGreen{26, 150, 65};
  const double s = std::min(clearance_m / scale_m, 1.0);
  return s < 0.5 ? Mix(kRed, kYellow, 2.0 * s)
                 : Mix(kYellow, kGreen, 2.0 * s - 1.0);
}

StreamOverviewLayout LayoutStreamOverview(const StreamOverviewInput& input,
                                          int width, int height) {
  CheckInput(input, width, height);
  const std::vector<std::size_t> drawn = DrawnSnapshots(input.snapshots.size());
  const Panels panels =
      Arrange(input, drawn, EnvelopeMeshes(input, drawn), width, height);
  return {FrameOf(panels, 0), FrameOf(panels, 1)};
}

Image DrawStreamOverview(const StreamOverviewInput& input, int width,
                         int height) {
  CheckInput(input, width, height);
  const std::vector<std::size_t> drawn = DrawnSnapshots(input.snapshots.size());
  const std::vector<std::vector<Mesh>> envelopes = EnvelopeMeshes(input, drawn);
  const Panels panels = Arrange(input, drawn, envelopes, width, height);

  Image out;
  out.width = width;
  out.height = height;
  out.rgb.assign(static_cast<std::size_t>(width) * height * 3, 255);
  cv::Mat image(height, width, CV_8UC3, out.rgb.data());  // RGB order
  for (int panel = 0; panel < 2; ++panel) {
    // Axes, ticks and panel title from the figure renderer.
    FigureOptions options =
        PanelOptions(panel, panels.panel_width, panels.panel_height);
    options.range = panels.range[panel];
    const Image axes = RenderFigure(Figure{}, options).image;
    for (int r = 0; r < axes.height; ++r) {
      std::memcpy(
          out.rgb.data() +
              (static_cast<std::size_t>(r + panels.top_offset) * width +
               static_cast<std::size_t>(panel) * panels.panel_width) *
                  3,
          axes.rgb.data() + static_cast<std::size_t>(r) * axes.width * 3,
          static_cast<std::size_t>(axes.width) * 3);
    }
    PanelPainter painter(image, FrameOf(panels, panel), panel == 0 ? 1 : 2);

    // Oldest first; age 1 = the first drawn snapshot, 0 = the last.
    const std::size_t n = drawn.size();
    const auto age = [n](std::size_t i) {
      return n == 1 ? 0.0 : static_cast<double>(n - 1 - i) / (n - 1);
    };
    // True objects, painter's order: lowest first along the line of sight
    // (by the top of each object: x3 from above, -x2 from the side), older
    // snapshots of one height first. A mesh that has not moved by the next
    // drawn snapshot is covered by it exactly and skipped.
    const Eigen::Vector3d towards_viewer =
        panel == 0 ? Eigen::Vector3d(0.0, 0.0, 1.0)
                   : Eigen::Vector3d(0.0, -1.0, 0.0);
    struct Item {
      double top;
      std::size_t snapshot;  // index into drawn
      std::size_t mesh;
    };
    std::vector<Item> items;
    for (std::size_t i = 0; i < n; ++i) {
      const std::vector<Mesh>& meshes = input.snapshots[drawn[i]].true_meshes_W;
      const std::vector<Mesh>* next =
          i + 1 < n ? &input.snapshots[drawn[i + 1]].true_meshes_W : nullptr;
      for (std::size_t k = 0; k < meshes.size(); ++k) {
        if (meshes[k].vertices.cols() == 0) continue;
        if (next != nullptr && k < next->size() &&
            (*next)[k].vertices.cols() == meshes[k].vertices.cols() &&
            (*next)[k].triangles.cols() == meshes[k].triangles.cols() &&
            (*next)[k].vertices == meshes[k].vertices &&
            (*next)[k].triangles == meshes[k].triangles) {
          continue;
        }
        items.push_back(
            {(towards_viewer.transpose() * meshes[k].vertices).maxCoeff(), i,
             k});
      }
    }
    std::stable_sort(
        items.begin(), items.end(), [](const Item& a, const Item& b) {
          return a.top < b.top || (a.top == b.top && a.snapshot < b.snapshot);
        });
    for (const Item& item : items) {
      const Rgb fill = Lighter(kTrueObjectFill, 0.6 * age(item.snapshot));
      const Rgb edge = Lighter(kTrueObjectEdge, 0.6 * age(item.snapshot));
      painter.MeshSilhouette(
          input.snapshots[drawn[item.snapshot]].true_meshes_W[item.mesh], false,
          &fill, edge, 1);
    }
    for (std::size_t i = 0; i < n; ++i) {
      const Rgb colour = Lighter(kEnvelopeColour, 0.75 * age(i));
      const int thickness = i + 1 == n ? 2 : 1;
      for (const Mesh& mesh : envelopes[i]) {
        painter.MeshSilhouette(mesh, true, nullptr, colour, thickness);
      }
    }
    painter.Dashed(input.target_W, kTargetColour, 2, 8.0, 5.0);
    painter.Cross(input.target_W.col(input.target_W.cols() - 1), 6,
                  kTargetColour);
    DrawRobotPath(input, &painter);
    const Rgb black{0, 0, 0};
    const Rgb white{255, 255, 255};
    painter.Disc(input.robot_W.col(0), 6, black, white);
    painter.Square(input.robot_W.col(input.robot_W.cols() - 1), 5, black,
                   white);
  }
  if (!input.title.empty()) {
    int baseline = 0;
    const double scale = 0.7;
    const cv::Size size = cv::getTextSize(input.title, cv::FONT_HERSHEY_SIMPLEX,
                                          scale, 2, &baseline);
    Text(&image, input.title, (width - size.width) / 2, 24, scale, 2);
  }
  DrawLegend(&image, input, drawn.size(), 2 * panels.panel_width,
             panels.top_offset);
  return out;
}

}  // namespace plot
}  // namespace dsavoid
