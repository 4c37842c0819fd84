#include "cli/validate_command.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/batch.h"
#include "cli/flag_parse.h"
#include "cli/output.h"
#include "dsavoid/core/timer.h"
#include "dsavoid/io/atomic_file.h"
#include "dsavoid/io/input_error.h"
#include "dsavoid/io/mesh_reader.h"
#include "dsavoid/io/text_file.h"
#include "dsavoid/io/yaml_field.h"
#include "dsavoid/library/validation.h"
#include "dsavoid/library/validation_run.h"
#include "dsavoid/plot/fit_figure.h"
#include "dsavoid/plot/validation_figure.h"

namespace dsavoid {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

struct ValidateFlags {
  std::string meshes;
  std::string classes;
  std::string views = "full";
  int points = 5000;
  std::string out = "validation";
  int jobs = 1;
  std::string shard;
  std::string size = "0.3";
  int seed = 1;
  bool outliers = false;
  std::string max_volume_ratio;
  std::string noise_margin;
  std::string superquadric_factor;
  int max_parts = 0;
  bool mesh_vertices = true;
  std::vector<std::string> merge;
};

using Skipped = ValidationSkip;

// What the outputs are made of (one run or merged shards).
struct RunData : ValidationRunResult {
  Json run;
};

double CpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec +
         1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

ValidationOptions ToOptions(const Json& run) {
  ValidationOptions o;
  o.views = run.at("views").get<int>();
  o.points = run.at("points").get<int>();
  o.size = run.at("size").get<double>();
  o.seed = run.at("seed").get<std::uint64_t>();
  o.mesh_vertices = run.value("mesh_vertices", false);
  return o;
}

// Ours as the run's `run` object says (outlier stage, loose threshold,
// noise margin).
std::vector<ValidationMethod> Methods(const Json& run) {
  SingleObjectOptions options;
  options.outliers.enabled = run.at("outliers").get<bool>();
  options.envelope.max_volume_ratio = run.at("max_volume_ratio").get<double>();
  options.envelope.noise_margin = run.at("noise_margin").get<double>();
  options.envelope.superquadric_factor =
      run.value("superquadric_factor", options.envelope.superquadric_factor);
  return ValidationRunMethods(options, run.value("max_parts", 0));
}

Json SummaryJson(const RunData& data) {
  return Json::parse(ValidationSummaryJson(data, data.run.dump()));
}

std::string Fixed(double v, int digits) {
  if (!std::isfinite(v)) return "-";
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.*f", digits, v);
  return buffer;
}

// The rows of `method` that are the worst for it: lowest coverage, then
// largest volume ratio, one per mesh.
std::vector<ValidationRow> Worst(const std::vector<ValidationRow>& rows,
                                 const std::string& method, int count) {
  std::vector<ValidationRow> mine;
  for (const ValidationRow& r : rows) {
    if (r.method == method) mine.push_back(r);
  }
  std::stable_sort(mine.begin(), mine.end(),
                   [](const ValidationRow& a, const ValidationRow& b) {
                     if (a.coverage != b.coverage)
                       return a.coverage < b.coverage;
                     const double ra =
                         std::isfinite(a.volume_ratio) ? a.volume_ratio : 1e300;
                     const double rb =
                         std::isfinite(b.volume_ratio) ? b.volume_ratio : 1e300;
                     return ra > rb;
                   });
  std::vector<ValidationRow> out;
  std::set<std::string> seen;
  for (const ValidationRow& r : mine) {
    if (static_cast<int>(out.size()) == count) break;
    if (seen.insert(r.mesh).second) out.push_back(r);
  }
  return out;
}

// worst_<k>.png: the fitted cloud, the mesh's outline (grey) and ours.
// Returns a note if the picture cannot be made (the mesh file is gone).
std::string WorstPicture(const RunData& data, const ValidationRow& row,
                         const std::string& path) {
  const auto file = data.files.find(row.mesh);
  if (file == data.files.end()) return "no file recorded";
  const std::string mesh_path =
      (fs::path(data.run.at("meshes_dir").get<std::string>()) / file->second)
          .string();
  try {
    ValidationOptions options = ToOptions(data.run);
    options.keep_geometry = true;
    std::vector<ValidationMethod> methods = Methods(data.run);
    methods.resize(1);
    const MeshValidation v =
        ValidateMesh(ReadMesh(mesh_path), row.mesh, methods, options);
    for (const ValidationViewGeometry& g : v.geometry) {
      if (g.view != row.view) continue;
      plot::FitFigureData figure;
      figure.points_C = g.points;
      figure.labels.assign(g.points.cols(), 0);
      figure.meshes_C.push_back(v.measured_mesh);
      figure.colours.push_back(plot::Rgb{150, 150, 150});
      for (const Mesh& m : g.envelope_meshes) {
        figure.meshes_C.push_back(m);
        figure.colours.push_back(plot::ObjectColour(0));
      }
      figure.title = row.mesh + " " + row.view;
      plot::WritePng(plot::RenderFitFigure(figure, 500, 400), path);
      return "";
    }
    return "view not found";
  } catch (const std::exception& e) {
    return e.what();
  }
}

std::string ReportMarkdown(const RunData& data, const Json& summary,
                           const std::string& out_dir) {
  std::ostringstream md;
  const Json& run = data.run;
  md << "# dsavoid validate\n\n";
  md << "Meshes: " << run.value("meshes_dir", "") << ", views: "
     << (run.value("views", 0) == 0 ? std::string("full")
                                    : std::to_string(run.value("views", 0)))
     << ", points: " << run.value("points", 0)
     << ", size: " << run.value("size", 0.0)
     << " m, seed: " << run.value("seed", 0)
     << ", outlier stage: " << (run.value("outliers", false) ? "on" : "off")
     << ", ours' loose threshold (max_volume_ratio): "
     << run.value("max_volume_ratio", 0.0)
     << ", superquadric_factor: " << run.value("superquadric_factor", 0.0)
     << ", noise margin (ours and hull): " << run.value("noise_margin", 0.0)
     << " m.\n\n";
  md << data.meshes << " meshes measured (" << summary["closed_meshes"]
     << " closed), " << data.skipped.size() << " skipped.\n\n";
  md << "## Methods\n\n"
        "Volume ratio: envelope volume / convex hull of the mesh; to mesh: "
        "/ the mesh's own volume (closed meshes only). Coverage: fraction "
        "of separate surface samples inside. Over-reach: one-sided "
        "Hausdorff distance envelope -> mesh / bounding-box diagonal.\n\n";
  md << "| method | rows | median ratio | p90 ratio | median ratio to mesh "
        "| min coverage | median over-reach | median fit ms |\n"
        "|---|---|---|---|---|---|---|---|\n";
  for (const std::string& name : ValidationSummaryMethods()) {
    const MethodSummary s = SummarizeMethod(data.rows, name);
    if (s.rows == 0) continue;
    md << "| " << name << " | " << s.rows << " | "
       << Fixed(s.median_volume_ratio, 3) << " | "
       << Fixed(s.p90_volume_ratio, 3) << " | "
       << Fixed(s.median_volume_ratio_mesh, 3) << " | "
       << Fixed(s.min_coverage, 4) << " | " << Fixed(s.median_hausdorff, 4)
       << " | " << Fixed(s.median_fit_ms, 1) << " |\n";
  }
  md << "\n![volume ratios and coverage](report.png)\n\n";
  // Per-class medians of the volume ratio.
  std::map<std::string, std::vector<ValidationRow>> by_class;
  for (const ValidationRow& r : data.rows) {
    by_class[r.label.empty() ? "(none)" : r.label].push_back(r);
  }
  std::vector<std::string> present;
  for (const std::string& name : ValidationSummaryMethods()) {
    if (SummarizeMethod(data.rows, name).rows > 0) present.push_back(name);
  }
  md << "## Per-class median volume ratio\n\n| class | meshes |";
  for (const std::string& m : present) md << " " << m << " |";
  md << " ours min coverage |\n|---|---|";
  for (std::size_t i = 0; i <= present.size(); ++i) md << "---|";
  md << "\n";
  for (const auto& [label, rows] : by_class) {
    std::set<std::string> meshes;
    for (const ValidationRow& r : rows) meshes.insert(r.mesh);
    md << "| " << label << " | " << meshes.size() << " |";
    for (const std::string& m : present) {
      md << " " << Fixed(SummarizeMethod(rows, m).median_volume_ratio, 3)
         << " |";
    }
    md << " " << Fixed(SummarizeMethod(rows, "ours").min_coverage, 4) << " |\n";
  }
  md << "\n## Worst five meshes (ours: lowest coverage, then loosest)\n\n";
  int k = 0;
  for (const ValidationRow& r : Worst(data.rows, "ours", 5)) {
    const std::string png = "worst_" + std::to_string(k++) + ".png";
    md << "### " << r.mesh << " (" << (r.label.empty() ? "-" : r.label) << "), "
       << r.view << "\n\ncoverage " << Fixed(r.coverage, 4) << ", volume ratio "
       << Fixed(r.volume_ratio, 3) << ", over-reach "
       << Fixed(r.hausdorff_rel, 4) << ", " << r.note << "\n\n";
    const std::string problem =
        WorstPicture(data, r, (fs::path(out_dir) / png).string());
    if (problem.empty()) {
      md << "![" << r.mesh << "](" << png << ")\n\n";
    } else {
      md << "(no picture: " << problem << ")\n\n";
    }
  }
  if (!data.skipped.empty()) {
    md << "## Skipped\n\n| file | reason |\n|---|---|\n";
    for (const Skipped& s : data.skipped) {
      md << "| " << s.file << " | " << s.reason << " |\n";
    }
    md << "\n";
  }
  if (run.contains("wall_s")) {
    md << "Time: " << Fixed(run["wall_s"].get<double>(), 1) << " s wall, "
       << Fixed(run["cpu_s"].get<double>(), 1) << " s CPU, "
       << run.value("jobs", 1) << " jobs.\n";
  }
  return md.str();
}

void WriteOutputs(const RunData& data, const std::string& out_dir) {
  const Json summary = SummaryJson(data);
  std::vector<plot::ValidationSeries> series;
  for (const std::string& name : ValidationSummaryMethods()) {
    plot::ValidationSeries s;
    s.name = name;
    for (const ValidationRow& r : data.rows) {
      if (r.method != name) continue;
      s.volume_ratios.push_back(r.volume_ratio);
      s.coverages.push_back(r.coverage);
    }
    if (!s.coverages.empty()) series.push_back(std::move(s));
  }
  const std::string report = ReportMarkdown(data, summary, out_dir);
  WriteFileAtomically((fs::path(out_dir) / "results.csv").string(),
                      FormatValidationCsv(data.rows));
  WriteFileAtomically((fs::path(out_dir) / "summary.json").string(),
                      summary.dump(2) + "\n");
  WriteFileAtomically((fs::path(out_dir) / "report.md").string(), report);
  if (!series.empty()) {
    plot::WritePng(plot::RenderValidationFigure(
                       series, std::to_string(data.meshes) + " meshes, " +
                                   std::to_string(data.rows.size()) + " rows"),
                   (fs::path(out_dir) / "report.png").string());
  }
}

void PrepareOut(const std::string& out) {
  if (out.empty()) BadFlag("--out", "must not be empty");
  std::error_code error;
  if (fs::exists(out, error) && !fs::is_directory(out, error)) {
    BadFlag("--out", "'" + out + "' is not a folder");
  }
  fs::create_directories(out, error);
  if (error)
    BadFlag("--out", "cannot create '" + out + "': " + error.message());
}

void RunValidate(const ValidateFlags& flags) {
  ValidationOptions options;
  if (flags.views != "full") {
    int views = 0;
    const std::string& v = flags.views;
    if (v.empty() || v.size() > 4 ||
        !std::all_of(v.begin(), v.end(), ::isdigit) ||
        (views = std::stoi(v)) < 1 || views > 1000) {
      BadFlag("--views",
              "expected full or a number of views in [1, 1000], "
              "got '" +
                  v + "'");
    }
    options.views = views;
  }
  options.points = flags.points;
  if (!ParseFiniteNumber(flags.size, &options.size) || options.size < 0.0) {
    BadFlag("--size",
            "expected a finite size >= 0 (m; 0 keeps the file's "
            "units), got '" +
                flags.size + "'");
  }
  options.seed = static_cast<std::uint64_t>(flags.seed);
  options.mesh_vertices = flags.mesh_vertices;
  SingleObjectOptions ours;
  ours.outliers.enabled = flags.outliers;
  EnvelopeOptions& envelope = ours.envelope;
  if (!flags.max_volume_ratio.empty() &&
      (!ParseFiniteNumber(flags.max_volume_ratio, &envelope.max_volume_ratio) ||
       envelope.max_volume_ratio <= 1.0)) {
    BadFlag("--max-volume-ratio", "expected a finite number > 1, got '" +
                                      flags.max_volume_ratio + "'");
  }
  if (!flags.noise_margin.empty() &&
      (!ParseFiniteNumber(flags.noise_margin, &envelope.noise_margin) ||
       envelope.noise_margin < 0.0)) {
    BadFlag("--noise-margin", "expected a finite margin >= 0 (m), got '" +
                                  flags.noise_margin + "'");
  }
  if (!flags.superquadric_factor.empty() &&
      (!ParseFiniteNumber(flags.superquadric_factor,
                          &envelope.superquadric_factor) ||
       envelope.superquadric_factor < 1.0)) {
    BadFlag("--superquadric-factor", "expected a finite number >= 1, got '" +
                                         flags.superquadric_factor + "'");
  }
  if (flags.max_parts == 1) {
    BadFlag("--max-parts", "1 part is ours itself: give 0 (off) or 2-" +
                               std::to_string(kMaxDecompositionParts));
  }
  const Shard shard = flags.shard.empty() ? Shard{} : ParseShard(flags.shard);
  const std::vector<std::string> all =
      FindValidationMeshes(flags.meshes, kCommandLine, "--meshes");
  const std::map<std::string, std::string> classes =
      LoadValidationClasses(flags.classes, flags.meshes);
  std::error_code out_error;
  const bool out_existed = fs::exists(flags.out, out_error);
  PrepareOut(flags.out);

  std::vector<std::string> files;
  for (std::size_t k = 0; k < all.size(); ++k) {
    if (static_cast<int>(k % shard.count) == shard.index)
      files.push_back(all[k]);
  }
  Json run = Json::parse(
      ValidationRunSettingsJson(flags.meshes, options, ours, flags.max_parts));
  run["shard"] =
      std::to_string(shard.index) + "/" + std::to_string(shard.count);
  const std::vector<ValidationMethod> methods = Methods(run);
  Progress progress(files.size(), ::isatty(STDERR_FILENO) == 1);
  const Timer timer;
  const double cpu0 = CpuSeconds();
  const int jobs =
      std::max(1, std::min<int>(flags.jobs, static_cast<int>(files.size())));
  RunData data;
  static_cast<ValidationRunResult&>(data) =
      ValidateMeshFiles(flags.meshes, files, methods, options, classes, jobs,
                        [&](std::size_t done, std::size_t failed) {
                          progress.Update(done, failed, "");
                        });
  if (data.meshes == 0 && !data.skipped.empty()) {
    // Nothing validated: an error, not a report of skips (and no output
    // folder left by this run).
    if (!out_existed) fs::remove(flags.out, out_error);
    BadFlag("--meshes", "no mesh in '" + flags.meshes + "' could be read (" +
                            std::to_string(data.skipped.size()) +
                            " skipped), e.g. " + data.skipped.front().reason);
  }
  data.run = run;
  data.run["jobs"] = jobs;
  data.run["meshes_total"] = all.size();
  data.run["wall_s"] = timer.ElapsedMs() / 1000.0;
  data.run["cpu_s"] = CpuSeconds() - cpu0;
  WriteOutputs(data, flags.out);
}

void RunMerge(const ValidateFlags& flags) {
  if (!flags.meshes.empty() || !flags.shard.empty()) {
    BadFlag("--merge",
            "give --merge alone (with --out), not with --meshes "
            "or --shard");
  }
  // The settings that decide the rows (their keys; the values are the
  // shards').
  const Json settings = Json::parse(ValidationRunSettingsJson(".", {}, {}, 0));
  RunData data;
  std::set<int> shards;
  int count = -1;
  double wall = 0.0, cpu = 0.0;
  for (const std::string& dir : flags.merge) {
    const std::string summary_path = (fs::path(dir) / "summary.json").string();
    const std::string csv_path = (fs::path(dir) / "results.csv").string();
    Json summary;
    try {
      summary = Json::parse(ReadTextFile(summary_path));
    } catch (const Json::exception& e) {
      throw InputError(summary_path, "(file)", e.what());
    }
    const std::vector<ValidationRow> rows =
        ParseValidationCsv(ReadTextFile(csv_path), csv_path);
    try {
      const Json& run = summary.at("run");
      const std::string shard_text = run.at("shard").get<std::string>();
      const Shard shard = ParseShard(shard_text);
      if (count < 0) {
        count = shard.count;
        data.run = run;
      }
      for (const auto& setting : settings.items()) {
        const std::string& key = setting.key();
        if (run.value(key, Json()) != data.run.value(key, Json())) {
          throw InputError(summary_path, std::string("run.") + key,
                           "differs from the first shard's (" +
                               data.run.at(key).dump() + " vs " +
                               run.at(key).dump() + ")");
        }
      }
      if (shard.count != count || !shards.insert(shard.index).second) {
        throw InputError(summary_path, "run.shard",
                         "shard " + shard_text +
                             " repeated or of another "
                             "split (first: N = " +
                             std::to_string(count) + ")");
      }
      wall += run.at("wall_s").get<double>();
      cpu += run.at("cpu_s").get<double>();
      data.meshes += summary.at("meshes").get<int>();
      for (const Json& s : summary.at("skipped")) {
        data.skipped.push_back({s.at("file").get<std::string>(),
                                s.at("reason").get<std::string>()});
      }
      for (const auto& [mesh, file] : summary.at("files").items()) {
        data.files[mesh] = file.get<std::string>();
      }
    } catch (const Json::exception& e) {
      throw InputError(summary_path, "run", e.what());
    }
    data.rows.insert(data.rows.end(), rows.begin(), rows.end());
  }
  if (static_cast<int>(shards.size()) != count) {
    std::string missing;
    for (int i = 0; i < count; ++i) {
      if (!shards.count(i)) {
        missing += (missing.empty() ? "" : ", ") + std::to_string(i) + "/" +
                   std::to_string(count);
      }
    }
    BadFlag("--merge", "missing shards: " + missing);
  }
  PrepareOut(flags.out);
  SortValidationRows(&data.rows);
  std::sort(data.skipped.begin(), data.skipped.end(),
            [](const Skipped& a, const Skipped& b) { return a.file < b.file; });
  data.run["shard"] = "merged " + std::to_string(count);
  data.run["wall_s"] = wall;
  data.run["cpu_s"] = cpu;
  WriteOutputs(data, flags.out);
}

}  // namespace

