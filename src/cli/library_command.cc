#include "cli/library_command.h"

#include <cmath>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/flag_parse.h"
#include "cli/output.h"
#include "dsavoid/geometry/envelope_mesh.h"
#include "dsavoid/io/atomic_file.h"
#include "dsavoid/io/input_error.h"
#include "dsavoid/io/mesh_reader.h"
#include "dsavoid/io/point_cloud.h"
#include "dsavoid/io/yaml_field.h"
#include "dsavoid/library/library_entry_fit.h"
#include "dsavoid/library/object_library.h"
#include "dsavoid/perception/envelope_fit.h"
#include "dsavoid/plot/fit_figure.h"
#include "dsavoid/plot/image.h"

namespace dsavoid {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

constexpr const char* kDefaultDir = "configs/library";

struct LibraryFlags {
  std::string dir = kDefaultDir;
  // add
  std::string name;
  std::string cloud;
  std::string mesh;
  std::string source;
  int points = 2000;
  bool force = false;
  // list, show
  std::string format;
  std::string figure;
};

void RequireFolder(const std::string& dir) {
  std::error_code error;
  if (!fs::is_directory(dir, error)) {
    throw InputError(kCommandLine, "--dir",
                     "library folder '" + dir + "' not found");
  }
}

Json Numbers(const Eigen::VectorXd& v) {
  Json array = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) array.push_back(v[i]);
  return array;
}

// Full extents of the envelope's bounding box along the axes of O (m),
// from its surface mesh.
Eigen::Vector3d EnvelopeSize(const LibraryEntry& entry) {
  const Mesh mesh = SurfaceMesh(entry.envelope_O, 32, 64);
  const Eigen::Vector3d size =
      mesh.vertices.rowwise().maxCoeff() - mesh.vertices.rowwise().minCoeff();
  // To the micrometre: the mesh's poles and equator give the extent to
  // rounding (~1e-14), which would only clutter the listing.
  return (size * 1e6).array().round() / 1e6;
}

Json PreferencesJson(const ObjectPreferences& p) {
  Json json = Json::object();
  if (p.safety_factor) json["safety_factor"] = Numbers(*p.safety_factor);
  if (p.reactivity) json["reactivity"] = *p.reactivity;
  if (p.tail_effect) json["tail_effect"] = *p.tail_effect;
  return json;
}

Json EntrySummaryJson(const LibraryEntry& entry) {
  Json json;
  json["name"] = entry.name;
  json["shape"] = entry.envelope_O.shape().type_name();
  json["size"] = Numbers(EnvelopeSize(entry));
  json["preferences"] = PreferencesJson(entry.preferences);
  json["descriptor"] = ToString(entry.descriptor.from);
  json["points_file"] = entry.descriptor.from == DescriptorSource::kPoints
                            ? Json(entry.descriptor.points_file)
                            : Json(nullptr);
  json["source"] = entry.source;
  json["file"] = entry.file;
  return json;
}

std::string PreferencesText(const ObjectPreferences& p) {
  if (p.empty()) return "-";
  std::ostringstream out;
  const char* separator = "";
  if (p.safety_factor) {
    const Eigen::Vector3d& eta = *p.safety_factor;
    out << "eta=";
    if (eta[0] == eta[1] && eta[1] == eta[2]) {
      out << FormatNumber(eta[0]);
    } else {
      out << FormatNumber(eta[0]) << "," << FormatNumber(eta[1]) << ","
          << FormatNumber(eta[2]);
    }
    separator = " ";
  }
  if (p.reactivity) {
    out << separator << "rho=" << FormatNumber(*p.reactivity);
    separator = " ";
  }
  if (p.tail_effect) {
    out << separator << "kappa=" << (*p.tail_effect ? 1 : 0);
  }
  return out.str();
}

const LibraryEntry& FindEntry(const ObjectLibrary& library,
                              const std::string& dir, const std::string& name) {
  const int index = library.Find(name);
  if (index < 0) {
    std::string known;
    for (const LibraryEntry& e : library.entries()) {
      known += (known.empty() ? "" : ", ") + e.name;
    }
    throw InputError(dir, kWholeFile,
                     "no library entry named '" + name + "' (entries: " +
                         (known.empty() ? "none" : known) + ")");
  }
  return library.entry(index);
}

