#include "dsavoid/plot/streamlines.h"

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace dsavoid {
namespace plot {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(StreamlinesTest, UniformFlowGivesParallelHorizontalLines) {
  const PlaneField right = [](const Eigen::Vector2d&, Eigen::Vector2d* v) {
    *v = Eigen::Vector2d(2.0, 0.0);
    return true;
  };
  StreamlineOptions options;
  options.spacing = 0.1;
  const auto lines = TraceStreamlines(right, {0, 10, 0, 5}, options);
  // One line per row of cells (5 / (0.1 * 10) = 5 rows), each spanning
  // nearly the whole width, flowing to the right.
  ASSERT_EQ(lines.size(), 5u);
  for (const Streamline& line : lines) {
    ASSERT_GE(line.size(), 2u);
    EXPECT_LT(line.front().x(), 0.5);
    EXPECT_GT(line.back().x(), 9.5);
    EXPECT_NEAR(line.front().y(), line.back().y(), 1e-9);
  }
}

TEST(StreamlinesTest, StopsWhereTheFieldIsUndefined) {
  // A disc of radius 1 at the origin has no field: no point enters it.
  const PlaneField field = [](const Eigen::Vector2d& p, Eigen::Vector2d* v) {
    if (p.norm() < 1.0) return false;
    *v = Eigen::Vector2d(1.0, 0.3);
    return true;
  };
  const auto lines = TraceStreamlines(field, {-3, 3, -3, 3});
  ASSERT_FALSE(lines.empty());
  for (const Streamline& line : lines) {
    for (const Eigen::Vector2d& p : line) EXPECT_GE(p.norm(), 1.0 - 1e-9);
  }
}

TEST(StreamlinesTest, SinkEndsLinesAndIsDeterministic) {
  const PlaneField sink = [](const Eigen::Vector2d& p, Eigen::Vector2d* v) {
    *v = -p;
    return true;
  };
  const auto a = TraceStreamlines(sink, {-1, 1, -1, 1});
  const auto b = TraceStreamlines(sink, {-1, 1, -1, 1});
  ASSERT_EQ(a.size(), b.size());
  ASSERT_FALSE(a.empty());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]);
  // Lines flow inwards.
  for (const Streamline& line : a) {
    EXPECT_LE(line.back().norm(), line.front().norm() + 1e-12);
  }
}

TEST(StreamlinesTest, NoFieldAnywhereGivesNothing) {
  const PlaneField none = [](const Eigen::Vector2d&, Eigen::Vector2d*) {
    return false;
  };
  EXPECT_TRUE(TraceStreamlines(none, {-1, 1, -1, 1}).empty());
}

TEST(StreamlinesTest, RejectsBadInput) {
  const PlaneField f = [](const Eigen::Vector2d&, Eigen::Vector2d* v) {
    *v = Eigen::Vector2d(1, 0);
    return true;
  };
  EXPECT_THAT(
      [&] {
        TraceStreamlines(f, {0, 0, 0, 1});
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("xmin < xmax")));
  StreamlineOptions options;
  options.spacing = 0.0;
  EXPECT_THAT(
      [&] {
        TraceStreamlines(f, {0, 1, 0, 1}, options);
      },
      ThrowsMessage<std::invalid_argument>(
          HasSubstr("spacing must be in (0, 1]")));
  options = {};
  options.step = 2.0;
  EXPECT_THAT(
      [&] {
        TraceStreamlines(f, {0, 1, 0, 1}, options);
      },
      ThrowsMessage<std::invalid_argument>(
          HasSubstr("step must be in (0, 1]")));
  options = {};
  options.max_steps = 0;
  EXPECT_THAT(
      [&] {
        TraceStreamlines(f, {0, 1, 0, 1}, options);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("max_steps")));
}

}  // namespace
}  // namespace plot
}  // namespace dsavoid
