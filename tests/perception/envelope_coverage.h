#pragma once
// The fraction of points inside an envelope, for the perception tests.

#include <Eigen/Core>

#include "dsavoid/perception/envelope_fit.h"

namespace dsavoid {
namespace testing {

// Fraction of points (frame C) with Gamma <= 1 in the envelope.
inline double Coverage(const EnvelopeResult& r,
                       const Eigen::Matrix3Xd& points_C) {
  int inside = 0;
  for (int i = 0; i < points_C.cols(); ++i) {
    const Eigen::Vector3d x_E =
        r.R_CE.transpose() * (points_C.col(i) - r.center_C);
    inside += r.shape().Gamma(x_E) <= 1.0;
  }
  return double(inside) / points_C.cols();
}

}  // namespace testing
}  // namespace dsavoid
