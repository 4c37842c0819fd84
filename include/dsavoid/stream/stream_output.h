#pragma once
/// @file
/// The files of `dsavoid stream` (docs/stream.md, "Outputs"): the summary
/// (JSON), the robot trajectory (CSV) and the depth frames (16-bit PNG in
/// millimetres, sensor/depth_png.h). Every file is written atomically
/// (io/atomic_file.h): complete or not at all. The figures (overview,
/// video) are drawn by the plot stage from the same StreamResult.

#include <string>

#include "dsavoid/stream/stream_loop.h"

namespace dsavoid {

/// The summary as JSON text: `scene`, `frames`, `control_steps`, `reached`,
/// `time_to_target` (s, null if never), `min_clearance_m` (null if no
/// object), `penetrations`, `quasi_static_violations`, `tracks` [{`id`,
/// `label`, `recognised`, `refits`, `max_eta`}], `latency_ms`
/// {`render`, `perception`: {`median`, `p99`}, `control_step_us`:
/// {`median`, `p99`} (microseconds)}, `perception_hz`, `control_hz`; then
/// `source` ("scene" or "replay"), `ground_truth`, `duration`,
/// `final_distance`, `escapes`, `target_unreachable`,
/// `target_unreachable_steps`, `quasi_static_raw_violations`, `faults`
/// {every StreamFaults count},
/// `ground_truth_us`, `cpu_s` {`perception`, `control`}, `wall_s`,
/// `realtime`. A replay (no ground truth) has `min_clearance_m`,
/// `penetrations`, `ground_truth_us` and `latency_ms.render` null and
/// `latency_ms.load`; without a robot `reached`, `control_hz`,
/// `final_distance` and `latency_ms.control_step_us` are null.
std::string StreamSummaryJson(const StreamResult& result, bool realtime);

/// The trajectory as CSV: `t,x1,x2,x3,xdot1,xdot2,xdot3,target1,target2,
/// target3,clearance,gamma_min,world_age,waiting,escaping`, one row per
/// kept control step (non-finite values as `inf`, `nan`).
std::string TrajectoryCsv(const StreamResult& result);

/// Writes DIR/summary.json and DIR/trajectory.csv. DIR must exist.
/// @throws InputError if a file cannot be written.
void WriteStreamOutputs(const StreamResult& result, bool realtime,
                        const std::string& dir);

/// An observer writing each frame's depth as DIR/depth_<k>.png (k with 6
/// digits) into the existing folder `dir`, then calling `next` (if any).
/// @throws InputError (from the observer) if a file cannot be written.
StreamObserver DepthPngObserver(const std::string& dir,
                                StreamObserver next = {});

}  // namespace dsavoid
