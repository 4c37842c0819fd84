// Automatic safety inflation: each term monotone, bounded, overridable.

#include "dsavoid/library/safety_inflation.h"

#include <functional>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace dsavoid {
namespace {

InflationInput Base() {
  InflationInput in;
  in.half_sizes = Vec<3>(0.1, 0.05, 0.2);
  in.center_W = Vec<3>(0.0, 1.0, 0.3);
  in.sensor_W = Vec<3>(0.0, -0.5, 0.8);
  in.position_covariance_W = Mat<3>::Identity() * 1e-6;
  in.fit_residual = 0.002;
  in.coverage_margin = 0.001;
  return in;
}

// eta never decreases, on any axis, as `grow` increases one input, and
// strictly increases somewhere over the range.
void ExpectMonotone(const std::function<void(double, InflationInput*)>& grow,
                    const InflationOptions& options = {}) {
  Vec<3> previous = Vec<3>::Ones();
  Vec<3> first;
  for (int step = 0; step <= 20; ++step) {
    InflationInput in = Base();
    grow(step / 20.0, &in);
    const Inflation out = ComputeInflation(in, options);
    ASSERT_TRUE((out.safety_factor.array() >= previous.array() - 1e-15).all())
        << "step " << step << ": " << out.safety_factor.transpose();
    ASSERT_TRUE((out.safety_factor.array() >= 1.0).all());
    ASSERT_TRUE((out.safety_factor.array() <= options.max_safety_factor).all());
    if (step == 0) first = out.safety_factor;
    previous = out.safety_factor;
  }
  EXPECT_GT((previous - first).maxCoeff(), 1e-6);
}

TEST(SafetyInflationTest, SensorTermGrowsWithRange) {
  ExpectMonotone([](double s, InflationInput* in) {
    in->center_W = in->sensor_W + Vec<3>(0.3, 1.0, -0.2) * (0.5 + 4.0 * s);
  });
  // The Kinect's axial noise at 3 m exceeds that at 1 m by about 10x.
  InflationInput near = Base(), far = Base();
  near.center_W = near.sensor_W + Vec<3>(0.0, 1.0, 0.0);
  far.center_W = far.sensor_W + Vec<3>(0.0, 3.0, 0.0);
  EXPECT_GT(ComputeInflation(far, {}).sensor_sigma[1],
            5.0 * ComputeInflation(near, {}).sensor_sigma[1]);
}

TEST(SafetyInflationTest, FitResidualAndCoverageTerms) {
  ExpectMonotone(
      [](double s, InflationInput* in) { in->fit_residual = 0.05 * s; });
  ExpectMonotone(
      [](double s, InflationInput* in) { in->coverage_margin = 0.05 * s; });
  // Coverage enters linearly: 1 cm uncovered adds 1 cm on every axis.
  InflationInput in = Base();
  const Inflation before = ComputeInflation(in, {});
  in.coverage_margin += 0.01;
  const Inflation after = ComputeInflation(in, {});
  EXPECT_TRUE((after.margin - before.margin).isApproxToConstant(0.01, 1e-9));
}

TEST(SafetyInflationTest, TrackCovarianceTerm) {
  ExpectMonotone([](double s, InflationInput* in) {
    in->position_covariance_W = Mat<3>::Identity() * (1e-6 + 4e-4 * s);
  });
}

TEST(SafetyInflationTest, MotionTermGrowsWithSpeedAndRhoToo) {
  ExpectMonotone([](double s, InflationInput* in) {
    in->velocity_W = Vec<3>(0.2, -1.0, 0.1) * s;
  });
  InflationInput in = Base();
  in.velocity_W = Vec<3>(0.0, 0.5, 0.0);  // along the obstacle's axis 1
  const InflationOptions options;
  const Inflation out = ComputeInflation(in, options);
  const double tau = options.perception_latency + options.control_period +
                     options.frame_period;
  EXPECT_NEAR(out.motion[1], 0.5 * tau, 1e-12);
  EXPECT_NEAR(out.motion[0], 0.0, 1e-12);
  EXPECT_NEAR(out.reactivity, 2.0, 1e-12);  // doubled at 0.5 m/s
  EXPECT_NEAR(ComputeInflation(Base(), options).reactivity, 1.0, 1e-12);
  in.velocity_W = Vec<3>(0.0, 10.0, 0.0);
  EXPECT_NEAR(ComputeInflation(in, options).reactivity, 4.0, 1e-12);
}

TEST(SafetyInflationTest, BoundedByMaxMarginAndMaxEta) {
  InflationInput in = Base();
  in.velocity_W = Vec<3>(0.0, 50.0, 0.0);
  in.coverage_margin = 1.0;
  InflationOptions options;
  const Inflation out = ComputeInflation(in, options);
  EXPECT_TRUE(out.margin_bounded);
  EXPECT_NEAR(out.margin.maxCoeff(), options.max_margin, 1e-15);
  EXPECT_TRUE(out.eta_bounded);  // 1 + 0.3 / 0.05 > 3
  EXPECT_NEAR(out.safety_factor[1], options.max_safety_factor, 1e-15);
  EXPECT_NEAR(out.safety_factor[2], 1.0 + 0.3 / 0.2, 1e-12);
}

TEST(SafetyInflationTest, ManualValuesOverride) {
  InflationInput in = Base();
  in.velocity_W = Vec<3>(1.0, 0.0, 0.0);
  InflationOptions options;
  options.safety_factor = Vec<3>(1.5, 1.5, 1.5);
  options.reactivity = 1.0;
  Inflation out = ComputeInflation(in, options);
  EXPECT_TRUE(out.manual_safety_factor);
  EXPECT_TRUE(out.manual_reactivity);
  EXPECT_EQ(out.safety_factor, Vec<3>(1.5, 1.5, 1.5));
  EXPECT_EQ(out.reactivity, 1.0);
  // The obstacle's own values win over the options'.
  in.safety_factor = Vec<3>(1.2, 1.3, 1.4);
  in.reactivity = 3.0;
  out = ComputeInflation(in, options);
  EXPECT_EQ(out.safety_factor, Vec<3>(1.2, 1.3, 1.4));
  EXPECT_EQ(out.reactivity, 3.0);
  // The computed terms are still reported.
  EXPECT_GT(out.motion[0], 0.0);
}

TEST(SafetyInflationTest, MarginIncludedGivesEtaOneAndNoMargin) {
  InflationInput in = Base();
  in.velocity_W = Vec<3>(0.3, 0.0, 0.0);
  in.fit_residual = 0.05;
  in.margin_included = true;
  InflationOptions options;
  options.safety_factor = Vec<3>::Constant(1.5);  // does not apply
  const Inflation out = ComputeInflation(in, options);
  EXPECT_TRUE(out.margin_included);
  EXPECT_FALSE(out.manual_safety_factor);
  EXPECT_EQ(out.safety_factor, Vec<3>::Ones());
  EXPECT_EQ(out.margin, Vec<3>::Zero());
  // The terms are still reported, and rho follows the speed.
  EXPECT_GT(out.sensor_sigma.minCoeff(), 0.0);
  EXPECT_GT(out.motion.x(), 0.0);
  EXPECT_GT(out.reactivity, 1.0);
  // The obstacle's own manual eta still wins.
  in.safety_factor = Vec<3>(1.2, 1.3, 1.4);
  const Inflation manual = ComputeInflation(in, options);
  EXPECT_FALSE(manual.margin_included);
  EXPECT_TRUE(manual.manual_safety_factor);
  EXPECT_EQ(manual.safety_factor, Vec<3>(1.2, 1.3, 1.4));
}

TEST(SafetyInflationTest, RejectsBadInput) {
  InflationOptions options;
  std::string why;
  options.max_safety_factor = 0.5;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("max_safety_factor"), std::string::npos) << why;
  EXPECT_THROW(ComputeInflation(Base(), options), std::invalid_argument);
  InflationInput in = Base();
  in.half_sizes[2] = 0.0;
  EXPECT_THAT([&] { ComputeInflation(in, {}); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("in.half_sizes.array() > 0.0")));
  in = Base();
  in.safety_factor = Vec<3>(1.0, 0.9, 1.0);
  EXPECT_THROW(ComputeInflation(in, {}), std::invalid_argument);
}

}  // namespace
}  // namespace dsavoid
