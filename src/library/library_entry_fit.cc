#include "dsavoid/library/library_entry_fit.h"

#include <algorithm>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>

#include "dsavoid/core/check.h"
#include "dsavoid/geometry/surface_sampling.h"

namespace dsavoid {
namespace {

void CheckInputs(const std::string& name, const LibraryFitOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) {
    throw std::invalid_argument("FitLibraryEntry: invalid options: " + why);
  }
  if (!IsValidEntryName(name)) {
    throw std::invalid_argument("FitLibraryEntry: invalid entry name '" + name +
                                "'");
  }
}

// Fits the full-view envelope of `fit_points_C` and makes the entry with
// `samples_C` / `normals_C` moved into O = E.
LibraryFitResult MakeEntry(
    const std::string& name,
    const Eigen::Ref<const Eigen::Matrix3Xd>& fit_points_C,
    const Eigen::Matrix3Xd& samples_C, const Eigen::Matrix3Xd& normals_C,
    const LibraryFitOptions& options) {
  EnvelopeOptions envelope_options = options.envelope;
  envelope_options.partial_view.enabled = false;
  EnvelopeResult envelope = FitEnvelope(fit_points_C, envelope_options);
  const Eigen::Matrix3d R_EC = envelope.R_CE.transpose();
  Obstacle<Eigen::Dynamic> envelope_O(envelope.shape().Clone());
  RecognitionDescriptor descriptor;
  descriptor.from = DescriptorSource::kPoints;
  descriptor.points_file = name + "_points.csv";
  descriptor.points_O = R_EC * (samples_C.colwise() - envelope.center_C);
  descriptor.normals_O = R_EC * normals_C;
  LibraryEntry entry{name, std::move(envelope_O), {}, std::move(descriptor), {},
                     {}};
  return LibraryFitResult{std::move(entry), std::move(envelope)};
}

}  // namespace

bool LibraryFitOptions::IsValid(std::string* why) const {
  std::ostringstream out;
  std::string inner;
  if (!envelope.IsValid(&inner)) {
    out << "envelope: " << inner;
  } else if (!(samples >= kMinDescriptorSamples &&
               samples <= kMaxDescriptorSamples)) {
    out << "samples must be in [" << kMinDescriptorSamples << ", "
        << kMaxDescriptorSamples << "], got " << samples;
  } else if (!(normal_neighbours >= 3 && normal_neighbours <= 100)) {
    out << "normal_neighbours must be in [3, 100], got " << normal_neighbours;
  } else {
    return true;
  }
  if (why != nullptr) *why = out.str();
  return false;
}

Eigen::Matrix3Xd EstimateNormals(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points, int neighbours) {
  const Eigen::Index n = points.cols();
  DSAVOID_THROW_UNLESS(neighbours >= 3, neighbours);
  DSAVOID_THROW_UNLESS(n > neighbours, n, neighbours);
  DSAVOID_THROW_UNLESS(points.allFinite());
  const Eigen::Vector3d centroid = points.rowwise().mean();
  Eigen::Matrix3Xd normals(3, n);
  std::vector<std::pair<double, Eigen::Index>> distances(
      static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) {
      distances[static_cast<std::size_t>(j)] = {
          (points.col(j) - points.col(i)).squaredNorm(), j};
    }
    std::nth_element(distances.begin(), distances.begin() + (neighbours - 1),
                     distances.end());
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int k = 0; k < neighbours; ++k) {
      mean += points.col(distances[static_cast<std::size_t>(k)].second);
    }
    mean /= neighbours;
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (int k = 0; k < neighbours; ++k) {
      const Eigen::Vector3d d =
          points.col(distances[static_cast<std::size_t>(k)].second) - mean;
      scatter += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(scatter);
    Eigen::Vector3d normal = solver.eigenvectors().col(0);  // least variance
    if (normal.dot(points.col(i) - centroid) < 0) normal = -normal;
    normals.col(i) = normal;
  }
  return normals;
}

LibraryFitResult FitLibraryEntryToCloud(
    const std::string& name, const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
    const LibraryFitOptions& options) {
  CheckInputs(name, options);
  const Eigen::Index n = points_C.cols();
  DSAVOID_THROW_UNLESS(n >= kMinDescriptorSamples, n);
  DSAVOID_THROW_UNLESS(points_C.allFinite());
  // Point floor(k n / count) for k < count: evenly spread, exactly count.
  const Eigen::Index count = std::min<Eigen::Index>(n, options.samples);
  Eigen::Matrix3Xd samples(3, count);
  for (Eigen::Index k = 0; k < count; ++k) {
    samples.col(k) = points_C.col(k * n / count);
  }
  const Eigen::Matrix3Xd normals =
      EstimateNormals(samples, options.normal_neighbours);
  return MakeEntry(name, points_C, samples, normals, options);
}

LibraryFitResult FitLibraryEntryToMesh(const std::string& name,
                                       const Mesh& mesh_C,
                                       const LibraryFitOptions& options) {
  CheckInputs(name, options);
  SurfaceSamples samples =
      SampleMeshSurface(mesh_C, options.samples, options.seed);
  const Eigen::Vector3d centroid = samples.points.rowwise().mean();
  Eigen::Index outward = 0;
  for (Eigen::Index k = 0; k < samples.points.cols(); ++k) {
    if (samples.normals.col(k).dot(samples.points.col(k) - centroid) > 0) {
      ++outward;
    }
  }
  if (2 * outward < samples.points.cols()) samples.normals = -samples.normals;
  // Vertices and samples: the envelope encloses the whole surface.
  Eigen::Matrix3Xd fit_points(3,
                              mesh_C.vertices.cols() + samples.points.cols());
  fit_points << mesh_C.vertices, samples.points;
  return MakeEntry(name, fit_points, samples.points, samples.normals, options);
}

}  // namespace dsavoid
