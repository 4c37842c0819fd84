#pragma once
/// @file
/// Machine-readable outputs of `dsavoid simulate`: the trajectories (CSV)
/// and the per-trajectory summary (JSON).

#include <string>
#include <vector>

#include "dsavoid/sim/scene_simulation.h"

namespace dsavoid {

/// CSV with header `traj,t,x1..xd,v1..vd,gamma_min` and one line per
/// recorded state: `traj` the index of the start in `simulation.starts`
/// (from 0), t in s, x the state, v the velocity followed from it (the
/// modulated velocity, or alpha e during an Algorithm 1 escape), gamma_min
/// the smallest Gamma over the obstacles (`inf` without obstacles). Numbers
/// with 17 significant digits.
std::string FormatTrajectoriesCsv(const SceneSimulation& simulation);

/// JSON, one trajectory object per line, numbers round-trip exact:
///
///     {"trajectories": [
///       {"start":[..],"final":[..],"status":"reached","reached":true,
///        "stalled":false,"time":s,"steps":n,"gamma_min":g,"escapes":n,
///        "clips":n,"substeps":n,"stall_reason":null},
///       ...
///     ]}
///
/// one object per start, keys in this order:
/// - `start`, `final`: the start and final states (d numbers each);
/// - `status`: how it ended (TrajectoryStatusName): "reached",
///   "stalled", "non_finite" (f turned non-finite; `final` is the last
///   finite state) or "running" (still moving when `duration` ran out);
/// - `reached`, `stalled`: status == "reached", status == "stalled";
/// - `time`: the time of the final state in s; `steps`: control steps;
/// - `gamma_min`: the smallest Gamma_min over all states, null when the
///   scene has no obstacles (+inf has no JSON form);
/// - `escapes`: Algorithm 1 episodes; `clips`: steps shortened by the
///   boundary-safe stepping; `substeps`: substeps of split RK4 steps;
/// - `stall_reason`: null unless stalled, else "boundary" or "unresolved"
///   (StallReasonName).
std::string FormatSummaryJson(const std::vector<TrajectorySummary>& summaries);

}  // namespace dsavoid
