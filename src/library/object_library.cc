#include "dsavoid/library/object_library.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>
#include <utility>

#include <yaml-cpp/yaml.h>

#include "dsavoid/core/check.h"
#include "dsavoid/geometry/envelope_mesh.h"
#include "dsavoid/io/atomic_file.h"
#include "dsavoid/io/csv.h"
#include "dsavoid/io/input_error.h"
#include "dsavoid/io/obstacle_yaml.h"
#include "dsavoid/io/text_file.h"
#include "dsavoid/io/yaml_field.h"

namespace dsavoid {
namespace {

namespace fs = std::filesystem;

// Obstacle keys a library envelope may not have, and why.
constexpr const char* kForbiddenEnvelopeKeys[] = {
    "name", "safety_factor", "reactivity", "tail_effect", "velocity"};

ObjectPreferences ReadPreferences(const YamlField& field) {
  field.ExpectMap({"safety_factor", "reactivity", "tail_effect"});
  ObjectPreferences preferences;
  const YamlField eta = field.Child("safety_factor");
  if (eta.IsDefined()) {
    if (eta.IsScalar()) {
      preferences.safety_factor =
          Eigen::Vector3d::Constant(eta.NumberAtLeast(1.0));
    } else {
      const Eigen::VectorXd values = eta.ScalarOrVector(3);
      for (int i = 0; i < 3; ++i) eta.Element(i).NumberAtLeast(1.0);
      preferences.safety_factor = Eigen::Vector3d(values);
    }
  }
  const YamlField rho = field.Child("reactivity");
  if (rho.IsDefined()) preferences.reactivity = rho.NumberAbove(0.0);
  const YamlField tail = field.Child("tail_effect");
  if (tail.IsDefined()) preferences.tail_effect = tail.Boolean();
  return preferences;
}

// Reads the points file of a `from: points` descriptor into `descriptor`.
void ReadPointsFile(const YamlField& field, const std::string& folder,
                    RecognitionDescriptor* descriptor) {
  const std::string name = field.String();
  if (name.empty() || name.find('/') != std::string::npos) {
    field.Fail("must be a file name in the entry's folder, got '" + name + "'");
  }
  const std::string path = (fs::path(folder) / name).string();
  std::error_code error;
  if (!fs::is_regular_file(path, error)) {
    field.Fail(
        "points file '" + path + "' " +
        (fs::is_directory(path, error) ? "is a directory" : "not found"));
  }
  // x, y, z, nx, ny, nz per line; the CSV reader names the file and line.
  const Eigen::MatrixXd table = ReadPointsCsv(path, 6);
  const Eigen::Index n = table.cols();
  if (n < kMinDescriptorSamples) {
    field.Fail("points file '" + path + "' has " + std::to_string(n) +
               " points, at least " + std::to_string(kMinDescriptorSamples) +
               " are needed");
  }
  descriptor->points_file = name;
  descriptor->points_O = table.topRows(3);
  descriptor->normals_O.resize(3, n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::Vector3d normal = table.block<3, 1>(3, k);
    const double length = normal.norm();
    // Unit normals written with 17 digits read back within 1e-15; allow
    // hand-written ones that are roughly unit.
    if (!(length > 0.5 && length < 2.0)) {
      field.Fail("points file '" + path + "': point " + std::to_string(k) +
                 " (line " + std::to_string(k + 2) +
                 "): normal must have length about 1, got " +
                 FormatNumber(length));
    }
    descriptor->normals_O.col(k) = normal / length;
  }
}

RecognitionDescriptor ReadDescriptor(const YamlField& field,
                                     const std::string& folder) {
  field.ExpectMap({"from", "samples", "points"});
  RecognitionDescriptor descriptor;
  const YamlField from = field.Required("from");
  const std::string source = from.String();
  const YamlField samples = field.Child("samples");
  const YamlField points = field.Child("points");
  if (source == "envelope") {
    descriptor.from = DescriptorSource::kEnvelope;
    if (points.IsDefined()) {
      points.Fail("only with 'from: points'");
    }
    if (samples.IsDefined()) {
      descriptor.samples =
          samples.IntegerIn(kMinDescriptorSamples, kMaxDescriptorSamples);
    }
  } else if (source == "points") {
    descriptor.from = DescriptorSource::kPoints;
    if (samples.IsDefined()) {
      samples.Fail(
          "only with 'from: envelope' (the points file sets the "
          "samples)");
    }
    ReadPointsFile(field.Required("points"), folder, &descriptor);
  } else {
    from.Fail("must be 'envelope' or 'points', got '" + source + "'");
  }
  return descriptor;
}

Obstacle<Eigen::Dynamic> ReadEnvelope(const YamlField& field) {
  if (!field.node().IsMap()) {
    field.Fail(
        "must be an obstacle mapping, e.g. {center: [0, 0, 0], "
        "shape: {type: sphere, radius: 0.05}}");
  }
  for (const char* key : kForbiddenEnvelopeKeys) {
    const YamlField child = field.Child(key);
    if (child.IsDefined()) {
      child.Fail(std::string(key) == "name"
                     ? "not allowed in a library envelope (the entry's "
                       "name is used)"
                 : std::string(key) == "velocity"
                     ? "not allowed in a library envelope (library "
                       "objects are at rest in O)"
                     : "not allowed in a library envelope (set it under "
                       "'preferences')");
    }
  }
  return ObstacleFromYaml(field, 3);
}

// The YAML node of a preference set (empty mapping if none).
YAML::Node PreferencesNode(const ObjectPreferences& p) {
  YAML::Node node(YAML::NodeType::Map);
  if (p.safety_factor) {
    const Eigen::Vector3d& eta = *p.safety_factor;
    if (eta[0] == eta[1] && eta[1] == eta[2]) {
      node["safety_factor"] = FormatNumber(eta[0]);
    } else {
      YAML::Node values(YAML::NodeType::Sequence);
      for (int i = 0; i < 3; ++i) values.push_back(FormatNumber(eta[i]));
      values.SetStyle(YAML::EmitterStyle::Flow);
      node["safety_factor"] = values;
    }
  }
  if (p.reactivity) node["reactivity"] = FormatNumber(*p.reactivity);
  if (p.tail_effect) node["tail_effect"] = *p.tail_effect;
  return node;
}

void CheckPose(const Eigen::Isometry3d& pose) {
  DSAVOID_THROW_UNLESS(pose.matrix().allFinite());
  const Eigen::Matrix3d R = pose.linear();
  const double orthogonality =
      (R.transpose() * R - Eigen::Matrix3d::Identity()).norm();
  DSAVOID_THROW_UNLESS(orthogonality < 1e-6 && R.determinant() > 0,
                       orthogonality);
}

}  // namespace

const char* ToString(DescriptorSource source) {
  switch (source) {
    case DescriptorSource::kEnvelope:
      return "envelope";
    case DescriptorSource::kPoints:
      return "points";
  }
  return "unknown";
}

bool IsValidEntryName(const std::string& name) {
  if (name.empty() || name.size() > 64) return false;
  if (name[0] == '.' || name[0] == '-') return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
           (c >= '0' && c <= '9') || c == '_' || c == '-' || c == '.';
  });
}

