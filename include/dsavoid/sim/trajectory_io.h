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
/// `{"trajectories":[{"start":[..],"final":[..],"reached":true,
/// "stalled":false,"time":s,"steps":n,"min_gamma":g,"escapes":n,
/// "clips":n}, ...]}`, keys in this order, one object per start. `time` is
/// the time of the final state in s; `min_gamma` is null when the scene has
/// no obstacles (+inf has no JSON form).
std::string FormatSummaryJson(const std::vector<TrajectorySummary>& summaries);

}  // namespace dsavoid
