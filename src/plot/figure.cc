#include "dsavoid/plot/figure.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <stdexcept>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "dsavoid/core/check.h"
#include "dsavoid/core/constants.h"
#include "plot/cv_image.h"
#include "plot/glyphs.h"

namespace dsavoid {
namespace plot {

bool FigureOptions::IsValid(std::string* why) const {
  const auto fail = [why](const std::string& message) {
    if (why != nullptr) *why = message;
    return false;
  };
  if (width < 200 || width > 4000 || height < 200 || height > 4000) {
    return fail("figure size must be within 200..4000 pixels, got " +
                std::to_string(width) + "x" + std::to_string(height));
  }
  std::string reason;
  if (range && !range->IsValid(&reason)) return fail(reason);
  if (!view.IsValid(&reason)) return fail(reason);
  if (streamlines && !streamline_options.IsValid(&reason)) return fail(reason);
  for (const std::string* text : {&axis_symbol, &axis_unit, &title}) {
    for (const char c : *text) {
      if (c < 32 || c > 126) {
        return fail("figure text must be printable ASCII: '" + *text + "'");
      }
    }
  }
  return true;
}

namespace {

// Everything is drawn at kSuper times the output size, then averaged down
// (INTER_AREA): smooth edges, fills and text on top of LINE_AA.
constexpr int kSuper = 2;
// Sub-pixel precision of OpenCV drawing calls (coordinates x 16).
constexpr int kShift = 4;

cv::Scalar Bgr(const Rgb& c) { return cv::Scalar(c.b, c.g, c.r); }

cv::Point Fixed(const Eigen::Vector2d& p) {
  // Outlines far outside the image stay far outside; clamp keeps int range.
  const double limit = 1e6;
  return cv::Point(
      static_cast<int>(std::lround(std::clamp(p.x(), -limit, limit) * 16.0)),
      static_cast<int>(std::lround(std::clamp(p.y(), -limit, limit) * 16.0)));
}

struct Box {
  double x0, y0, x1, y1;
};

// Liang-Barsky: clips segment a-b to the box; false if nothing is left.
bool ClipSegment(const Box& box, Eigen::Vector2d* a, Eigen::Vector2d* b) {
  const Eigen::Vector2d d = *b - *a;
  double t0 = 0.0;
  double t1 = 1.0;
  const double p[4] = {-d.x(), d.x(), -d.y(), d.y()};
  const double q[4] = {a->x() - box.x0, box.x1 - a->x(), a->y() - box.y0,
                       box.y1 - a->y()};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0) return false;
      continue;
    }
    const double t = q[i] / p[i];
    if (p[i] < 0.0) {
      t0 = std::max(t0, t);
    } else {
      t1 = std::min(t1, t);
    }
    if (t0 > t1) return false;
  }
  const Eigen::Vector2d start = *a + t0 * d;
  *b = *a + t1 * d;
  *a = start;
  return true;
}

class Canvas {
 public:
  Canvas(int width, int height)
      : mat_(height * kSuper, width * kSuper, CV_8UC3, Bgr(kBackground)) {
    const double w = mat_.cols;
    const double h = mat_.rows;
    clip_ = {-w, -h, 2.0 * w, 2.0 * h};
  }

  cv::Mat& mat() { return mat_; }

  // Draws a polyline (pixel coordinates of the supersampled canvas), solid
  // or dashed (dash lengths in output pixels).
  void Polyline(const std::vector<Eigen::Vector2d>& points, bool closed,
                const Rgb& colour, double width_px, double dash_on = 0.0,
                double dash_off = 0.0) {
    if (points.size() < 2) return;
    std::vector<Eigen::Vector2d> path = points;
    if (closed) path.push_back(points.front());
    const int thickness =
        std::max(1, static_cast<int>(std::lround(width_px * kSuper)));
    std::vector<std::vector<cv::Point>> pieces;
    std::vector<cv::Point> piece;
    const auto flush = [&]() {
      if (piece.size() >= 2) pieces.push_back(piece);
      piece.clear();
    };
    const bool dashed = dash_on > 0.0 && dash_off > 0.0;
    const double on = dash_on * kSuper;
    const double period = (dash_on + dash_off) * kSuper;
    double phase = 0.0;  // arc length into the current dash period
    for (size_t i = 0; i + 1 < path.size(); ++i) {
      Eigen::Vector2d a = path[i];
      Eigen::Vector2d b = path[i + 1];
      const double full = (b - a).norm();
      if (!ClipSegment(clip_, &a, &b)) {
        flush();
        if (dashed) phase = std::fmod(phase + full, period);
        continue;
      }
      if (a != path[i]) flush();
      if (!dashed) {
        if (piece.empty()) piece.push_back(Fixed(a));
        piece.push_back(Fixed(b));
        if (b != path[i + 1]) flush();
        continue;
      }
      // Walk the segment through the dash pattern.
      const double length = (b - a).norm();
      if (length == 0.0) continue;
      double s = 0.0;
      while (s < length) {
        if (phase < on) {
          const double advance = std::min(on - phase, length - s);
          if (piece.empty()) piece.push_back(Fixed(a + (b - a) * (s / length)));
          s += advance;
          phase += advance;
          piece.push_back(Fixed(a + (b - a) * (s / length)));
          if (phase >= on) flush();
        } else {
          const double advance = std::min(period - phase, length - s);
          s += advance;
          phase += advance;
          if (phase >= period) phase = 0.0;
        }
      }
      if (b != path[i + 1]) flush();
    }
    flush();
    if (!pieces.empty()) {
      cv::polylines(mat_, pieces, false, Bgr(colour), thickness, cv::LINE_AA,
                    kShift);
    }
  }

