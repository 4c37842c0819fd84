#include "dsavoid/stream/stream_output.h"

#include <cmath>
#include <cstdio>
#include <utility>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "dsavoid/io/atomic_file.h"
#include "dsavoid/io/csv.h"
#include "dsavoid/sensor/depth_png.h"

namespace dsavoid {
namespace {

using Json = nlohmann::ordered_json;

// A number, or null where it is not finite (JSON has no inf or NaN).
Json Number(double value) {
  if (!std::isfinite(value)) return Json(nullptr);
  return Json(value);
}

Json Latency(const LatencyStats& stats) {
  return Json{{"median", stats.median}, {"p99", stats.p99}};
}

// As Latency, null where nothing was measured.
Json LatencyOrNull(const LatencyStats& stats) {
  if (stats.count == 0) return Json(nullptr);
  return Latency(stats);
}

std::string JoinPath(const std::string& dir, const std::string& name) {
  if (dir.empty() || dir.back() == '/') return dir + name;
  return dir + "/" + name;
}

}  // namespace

std::string StreamSummaryJson(const StreamResult& result, bool realtime) {
  Json json;
  json["scene"] = result.scene;
  json["frames"] = result.frames;
  json["control_steps"] = result.control_steps;
  // Without a robot (a replay of clouds alone) nothing is reached or
  // controlled; without ground truth (a replay) no clearance is known:
  // null, not 0.
  json["reached"] = result.has_robot ? Json(result.reached) : Json(nullptr);
  json["time_to_target"] = Number(result.time_to_target);
  json["min_clearance_m"] = Number(result.min_clearance_m);
  json["penetrations"] =
      result.ground_truth ? Json(result.penetrations) : Json(nullptr);
  json["quasi_static_violations"] = result.quasi_static_violations;
  Json tracks = Json::array();
  for (const StreamTrack& track : result.tracks) {
    tracks.push_back(Json{{"id", track.id},
                          {"label", track.label},
                          {"recognised", track.recognised},
                          {"refits", track.refits},
                          {"max_eta", track.max_eta},
                          {"plane", track.plane},
                          {"frames", track.frames},
                          {"fits",
                           {{"new_track", track.fits_new},
                            {"not_covered", track.fits_not_covered},
                            {"extent_changed", track.fits_extent_changed}}},
                          {"nearest_object", track.nearest_object}});
  }
  json["tracks"] = tracks;
  json["latency_ms"] = Json{
      {"render", result.replay ? LatencyOrNull(result.render_ms)
                               : Latency(result.render_ms)},
      {"perception", Latency(result.perception_ms)},
      {"control_step_us",
       result.has_robot ? Latency(result.control_step_us) : Json(nullptr)}};
  if (result.replay) json["latency_ms"]["load"] = Latency(result.load_ms);
  json["perception_hz"] = result.perception_hz;
  json["control_hz"] =
      result.has_robot ? Json(result.control_hz) : Json(nullptr);
  json["source"] = result.replay ? "replay" : "scene";
  json["ground_truth"] = result.ground_truth;
  json["duration"] = result.duration;
  json["final_distance"] = Number(result.final_distance);
  json["escapes"] = result.escapes;
  json["target_unreachable"] = result.target_unreachable;
  json["target_unreachable_steps"] = result.target_unreachable_steps;
  json["quasi_static_raw_violations"] = result.quasi_static_raw_violations;
  const StreamFaults& f = result.faults;
  json["faults"] = Json{{"dropped_frames", f.dropped_frames},
                        {"late_frames", f.late_frames},
                        {"empty_frames", f.empty_frames},
                        {"corrupt_frames", f.corrupt_frames},
                        {"invalid_pixels", f.invalid_pixels},
                        {"perception_failures", f.perception_failures},
                        {"inside_margin", f.inside_margin},
                        {"inside_steps", f.inside_steps},
                        {"waiting_steps", f.waiting_steps},
                        {"unguarded_steps", f.unguarded_steps}};
  json["ground_truth_us"] =
      result.ground_truth ? Latency(result.ground_truth_us) : Json(nullptr);
  json["perception_parts_ms"] =
      Json{{"cloud", result.replay ? LatencyOrNull(result.cloud_ms)
                                   : Latency(result.cloud_ms)},
           {"segment", Latency(result.segment_ms)},
           {"process", Latency(result.process_ms)},
           {"fit", Latency(result.fit_ms)}};
  json["fits"] = result.fits;
  json["cpu_s"] = Json{{"perception", result.perception_cpu_s},
                       {"render", result.render_cpu_s},
                       {"load", result.load_cpu_s},
                       {"segment", result.segment_cpu_s},
                       {"process", result.process_cpu_s},
                       {"control", result.control_cpu_s}};
  json["wall_s"] = result.wall_s;
  json["realtime"] = realtime;
  return json.dump(2) + "\n";
}

std::string TrajectoryCsv(const StreamResult& result) {
  const std::vector<std::string> columns = {
      "t",         "x1",        "x2",        "x3",      "xdot1",
      "xdot2",     "xdot3",     "target1",   "target2", "target3",
      "clearance", "gamma_min", "world_age", "waiting", "escaping"};
  Eigen::MatrixXd rows(static_cast<Eigen::Index>(result.trajectory.size()),
                       static_cast<Eigen::Index>(columns.size()));
  for (size_t i = 0; i < result.trajectory.size(); ++i) {
    const TrajectorySample& s = result.trajectory[i];
    rows.row(static_cast<Eigen::Index>(i)) << s.t, s.x.transpose(),
        s.xdot.transpose(), s.target.transpose(), s.clearance, s.gamma_min,
        s.world_age, s.waiting ? 1.0 : 0.0, s.escaping ? 1.0 : 0.0;
  }
  return FormatCsv(columns, rows);
}

void WriteStreamOutputs(const StreamResult& result, bool realtime,
                        const std::string& dir) {
  // Both texts first, so that a failure to format writes nothing.
  const std::string summary = StreamSummaryJson(result, realtime);
  const std::string trajectory = TrajectoryCsv(result);
  WriteFileAtomically(JoinPath(dir, "trajectory.csv"), trajectory);
  WriteFileAtomically(JoinPath(dir, "summary.json"), summary);
}

StreamObserver DepthPngObserver(const std::string& dir, StreamObserver next) {
  return [dir, next = std::move(next)](const StreamFrameView& view) {
    char name[32];
    std::snprintf(name, sizeof(name), "depth_%06d.png", view.frame);
    WriteDepthPng(*view.depth, JoinPath(dir, name));
    if (next) next(view);
  };
}

}  // namespace dsavoid
