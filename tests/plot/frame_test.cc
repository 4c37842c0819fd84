#include "dsavoid/plot/frame.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace dsavoid {
namespace plot {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(PlotRangeTest, ValidatesBounds) {
  std::string why;
  EXPECT_TRUE((PlotRange{-1, 1, -2, 2}.IsValid(&why)));
  EXPECT_FALSE((PlotRange{1, 1, -2, 2}.IsValid(&why)));
  EXPECT_THAT(why, HasSubstr("xmin < xmax"));
  EXPECT_FALSE((PlotRange{0, 1, 3, 2}.IsValid(&why)));
  EXPECT_THAT(why, HasSubstr("ymin < ymax"));
  EXPECT_FALSE((PlotRange{0, std::nan(""), 0, 1}.IsValid(&why)));
  EXPECT_THAT(why, HasSubstr("finite"));
}

TEST(PlotFrameTest, MapsCornersAndBack) {
  const PlotFrame frame({-2, 2, 0, 1}, {10, 20, 400, 100});
  EXPECT_TRUE(frame.ToPixel({-2, 1}).isApprox(Eigen::Vector2d(10, 20)));
  EXPECT_TRUE(frame.ToPixel({2, 0}).isApprox(Eigen::Vector2d(410, 120)));
  const Eigen::Vector2d p(0.3, 0.7);
  EXPECT_TRUE(frame.FromPixel(frame.ToPixel(p)).isApprox(p, 1e-12));
  EXPECT_DOUBLE_EQ(frame.x_scale(), 100.0);
  EXPECT_DOUBLE_EQ(frame.y_scale(), 100.0);
}

TEST(PlotFrameTest, RejectsBadInput) {
  EXPECT_THAT(
      [] {
        PlotFrame({0, 0, 0, 1}, {0, 0, 1, 1});
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("xmin < xmax")));
  EXPECT_THAT(
      [] {
        PlotFrame({0, 1, 0, 1}, {0, 0, 0, 1});
      },
      ThrowsMessage<std::invalid_argument>(
          HasSubstr("rect.width > 0 && rect.height > 0")));
}

TEST(NiceTicksTest, PicksRoundSteps) {
  EXPECT_THAT(NiceTicks(-10, 10, 5), ::testing::ElementsAre(-10, -5, 0, 5, 10));
  const std::vector<double> t = NiceTicks(0.43, 1.57, 6);
  ASSERT_GE(t.size(), 4u);
  EXPECT_NEAR(t[1] - t[0], 0.25, 1e-12);
  EXPECT_NEAR(t.front(), 0.5, 1e-12);
  for (const double v : t) {
    EXPECT_GE(v, 0.43);
    EXPECT_LE(v, 1.57);
  }
  // A tiny interval still gets at least two ticks.
  EXPECT_GE(NiceTicks(1.0, 1.001, 2).size(), 2u);
}

TEST(NiceTicksTest, RejectsBadInput) {
  EXPECT_THAT([] { NiceTicks(1, 1, 5); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("lo < hi")));
  EXPECT_THAT([] { NiceTicks(0, 1, 1); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("target >= 2")));
}

TEST(TickLabelTest, UsesJustEnoughDecimals) {
  EXPECT_EQ(TickLabel(5.0, 5.0), "5");
  EXPECT_EQ(TickLabel(-2.5, 2.5), "-2.5");
  EXPECT_EQ(TickLabel(0.6000000001, 0.2), "0.6");
  EXPECT_EQ(TickLabel(1e-17, 0.1), "0");
  EXPECT_EQ(TickLabel(-1.25, 0.05), "-1.25");
  EXPECT_EQ(TickLabel(2e150, 1e150), "2e+150");
  EXPECT_EQ(TickLabel(1.5e-6, 5e-7), "1.5e-06");
}

TEST(FitRangeTest, PadsAndEqualisesScales) {
  const PlotRange r = FitRange({{0, 0}, {4, 1}}, 0.0, 2.0);
  EXPECT_NEAR(r.width() / r.height(), 2.0, 1e-12);
  EXPECT_LE(r.x_min, 0.0);
  EXPECT_GE(r.x_max, 4.0);
  EXPECT_LE(r.y_min, 0.0);
  EXPECT_GE(r.y_max, 1.0);
  const PlotRange single = FitRange({{3, 3}}, 0.1, 1.0);
  EXPECT_TRUE(single.IsValid(nullptr));
  EXPECT_TRUE(single.Contains({3, 3}));
  EXPECT_TRUE(FitRange({}, 0.1, 1.5).IsValid(nullptr));
}

TEST(FitRangeTest, RejectsBadInput) {
  EXPECT_THAT(
      [] {
        FitRange({{0, std::nan("")}}, 0.1, 1.0);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("p.allFinite()")));
  EXPECT_THAT([] { FitRange({}, 0.1, 0.0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("aspect > 0")));
}

}  // namespace
}  // namespace plot
}  // namespace dsavoid
