#include "dsavoid/core/literal_modulation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace dsavoid {
namespace {

TEST(LiteralModulationTest, Eq14BasisIsTangent) {
  const Vec<3> n(0.3, -0.5, 0.8);
  const Mat<3> E = Eq14Basis<3>(n, 0);
  EXPECT_EQ(E.col(0), n);
  for (int i = 1; i < 3; ++i) EXPECT_NEAR(E.col(i).dot(n), 0.0, 1e-15);
  // The paper's layout: e_1 = [-n_2, n_1, 0].
  EXPECT_EQ(E.col(1), Vec<3>(0.5, 0.3, 0.0));
}

TEST(LiteralModulationTest, SingularWherePivotDerivativeVanishes) {
  // Footnote 2: with dGamma/dxi_1 = 0 the basis degenerates (d >= 3; in
  // 2-D e_1 = [-n_2, n_1] is always regular).
  const Vec<3> n(0.0, 0.6, 0.8);
  Mat<3> M;
  EXPECT_FALSE(LiteralModulationMatrix<3>(n, 0.5, 1.5, 0, &M));
  ASSERT_TRUE(LiteralModulationMatrix<3>(n, 0.5, 1.5, 2, &M));
  EXPECT_TRUE((M * n).isApprox(0.5 * n));
  EXPECT_TRUE((M * Vec<3>(1, 0, 0)).isApprox(Vec<3>(1.5, 0, 0)));
}

TEST(LiteralModulationTest, RejectsBadPivot) {
  EXPECT_THAT([] { Eq14Basis<2>(Vec<2>(1, 0), 2); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("pivot, d = 2, 2")));
}

}  // namespace
}  // namespace dsavoid
