#pragma once
/// @file
/// A new object library entry (object_library.h) from a full view of an
/// object: a point cloud that covers it all round, or a surface mesh
/// (`dsavoid library add`). The envelope is fitted as perception fits a
/// cluster (envelope_fit.h) but with single-view completion off: the data
/// show the whole object, nothing is mirrored. The object frame O is the
/// envelope frame E (origin at the envelope centre, axes R_CE), so the entry's
/// envelope sits at the origin of O with identity orientation and the
/// stored surface samples are x_O = R_CE^T (x_C - center_C).

#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "dsavoid/geometry/mesh.h"
#include "dsavoid/library/object_library.h"
#include "dsavoid/perception/envelope_fit.h"

namespace dsavoid {

/// Options of FitLibraryEntry*.
struct LibraryFitOptions {
  /// The envelope fit; partial_view.enabled is forced off.
  EnvelopeOptions envelope;
  /// Surface samples stored for the recognizer, in
  /// [kMinDescriptorSamples, kMaxDescriptorSamples]. A cloud with fewer
  /// points keeps all of them (and must have at least
  /// kMinDescriptorSamples).
  int samples = 2000;
  /// Cloud: neighbours of the local plane fit that gives each sample's
  /// normal, in [3, 100].
  int normal_neighbours = 12;
  /// Mesh: seed of the surface sampling.
  std::uint64_t seed = 1;

  /// True if usable; otherwise `why` (if non-null) names the field.
  bool IsValid(std::string* why) const;
};

/// A fitted entry and the fit it came from.
struct LibraryFitResult {
  /// name, envelope_O (identity pose), descriptor {from: points,
  /// points_file `<name>_points.csv`, samples and normals in O}, source;
  /// no preferences.
  LibraryEntry entry;
  /// The envelope fit in the input's frame C (center_C and R_CE are the
  /// pose of O in C).
  EnvelopeResult envelope;
};

/// Unit normals of `points` (3 x n): the least-variance direction of each
/// point's `neighbours` nearest neighbours (itself included; brute force,
/// O(n^2)), pointing away from the centroid of all the points (right for
/// convex, star-shaped objects).
/// @throws std::invalid_argument if n <= neighbours, neighbours < 3 or a
///   point is not finite.
Eigen::Matrix3Xd EstimateNormals(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points, int neighbours);

/// The entry of the object seen in the full-view cloud `points_C`: the
/// envelope of all the points; as samples, min(n, samples) points evenly
/// spread over the input order (point floor(k n / count), deterministic)
/// with EstimateNormals.
/// @throws std::invalid_argument on invalid options or name, fewer than
///   kMinDescriptorSamples points or a point that is not finite.
LibraryFitResult FitLibraryEntryToCloud(
    const std::string& name, const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
    const LibraryFitOptions& options = {});

/// The entry of the object whose surface is `mesh_C`: the envelope of the
/// mesh vertices and the surface samples; samples drawn by area
/// (SampleMeshSurface) with their triangle normals, all flipped if most
/// point towards the centroid (a mesh wound clockwise).
/// @throws std::invalid_argument on invalid options or name, or as
///   SampleMeshSurface.
LibraryFitResult FitLibraryEntryToMesh(const std::string& name,
                                       const Mesh& mesh_C,
                                       const LibraryFitOptions& options = {});

}  // namespace dsavoid