  void FillPolygon(const std::vector<Eigen::Vector2d>& points,
                   const Rgb& colour) {
    if (points.size() < 3) return;
    std::vector<cv::Point> poly;
    poly.reserve(points.size());
    for (const Eigen::Vector2d& p : points) poly.push_back(Fixed(p));
    cv::fillPoly(mat_, std::vector<std::vector<cv::Point>>{poly}, Bgr(colour),
                 cv::LINE_AA, kShift);
  }

  void Disc(const Eigen::Vector2d& c, double radius_px, const Rgb& colour) {
    cv::circle(mat_, Fixed(c), static_cast<int>(radius_px * kSuper * 16),
               Bgr(colour), cv::FILLED, cv::LINE_AA, kShift);
  }

 private:
  cv::Mat mat_;
  Box clip_;
};

// A filled star of five points centred at c (canvas pixels).
std::vector<Eigen::Vector2d> Star(const Eigen::Vector2d& c, double outer) {
  std::vector<Eigen::Vector2d> points;
  const double inner = outer * 0.42;
  for (int k = 0; k < 10; ++k) {
    const double angle = -kPi / 2 + k * kPi / 5;
    const double r = k % 2 == 0 ? outer : inner;
    points.emplace_back(c.x() + r * std::cos(angle),
                        c.y() + r * std::sin(angle));
  }
  return points;
}

// `colour` moved towards white by `amount` in [0, 1].
Rgb Fade(const Rgb& colour, double amount) {
  const auto mix = [amount](std::uint8_t c) {
    return static_cast<std::uint8_t>(std::lround(c + amount * (255 - c)));
  };
  return {mix(colour.r), mix(colour.g), mix(colour.b)};
}

std::vector<Eigen::Vector2d> Diamond(const Eigen::Vector2d& c, double r) {
  return {{c.x(), c.y() - r},
          {c.x() + r, c.y()},
          {c.x(), c.y() + r},
          {c.x() - r, c.y()}};
}

// The parts of a closed outline where `hidden` is false, as open runs; the
// whole loop (closed again) if nothing is hidden.
std::vector<std::vector<Eigen::Vector2d>> VisibleRuns(
    const std::vector<Eigen::Vector2d>& outline,
    const std::function<bool(const Eigen::Vector2d&)>& hidden) {
  const size_t n = outline.size();
  std::vector<char> off(n);
  size_t first_hidden = n;
  for (size_t i = 0; i < n; ++i) {
    off[i] = hidden(outline[i]);
    if (off[i] && first_hidden == n) first_hidden = i;
  }
  if (first_hidden == n) {
    std::vector<Eigen::Vector2d> loop = outline;
    if (!loop.empty()) loop.push_back(loop.front());
    return {loop};
  }
  std::vector<std::vector<Eigen::Vector2d>> runs;
  std::vector<Eigen::Vector2d> run;
  for (size_t step = 1; step <= n; ++step) {
    const size_t i = (first_hidden + step) % n;
    if (off[i]) {
      if (run.size() >= 2) runs.push_back(run);
      run.clear();
    } else {
      run.push_back(outline[i]);
    }
  }
  if (run.size() >= 2) runs.push_back(run);
  return runs;
}

// Arrowhead at the middle (by length) of a pixel polyline.
void Arrow(Canvas* canvas, const std::vector<Eigen::Vector2d>& line,
           const Rgb& colour) {
  if (line.size() < 3) return;
  double total = 0.0;
  for (size_t i = 0; i + 1 < line.size(); ++i) {
    total += (line[i + 1] - line[i]).norm();
  }
  double run = 0.0;
  for (size_t i = 0; i + 1 < line.size(); ++i) {
    const double piece = (line[i + 1] - line[i]).norm();
    if (run + piece >= 0.5 * total && piece > 0.0) {
      const Eigen::Vector2d tip =
          line[i] + (line[i + 1] - line[i]) * ((0.5 * total - run) / piece);
      // Direction over a few pixels, robust to tiny steps.
      const size_t j0 = i > 2 ? i - 2 : 0;
      const size_t j1 = std::min(line.size() - 1, i + 3);
      Eigen::Vector2d u = line[j1] - line[j0];
      if (u.norm() == 0.0) return;
      u.normalize();
      const Eigen::Vector2d side(-u.y(), u.x());
      const double length = 8.0 * kSuper;
      const double half = 3.2 * kSuper;
      const Eigen::Vector2d head = tip + 0.5 * length * u;
      const Eigen::Vector2d back = tip - 0.5 * length * u;
      canvas->FillPolygon({head, back + half * side, back - half * side},
                          colour);
      return;
    }
    run += piece;
  }
}

