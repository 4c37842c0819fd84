#pragma once
// The decomposition of a cluster into part obstacles (fit.decomposition),
// shared by the unorganized (pipeline.cc) and organized
// (organized_segmentation.cc) paths.

#include "dsavoid/perception/convex_decomposition.h"
#include "dsavoid/perception/envelope_fit.h"
#include "dsavoid/perception/pipeline.h"

namespace dsavoid {

// FitDecomposedEnvelope on object->points_C: sets object->decomposition,
// object->envelope (the whole-cluster envelope) and, when decomposed,
// object->part_obstacles (unnamed; see NamePartObstacles).
void AttachDecomposition(const DecompositionOptions& options,
                         const EnvelopeOptions& envelope_options,
                         PerceivedObject* object);

// Names object->part_obstacles `object<id>_part<k>`.
void NamePartObstacles(PerceivedObject* object);

}  // namespace dsavoid
