#pragma once
/// @file
/// The pictures of a closed-loop run (docs/stream.md, "Overview figure and
/// video"): the overview figure's input made from a StreamResult, and an
/// observer that writes each delivered depth frame with the published
/// envelopes' outlines to a video.

#include <string>

#include "dsavoid/io/stream_scene.h"
#include "dsavoid/plot/depth_video.h"
#include "dsavoid/plot/stream_overview.h"
#include "dsavoid/stream/stream_loop.h"

namespace dsavoid {

/// The overview of a run: every snapshot of `result` with the true meshes
/// of `scene` posed at that frame (TruePoses) and the obstacles the
/// controller used; the robot path coloured by its true clearance (steps
/// with no true object nearby get a clearance far above the colour scale),
/// the target path. Needs options.keep_snapshots and a kept trajectory.
/// @throws std::invalid_argument if the result has no snapshot or no
///   trajectory sample, or the scene does not match it.
plot::StreamOverviewInput StreamOverviewOf(const StreamScene& scene,
                                           const StreamResult& result);

/// An observer that renders each delivered frame (plot::RenderDepthOverlay:
/// depth colourised over [near_m, far_m] of the camera's range as seen in
/// the first frame, the published envelopes' outlines, the time) into
/// `writer` (which must outlive the run), then calls `next`. The writer's
/// size must be the camera's.
StreamObserver DepthVideoObserver(const CameraSpec& camera,
                                  plot::DepthVideoWriter* writer,
                                  StreamObserver next = {});

}  // namespace dsavoid