struct Layout {
  int left;
  int right;
  int top;
  int bottom;
};

// Margins around the plot area: tick labels and axis names left and below,
// the title (if any) above.
Layout LayoutFor(const std::string& title) {
  return {82, 22, title.empty() ? 18 : 42, 64};
}

double TextScale() { return 0.5 * kSuper; }

void PutText(cv::Mat* mat, const std::string& text, const cv::Point& origin,
             double scale, const Rgb& colour) {
  cv::putText(*mat, text, origin, cv::FONT_HERSHEY_SIMPLEX, scale, Bgr(colour),
              kSuper, cv::LINE_AA);
}

cv::Size TextSize(const std::string& text, double scale, int* baseline) {
  return cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, kSuper,
                         baseline);
}

// An axis name: a Greek glyph (xi, theta, Gamma) or text, a subscript, an
// optional unit in parentheses.
struct AxisLabel {
  std::string symbol;
  std::string subscript;
  std::string unit;
};

AxisLabel StateAxisLabel(const FigureOptions& options, int axis) {
  return {options.axis_symbol, std::to_string(axis + 1), options.axis_unit};
}

// Draws `label` centred horizontally at `anchor_x` (canvas pixels) with its
// baseline at `baseline_y`, or right-aligned at `anchor_x`. Returns its
// width; draws nothing if mat is null.
double AxisName(cv::Mat* mat, const AxisLabel& label, double anchor_x,
                double baseline_y, bool right_aligned) {
  const double cap = 15.0 * kSuper;  // height of the main symbol
  const double scale = TextScale() * 1.3;
  const double sub_scale = TextScale() * 0.95;
  const std::string& index = label.subscript;
  const std::string unit = label.unit.empty() ? "" : "(" + label.unit + ")";
  int baseline = 0;
  double symbol_width = 0.0;
  const Glyph glyph = GreekGlyph(label.symbol);
  const bool greek = !glyph.strokes.empty();
  if (greek) {
    symbol_width = glyph.advance * cap;
  } else {
    symbol_width = TextSize(label.symbol, scale, &baseline).width;
  }
  const double index_width =
      index.empty() ? 0.0 : TextSize(index, sub_scale, &baseline).width;
  const double unit_width =
      unit.empty() ? 0.0 : TextSize(unit, scale, &baseline).width;
  const double total =
      symbol_width + index_width + (unit.empty() ? 1 : 7) * kSuper + unit_width;
  if (mat == nullptr) return total;
  double x = right_aligned ? anchor_x - total : anchor_x - 0.5 * total;
  const Rgb black{0, 0, 0};
  if (greek) {
    for (const std::vector<Eigen::Vector2d>& stroke : glyph.strokes) {
      std::vector<cv::Point> points;
      for (const Eigen::Vector2d& q : stroke) {
        points.push_back(
            Fixed(Eigen::Vector2d(x + q.x() * cap, baseline_y - q.y() * cap)));
      }
      cv::polylines(*mat, points, false, Bgr(black),
                    static_cast<int>(std::lround(1.6 * kSuper)), cv::LINE_AA,
                    kShift);
    }
  } else {
    PutText(mat, label.symbol,
            cv::Point(static_cast<int>(x), static_cast<int>(baseline_y)), scale,
            black);
  }
  x += symbol_width + kSuper;
  if (!index.empty()) {
    PutText(mat, index,
            cv::Point(static_cast<int>(x),
                      static_cast<int>(baseline_y + 0.3 * cap)),
            sub_scale, black);
  }
  x += index_width + 6 * kSuper;
  if (!unit.empty()) {
    PutText(mat, unit,
            cv::Point(static_cast<int>(x), static_cast<int>(baseline_y)), scale,
            black);
  }
  return total;
}

