#include "cli/soak_command.h"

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
#include "cli/output.h"
#include "dsavoid/io/input_error.h"
#include "dsavoid/io/text_file.h"
#include "dsavoid/sim/safety_soak.h"

namespace dsavoid {
namespace {

using Json = nlohmann::ordered_json;

constexpr const char* kCommandLine = "command line";
constexpr const char* kFormat = "dsavoid-soak-1";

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
};

[[noreturn]] void BadFlag(const std::string& flag, const std::string& problem) {
  throw InputError(kCommandLine, flag, problem);
}

std::int64_t ParseWhole(const std::string& text, const std::string& flag,
                        std::int64_t min, std::int64_t max) {
  std::int64_t value = 0;
  const char* end = text.data() + text.size();
  const std::from_chars_result r = std::from_chars(text.data(), end, value);
  if (text.empty() || r.ec != std::errc() || r.ptr != end || value < min ||
      value > max) {
    BadFlag(flag, "expected a whole number in [" + std::to_string(min) + ", " +
                      std::to_string(max) + "], got '" + text + "'");
  }
  return value;
}

double ParsePositive(const std::string& text, const std::string& flag,
                     double max) {
  double value = 0.0;
  const char* end = text.data() + text.size();
  const std::from_chars_result r = std::from_chars(text.data(), end, value);
  if (text.empty() || r.ec != std::errc() || r.ptr != end ||
      !std::isfinite(value) || value <= 0.0 || value > max) {
    BadFlag(flag, "expected a number in (0, " + std::to_string(max) +
                      "], got '" + text + "'");
  }
  return value;
}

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

Json FailuresJson(const SoakCounts& c) {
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

// Reads one shard's summary back (what --merge adds up).
void ReadShard(const std::string& path, SoakOptions* options,
               SoakCounts* counts) {
  Json j;
  try {
    j = Json::parse(ReadTextFile(path));
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path, kWholeFile, std::string("not JSON: ") + e.what());
  }
  try {
    if (!j.is_object() || j.value("format", "") != kFormat) {
      throw InputError(path, "format",
                       std::string("expected \"") + kFormat +
                           "\" (a `dsavoid soak` summary)");
    }
    const Json& o = j.at("options");
    options->scenes = o.at("scenes").get<std::int64_t>();
    options->starts_per_scene = o.at("starts_per_scene").get<int>();
    options->seed = o.at("seed").get<std::uint64_t>();
    options->duration = o.at("duration_s").get<double>();
    const Shard shard = ParseShard(o.at("shard").get<std::string>());
    options->shard_index = shard.index;
    options->shard_count = shard.count;
    const Json& c = j.at("counts");
    const auto n = [&](const char* key) {
      return c.at(key).get<std::int64_t>();
    };
    counts->scenes = n("scenes");
    counts->empty_scenes = n("empty_scenes");
    counts->trajectories = n("trajectories");
    counts->by_dimension[0] = c.at("by_dimension").at("2").get<std::int64_t>();
    counts->by_dimension[1] = c.at("by_dimension").at("3").get<std::int64_t>();
    counts->by_dimension[2] = c.at("by_dimension").at("7").get<std::int64_t>();
    counts->euler = n("euler");
    counts->rk4 = n("rk4");
    counts->reached = n("reached");
    counts->stalled = n("stalled");
    counts->running = n("running");
    counts->non_finite = n("non_finite");
    counts->separated = n("separated");
    counts->separated_reached = n("separated_reached");
    counts->penetrations = n("penetrations");
    counts->margin_violations = n("margin_violations");
    counts->chord_cuts = n("chord_cuts");
    counts->trajectories_with_chord_cuts = n("trajectories_with_chord_cuts");
    counts->obstacles = n("obstacles");
    counts->polytopes = n("polytopes");
    counts->superquadrics = n("superquadrics");
    counts->superellipsoids = n("superellipsoids");
    counts->asymmetric = n("asymmetric");
    counts->steps = n("steps");
    counts->substeps = n("substeps");
    counts->escapes = n("escapes");
    counts->min_true_gamma = c.at("min_true_gamma").get<double>();
    counts->cpu_seconds = c.at("cpu_seconds").get<double>();
    counts->failure_count = n("failure_count");
    for (const Json& f : j.at("failures")) {
      SoakFailure failure;
      failure.scene = f.at("scene").get<std::int64_t>();
      failure.start = f.at("start").get<int>();
      failure.dimension = f.at("dimension").get<int>();
      failure.kind = f.at("kind").get<std::string>();
      failure.status = f.at("status").get<std::string>();
      failure.stall_reason = f.at("stall_reason").get<std::string>();
      failure.final_distance = f.at("final_distance").get<double>();
      failure.min_true_gamma = f.at("min_true_gamma").get<double>();
      counts->failures.push_back(failure);
    }
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path, kWholeFile,
                     std::string("not a `dsavoid soak` summary: ") + e.what());
  }
}

