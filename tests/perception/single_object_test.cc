#include "dsavoid/perception/single_object.h"

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "superquadric_sampling.h"
#include "synthetic_shapes.h"

namespace dsavoid {
namespace {

using testing::Sampling;

// Fraction of points (frame C) inside the envelope.
double Coverage(const EnvelopeResult& r, const Eigen::Matrix3Xd& points_C) {
  int inside = 0;
  for (int i = 0; i < points_C.cols(); ++i) {
    const Eigen::Vector3d x_E =
        r.R_CE.transpose() * (points_C.col(i) - r.center_C);
    inside += r.shape().Gamma(x_E) <= 1.0;
  }
  return double(inside) / points_C.cols();
}

struct Case {
  Eigen::Vector3d axes;
  double eps1, eps2;
};

std::vector<Case> Cases() {
  return {{{0.10, 0.07, 0.12}, 0.3, 0.3}, {{0.06, 0.09, 0.12}, 0.6, 1.0},
          {{0.08, 0.11, 0.07}, 1.0, 1.0}, {{0.12, 0.08, 0.10}, 1.5, 0.6},
          {{0.07, 0.10, 0.09}, 1.0, 1.5}, {{0.09, 0.06, 0.13}, 0.3, 1.0},
          {{0.11, 0.09, 0.06}, 0.6, 0.3}, {{0.08, 0.12, 0.10}, 1.5, 1.5}};
}

TEST(FitSingleObjectTest, Explore) {
  std::mt19937 rng(1101);
  for (Sampling sampling : {Sampling::kAreaUniform, Sampling::kParametric}) {
    for (const Case& c : Cases()) {
      const Superquadric truth(c.axes, c.eps1, c.eps2);
      const Eigen::Matrix3d R = testing::RandomRotation3(&rng);
      const Eigen::Vector3d center(0.3, -0.2, 1.0);
      const Eigen::Matrix3Xd points =
          (R * testing::SampleSuperquadric(truth, 2000, sampling, &rng))
              .colwise() + center;
      const SingleObjectResult r = FitSingleObject(points);
      const EnvelopeResult& e = r.envelope;
      std::printf("%-12s e=(%.1f,%.1f) -> %s eps (%.3f, %.3f) vol/true %.3f "
                  "view %s (%s) outliers %d time %.1f ms cov %.3f %s\n",
                  ToString(sampling), c.eps1, c.eps2, ToString(e.type),
                  e.superquadric ? e.superquadric->eps1() : -1.0,
                  e.superquadric ? e.superquadric->eps2() : -1.0,
                  e.volume / truth.Volume(), ToString(r.view.mode),
                  r.view.reason.c_str(), r.outliers.count, r.timing.total_ms,
                  Coverage(e, points), e.fallback_reason.c_str());
    }
  }
}

}  // namespace
}  // namespace dsavoid