// Paints white everything outside the plot area of plot_w x plot_h pixels
// (drawing may overflow it), before the axes are drawn there.
void BlankMargins(const Layout& layout, int plot_w, int plot_h,
                  Canvas* canvas) {
  cv::Mat& mat = canvas->mat();
  const int l = layout.left * kSuper;
  const int t = layout.top * kSuper;
  const int pw = plot_w * kSuper;
  const int ph = plot_h * kSuper;
  const cv::Scalar white = Bgr(kBackground);
  cv::rectangle(mat, cv::Rect(0, 0, mat.cols, t), white, cv::FILLED);
  cv::rectangle(mat, cv::Rect(0, t + ph, mat.cols, mat.rows - t - ph), white,
                cv::FILLED);
  cv::rectangle(mat, cv::Rect(0, 0, l, mat.rows), white, cv::FILLED);
  cv::rectangle(mat, cv::Rect(l + pw, 0, mat.cols - l - pw, mat.rows), white,
                cv::FILLED);
}

void DrawAxes(Canvas* canvas, const PlotFrame& frame, const AxisLabel& x_name,
              const AxisLabel& y_name, const std::string& title) {
  cv::Mat& mat = canvas->mat();
  const PixelRect& r = frame.rect();
  const PlotRange& range = frame.range();
  const Rgb black{0, 0, 0};
  const int line = kSuper;
  const double x0 = r.left;
  const double y0 = r.top;
  const double x1 = r.left + r.width;
  const double y1 = r.top + r.height;
  cv::rectangle(mat, Fixed({x0, y0}), Fixed({x1, y1}), Bgr(black), line,
                cv::LINE_AA, kShift);
  const double tick = 6.0 * kSuper;
  const double scale = TextScale();
  int baseline = 0;
  const int text_height = TextSize("0", scale, &baseline).height;

  const int x_target = std::max(3, static_cast<int>(r.width / (95.0 * kSuper)));
  const std::vector<double> xt = NiceTicks(range.x_min, range.x_max, x_target);
  const double x_step = xt.size() > 1 ? xt[1] - xt[0] : range.width();
  for (const double v : xt) {
    const double px = frame.ToPixel({v, range.y_min}).x();
    cv::line(mat, Fixed({px, y1}), Fixed({px, y1 - tick}), Bgr(black), line,
             cv::LINE_AA, kShift);
    cv::line(mat, Fixed({px, y0}), Fixed({px, y0 + tick}), Bgr(black), line,
             cv::LINE_AA, kShift);
    const std::string label = TickLabel(v, x_step);
    const cv::Size size = TextSize(label, scale, &baseline);
    PutText(&mat, label,
            cv::Point(static_cast<int>(px - 0.5 * size.width),
                      static_cast<int>(y1 + 8 * kSuper + text_height)),
            scale, black);
  }
  const int y_target =
      std::max(3, static_cast<int>(r.height / (80.0 * kSuper)));
  const std::vector<double> yt = NiceTicks(range.y_min, range.y_max, y_target);
  const double y_step = yt.size() > 1 ? yt[1] - yt[0] : range.height();
  int widest = 0;
  for (const double v : yt) {
    const double py = frame.ToPixel({range.x_min, v}).y();
    cv::line(mat, Fixed({x0, py}), Fixed({x0 + tick, py}), Bgr(black), line,
             cv::LINE_AA, kShift);
    cv::line(mat, Fixed({x1, py}), Fixed({x1 - tick, py}), Bgr(black), line,
             cv::LINE_AA, kShift);
    const std::string label = TickLabel(v, y_step);
    const cv::Size size = TextSize(label, scale, &baseline);
    widest = std::max(widest, size.width);
    PutText(&mat, label,
            cv::Point(static_cast<int>(x0 - 6 * kSuper - size.width),
                      static_cast<int>(py + 0.5 * text_height)),
            scale, black);
  }
  // Axis names: below the x tick labels, left of the y tick labels.
  AxisName(&mat, x_name, 0.5 * (x0 + x1),
           y1 + 8 * kSuper + 2 * text_height + 18 * kSuper, false);
  // The y name: upright left of the tick labels when it is short (the
  // paper's xi_2), else turned by 90 degrees (names with a unit).
  const double y_right = x0 - 6 * kSuper - widest - 8 * kSuper;
  const double width = AxisName(nullptr, y_name, 0, 0, false);
  if (y_name.unit.empty() && width <= y_right - 2 * kSuper) {
    AxisName(&mat, y_name, y_right, 0.5 * (y0 + y1) + 7 * kSuper, true);
  } else {
    const int w = static_cast<int>(std::ceil(width)) + 4 * kSuper;
    const int h = 30 * kSuper;
    cv::Mat label(h, w, CV_8UC3, Bgr(kBackground));
    AxisName(&label, y_name, 0.5 * w, 0.62 * h, false);
    cv::Mat turned;
    cv::rotate(label, turned, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int left = std::max(0, static_cast<int>(y_right) - turned.cols);
    const int top =
        std::max(0, static_cast<int>(0.5 * (y0 + y1)) - turned.rows / 2);
    const cv::Rect roi(left, top, std::min(turned.cols, mat.cols - left),
                       std::min(turned.rows, mat.rows - top));
    cv::Mat target = mat(roi);
    cv::min(target, turned(cv::Rect(0, 0, roi.width, roi.height)), target);
  }
  if (!title.empty()) {
    const double title_scale = scale * 1.2;
    const cv::Size size = TextSize(title, title_scale, &baseline);
    PutText(&mat, title,
            cv::Point(static_cast<int>(0.5 * (x0 + x1) - 0.5 * size.width),
                      static_cast<int>(y0 - 10 * kSuper)),
            title_scale, black);
  }
}

// The supersampled canvas averaged down to width x height, as RGB.
Image ToImage(const cv::Mat& canvas, int width, int height) {
  cv::Mat small;
  cv::resize(canvas, small, cv::Size(width, height), 0, 0, cv::INTER_AREA);
  return ImageFromBgr(small);
}

void CheckDimension(const Eigen::Ref<const Eigen::VectorXd>& x, int d,
                    const char* what) {
  if (x.size() != d) {
    throw std::invalid_argument(std::string("RenderFigure: ") + what +
                                " has dimension " + std::to_string(x.size()) +
                                ", the view has " + std::to_string(d));
  }
  if (!x.allFinite()) {
    throw std::invalid_argument(std::string("RenderFigure: ") + what +
                                " is not finite");
  }
}

}  // namespace