Obstacle<Eigen::Dynamic> LibraryEntry::PlacedObstacle(
    const Eigen::Isometry3d& pose_CO, const std::string& name) const {
  CheckPose(pose_CO);
  Obstacle<Eigen::Dynamic> obstacle = envelope_O;
  const Eigen::Vector3d center_O = envelope_O.center();
  const Eigen::Matrix3d R_OS = envelope_O.rotation();
  const Eigen::Vector3d center_C = pose_CO * center_O;
  const Eigen::Matrix3d R_CS = pose_CO.linear() * R_OS;
  obstacle.SetPose(Eigen::VectorXd(center_C), Eigen::MatrixXd(R_CS));
  obstacle.set_name(name);
  if (preferences.safety_factor) {
    obstacle.set_safety_factor(Eigen::VectorXd(*preferences.safety_factor));
  }
  if (preferences.reactivity) obstacle.set_reactivity(*preferences.reactivity);
  if (preferences.tail_effect) {
    obstacle.set_tail_effect(*preferences.tail_effect);
  }
  return obstacle;
}

LibraryEntry ParseLibraryEntry(const std::string& yaml_text,
                               const std::string& file,
                               const std::string& folder) {
  const YamlField root(ParseYamlDocument(yaml_text, file), file, "");
  if (!root.node().IsMap()) {
    root.Fail("must be a mapping with name and envelope");
  }
  root.ExpectMap({"name", "source", "envelope", "preferences", "descriptor"});
  const YamlField name_field = root.Required("name");
  const std::string name = name_field.String();
  if (!IsValidEntryName(name)) {
    name_field.Fail(
        "must be 1 to 64 characters from A-Z a-z 0-9 _ - . (not "
        "starting with . or -), got '" +
        name + "'");
  }
  Obstacle<Eigen::Dynamic> envelope = ReadEnvelope(root.Required("envelope"));
  LibraryEntry entry{name, std::move(envelope), {}, {}, {}, file};
  const YamlField source = root.Child("source");
  if (source.IsDefined()) entry.source = source.String();
  const YamlField preferences = root.Child("preferences");
  if (preferences.IsDefined()) entry.preferences = ReadPreferences(preferences);
  const YamlField descriptor = root.Child("descriptor");
  if (descriptor.IsDefined()) {
    entry.descriptor = ReadDescriptor(descriptor, folder);
  }
  return entry;
}

