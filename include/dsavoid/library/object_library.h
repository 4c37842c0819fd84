#pragma once
/// @file
/// The object library of the paper's Fig. 11: known objects, each with its
/// analytic envelope (the Gamma the avoidance uses), the user preferences
/// Upsilon_i = {eta_i, rho_i, kappa_i} (paper Sec. 5, Fig. 11) and what the
/// recognizer matches a segmented cluster against. One YAML file per entry
/// in a folder (`configs/library/`, docs/library.md):
///
/// ```yaml
/// name: mug                 # required; the file is <name>.yaml;
///                           # letters, digits, '_', '-', '.'
/// source: "paper Fig. 9"    # optional provenance text
/// envelope:                 # required: the obstacle mapping of the scene
///   center: [0, 0, 0]       # format (obstacle_yaml.h), 3-D, in the
///   shape: {type: superellipsoid, axes: [0.05, 0.05, 0.05],   # object
///           powers: [2, 4, 2]}                                # frame O
/// preferences:              # optional, each key optional
///   safety_factor: 1.2      # eta >= 1, scalar or [x, y, z] (axes of O)
///   reactivity: 1.0         # rho > 0
///   tail_effect: true       # kappa: true = 1, false = 0
/// descriptor:               # optional, default {from: envelope}
///   from: envelope          # envelope | points
///   samples: 2000           # from: envelope: surface samples, 100..1e6
///   points: mug_points.csv  # from: points: a file next to the entry
/// ```
///
/// The envelope's `center` and `orientation` place the shape frame S in
/// O (x_O = center + R_OS x_S): the reference point of the paper's box
/// (Sec. 8.3.1) is at its bottom face, not at its middle. The envelope may
/// not carry `name`, `safety_factor`, `reactivity`, `tail_effect` or
/// `velocity`: the name is the entry's, the preferences are in
/// `preferences`, a library object is at rest.
///
/// The points file (`from: points`) is a CSV with the header
/// `x1,x2,x3,x4,x5,x6` (csv.h) and one surface sample per line: the
/// position (x, y, z, metres, frame O) and the outward unit normal
/// (nx, ny, nz). `dsavoid library add` writes it as `<name>_points.csv`.
///
/// Every error is a YamlError `<file>: <field path>: <problem>` (yaml_field.h)
/// or an InputError naming the file.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dsavoid/core/obstacle.h"
#include "dsavoid/geometry/surface_sampling.h"

namespace dsavoid {

/// The optional preferences Upsilon_i = {eta_i, rho_i, kappa_i} of an
/// object (paper Sec. 5 and Fig. 11). Unset values keep the obstacle
/// defaults (eta = 1, rho = 1, tail effect kept) or whatever an automatic
/// inflation sets.
struct ObjectPreferences {
  /// Safety factor eta per axis of O (Eq. 21), each finite and >= 1.
  std::optional<Eigen::Vector3d> safety_factor;
  /// Reactivity rho (Eq. 22), finite and > 0.
  std::optional<double> reactivity;
  /// Tail effect kappa (Eq. 23): true keeps it (kappa = 1).
  std::optional<bool> tail_effect;

  /// True if no preference is set.
  bool empty() const { return !safety_factor && !reactivity && !tail_effect; }
};

/// Where the recognizer's model surface comes from.
enum class DescriptorSource {
  /// Samples of the analytic envelope surface (what the paper does: "we use
  /// this analytical descriptor of the envelope both to detect the object
  /// and for our obstacle avoidance module", Sec. 7).
  kEnvelope,
  /// Samples stored in a points file next to the entry (from a mesh or a
  /// full-view cloud, `dsavoid library add`).
  kPoints,
};

/// "envelope" or "points" (the YAML spelling).
const char* ToString(DescriptorSource source);

/// What the recognizer matches against.
struct RecognitionDescriptor {
  DescriptorSource from = DescriptorSource::kEnvelope;
  /// kEnvelope: number of surface samples of the model, in
  /// [kMinDescriptorSamples, kMaxDescriptorSamples].
  int samples = 2000;
  /// kPoints: the file name as written in the entry (relative to the
  /// entry's folder).
  std::string points_file;
  /// kPoints: the samples (3 x n, metres, frame O) and their outward unit
  /// normals (3 x n); empty for kEnvelope.
  Eigen::Matrix3Xd points_O;
  Eigen::Matrix3Xd normals_O;
};

inline constexpr int kMinDescriptorSamples = 100;
inline constexpr int kMaxDescriptorSamples = 1000000;

/// One known object.
struct LibraryEntry {
  /// Unique in its library; the entry file is `<name>.yaml`.
  std::string name;
  /// The analytic envelope, its pose being that of the shape frame S in the
  /// object frame O (identity for most entries). eta = 1, rho = 1, tail
  /// effect kept, at rest: the preferences are apart.
  Obstacle<Eigen::Dynamic> envelope_O;
  ObjectPreferences preferences;
  RecognitionDescriptor descriptor;
  /// Free provenance text (where the numbers come from).
  std::string source;
  /// The file it was read from (empty if built in memory).
  std::string file;