PixelRect FigurePlotArea(const FigureOptions& options) {
  const Layout layout = LayoutFor(options.title);
  return {static_cast<double>(layout.left), static_cast<double>(layout.top),
          static_cast<double>(options.width - layout.left - layout.right),
          static_cast<double>(options.height - layout.top - layout.bottom)};
}

RenderedFigure RenderFigure(const Figure& figure,
                            const FigureOptions& options) {
  std::string why;
  if (!options.IsValid(&why))
    throw std::invalid_argument("RenderFigure: " + why);
  const SliceView& view = options.view;
  const int d = view.dimension();
  for (const Obstacle<Eigen::Dynamic>& obstacle : figure.obstacles) {
    if (obstacle.dimension() != d) {
      throw std::invalid_argument("RenderFigure: obstacle '" + obstacle.name() +
                                  "' has dimension " +
                                  std::to_string(obstacle.dimension()) +
                                  ", the view has " + std::to_string(d));
    }
  }
  for (const FigureTrajectory& trajectory : figure.trajectories) {
    if (trajectory.states.cols() == 0) {
      throw std::invalid_argument("RenderFigure: empty trajectory");
    }
    for (int i = 0; i < trajectory.states.cols(); ++i) {
      CheckDimension(trajectory.states.col(i), d, "trajectory state");
    }
    if (!trajectory.escaping.empty() &&
        trajectory.escaping.size() !=
            static_cast<size_t>(trajectory.states.cols())) {
      throw std::invalid_argument(
          "RenderFigure: trajectory escaping flags must have one entry per "
          "state");
    }
  }
  if (figure.target) CheckDimension(*figure.target, d, "target");
  for (const FigureMarker& marker : figure.markers) {
    CheckDimension(marker.x, d, "marker");
  }

  const Layout layout = LayoutFor(options.title);
  const int plot_w = options.width - layout.left - layout.right;
  const int plot_h = options.height - layout.top - layout.bottom;
  const double aspect = static_cast<double>(plot_w) / plot_h;

  // The window: given, or fitted to what moves plus nearby obstacles.
  std::vector<Eigen::Vector2d> anchors;
  for (const FigureTrajectory& trajectory : figure.trajectories) {
    for (int i = 0; i < trajectory.states.cols(); ++i) {
      anchors.push_back(view.Project(trajectory.states.col(i)));
    }
  }
  if (figure.target) anchors.push_back(view.Project(*figure.target));
  PlotRange search;
  if (options.range) {
    search = *options.range;
  } else if (!anchors.empty()) {
    search = FitRange(anchors, 0.5, aspect);
  } else {
    std::vector<Eigen::Vector2d> centres;
    for (const auto& obstacle : figure.obstacles) {
      centres.push_back(view.Project(obstacle.center()));
    }
    search = FitRange(centres, 0.5, aspect);
  }
  std::vector<ObstacleOutline> outlines;
  outlines.reserve(figure.obstacles.size());
  for (const Obstacle<Eigen::Dynamic>& obstacle : figure.obstacles) {
    outlines.push_back(OutlineObstacle(obstacle, view, search));
  }
  PlotRange range;
  if (options.range) {
    range = *options.range;
  } else {
    std::vector<Eigen::Vector2d> points = anchors;
    for (const ObstacleOutline& outline : outlines) {
      const auto& boundary =
          outline.margin.empty() ? outline.body : outline.margin;
      for (const Eigen::Vector2d& p : boundary) {
        Eigen::Vector2d q(std::clamp(p.x(), search.x_min, search.x_max),
                          std::clamp(p.y(), search.y_min, search.y_max));
        points.push_back(q);
      }
    }
    range = FitRange(points, 0.06, aspect);
  }

  Canvas canvas(options.width, options.height);
  const PlotFrame frame(range, {static_cast<double>(layout.left * kSuper),
                                static_cast<double>(layout.top * kSuper),
                                static_cast<double>(plot_w * kSuper),
                                static_cast<double>(plot_h * kSuper)});
  const auto to_pixels = [&frame](const std::vector<Eigen::Vector2d>& plane) {
    std::vector<Eigen::Vector2d> pixels;
    pixels.reserve(plane.size());
    for (const Eigen::Vector2d& p : plane) pixels.push_back(frame.ToPixel(p));
    return pixels;
  };

  for (const ObstacleOutline& outline : outlines) {
    canvas.FillPolygon(to_pixels(outline.body), kObstacleFill);
  }

  RenderedFigure result{Image{}, frame, 0};
  if (options.streamlines && figure.field) {
    const PlaneField plane = [&](const Eigen::Vector2d& p, Eigen::Vector2d* v) {
      const Eigen::VectorXd x = view.Lift(p);
      for (const Obstacle<Eigen::Dynamic>& obstacle : figure.obstacles) {
        if (obstacle.Gamma(x) < 1.0) return false;
      }
      Eigen::VectorXd xdot;
      if (!figure.field(x, &xdot) || xdot.size() != d) return false;
      *v = view.Project(xdot);
      return true;
    };
    const std::vector<Streamline> lines =
        TraceStreamlines(plane, range, options.streamline_options);
    result.num_streamlines = static_cast<int>(lines.size());
    for (const Streamline& line : lines) {
      const std::vector<Eigen::Vector2d> pixels = to_pixels(line);
      canvas.Polyline(pixels, false, kStreamlineColour, 0.9);
      Arrow(&canvas, pixels, kStreamlineColour);
    }
  }

  // Edges of overlapping obstacles are drawn as the outline of their union:
  // no edge inside another obstacle's body.
  const auto inside_other = [&](size_t k, const Eigen::Vector2d& p) {
    const Eigen::VectorXd x = view.Lift(p);
    for (size_t j = 0; j < figure.obstacles.size(); ++j) {
      if (j == k) continue;
      const Obstacle<Eigen::Dynamic>& other = figure.obstacles[j];
      const Eigen::VectorXd local =
          other.rotation().transpose() * (x - other.center());
      if (other.shape().Gamma(local) < 1.0) return true;
    }
    return false;
  };
  for (size_t k = 0; k < outlines.size(); ++k) {
    const auto hidden = [&](const Eigen::Vector2d& p) {
      return inside_other(k, p);
    };
    for (const auto& run : VisibleRuns(outlines[k].margin, hidden)) {
      canvas.Polyline(to_pixels(run), false, kMarginColour, 1.2, 6.0, 4.0);
    }
    for (const auto& run : VisibleRuns(outlines[k].body, hidden)) {
      canvas.Polyline(to_pixels(run), false, kObstacleEdge, 1.2);
    }
  }

  const double off_tolerance = 0.01 * std::max(range.width(), range.height());
  // Nominal runs underneath, then the modulated ones.
  for (const int pass : {0, 1}) {
    for (const FigureTrajectory& trajectory : figure.trajectories) {
      const bool nominal = trajectory.kind == TrajectoryKind::kNominal;
      if (nominal != (pass == 0)) continue;
      std::vector<Eigen::Vector2d> plane;
      for (int i = 0; i < trajectory.states.cols(); ++i) {
        plane.push_back(view.Project(trajectory.states.col(i)));
      }
      const std::vector<Eigen::Vector2d> pixels = to_pixels(plane);
      // Runs of states on the slice plane (within off_tolerance) and off it
      // (projected: drawn lighter and thinner); they share end points.
      std::vector<char> off(pixels.size(), 0);
      if (options.fade_off_slice && d > 2) {
        for (int i = 0; i < trajectory.states.cols(); ++i) {
          Eigen::VectorXd gap = trajectory.states.col(i) - view.point;
          gap[view.axis_x] = 0.0;
          gap[view.axis_y] = 0.0;
          if (gap.norm() <= off_tolerance) continue;
          // Off the plane: only where the projection falls on an obstacle's
          // slice does it mislead (it passes beside, above or below).
          const Eigen::VectorXd lifted = view.Lift(plane[i]);
          for (const Obstacle<Eigen::Dynamic>& obstacle : figure.obstacles) {
            if (obstacle.Gamma(lifted) < 1.0) off[i] = 1;
          }
        }
      }
      for (size_t begin = 0; begin < pixels.size();) {
        size_t end = begin + 1;
        while (end < pixels.size() && off[end] == off[begin]) ++end;
        const std::vector<Eigen::Vector2d> run(
            pixels.begin() + static_cast<long>(begin),
            pixels.begin() +
                static_cast<long>(std::min(end + 1, pixels.size())));
        const double faded = off[begin] ? 0.6 : 0.0;
        const double width = off[begin] ? 0.75 : 1.0;
        switch (trajectory.kind) {
          case TrajectoryKind::kModulated:
            canvas.Polyline(run, false, Fade(kModulatedColour, faded),
                            2.0 * width);
            break;
          case TrajectoryKind::kStalled:
            canvas.Polyline(run, false, Fade(kModulatedColour, faded),
                            2.0 * width, 7.0, 4.0);
            break;
          case TrajectoryKind::kNominal:
            canvas.Polyline(run, false, Fade(kNominalColour, faded),
                            1.8 * width, 7.0, 4.0);
            break;
        }
        begin = end;
      }
      if (!trajectory.escaping.empty()) {
        std::vector<Eigen::Vector2d> run;
        for (size_t i = 0; i < pixels.size(); ++i) {
          if (trajectory.escaping[i]) {
            if (run.empty() && i > 0) run.push_back(pixels[i - 1]);
            run.push_back(pixels[i]);
          } else if (!run.empty()) {
            run.push_back(pixels[i]);
            canvas.Polyline(run, false, kEscapeColour, 4.0);
            run.clear();
          }
        }
        canvas.Polyline(run, false, kEscapeColour, 4.0);
      }
      if (!pixels.empty()) {
        const Rgb black{0, 0, 0};
        canvas.Disc(pixels.front(), nominal ? 3.0 : 4.0, black);
        if (trajectory.kind == TrajectoryKind::kStalled) {
          const Eigen::Vector2d& e = pixels.back();
          const double h = 3.5 * kSuper;
          canvas.FillPolygon({{e.x() - h, e.y() - h},
                              {e.x() + h, e.y() - h},
                              {e.x() + h, e.y() + h},
                              {e.x() - h, e.y() + h}},
                             black);
        }
      }
    }
  }
  for (const FigureMarker& marker : figure.markers) {
    const Eigen::Vector2d c = frame.ToPixel(view.Project(marker.x));
    const double r = 7.0 * kSuper;
    std::vector<Eigen::Vector2d> outline;
    switch (marker.kind) {
      case MarkerKind::kSaddle:
        for (int i = 0; i < 32; ++i) {
          const double a = 2.0 * 3.14159265358979323846 * i / 32;
          outline.emplace_back(c.x() + r * std::cos(a),
                               c.y() + r * std::sin(a));
        }
        break;
      case MarkerKind::kMinimum:
        outline = Diamond(c, 1.25 * r);
        break;
      case MarkerKind::kSource:
        outline = {{c.x(), c.y() - 1.2 * r},
                   {c.x() + 1.04 * r, c.y() + 0.6 * r},
                   {c.x() - 1.04 * r, c.y() + 0.6 * r}};
        break;
    }
    // White inside (hollow), black outline, over everything drawn so far.
    canvas.FillPolygon(outline, kBackground);
    canvas.Polyline(outline, true, Rgb{0, 0, 0}, 1.6);
  }
  if (figure.target) {
    const Eigen::Vector2d star = frame.ToPixel(view.Project(*figure.target));
    canvas.FillPolygon(Star(star, 9.0 * kSuper), Rgb{0, 0, 0});
  }

  // Blank the margins (drawing above may overflow the plot area), then axes.
  BlankMargins(layout, plot_w, plot_h, &canvas);
  DrawAxes(&canvas, frame, StateAxisLabel(options, view.axis_x),
           StateAxisLabel(options, view.axis_y), options.title);

  result.image = ToImage(canvas.mat(), options.width, options.height);
  result.frame = PlotFrame(
      range, {static_cast<double>(layout.left), static_cast<double>(layout.top),
              static_cast<double>(plot_w), static_cast<double>(plot_h)});
  return result;
}