LibraryEntry LoadLibraryEntry(const std::string& path) {
  const std::string text = ReadTextFile(path);
  const std::string folder = fs::path(path).parent_path().string();
  LibraryEntry entry =
      ParseLibraryEntry(text, path, folder.empty() ? "." : folder);
  const std::string stem = fs::path(path).stem().string();
  if (entry.name != stem) {
    throw YamlError(path, "name",
                    "must be the file name without .yaml ('" + stem +
                        "'), got '" + entry.name + "'");
  }
  return entry;
}

std::string LibraryEntryToYaml(const LibraryEntry& entry) {
  YAML::Node root(YAML::NodeType::Map);
  root["name"] = entry.name;
  if (!entry.source.empty()) root["source"] = entry.source;
  // The obstacle writer's mapping without the keys a library envelope
  // leaves to the entry (see kForbiddenEnvelopeKeys).
  Obstacle<Eigen::Dynamic> bare = entry.envelope_O;
  bare.set_name("");
  YAML::Node envelope = YAML::Load(ObstacleToYaml(bare));
  for (const char* key : kForbiddenEnvelopeKeys) envelope.remove(key);
  root["envelope"] = envelope;
  if (!entry.preferences.empty()) {
    root["preferences"] = PreferencesNode(entry.preferences);
  }
  YAML::Node descriptor(YAML::NodeType::Map);
  descriptor["from"] = ToString(entry.descriptor.from);
  if (entry.descriptor.from == DescriptorSource::kEnvelope) {
    descriptor["samples"] = entry.descriptor.samples;
  } else {
    descriptor["points"] = entry.descriptor.points_file;
  }
  root["descriptor"] = descriptor;
  YAML::Emitter out;
  out << root;
  return std::string(out.c_str()) + "\n";
}

void SaveLibraryEntry(const std::string& folder, const LibraryEntry& entry,
                      bool overwrite) {
  DSAVOID_THROW_UNLESS(IsValidEntryName(entry.name), entry.name);
  const RecognitionDescriptor& d = entry.descriptor;
  const bool points = d.from == DescriptorSource::kPoints;
  if (points) {
    DSAVOID_THROW_UNLESS(
        !d.points_file.empty() && d.points_file.find('/') == std::string::npos,
        d.points_file);
    DSAVOID_THROW_UNLESS(d.points_O.cols() == d.normals_O.cols(),
                         d.points_O.cols(), d.normals_O.cols());
  }
  const std::string path = (fs::path(folder) / (entry.name + ".yaml")).string();
  std::error_code error;
  if (!overwrite && fs::exists(path, error)) {
    throw InputError(
        path, kWholeFile,
        "library entry '" + entry.name + "' exists (--force replaces it)");
  }
  const std::string yaml = LibraryEntryToYaml(entry);
  std::unique_ptr<AtomicFile> points_file;
  if (points) {
    Eigen::MatrixXd table(d.points_O.cols(), 6);
    table.leftCols(3) = d.points_O.transpose();
    table.rightCols(3) = d.normals_O.transpose();
    points_file = std::make_unique<AtomicFile>(
        (fs::path(folder) / d.points_file).string());
    points_file->Write(FormatCsv(NumberedColumns("x", 6), table));
  }
  AtomicFile entry_file(path);
  entry_file.Write(yaml);
  // Points first: an entry never names a points file that is not there.
  if (points_file) points_file->Commit();
  entry_file.Commit();
}

