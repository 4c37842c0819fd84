#include "cli/soak_command.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <limits>
#include <memory>
#include <set>
#include <string>
#include <system_error>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/app.h"
#include "cli/batch.h"
#include "cli/flag_parse.h"
#include "cli/output.h"
#include "dsavoid/io/input_error.h"
#include "dsavoid/io/text_file.h"
#include "dsavoid/perception/fit_soak.h"
#include "dsavoid/sim/safety_soak.h"
#include "dsavoid/stream/stream_soak.h"

namespace dsavoid {
namespace {

using Json = nlohmann::ordered_json;

constexpr const char* kFormat = "dsavoid-soak-1";
constexpr const char* kFitFormat = "dsavoid-fit-soak-1";
constexpr const char* kStreamFormat = "dsavoid-stream-soak-1";

struct SoakFlags {
  std::string scenes = "100000";
  std::string starts = "10";
  std::string seed = "1";
  std::string shard;
  std::string jobs = "0";
  std::string duration = "60";
  std::string scene;
  std::string out;
  std::vector<std::string> merge;
  bool fit = false;
  std::string clouds = "10000";
  std::string points = "1500";
  std::string stream;
  std::string stream_duration;
  std::string scene_yaml;
};

Json OptionsJson(const SoakOptions& o) {
  return Json{{"scenes", o.scenes},
              {"starts_per_scene", o.starts_per_scene},
              {"seed", o.seed},
              {"duration_s", o.duration},
              {"shard", std::to_string(o.shard_index) + "/" +
                            std::to_string(o.shard_count)}};
}

Json CountsJson(const SoakCounts& c) {
  return Json{{"scenes", c.scenes},
              {"empty_scenes", c.empty_scenes},
              {"trajectories", c.trajectories},
              {"by_dimension",
               {{"2", c.by_dimension[0]},
                {"3", c.by_dimension[1]},
                {"7", c.by_dimension[2]}}},
              {"euler", c.euler},
              {"rk4", c.rk4},
              {"reached", c.reached},
              {"stalled", c.stalled},
              {"running", c.running},
              {"non_finite", c.non_finite},
              {"separated", c.separated},
              {"separated_reached", c.separated_reached},
              {"penetrations", c.penetrations},
              {"margin_violations", c.margin_violations},
              {"chord_cuts", c.chord_cuts},
              {"trajectories_with_chord_cuts", c.trajectories_with_chord_cuts},
              {"straight_chord_cuts", c.straight_chord_cuts},
              {"obstacles", c.obstacles},
              {"polytopes", c.polytopes},
              {"superquadrics", c.superquadrics},
              {"superellipsoids", c.superellipsoids},
              {"asymmetric", c.asymmetric},
              {"steps", c.steps},
              {"substeps", c.substeps},
              {"escapes", c.escapes},
              {"min_true_gamma", c.min_true_gamma},
              {"cpu_seconds", c.cpu_seconds},
              {"failure_count", c.failure_count}};
}

Json FailuresJson(const SoakCounts& c) {  // NOLINT
  Json out = Json::array();
  for (const SoakFailure& f : c.failures) {
    out.push_back(Json{{"scene", f.scene},
                       {"start", f.start},
                       {"dimension", f.dimension},
                       {"kind", f.kind},
                       {"status", f.status},
                       {"stall_reason", f.stall_reason},
                       {"final_distance", f.final_distance},
                       {"min_true_gamma", f.min_true_gamma}});
  }
  return out;
}

std::string SummaryText(const SoakOptions& options, const SoakCounts& counts) {
  Json out{{"format", kFormat},
           {"options", OptionsJson(options)},
           {"counts", CountsJson(counts)},
           {"failures", FailuresJson(counts)},
           {"ok", counts.ok()}};
  return out.dump(2) + "\n";
}

// Adds the counts `from` into `into` (same keys): sums, except min_* and
// max_* (the extreme) and nested objects (key by key).
void AddCounts(const std::string& path, const Json& from, Json* into) {
  for (auto it = from.begin(); it != from.end(); ++it) {
    const std::string& key = it.key();
    if (!into->contains(key)) {
      throw InputError(path, "counts." + key, "not in the first shard");
    }
    Json& to = (*into)[key];
    if (it->is_object()) {
      AddCounts(path, *it, &to);
    } else if (it->is_number_integer() && to.is_number_integer()) {
      to = to.get<std::int64_t>() + it->get<std::int64_t>();
    } else if (it->is_number() && to.is_number()) {
      const double a = to.get<double>(), b = it->get<double>();
      to = key.rfind("min_", 0) == 0   ? std::min(a, b)
           : key.rfind("max_", 0) == 0 ? std::max(a, b)
                                       : a + b;
    } else {
      throw InputError(path, "counts." + key, "is not a number");
    }
  }
}

// --merge: the summaries of the shards of one run (same format and
// options, every shard once) added up into the summary of the whole run.
void RunMerge(const SoakFlags& flags) {
  Json total;
  std::set<int> seen;
  int shard_count = 0;
  for (std::size_t i = 0; i < flags.merge.size(); ++i) {
    const std::string& path = flags.merge[i];
    Json j;
    try {
      j = Json::parse(ReadTextFile(path));
    } catch (const InputError&) {
      throw;
    } catch (const std::exception& e) {
      throw InputError(path, kWholeFile, std::string("not JSON: ") + e.what());
    }
    const std::string format =
        j.is_object() && j.contains("format") && j["format"].is_string()
            ? j["format"].get<std::string>()
            : "";
    if (format != kFormat && format != kFitFormat && format != kStreamFormat) {
      throw InputError(path, "format",
                       std::string("expected \"") + kFormat + "\", \"" +
                           kFitFormat + "\" or \"" + kStreamFormat +
                           "\" (a `dsavoid soak` summary)");
    }
    Shard shard;
    try {
      shard = ParseShard(j.at("options").at("shard").get<std::string>());
      (void)j.at("counts").at("failure_count").get<std::int64_t>();
      (void)j.at("failures").size();
    } catch (const InputError&) {
      throw InputError(path, "options.shard", "expected I/N");
    } catch (const std::exception& e) {
      throw InputError(
          path, kWholeFile,
          std::string("not a `dsavoid soak` summary: ") + e.what());
    }
    Json options = j["options"];
    options.erase("shard");
    if (i == 0) {
      total = j;
      shard_count = shard.count;
    } else {
      Json first_options = total["options"];
      first_options.erase("shard");
      if (format != total["format"].get<std::string>() ||
          options != first_options || shard.count != shard_count) {
        throw InputError(path, "options",
                         "differ from those of " + flags.merge[0] +
                             " (the kind, options and shard count must agree)");
      }
      AddCounts(path, j["counts"], &total["counts"]);
      for (const Json& f : j["failures"]) total["failures"].push_back(f);
    }
    if (!seen.insert(shard.index).second) {
      throw InputError(path, "options.shard",
                       "shard " + std::to_string(shard.index) + "/" +
                           std::to_string(shard.count) + " is given twice");
    }
  }
  if (static_cast<int>(seen.size()) != shard_count) {
    BadFlag("--merge", std::to_string(seen.size()) + " of " +
                           std::to_string(shard_count) + " shards given");
  }
  // Failures in run order, at most as many as one run keeps.
  std::vector<Json> failures(total["failures"].begin(),
                             total["failures"].end());
  const char* order = total["format"] == kFitFormat ? "cloud" : "scene";
  std::stable_sort(failures.begin(), failures.end(),
                   [&](const Json& a, const Json& b) {
                     return a.value(order, std::int64_t{0}) <
                            b.value(order, std::int64_t{0});
                   });
  if (failures.size() > static_cast<std::size_t>(SoakCounts::kMaxFailures)) {
    failures.resize(SoakCounts::kMaxFailures);
  }
  total["failures"] = failures;
  total["options"]["shard"] = "0/1";
  const std::int64_t failed =
      total["counts"]["failure_count"].get<std::int64_t>();
  total["ok"] = failed == 0;
  WriteOutput(flags.out, total.dump(2) + "\n");
  if (failed != 0) {
    throw CommandFailed(std::to_string(failed) +
                        " runs broke a property (see failures)");
  }
}

Json FitCountsJson(const FitSoakCounts& c) {
  return Json{
      {"clouds", c.clouds},
      {"superquadric_objects", c.superquadric_objects},
      {"polytope_objects", c.polytope_objects},
      {"edge_dense", c.edge_dense},
      {"partial_views", c.partial_views},
      {"noisy", c.noisy},
      {"with_outliers", c.with_outliers},
      {"superquadric_envelopes", c.superquadric_envelopes},
      {"polytope_envelopes", c.polytope_envelopes},
      {"object_points", c.object_points},
      {"uncovered_points", c.uncovered_points},
      {"uncovered_clouds", c.uncovered_clouds},
      {"uncovered_superquadric_clouds", c.uncovered_superquadric_clouds},
      {"uncovered_polytope_clouds", c.uncovered_polytope_clouds},
      {"object_points_removed", c.object_points_removed},
      {"outliers_injected", c.outliers_injected},
      {"outliers_removed", c.outliers_removed},
      {"non_finite", c.non_finite},
      {"no_envelope", c.no_envelope},
      {"exceptions", c.exceptions},
      {"max_object_gamma", c.max_object_gamma},
      {"max_volume_ratio_true", c.max_volume_ratio_true},
      {"sum_log_volume_ratio_true", c.sum_log_volume_ratio_true},
      {"volume_ratio_count", c.volume_ratio_count},
      {"fit_ms", c.fit_ms},
      {"failure_count", c.failure_count}};
}

void RunFitSoakCommand(const SoakFlags& flags) {
  FitSoakOptions options;
  options.clouds = ParseWholeFlag(flags.clouds, "--clouds", 0, 1000000000);
  options.points =
      static_cast<int>(ParseWholeFlag(flags.points, "--points", 50, 100000));
  options.seed = static_cast<std::uint64_t>(ParseWholeFlag(
      flags.seed, "--seed", 0, std::numeric_limits<std::int64_t>::max()));
  options.max_threads =
      static_cast<int>(ParseWholeFlag(flags.jobs, "--jobs", 0, 1024));
  if (!flags.shard.empty()) {
    const Shard shard = ParseShard(flags.shard);
    options.shard_index = shard.index;
    options.shard_count = shard.count;
  }
  FitSoakCounts counts;
  if (!flags.scene.empty()) {
    counts = RunFitSoakCloud(
        ParseWholeFlag(flags.scene, "--scene", 0, 1000000000), options);
  } else {
    counts = RunFitSoak(options);
  }
  Json failures = Json::array();
  for (const FitSoakFailure& f : counts.failures) {
    failures.push_back(
        Json{{"cloud", f.cloud}, {"kind", f.kind}, {"detail", f.detail}});
  }
  const Json out{{"format", kFitFormat},
                 {"options",
                  {{"clouds", options.clouds},
                   {"points", options.points},
                   {"seed", options.seed},
                   {"shard", std::to_string(options.shard_index) + "/" +
                                 std::to_string(options.shard_count)}}},
                 {"counts", FitCountsJson(counts)},
                 {"failures", failures},
                 {"ok", counts.ok()}};
  WriteOutput(flags.out, out.dump(2) + "\n");
  if (!counts.ok()) {
    throw CommandFailed(std::to_string(counts.failure_count) +
                        " clouds broke a property (see failures)");
  }
}

Json StreamCountsJson(const StreamSoakCounts& c) {
  return Json{{"scenes", c.scenes},
              {"objects", c.objects},
              {"by_kind",
               {{"box", c.boxes},
                {"cylinder", c.cylinders},
                {"sphere", c.spheres},
                {"mug", c.mugs},
                {"lamp", c.lamps}}},
              {"by_motion",
               {{"static", c.static_objects},
                {"velocity", c.velocity_objects},
                {"waypoints", c.waypoint_objects},
                {"appear", c.appearing_objects},
                {"disappear", c.disappearing_objects}}},
              {"redrawn_objects", c.redrawn_objects},
              {"dropped_objects", c.dropped_objects},
              {"frames", c.frames},
              {"control_steps", c.control_steps},
              {"penetrations", c.penetrations},
              {"penetrating_scenes", c.penetrating_scenes},
              {"min_clearance_m", c.min_clearance_m},
              {"reached", c.reached},
              {"target_unreachable", c.target_unreachable},
              {"not_reached", c.not_reached},
              {"scenes_waited", c.scenes_waited},
              {"injected",
               {{"drop", c.injected_drop},
                {"blank", c.injected_blank},
                {"nan", c.injected_nan},
                {"delay", c.injected_delay}}},
              {"faults",
               {{"dropped_frames", c.dropped_frames},
                {"late_frames", c.late_frames},
                {"empty_frames", c.empty_frames},
                {"corrupt_frames", c.corrupt_frames},
                {"invalid_pixels", c.invalid_pixels},
                {"perception_failures", c.perception_failures},
                {"inside_margin", c.inside_margin},
                {"inside_steps", c.inside_steps},
                {"waiting_steps", c.waiting_steps},
                {"unguarded_steps", c.unguarded_steps}}},
              {"target_unreachable_steps", c.target_unreachable_steps},
              {"quasi_static_violations", c.quasi_static_violations},
              {"quasi_static_raw_violations", c.quasi_static_raw_violations},
              {"escapes", c.escapes},
              {"fits", c.fits},
              {"non_finite", c.non_finite},
              {"exceptions", c.exceptions},
              {"cpu_seconds", c.cpu_seconds},
              {"max_scene_cpu_seconds", c.max_scene_cpu_seconds},
              {"failure_count", c.failure_count}};
}

void RunStreamSoakCommand(const SoakFlags& flags) {
  StreamSoakOptions options;
  options.scenes = ParseWholeFlag(flags.stream, "--stream", 0, 1000000000);
  options.seed = static_cast<std::uint64_t>(ParseWholeFlag(
      flags.seed, "--seed", 0, std::numeric_limits<std::int64_t>::max()));
  options.max_threads =
      static_cast<int>(ParseWholeFlag(flags.jobs, "--jobs", 0, 1024));
  if (!flags.stream_duration.empty()) {
    options.duration =
        ParsePositiveFlag(flags.stream_duration, "--stream-duration", 60.0);
  }
  if (!flags.shard.empty()) {
    const Shard shard = ParseShard(flags.shard);
    options.shard_index = shard.index;
    options.shard_count = shard.count;
  }
  std::int64_t scene = -1;
  if (!flags.scene.empty()) {
    scene = ParseWholeFlag(flags.scene, "--scene", 0, 1000000000);
  }
  // The scene as a file for `dsavoid stream` (its faults in a comment),
  // written after the summary.
  std::string scene_yaml;
  if (!flags.scene_yaml.empty()) {
    if (scene < 0) BadFlag("--scene-yaml", "needs --scene K");
    scene_yaml = StreamSoakSceneYaml(scene, options);
  }
  const StreamSoakCounts counts =
      scene >= 0 ? RunStreamSoakScene(scene, options) : RunStreamSoak(options);
  Json failures = Json::array();
  for (const StreamSoakFailure& f : counts.failures) {
    failures.push_back(
        Json{{"scene", f.scene}, {"kind", f.kind}, {"detail", f.detail}});
  }
  const Json out{{"format", kStreamFormat},
                 {"options",
                  {{"scenes", options.scenes},
                   {"seed", options.seed},
                   {"duration_s", options.duration},
                   {"shard", std::to_string(options.shard_index) + "/" +
                                 std::to_string(options.shard_count)}}},
                 {"counts", StreamCountsJson(counts)},
                 {"failures", failures},
                 {"ok", counts.ok()}};
  WriteOutput(flags.out, out.dump(2) + "\n");
  if (!flags.scene_yaml.empty()) WriteOutput(flags.scene_yaml, scene_yaml);
  if (!counts.ok()) {
    throw CommandFailed(std::to_string(counts.failure_count) +
                        " stream scenes broke a property (see failures)");
  }
}

void RunSoakCommand(const SoakFlags& flags) {
  if (!flags.merge.empty()) {
    RunMerge(flags);
    return;
  }
  if (!flags.stream.empty()) {
    if (flags.fit)
      BadFlag("--stream", "give either --fit or --stream, not both");
    RunStreamSoakCommand(flags);
    return;
  }
  if (!flags.stream_duration.empty()) {
    BadFlag("--stream-duration", "only with --stream N");
  }
  if (!flags.scene_yaml.empty()) {
    BadFlag("--scene-yaml", "only with --stream N");
  }
  if (flags.fit) {
    RunFitSoakCommand(flags);
    return;
  }
  SoakOptions options;
  options.scenes = ParseWholeFlag(flags.scenes, "--scenes", 0, 1000000000);
  options.starts_per_scene =
      static_cast<int>(ParseWholeFlag(flags.starts, "--starts", 1, 1000));
  options.seed = static_cast<std::uint64_t>(ParseWholeFlag(
      flags.seed, "--seed", 0, std::numeric_limits<std::int64_t>::max()));
  options.max_threads =
      static_cast<int>(ParseWholeFlag(flags.jobs, "--jobs", 0, 1024));
  options.duration = ParsePositiveFlag(flags.duration, "--duration", 1e4);
  if (!flags.shard.empty()) {
    const Shard shard = ParseShard(flags.shard);
    options.shard_index = shard.index;
    options.shard_count = shard.count;
  }
  SoakCounts counts;
  if (!flags.scene.empty()) {
    const std::int64_t scene =
        ParseWholeFlag(flags.scene, "--scene", 0, 1000000000);
    counts = RunSoakScene(scene, options);
  } else {
    counts = RunSoak(options);
  }
  WriteOutput(flags.out, SummaryText(options, counts));
  if (!counts.ok()) {
    throw CommandFailed(std::to_string(counts.failure_count) +
                        " trajectories broke a property (see failures)");
  }
}

}  // namespace

void RegisterSoakCommand(CLI::App& app) {
  auto flags = std::make_shared<SoakFlags>();
  CLI::App* cmd = app.add_subcommand(
      "soak",
      "Randomized safety at scale: trajectories through random scenes of "
      "disjoint convex obstacles in 2-D, 3-D and 7-D, checked against the "
      "true geometry");
  cmd->add_option("--scenes", flags->scenes, "Scenes 0 .. N-1 (default 100000)")
      ->type_name("N");
  cmd->add_option("--starts", flags->starts,
                  "Trajectories per scene (default 10)")
      ->type_name("S");
  cmd->add_option("--seed", flags->seed, "Seed (default 1)")->type_name("K");
  cmd->add_option("--shard", flags->shard,
                  "Run the scenes k with k mod N == I only")
      ->type_name("I/N");
  cmd->add_option("--jobs", flags->jobs, "Threads (default 0: every core)")
      ->type_name("J");
  cmd->add_option("--duration", flags->duration,
                  "Simulated time per trajectory, s (default 60)")
      ->type_name("T");
  cmd->add_option("--scene", flags->scene, "Run this one scene only")
      ->type_name("K");
  cmd->add_option("--out", flags->out, "Summary JSON (default: stdout)")
      ->type_name("FILE");
  cmd->add_flag("--fit", flags->fit,
                "The fit soak instead: FitSingleObject on random superquadric "
                "and polytope clouds (noise, outliers, partial views, "
                "edge-dense sampling)");
  cmd->add_option("--clouds", flags->clouds,
                  "With --fit: clouds 0 .. N-1 (default 10000)")
      ->type_name("N");
  cmd->add_option("--points", flags->points,
                  "With --fit: surface points per cloud (default 1500)")
      ->type_name("P");
  cmd->add_option("--stream", flags->stream,
                  "The stream soak instead: the closed loop of `dsavoid "
                  "stream` on random stream scenes 0 .. N-1 (80 x 60 camera, "
                  "moving objects, Kinect noise, injected frame faults)")
      ->type_name("N");
  cmd->add_option("--stream-duration", flags->stream_duration,
                  "With --stream: simulated time per scene, s (default 2)")
      ->type_name("T");
  cmd->add_option("--scene-yaml", flags->scene_yaml,
                  "With --stream and --scene K: also write scene K as a "
                  "stream scene file (for `dsavoid stream`)")
      ->type_name("FILE");
  cmd->add_option("--merge", flags->merge,
                  "Add up the summaries of the shards of one run")
      ->type_name("FILE...");
  cmd->callback([flags] { RunSoakCommand(*flags); });
}

}  // namespace dsavoid