Image RenderPanels(const Figure& figure,
                   const std::vector<FigureOptions>& panels, int columns) {
  DSAVOID_THROW_UNLESS(!panels.empty(), panels.size());
  DSAVOID_THROW_UNLESS(columns >= 1, columns);
  int cell_w = 0;
  int cell_h = 0;
  for (const FigureOptions& panel : panels) {
    cell_w = std::max(cell_w, panel.width);
    cell_h = std::max(cell_h, panel.height);
  }
  const int n = static_cast<int>(panels.size());
  const int cols = std::min(columns, n);
  const int rows = (n + cols - 1) / cols;
  Image out;
  out.width = cols * cell_w;
  out.height = rows * cell_h;
  out.rgb.assign(static_cast<size_t>(out.width) * out.height * 3, 255);
  for (int k = 0; k < n; ++k) {
    const Image panel = RenderFigure(figure, panels[k]).image;
    const int x0 = (k % cols) * cell_w;
    const int y0 = (k / cols) * cell_h;
    for (int r = 0; r < panel.height; ++r) {
      std::memcpy(
          out.rgb.data() + (static_cast<size_t>(y0 + r) * out.width + x0) * 3,
          panel.rgb.data() + static_cast<size_t>(r) * panel.width * 3,
          static_cast<size_t>(panel.width) * 3);
    }
  }
  return out;
}

