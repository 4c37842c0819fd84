// The validation report figure: size, content, bad input.

#include "dsavoid/plot/validation_figure.h"

#include "dsavoid/plot/fit_figure.h"

#include <stdexcept>

#include <gtest/gtest.h>

namespace dsavoid {
namespace plot {
namespace {

TEST(ValidationFigureTest, DrawsBothPanels) {
  std::vector<ValidationSeries> series(2);
  series[0] = {"ours", {1.1, 1.2, 1.3, 0.0}, {1.0, 1.0, 0.995}};
  series[1] = {"aabb", {2.0, 2.5, 3.0}, {1.0, 1.0, 1.0}};
  const Image image = RenderValidationFigure(series, "test", 400, 300);
  EXPECT_EQ(image.width, 800);
  EXPECT_EQ(image.height, 330);
  int coloured = 0;
  for (int y = 0; y < image.height; y += 2) {
    for (int x = 0; x < image.width; x += 2) {
      const Rgb c = image.At(x, y);
      if (c == ObjectColour(0) || c == ObjectColour(1)) ++coloured;
    }
  }
  EXPECT_GT(coloured, 100);
  EXPECT_THROW(RenderValidationFigure({}, "", 400, 300), std::invalid_argument);
  EXPECT_THROW(RenderValidationFigure(series, "", 100, 300),
               std::invalid_argument);
}

}  // namespace
}  // namespace plot
}  // namespace dsavoid