void RunMerge(const SoakFlags& flags) {
  SoakOptions first;
  SoakCounts total;
  std::set<int> seen;
  for (std::size_t i = 0; i < flags.merge.size(); ++i) {
    SoakOptions options;
    SoakCounts counts;
    ReadShard(flags.merge[i], &options, &counts);
    if (i == 0) {
      first = options;
    } else if (options.scenes != first.scenes ||
               options.starts_per_scene != first.starts_per_scene ||
               options.seed != first.seed ||
               options.duration != first.duration ||
               options.shard_count != first.shard_count) {
      throw InputError(flags.merge[i], "options",
                       "differ from those of " + flags.merge[0] +
                           " (scenes, starts, seed, duration and shard count "
                           "must agree)");
    }
    if (!seen.insert(options.shard_index).second) {
      throw InputError(flags.merge[i], "options.shard",
                       "shard " + std::to_string(options.shard_index) + "/" +
                           std::to_string(options.shard_count) +
                           " is given twice");
    }
    total.Add(counts);
  }
  if (static_cast<int>(seen.size()) != first.shard_count) {
    BadFlag("--merge", std::to_string(seen.size()) + " of " +
                           std::to_string(first.shard_count) + " shards given");
  }
  first.shard_index = 0;
  first.shard_count = 1;
  WriteOutput(flags.out, SummaryText(first, total));
  if (!total.ok()) {
    throw CommandFailed(std::to_string(total.failure_count) +
                        " trajectories broke a property (see failures)");
  }
}

void RunSoakCommand(const SoakFlags& flags) {
  if (!flags.merge.empty()) {
    RunMerge(flags);
    return;
  }
  SoakOptions options;
  options.scenes = ParseWhole(flags.scenes, "--scenes", 0, 1000000000);
  options.starts_per_scene =
      static_cast<int>(ParseWhole(flags.starts, "--starts", 1, 1000));
  options.seed = static_cast<std::uint64_t>(ParseWhole(
      flags.seed, "--seed", 0, std::numeric_limits<std::int64_t>::max()));
  options.max_threads =
      static_cast<int>(ParseWhole(flags.jobs, "--jobs", 0, 1024));
  options.duration = ParsePositive(flags.duration, "--duration", 1e4);
  if (!flags.shard.empty()) {
    const Shard shard = ParseShard(flags.shard);
    options.shard_index = shard.index;
    options.shard_count = shard.count;
  }
  SoakCounts counts;
  if (!flags.scene.empty()) {
    const std::int64_t scene =
        ParseWhole(flags.scene, "--scene", 0, 1000000000);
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
  cmd->add_option("--merge", flags->merge,
                  "Add up the summaries of the shards of one run")
      ->type_name("FILE...");
  cmd->callback([flags] { RunSoakCommand(*flags); });
}

}  // namespace dsavoid