bool SeriesOptions::IsValid(std::string* why) const {
  FigureOptions figure;
  figure.width = width;
  figure.height = height;
  figure.range = range;
  figure.streamlines = false;
  figure.axis_symbol = symbol;
  figure.axis_unit = subscript;
  figure.title = title;
  return figure.IsValid(why);
}

RenderedFigure RenderSeries(const SeriesFigure& figure,
                            const SeriesOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) {
    throw std::invalid_argument("RenderSeries: " + why);
  }
  std::vector<Eigen::Vector2d> points;
  for (size_t k = 0; k < figure.series.size(); ++k) {
    const TimeSeries& series = figure.series[k];
    if (series.t.size() != series.value.size()) {
      throw std::invalid_argument(
          "RenderSeries: series " + std::to_string(k) + " has " +
          std::to_string(series.t.size()) + " times but " +
          std::to_string(series.value.size()) + " values");
    }
    for (size_t i = 0; i < series.t.size(); ++i) {
      if (!std::isfinite(series.t[i]) || !std::isfinite(series.value[i]) ||
          (i > 0 && series.t[i] < series.t[i - 1])) {
        throw std::invalid_argument(
            "RenderSeries: series " + std::to_string(k) + " sample " +
            std::to_string(i) + " is not finite or goes back in time");
      }
      points.emplace_back(series.t[i], series.value[i]);
    }
  }
  const Layout layout = LayoutFor(options.title);
  const int plot_w = options.width - layout.left - layout.right;
  const int plot_h = options.height - layout.top - layout.bottom;
  PlotRange range;
  if (options.range) {
    range = *options.range;
  } else {
    range = {0.0, 1.0, 0.0, 1.0};
    if (!points.empty()) {
      range = {points.front().x(), points.front().x(), 0.0, 0.0};
      for (const Eigen::Vector2d& p : points) {
        range.x_min = std::min(range.x_min, p.x());
        range.x_max = std::max(range.x_max, p.x());
        range.y_min = std::min(range.y_min, p.y());
        range.y_max = std::max(range.y_max, p.y());
      }
    }
    if (figure.level) {
      range.y_min = std::min(range.y_min, *figure.level);
      range.y_max = std::max(range.y_max, *figure.level);
    }
    if (!(range.x_max > range.x_min)) range.x_max = range.x_min + 1.0;
    if (!(range.y_max > range.y_min)) range.y_max = range.y_min + 1.0;
    range.y_max += 0.05 * range.height();
  }
  Canvas canvas(options.width, options.height);
  const PlotFrame frame(range, {static_cast<double>(layout.left * kSuper),
                                static_cast<double>(layout.top * kSuper),
                                static_cast<double>(plot_w * kSuper),
                                static_cast<double>(plot_h * kSuper)});
  if (figure.level) {
    canvas.Polyline({frame.ToPixel({range.x_min, *figure.level}),
                     frame.ToPixel({range.x_max, *figure.level})},
                    false, kMarginColour, 1.2, 6.0, 4.0);
  }
  for (const int pass : {0, 1}) {
    for (const TimeSeries& series : figure.series) {
      const bool nominal = series.kind == TrajectoryKind::kNominal;
      if (nominal != (pass == 0)) continue;
      std::vector<Eigen::Vector2d> pixels;
      for (size_t i = 0; i < series.t.size(); ++i) {
        pixels.push_back(frame.ToPixel({series.t[i], series.value[i]}));
      }
      if (nominal) {
        canvas.Polyline(pixels, false, kNominalColour, 1.8, 7.0, 4.0);
      } else {
        canvas.Polyline(pixels, false, kModulatedColour, 2.0);
      }
    }
  }
  BlankMargins(layout, plot_w, plot_h, &canvas);
  DrawAxes(&canvas, frame, AxisLabel{"t", "", "s"},
           AxisLabel{options.symbol, options.subscript, ""}, options.title);
  RenderedFigure result{ToImage(canvas.mat(), options.width, options.height),
                        PlotFrame(range, {static_cast<double>(layout.left),
                                          static_cast<double>(layout.top),
                                          static_cast<double>(plot_w),
                                          static_cast<double>(plot_h)}),
                        0};
  return result;
}

}  // namespace plot
}  // namespace dsavoid
