#include "dsavoid/plot/fit_figure.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "dsavoid/plot/figure.h"
#include "dsavoid/plot/frame.h"

namespace dsavoid {
namespace plot {
namespace {

// Convex hull of 2-D points (Andrew's monotone chain), counter-clockwise.
std::vector<Eigen::Vector2d> ConvexHull2(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(),
            [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
              return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
            });
  if (p.size() < 3) return p;
  const auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a,
                        const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> hull(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], p[i - 1]) <= 0) --k;
    hull[k++] = p[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

// A raster to draw on, clipped to the plot area of a panel.
class Painter {
 public:
  Painter(Image* image, const PlotFrame& frame)
      : image_(image), frame_(frame) {}

  void Dot(const Eigen::Vector2d& p, int radius, const Rgb& colour) {
    const Eigen::Vector2d px = frame_.ToPixel(p);
    if (!px.allFinite()) return;
    const int cx = static_cast<int>(std::floor(px.x()));
    const int cy = static_cast<int>(std::floor(px.y()));
    for (int y = cy - radius; y <= cy + radius; ++y) {
      for (int x = cx - radius; x <= cx + radius; ++x) Set(x, y, colour);
    }
  }

  void Polyline(const std::vector<Eigen::Vector2d>& points, bool closed,
                const Rgb& colour) {
    const std::size_t n = points.size();
    for (std::size_t i = 0; i + (closed ? 0 : 1) < n; ++i) {
      const Eigen::Vector2d a = frame_.ToPixel(points[i]);
      const Eigen::Vector2d b = frame_.ToPixel(points[(i + 1) % n]);
      const double length = (b - a).norm();
      if (!std::isfinite(length) || length > 1e5) continue;
      const int steps = std::max(1, static_cast<int>(std::ceil(length * 2)));
      for (int s = 0; s <= steps; ++s) {
        const Eigen::Vector2d q =
            a + (b - a) * (static_cast<double>(s) / steps);
        const int x = static_cast<int>(std::floor(q.x()));
        const int y = static_cast<int>(std::floor(q.y()));
        for (int dy = -1; dy <= 0; ++dy) {
          for (int dx = -1; dx <= 0; ++dx) Set(x + dx, y + dy, colour);
        }
      }
    }
  }

 private:
  void Set(int x, int y, const Rgb& colour) {
    const PixelRect& r = frame_.rect();
    if (x < r.left || y < r.top || x >= r.left + r.width ||
        y >= r.top + r.height || x < 0 || y < 0 || x >= image_->width ||
        y >= image_->height) {
      return;
    }
    std::uint8_t* pixel =
        &image_->rgb[3 * (static_cast<std::size_t>(y) * image_->width + x)];
    pixel[0] = colour.r;
    pixel[1] = colour.g;
    pixel[2] = colour.b;
  }

  Image* image_;
  PlotFrame frame_;
};

Rgb Darker(const Rgb& c) {
  return {static_cast<std::uint8_t>(c.r * 0.6),
          static_cast<std::uint8_t>(c.g * 0.6),
          static_cast<std::uint8_t>(c.b * 0.6)};
}

}  // namespace

Rgb ObjectColour(int id) {
  // Tableau 10.
  static constexpr Rgb kPalette[10] = {
      {31, 119, 180},  {255, 127, 14}, {44, 160, 44},   {214, 39, 40},
      {148, 103, 189}, {140, 86, 75},  {227, 119, 194}, {127, 127, 127},
      {188, 189, 34},  {23, 190, 207}};
  return kPalette[((id % 10) + 10) % 10];
}

Image RenderFitFigure(const FitFigureData& data, int panel_width,
                      int panel_height) {
  if (panel_width < 200 || panel_width > 4000 || panel_height < 200 ||
      panel_height > 4000) {
    throw std::invalid_argument(
        "RenderFitFigure: panel size out of range [200, 4000]: " +
        std::to_string(panel_width) + " x " + std::to_string(panel_height));
  }
  const Eigen::Matrix3Xd& points = data.points_C;
  if (data.labels.size() != static_cast<std::size_t>(points.cols())) {
    throw std::invalid_argument(
        "RenderFitFigure: " + std::to_string(data.labels.size()) +
        " labels for " + std::to_string(points.cols()) + " points");
  }
  const std::vector<Mesh>& meshes = data.meshes_C;
  const std::vector<Rgb>& colours = data.colours;
  if (colours.size() != meshes.size()) {
    throw std::invalid_argument(
        "RenderFitFigure: " + std::to_string(colours.size()) + " colours for " +
        std::to_string(meshes.size()) + " meshes");
  }
  const std::string& title = data.title;
  // The view frame V: x_V = R^T (x_C - origin).
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  const bool in_plane = data.plane.has_value();
  if (in_plane) {
    R = data.plane->R_CP;
    origin = data.plane->origin_C;
  }
  const auto to_view = [&](const Eigen::Vector3d& p) -> Eigen::Vector3d {
    return R.transpose() * (p - origin);
  };
  const int axes_y[2] = {1, 2};
  const char* names[2] = {"top", "side"};

  Image image;
  image.width = 2 * panel_width;
  image.height = panel_height;
  image.rgb.assign(static_cast<std::size_t>(image.width) * image.height * 3,
                   255);
  for (int panel = 0; panel < 2; ++panel) {
    const int ay = axes_y[panel];
    const auto project = [&](const Eigen::Vector3d& p_C) {
      const Eigen::Vector3d v = to_view(p_C);
      return Eigen::Vector2d(v.x(), v[ay]);
    };
    // The window: envelopes and labelled points (all points if none).
    std::vector<Eigen::Vector2d> anchors;
    for (const Mesh& mesh : meshes) {
      for (Eigen::Index i = 0; i < mesh.vertices.cols(); ++i) {
        anchors.push_back(project(mesh.vertices.col(i)));
      }
    }
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
      if (meshes.empty() || data.labels[i] != kFitLabelUnassigned) {
        anchors.push_back(project(points.col(i)));
      }
    }
    FigureOptions options;
    options.width = panel_width;
    options.height = panel_height;
    options.streamlines = false;
    options.view.axis_x = 0;
    options.view.axis_y = ay;
    options.view.point = Eigen::VectorXd::Zero(3);
    options.axis_symbol = in_plane ? "p" : "x";
    options.axis_unit = "m";
    options.title = (in_plane ? std::string(names[panel]) +
                                    (panel == 0 ? " (plane frame, p3 = normal)"
                                                : " (plane frame)")
                              : std::string(panel == 0 ? "x1-x2" : "x1-x3") +
                                    " (cloud frame, no plane)") +
                    (title.empty() ? "" : ": " + title);
    const PixelRect area = FigurePlotArea(options);
    const double aspect = area.width / area.height;
    options.range = FitRange(anchors, 0.04, aspect);
    const RenderedFigure rendered = RenderFigure(Figure{}, options);
    Image panel_image = rendered.image;
    Painter painter(&panel_image, rendered.frame);

    // Points: unassigned, table, then objects on top.
    for (int pass = 0; pass < 3; ++pass) {
      for (Eigen::Index i = 0; i < points.cols(); ++i) {
        const int label = data.labels[i];
        const int kind = label == kFitLabelUnassigned ? 0
                         : label == kFitLabelPlane    ? 1
                                                      : 2;
        if (kind != pass) continue;
        const Rgb colour = kind == 0   ? kUnassignedColour
                           : kind == 1 ? kTableColour
                                       : ObjectColour(label);
        painter.Dot(project(points.col(i)), kind == 2 ? 1 : 0, colour);
      }
    }
    // Envelope silhouettes: the hull of the projected surface mesh.
    for (std::size_t k = 0; k < meshes.size(); ++k) {
      std::vector<Eigen::Vector2d> projected;
      projected.reserve(static_cast<std::size_t>(meshes[k].vertices.cols()));
      for (Eigen::Index i = 0; i < meshes[k].vertices.cols(); ++i) {
        projected.push_back(project(meshes[k].vertices.col(i)));
      }
      painter.Polyline(ConvexHull2(projected), true, Darker(colours[k]));
    }
    // Paste the panel.
    for (int y = 0; y < panel_height; ++y) {
      std::copy_n(
          &panel_image.rgb[3 * static_cast<std::size_t>(y) * panel_width],
          3 * panel_width,
          &image.rgb[3 * (static_cast<std::size_t>(y) * image.width +
                          panel * panel_width)]);
    }
  }
  return image;
}

}  // namespace plot
}  // namespace dsavoid
