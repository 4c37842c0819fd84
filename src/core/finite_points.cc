#include "dsavoid/core/finite_points.h"

#include <sstream>
#include <stdexcept>

namespace dsavoid {

void CheckFinitePoints(const Eigen::Ref<const Eigen::Matrix3Xd>& points,
                       const char* function) {
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    if (!points.col(i).allFinite()) {
      std::ostringstream out;
      out << function << ": point " << i << " is not finite (" << points(0, i)
          << ", " << points(1, i) << ", " << points(2, i) << ")";
      throw std::invalid_argument(out.str());
    }
  }
}

}  // namespace dsavoid