void RegisterValidateCommand(CLI::App& app) {
  auto flags = std::make_shared<ValidateFlags>();
  CLI::App* cmd = app.add_subcommand(
      "validate",
      "Envelope tightness and coverage on meshes against the standard "
      "bounding volumes (docs/validation.md)");
  cmd->add_option("--meshes", flags->meshes,
                  "Folder of .off/.obj/.ply meshes (any depth)");
  cmd->add_option("--classes", flags->classes,
                  "model,class CSV or benchmark .cla (default: "
                  "MESHES/classes.csv if present)");
  cmd->add_option("--views", flags->views,
                  "full (mesh samples) or N single views")
      ->capture_default_str();
  cmd->add_option("--points", flags->points, "Points of each fitted cloud")
      ->check(CLI::Range(100, 10000000))
      ->capture_default_str();
  cmd->add_option("--out", flags->out, "Output folder")->capture_default_str();
  cmd->add_option("--jobs", flags->jobs, "Meshes validated at a time")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_option("--shard", flags->shard, "I/N: this shard's meshes only");
  cmd->add_option("--size", flags->size,
                  "Bounding-box diagonal after scaling, m (0: file units)")
      ->capture_default_str();
  cmd->add_option("--seed", flags->seed, "Seed of the sampling")
      ->check(CLI::Range(0, 1000000000))
      ->capture_default_str();
  cmd->add_flag("--outliers", flags->outliers,
                "Run ours with its outlier stage (off: the clouds are exact)");
  cmd->add_option("--max-volume-ratio", flags->max_volume_ratio,
                  "Ours: hull fallback above this ratio (default: fit's 1.6)");
  cmd->add_option("--noise-margin", flags->noise_margin,
                  "Ours: clearance of every point, m (default: fit's 0.002)");
  cmd->add_option("--superquadric-factor", flags->superquadric_factor,
                  "Ours: keep the superquadric up to this times the hull "
                  "polytope's volume (default: fit's 1.1)");
  cmd->add_option("--max-parts", flags->max_parts,
                  "Also run ours_decomposed: the convex decomposition into "
                  "up to N parts (0: off; 2-64)")
      ->check(CLI::Range(0, kMaxDecompositionParts))
      ->capture_default_str();
  cmd->add_flag("--mesh-vertices,!--hull-vertices-only", flags->mesh_vertices,
                "Full views: every mesh vertex joins the samples (the "
                "default), or only the vertices of the mesh's convex hull");
  cmd->add_option("--merge", flags->merge,
                  "Merge the outputs of shard folders into --out");
  cmd->callback([flags]() {
    if (!flags->merge.empty()) {
      RunMerge(*flags);
    } else {
      if (flags->meshes.empty()) {
        BadFlag("--meshes", "give --meshes DIR (or --merge DIR...)");
      }
      RunValidate(*flags);
    }
  });
}

}  // namespace dsavoid