  /// The entry's envelope as an obstacle of the frame C in which the object
  /// sits at pose_CO (x_C = pose_CO x_O): centre pose_CO (centre_O), rotation
  /// R_CO R_OS, the preferences applied (defaults otherwise), named `name`.
  /// @throws std::invalid_argument if pose_CO is not a finite rigid motion.
  Obstacle<Eigen::Dynamic> PlacedObstacle(const Eigen::Isometry3d& pose_CO,
                                          const std::string& name) const;
};

/// True if `name` can name an entry: 1..64 characters from [A-Za-z0-9_.-],
/// not starting with '.' or '-'.
bool IsValidEntryName(const std::string& name);

/// Parses one entry; `file` stands for the file in messages and `folder` is
/// where a points file is looked up. Does not check the name against the
/// file name (LoadLibraryEntry does).
/// @throws YamlError naming the field (missing or bad name, unknown or
///   repeated key, bad envelope, non-finite number, value out of range,
///   wrong shape type or dimension, missing or bad points file).
LibraryEntry ParseLibraryEntry(const std::string& yaml_text,
                               const std::string& file,
                               const std::string& folder);

/// Reads the entry file `path`; its name must be the file's stem.
/// @throws YamlError as ParseLibraryEntry, or if the file cannot be read or
///   the name does not match.
LibraryEntry LoadLibraryEntry(const std::string& path);

/// The entry as YAML, readable back by ParseLibraryEntry (numbers exact, the
/// envelope orientation to rounding). `descriptor.points_file` is written,
/// not the points.
/// @throws std::invalid_argument if the shape has no YAML form.
std::string LibraryEntryToYaml(const LibraryEntry& entry);

/// Writes `entry` to `<folder>/<name>.yaml` and, for a kPoints descriptor,
/// its samples to `<folder>/<descriptor.points_file>`, each through an
/// AtomicFile committed only once both are complete (a failure leaves no
/// file). `folder` must exist.
/// @throws InputError if the entry exists and `overwrite` is false, or a
///   file cannot be written; std::invalid_argument on an invalid name, a
///   points file name with a '/', or points and normals of different sizes.
void SaveLibraryEntry(const std::string& folder, const LibraryEntry& entry,
                      bool overwrite);

/// A folder of entries.
class ObjectLibrary {
 public:
  /// An empty library.
  ObjectLibrary() = default;

  /// Reads every `*.yaml` file of `folder` (not recursive), in file name
  /// order. Other files (points files) are left alone.
  /// @throws InputError if the folder does not exist or cannot be listed;
  ///   YamlError as LoadLibraryEntry, or on a name given twice (naming both
  ///   files).
  static ObjectLibrary Load(const std::string& folder);

  /// Adds an entry.
  /// @throws std::invalid_argument if its name is invalid or taken.
  void Add(LibraryEntry entry);

  const std::vector<LibraryEntry>& entries() const { return entries_; }
  int size() const { return static_cast<int>(entries_.size()); }
  const LibraryEntry& entry(int index) const;
  /// Index of the entry named `name`, or -1.
  int Find(const std::string& name) const;

 private:
  std::vector<LibraryEntry> entries_;
};

/// The model surface of `entry` for the recognizer, in O: the stored
/// samples (kPoints), or `descriptor.samples` samples of the envelope
/// surface (kEnvelope: area-uniform on its 64 x 128 surface mesh
/// (ShapeSurfaceMesh, SampleMeshSurface), moved radially onto Gamma = 1,
/// normals from the gradient of Gamma, placed in O by the envelope's pose;
/// deterministic for one seed), each with its outward unit normal.
/// @throws std::invalid_argument if the envelope cannot be sampled.
SurfaceSamples DescriptorSamples(const LibraryEntry& entry,
                                 std::uint64_t seed = 1);

}  // namespace dsavoid
