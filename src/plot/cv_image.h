#pragma once
// Conversion of OpenCV images to the plot stage's Image. Private to the plot
// stage (keeps OpenCV out of the public headers).

#include <opencv2/core.hpp>

#include "dsavoid/plot/image.h"

namespace dsavoid {
namespace plot {

// An 8-bit, 3-channel BGR matrix as an RGB Image of the same size.
Image ImageFromBgr(const cv::Mat& bgr);

}  // namespace plot
}  // namespace dsavoid
