#pragma once
// Private helper of organized_segmentation.cc for the per-object envelope
// benchmark (bench/perception_envelope_bench.cc): the exact inputs of every
// envelope fit the organized pipeline makes.

#include <vector>

#include <Eigen/Core>

#include "dsavoid/perception/envelope_fit.h"
#include "dsavoid/perception/perception_config.h"
#include "dsavoid/perception/pipeline.h"
#include "dsavoid/io/point_cloud.h"

namespace dsavoid {
namespace internal {

// One FitEnvelope call: its points (EnvelopeFitPoints of the cluster) and
// options (viewpoint and support plane set per object).
struct EnvelopeFitInput {
  Eigen::Matrix3Xd points_C;
  EnvelopeOptions options;
};

// RunOrganizedPerception, appending to `inputs` (if not null) the inputs of
// each object's envelope fit, in object order (also when
// config.fit.envelopes is false and no fit is made).
PerceptionResult RunOrganizedPerception(const PointCloud& cloud,
                                        const PerceptionConfig& config,
                                        std::vector<EnvelopeFitInput>* inputs);

}  // namespace internal
}  // namespace dsavoid
