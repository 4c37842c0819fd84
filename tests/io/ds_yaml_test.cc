#include "dsavoid/io/ds_yaml.h"

#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace dsavoid {
namespace {

using ::testing::HasSubstr;

YamlField Field(const std::string& text) {
  return YamlField(ParseYamlDocument(text, "f.yaml"), "f.yaml", "robot.ds");
}

TEST(DsYamlTest, ReadsALinearDsOfTheGivenDimension) {
  const DsSpec ds = ReadDsSpec(Field("{type: linear, gain: [1, 2, 3]}"), 3);
  EXPECT_EQ(ds.type, DsType::kLinear);
  EXPECT_FALSE(ds.target_given);
  EXPECT_EQ(ds.target.size(), 3);
  EXPECT_DOUBLE_EQ(ds.matrix(2, 2), 3.0);
  EXPECT_DOUBLE_EQ(ds.matrix(0, 1), 0.0);
}

TEST(DsYamlTest, ReadsALimitCycle) {
  const DsSpec ds = ReadDsSpec(
      Field("{type: limit_cycle, target: [1, 2], radius: 2, speed: -1}"), 2);
  EXPECT_EQ(ds.type, DsType::kLimitCycle);
  EXPECT_TRUE(ds.target_given);
  EXPECT_DOUBLE_EQ(ds.radius, 2.0);
  EXPECT_DOUBLE_EQ(ds.speed, -1.0);
}

TEST(DsYamlTest, ErrorsNameTheFieldPath) {
  const auto error = [](const std::string& text, int d) {
    try {
      ReadDsSpec(Field(text), d);
    } catch (const YamlError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_THAT(error("{type: spline}", 3),
              HasSubstr("f.yaml: robot.ds.type: unknown ds type 'spline'"));
  EXPECT_THAT(error("{type: linear, gain: [1, 2]}", 3),
              HasSubstr("robot.ds.gain: must have 3 numbers, got 2"));
  EXPECT_THAT(error("[1, 2]", 3), HasSubstr("robot.ds: must be a mapping"));
  EXPECT_THAT(error("{type: linear, speed: 1}", 3),
              HasSubstr("robot.ds.speed: unknown key"));
}

}  // namespace
}  // namespace dsavoid
