#pragma once
// Stroke outlines of the Greek letters used in axis names (OpenCV's Hershey
// fonts are ASCII only). Private to the plot stage.

#include <string>
#include <vector>

#include <Eigen/Core>

namespace dsavoid {
namespace plot {

// A glyph in units of its height: x to the right from the pen position,
// y upwards from the baseline (descenders below 0), already slanted.
struct Glyph {
  std::vector<std::vector<Eigen::Vector2d>> strokes;
  double advance = 0.0;  // pen advance after the glyph
};

// "xi" and "theta" (lower case, italic), "Gamma" (capital, upright); an
// empty glyph for any other name.
Glyph GreekGlyph(const std::string& name);

}  // namespace plot
}  // namespace dsavoid
