#include "dsavoid/sim/trajectory_io.h"

#include <cmath>

#include <nlohmann/json.hpp>

#include "dsavoid/io/csv.h"

namespace dsavoid {
namespace {

nlohmann::ordered_json Array(const Eigen::VectorXd& v) {
  nlohmann::ordered_json array = nlohmann::ordered_json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) array.push_back(v[i]);
  return array;
}

}  // namespace

std::string FormatTrajectoriesCsv(const SceneSimulation& simulation) {
  const int d = simulation.dimension;
  std::vector<std::string> columns = {"traj", "t"};
  for (const std::string& name : NumberedColumns("x", d))
    columns.push_back(name);
  for (const std::string& name : NumberedColumns("v", d))
    columns.push_back(name);
  columns.push_back("gamma_min");
  Eigen::Index rows = 0;
  for (const auto& trajectory : simulation.trajectories) {
    rows += static_cast<Eigen::Index>(trajectory.size());
  }
  Eigen::MatrixXd table(rows, 3 + 2 * d);
  Eigen::Index row = 0;
  for (size_t j = 0; j < simulation.trajectories.size(); ++j) {
    for (const TrajectorySample& sample : simulation.trajectories[j]) {
      table(row, 0) = static_cast<double>(j);
      table(row, 1) = sample.t;
      table.block(row, 2, 1, d) = sample.x.transpose();
      table.block(row, 2 + d, 1, d) = sample.v.transpose();
      table(row, 2 + 2 * d) = sample.gamma_min;
      ++row;
    }
  }
  return FormatCsv(columns, table);
}

std::string FormatSummaryJson(const std::vector<TrajectorySummary>& summaries) {
  // One trajectory per line: compact, yet readable and diffable.
  std::string text = "{\"trajectories\": [";
  const char* separator = "\n  ";
  for (const TrajectorySummary& s : summaries) {
    nlohmann::ordered_json entry;
    entry["start"] = Array(s.start);
    entry["final"] = Array(s.final_state);
    entry["status"] = TrajectoryStatusName(s.status);
    entry["reached"] = s.reached;
    entry["stalled"] = s.stalled;
    entry["time"] = s.time;
    entry["steps"] = s.steps;
    entry["gamma_min"] = std::isfinite(s.gamma_min)
                             ? nlohmann::ordered_json(s.gamma_min)
                             : nlohmann::ordered_json(nullptr);
    entry["escapes"] = s.escapes;
    entry["clips"] = s.clips;
    entry["substeps"] = s.substeps;
    entry["stall_reason"] =
        s.stall_reason == StallReason::kNone
            ? nlohmann::ordered_json(nullptr)
            : nlohmann::ordered_json(StallReasonName(s.stall_reason));
    text += separator + entry.dump();
    separator = ",\n  ";
  }
  return text + (summaries.empty() ? "]}\n" : "\n]}\n");
}

}  // namespace dsavoid
