#include "cli/fit_plot.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "dsavoid/geometry/envelope_mesh.h"
#include "dsavoid/plot/figure.h"
#include "dsavoid/plot/frame.h"

namespace dsavoid {
namespace {

constexpr plot::Rgb kUnassignedColour{205, 205, 205};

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
  Painter(plot::Image* image, const plot::PlotFrame& frame)
      : image_(image), frame_(frame) {}

  void Dot(const Eigen::Vector2d& p, int radius, const plot::Rgb& colour) {
    const Eigen::Vector2d px = frame_.ToPixel(p);
    if (!px.allFinite()) return;
    const int cx = static_cast<int>(std::floor(px.x()));
    const int cy = static_cast<int>(std::floor(px.y()));
    for (int y = cy - radius; y <= cy + radius; ++y) {
      for (int x = cx - radius; x <= cx + radius; ++x) Set(x, y, colour);
    }
  }

  void Polyline(const std::vector<Eigen::Vector2d>& points, bool closed,
                const plot::Rgb& colour) {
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
  void Set(int x, int y, const plot::Rgb& colour) {
    const plot::PixelRect& r = frame_.rect();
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

  plot::Image* image_;
  plot::PlotFrame frame_;
};

plot::Rgb Darker(const plot::Rgb& c) {
  return {static_cast<std::uint8_t>(c.r * 0.6),
          static_cast<std::uint8_t>(c.g * 0.6),
          static_cast<std::uint8_t>(c.b * 0.6)};
}

}  // namespace

plot::Rgb ObjectColour(int id) {
  // Tableau 10.
  static constexpr plot::Rgb kPalette[10] = {
      {31, 119, 180},  {255, 127, 14}, {44, 160, 44},   {214, 39, 40},
      {148, 103, 189}, {140, 86, 75},  {227, 119, 194}, {127, 127, 127},
      {188, 189, 34},  {23, 190, 207}};
  return kPalette[((id % 10) + 10) % 10];
}

std::vector<Mesh> EnvelopeMeshes(const PerceptionResult& result,
                                 std::vector<plot::Rgb>* colours) {
  std::vector<Mesh> meshes;
  colours->clear();
  if (result.plane) {
    meshes.push_back(SurfaceMesh(result.plane->envelope.ToObstacle("table")));
    colours->push_back(kTableColour);
  }
  for (const PerceivedObject& object : result.objects) {
    if (!object.obstacle) continue;
    meshes.push_back(SurfaceMesh(*object.obstacle));
    colours->push_back(ObjectColour(object.id));
  }
  return meshes;
}

plot::Image RenderFitPlot(const PerceptionResult& result,
                          const std::vector<Mesh>& meshes,
                          const std::vector<plot::Rgb>& colours,
                          const std::string& title, int panel_width,
                          int panel_height) {
  if (panel_width < 200 || panel_width > 4000 || panel_height < 200 ||
      panel_height > 4000) {
    throw std::invalid_argument("RenderFitPlot: panel size out of range");
  }
  // The view frame V: x_V = R^T (x_S - origin).
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  const bool in_plane = result.plane.has_value();
  if (in_plane) {
    R = result.plane->plane.R_SP;
    origin = result.plane->plane.origin_S;
  }
  const auto to_view = [&](const Eigen::Vector3d& p) -> Eigen::Vector3d {
    return R.transpose() * (p - origin);
  };
  const Eigen::Matrix3Xd& points = result.filtered_points_S;
  const int axes_y[2] = {1, 2};
  const char* names[2] = {"top", "side"};

  plot::Image image;
  image.width = 2 * panel_width;
  image.height = panel_height;
  image.rgb.assign(static_cast<std::size_t>(image.width) * image.height * 3,
                   255);
  for (int panel = 0; panel < 2; ++panel) {
    const int ay = axes_y[panel];
    const auto project = [&](const Eigen::Vector3d& p_S) {
      const Eigen::Vector3d v = to_view(p_S);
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
      if (meshes.empty() || result.labels[i] != kLabelUnassigned) {
        anchors.push_back(project(points.col(i)));
      }
    }
    plot::FigureOptions options;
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
    // Plot area as RenderFigure lays it out (margins 82 + 22, 42 + 64).
    const double aspect =
        static_cast<double>(panel_width - 104) / (panel_height - 106);
    options.range = plot::FitRange(anchors, 0.04, aspect);
    const plot::RenderedFigure rendered =
        plot::RenderFigure(plot::Figure{}, options);
    plot::Image panel_image = rendered.image;
    Painter painter(&panel_image, rendered.frame);

    // Points: unassigned, table, then objects on top.
    for (int pass = 0; pass < 3; ++pass) {
      for (Eigen::Index i = 0; i < points.cols(); ++i) {
        const int label = result.labels[i];
        const int kind = label == kLabelUnassigned ? 0
                         : label == kLabelPlane    ? 1
                                                   : 2;
        if (kind != pass) continue;
        const plot::Rgb colour = kind == 0   ? kUnassignedColour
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

}  // namespace dsavoid
