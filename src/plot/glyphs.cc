#include "plot/glyphs.h"

#include <cmath>

namespace dsavoid {
namespace plot {
namespace {

constexpr double kSlant = 0.2;  // italic shear: x += kSlant * y

// Catmull-Rom spline through the control points, 8 samples per span.
std::vector<Eigen::Vector2d> Smooth(const std::vector<Eigen::Vector2d>& c) {
  std::vector<Eigen::Vector2d> out;
  const int n = static_cast<int>(c.size());
  for (int i = 0; i + 1 < n; ++i) {
    const Eigen::Vector2d& p0 = c[i > 0 ? i - 1 : 0];
    const Eigen::Vector2d& p1 = c[i];
    const Eigen::Vector2d& p2 = c[i + 1];
    const Eigen::Vector2d& p3 = c[i + 2 < n ? i + 2 : n - 1];
    for (int k = 0; k < 8; ++k) {
      const double t = k / 8.0;
      const double t2 = t * t;
      const double t3 = t2 * t;
      out.push_back(0.5 * (2.0 * p1 + (p2 - p0) * t +
                           (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * t2 +
                           (3.0 * p1 - p0 - 3.0 * p2 + p3) * t3));
    }
  }
  out.push_back(c.back());
  return out;
}

void Slant(Glyph* glyph) {
  for (auto& stroke : glyph->strokes) {
    for (Eigen::Vector2d& p : stroke) p.x() += kSlant * p.y();
  }
}

}  // namespace

Glyph GreekGlyph(const std::string& name) {
  Glyph glyph;
  if (name == "xi") {
    // Top hook, small upper bowl, waist, larger lower bowl, tail.
    glyph.strokes.push_back(Smooth({{0.52, 1.02},
                                    {0.36, 1.00},
                                    {0.22, 0.93},
                                    {0.19, 0.82},
                                    {0.28, 0.72},
                                    {0.46, 0.68},
                                    {0.26, 0.63},
                                    {0.10, 0.52},
                                    {0.05, 0.36},
                                    {0.10, 0.19},
                                    {0.26, 0.08},
                                    {0.44, 0.03},
                                    {0.52, -0.07},
                                    {0.48, -0.19},
                                    {0.37, -0.27}}));
    glyph.advance = 0.66;
  } else if (name == "theta") {
    std::vector<Eigen::Vector2d> oval;
    for (int k = 0; k <= 48; ++k) {
      const double a = 6.283185307179586 * k / 48;
      oval.emplace_back(0.28 + 0.22 * std::cos(a), 0.5 + 0.5 * std::sin(a));
    }
    glyph.strokes.push_back(oval);
    glyph.strokes.push_back({{0.07, 0.52}, {0.49, 0.52}});
    glyph.advance = 0.72;
  } else if (name == "Gamma") {
    // Upright, as capital Greek letters are set in mathematics.
    glyph.strokes.push_back(
        {{0.14, 0.0}, {0.14, 0.95}, {0.66, 0.95}, {0.66, 0.84}});
    glyph.advance = 0.74;
    return glyph;
  } else {
    return glyph;
  }
  Slant(&glyph);
  return glyph;
}

}  // namespace plot
}  // namespace dsavoid