std::string CheckFormat(const std::string& format,
                        const std::vector<std::string>& allowed) {
  for (const std::string& a : allowed) {
    if (format == a) return format;
  }
  std::string list;
  for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
  throw InputError(kCommandLine, "--format",
                   "must be one of " + list + ", got '" + format + "'");
}

// --- add ------------------------------------------------------------------

void RunAdd(const LibraryFlags& flags) {
  if (!IsValidEntryName(flags.name)) {
    throw InputError(kCommandLine, "--name",
                     "must be 1 to 64 characters from A-Z a-z 0-9 _ - . (not "
                     "starting with . or -), got '" +
                         flags.name + "'");
  }
  if (flags.cloud.empty() == flags.mesh.empty()) {
    throw InputError(kCommandLine, "--cloud/--mesh",
                     "give exactly one of --cloud and --mesh");
  }
  if (!(flags.points >= kMinDescriptorSamples &&
        flags.points <= kMaxDescriptorSamples)) {
    throw InputError(kCommandLine, "--points",
                     "must be between " +
                         std::to_string(kMinDescriptorSamples) + " and " +
                         std::to_string(kMaxDescriptorSamples) + ", got " +
                         std::to_string(flags.points));
  }
  RequireFolder(flags.dir);
  const std::string entry_path =
      (fs::path(flags.dir) / (flags.name + ".yaml")).string();
  std::error_code error;
  if (!flags.force && fs::exists(entry_path, error)) {
    throw InputError(
        entry_path, kWholeFile,
        "library entry '" + flags.name + "' exists (--force replaces it)");
  }
  LibraryFitOptions options;
  options.samples = flags.points;
  LibraryFitResult fit = [&] {
    if (!flags.cloud.empty()) {
      const PointCloud cloud = ReadPointCloud(flags.cloud);
      if (cloud.size() < kMinDescriptorSamples) {
        throw InputError(
            flags.cloud, kWholeFile,
            "has " + std::to_string(cloud.size()) + " valid points, at least " +
                std::to_string(kMinDescriptorSamples) + " are needed");
      }
      return FitLibraryEntryToCloud(flags.name, cloud.points, options);
    }
    return FitLibraryEntryToMesh(flags.name, ReadMesh(flags.mesh), options);
  }();
  const std::string input = flags.cloud.empty() ? flags.mesh : flags.cloud;
  fit.entry.source =
      flags.source.empty()
          ? "dsavoid library add --name " + flags.name +
                (flags.cloud.empty() ? " --mesh " : " --cloud ") + input +
                " --points " + std::to_string(flags.points) + " (full-view " +
                ToString(fit.envelope.type) + " envelope" +
                (fit.envelope.fallback_reason.empty()
                     ? ""
                     : ", " + fit.envelope.fallback_reason) +
                ")"
          : flags.source;
  SaveLibraryEntry(flags.dir, fit.entry, flags.force);
  WriteOutput("", LibraryEntryToYaml(fit.entry));
}

// --- list -----------------------------------------------------------------

void RunList(const LibraryFlags& flags) {
  const std::string format = CheckFormat(flags.format, {"text", "json"});
  RequireFolder(flags.dir);
  const ObjectLibrary library = ObjectLibrary::Load(flags.dir);
  if (format == "json") {
    Json entries = Json::array();
    for (const LibraryEntry& e : library.entries()) {
      entries.push_back(EntrySummaryJson(e));
    }
    WriteOutput(
        "", Json{{"library", flags.dir}, {"entries", entries}}.dump(2) + "\n");
    return;
  }
  std::ostringstream out;
  out << "name shape size_m preferences descriptor\n";
  for (const LibraryEntry& e : library.entries()) {
    const Eigen::Vector3d size = EnvelopeSize(e);
    out << e.name << " " << e.envelope_O.shape().type_name() << " "
        << FormatNumber(size[0]) << "x" << FormatNumber(size[1]) << "x"
        << FormatNumber(size[2]) << " " << PreferencesText(e.preferences) << " "
        << ToString(e.descriptor.from) << "\n";
  }
  WriteOutput("", out.str());
}