ObjectLibrary ObjectLibrary::Load(const std::string& folder) {
  std::error_code error;
  if (!fs::is_directory(folder, error)) {
    throw InputError(folder, kWholeFile, "library folder not found");
  }
  std::vector<std::string> files;
  for (const fs::directory_entry& item :
       fs::directory_iterator(folder, error)) {
    if (item.path().extension() == ".yaml" && item.is_regular_file(error)) {
      files.push_back(item.path().string());
    }
  }
  if (error) {
    throw InputError(folder, kWholeFile,
                     "cannot list the folder: " + error.message());
  }
  std::sort(files.begin(), files.end());
  ObjectLibrary library;
  std::map<std::string, std::string> file_of;  // name -> file
  for (const std::string& file : files) {
    LibraryEntry entry = LoadLibraryEntry(file);
    const auto [it, inserted] = file_of.emplace(entry.name, file);
    if (!inserted) {
      throw YamlError(
          file, "name",
          "'" + entry.name + "' is already the name of " + it->second);
    }
    library.entries_.push_back(std::move(entry));
  }
  return library;
}

void ObjectLibrary::Add(LibraryEntry entry) {
  DSAVOID_THROW_UNLESS(IsValidEntryName(entry.name), entry.name);
  if (Find(entry.name) >= 0) {
    throw std::invalid_argument("ObjectLibrary::Add: name '" + entry.name +
                                "' is taken");
  }
  entries_.push_back(std::move(entry));
}

const LibraryEntry& ObjectLibrary::entry(int index) const {
  DSAVOID_THROW_UNLESS(index >= 0 && index < size(), index, size());
  return entries_[static_cast<std::size_t>(index)];
}

int ObjectLibrary::Find(const std::string& name) const {
  for (std::size_t k = 0; k < entries_.size(); ++k) {
    if (entries_[k].name == name) return static_cast<int>(k);
  }
  return -1;
}

SurfaceSamples DescriptorSamples(const LibraryEntry& entry,
                                 std::uint64_t seed) {
  const RecognitionDescriptor& d = entry.descriptor;
  if (d.from == DescriptorSource::kPoints) {
    return SurfaceSamples{d.points_O, d.normals_O};
  }
  // Area-uniform samples of a fine surface mesh of the envelope (its
  // vertices lie on Gamma = 1), moved radially onto Gamma = 1 (the
  // triangles' chords lie just inside), with the gradient as the normal.
  // SampleShapeSurface's rejection sampling would be exact, but its
  // acceptance rate collapses for flat shapes (the paper's table, 300:1:
  // ~15 s for 2000 samples against ~0.1 s here).
  const Shape& shape = entry.envelope_O.shape();
  SurfaceSamples samples =
      SampleMeshSurface(ShapeSurfaceMesh(shape, 64, 128), d.samples, seed);
  const Eigen::Matrix3d R_OS = entry.envelope_O.rotation();
  const Eigen::Vector3d center_O = entry.envelope_O.center();
  Eigen::VectorXd gradient(3);
  for (int k = 0; k < d.samples; ++k) {
    const Eigen::VectorXd p_S = shape.SurfacePoint(samples.points.col(k));
    shape.GammaAndGradient(p_S, gradient);
    const double length = gradient.norm();
    if (length > 0 && std::isfinite(length)) {
      samples.normals.col(k) = gradient / length;
    }  // else keep the triangle's normal
    // Shape frame S to O: x_O = center + R_OS x_S.
    samples.points.col(k) = center_O + R_OS * Eigen::Vector3d(p_S);
    samples.normals.col(k) = R_OS * Eigen::Vector3d(samples.normals.col(k));
  }
  return samples;
}

}  // namespace dsavoid
