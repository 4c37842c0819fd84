#include "dsavoid/library/library_perception.h"

#include <limits>
#include <stdexcept>
#include <utility>

#include "dsavoid/core/check.h"
#include "dsavoid/core/timer.h"
#include "dsavoid/perception/envelope_fit.h"

namespace dsavoid {

std::vector<RecognitionModel> MakeRecognitionModels(
    const ObjectLibrary& library, std::uint64_t seed) {
  std::vector<RecognitionModel> models;
  for (const LibraryEntry& entry : library.entries()) {
    SurfaceSamples samples = DescriptorSamples(entry, seed);
    models.push_back(RecognitionModel{entry.name, std::move(samples.points),
                                      std::move(samples.normals)});
  }
  return models;
}

LibraryPerceptionResult RunPerceptionWithLibrary(const PointCloud& cloud,
                                                 const PerceptionConfig& config,
                                                 const ObjectLibrary& library,
                                                 const Recognizer& recognizer) {
  DSAVOID_THROW_UNLESS(recognizer.num_models() == library.size(),
                       recognizer.num_models(), library.size());
  std::string why;
  if (!config.IsValid(&why)) {
    throw std::invalid_argument("RunPerceptionWithLibrary: invalid config: " +
                                why);
  }
  // Steps 1-3 with every fit skipped (see the file comment).
  PerceptionConfig segment_only = config;
  segment_only.fit.envelope.min_points = std::numeric_limits<int>::max();
  // Unrecognised objects get one envelope (no convex decomposition yet).
  segment_only.fit.decomposition.max_parts = 1;
  LibraryPerceptionResult result;
  result.perception = RunPerception(cloud, segment_only);
  PerceptionResult& perception = result.perception;
  if (perception.status != PerceptionStatus::kOk) return result;

  // The envelope options RunPerception uses (pipeline.cc).
  EnvelopeOptions options = config.fit.envelope;
  options.partial_view.viewpoint_C = cloud.viewpoint_origin;
  if (perception.plane) {
    const SupportingPlane& plane = perception.plane->plane;
    options.partial_view.support_plane_C << plane.normal_C, plane.offset;
  } else {
    options.partial_view.extend_to_support_plane = false;
  }

  for (PerceivedObject& object : perception.objects) {
    LibraryObject item;
    item.recognition =
        recognizer.Recognize(object.points_C, cloud.viewpoint_origin);
    result.recognition_ms += item.recognition.time_ms;
    const std::string name = "object" + std::to_string(object.id);
    if (item.recognition.status == RecognitionStatus::kRecognised) {
      item.entry_index = item.recognition.model_index;
      const LibraryEntry& entry = library.entry(item.entry_index);
      item.entry_name = entry.name;
      item.pose_CO = item.recognition.pose_CO;
      object.obstacle = entry.PlacedObstacle(item.pose_CO, name);
      // Coverage of the body (eta = 1), as for a fitted envelope.
      const Eigen::Isometry3d pose_OC = item.pose_CO.inverse();
      Eigen::Index inside = 0;
      for (Eigen::Index k = 0; k < object.points_C.cols(); ++k) {
        const Eigen::Vector3d p_O =
            pose_OC * Eigen::Vector3d(object.points_C.col(k));
        if (entry.envelope_O.Gamma(p_O) <= 1.0) ++inside;
      }
      item.coverage = object.points_C.cols() > 0
                          ? static_cast<double>(inside) /
                                static_cast<double>(object.points_C.cols())
                          : 0.0;
      ++result.recognised;
    } else {
      object.envelope = FitEnvelope(object.points_C, options);
      result.fit_ms += object.envelope.time_ms;
      Obstacle<Eigen::Dynamic> obstacle =
          ConvertObstacle<Eigen::Dynamic>(object.envelope.MakeObstacle());
      obstacle.set_name(name);
      object.obstacle = std::move(obstacle);
      item.coverage = object.envelope.coverage;
    }
    result.objects.push_back(std::move(item));
  }
  perception.timing.fit_ms = result.fit_ms;
  return result;
}

}  // namespace dsavoid