// --- show -----------------------------------------------------------------

void RunShow(const LibraryFlags& flags) {
  const std::string format = CheckFormat(flags.format, {"yaml", "json"});
  RequireFolder(flags.dir);
  if (!flags.figure.empty() && IsStandardStream(flags.figure)) {
    throw InputError(
        kCommandLine, "--figure",
        "must be a file (a PNG image), got '" + flags.figure + "'");
  }
  const ObjectLibrary library = ObjectLibrary::Load(flags.dir);
  const LibraryEntry& entry = FindEntry(library, flags.dir, flags.name);
  std::string text;
  if (format == "json") {
    Json json = EntrySummaryJson(entry);
    json["yaml"] = LibraryEntryToYaml(entry);
    text = json.dump(2) + "\n";
  } else {
    text = LibraryEntryToYaml(entry);
  }
  if (!flags.figure.empty()) {
    const SurfaceSamples samples = DescriptorSamples(entry);
    plot::FitFigureData data;
    data.points_C = samples.points;
    data.labels.assign(static_cast<std::size_t>(samples.points.cols()), 0);
    data.meshes_C.push_back(SurfaceMesh(entry.envelope_O));
    data.colours.push_back(plot::ObjectColour(0));
    data.title = entry.name + " (O frame; " + ToString(entry.descriptor.from) +
                 " samples)";
    const std::vector<std::uint8_t> png =
        plot::EncodePng(plot::RenderFitFigure(data));
    WriteFileAtomically(flags.figure, std::string(png.begin(), png.end()));
  }
  WriteOutput("", text);
}

}  // namespace

void RegisterLibraryCommand(CLI::App& app) {
  CLI::App* library = app.add_subcommand(
      "library",
      "The object library: known objects with their analytic envelopes, "
      "preferences and recognition models (docs/library.md)");
  library->require_subcommand(1);

  auto add_flags = std::make_shared<LibraryFlags>();
  CLI::App* add = library->add_subcommand(
      "add", "Fit a full-view envelope to a cloud or mesh and store an entry");
  add->add_option("--name", add_flags->name, "Entry name (file <N>.yaml)")
      ->required()
      ->type_name("N");
  add->add_option("--cloud", add_flags->cloud,
                  "Full-view point cloud of the object (.pcd, .ply)")
      ->type_name("C");
  add->add_option("--mesh", add_flags->mesh,
                  "Surface mesh of the object (.off, .obj, .ply)")
      ->type_name("M");
  add->add_option("--dir", add_flags->dir,
                  "Library folder (must exist; default configs/library)")
      ->type_name("D");
  add->add_option("--points", add_flags->points,
                  "Surface samples stored for recognition (default 2000)")
      ->type_name("K");
  add->add_option("--source", add_flags->source,
                  "Provenance text (default: the command)")
      ->type_name("TEXT");
  add->add_flag("--force", add_flags->force, "Replace an existing entry");
  add->callback([add_flags] { RunAdd(*add_flags); });

  auto list_flags = std::make_shared<LibraryFlags>();
  list_flags->format = "text";
  CLI::App* list = library->add_subcommand("list", "List the entries");
  list->add_option("--dir", list_flags->dir,
                   "Library folder (default configs/library)")
      ->type_name("D");
  list->add_option("--format", list_flags->format, "text (default) or json")
      ->type_name("F");
  list->callback([list_flags] { RunList(*list_flags); });

  auto show_flags = std::make_shared<LibraryFlags>();
  show_flags->format = "yaml";
  CLI::App* show = library->add_subcommand("show", "Print one entry");
  show->add_option("name", show_flags->name, "Entry name")
      ->required()
      ->type_name("N");
  show->add_option("--dir", show_flags->dir,
                   "Library folder (default configs/library)")
      ->type_name("D");
  show->add_option("--format", show_flags->format, "yaml (default) or json")
      ->type_name("F");
  show->add_option("--figure", show_flags->figure,
                   "Draw the envelope and the model samples (PNG)")
      ->type_name("F.png");
  show->callback([show_flags] { RunShow(*show_flags); });
}

}  // namespace dsavoid
