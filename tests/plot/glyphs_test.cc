// The Greek glyphs are private to the plot stage (src/plot/glyphs.h).
#include "../../src/plot/glyphs.h"

#include <gtest/gtest.h>

namespace dsavoid {
namespace plot {
namespace {

TEST(GlyphsTest, XiAndThetaFitTheirBox) {
  for (const char* name : {"xi", "theta", "Gamma"}) {
    const Glyph glyph = GreekGlyph(name);
    ASSERT_FALSE(glyph.strokes.empty()) << name;
    EXPECT_GT(glyph.advance, 0.3);
    for (const auto& stroke : glyph.strokes) {
      ASSERT_GE(stroke.size(), 2u);
      for (const Eigen::Vector2d& p : stroke) {
        EXPECT_GE(p.x(), -0.1) << name;
        EXPECT_LE(p.x(), glyph.advance + 0.15) << name;
        EXPECT_GE(p.y(), -0.35) << name;
        EXPECT_LE(p.y(), 1.1) << name;
      }
    }
  }
}

TEST(GlyphsTest, OtherNamesHaveNoGlyph) {
  EXPECT_TRUE(GreekGlyph("x").strokes.empty());
  EXPECT_TRUE(GreekGlyph("").strokes.empty());
}

}  // namespace
}  // namespace plot
}  // namespace dsavoid
