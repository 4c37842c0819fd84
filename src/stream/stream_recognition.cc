#include "dsavoid/stream/stream_recognition.h"

#include "dsavoid/core/check.h"

namespace dsavoid {

RecognizeFunction LibraryRecognizeFunction(const ObjectLibrary& library,
                                           const Recognizer& recognizer,
                                           const Eigen::Isometry3d& X_WC) {
  DSAVOID_THROW_UNLESS(recognizer.num_models() == library.size(),
                       recognizer.num_models(), library.size());
  DSAVOID_THROW_UNLESS(X_WC.matrix().allFinite(), X_WC.matrix());
  const ObjectLibrary* lib = &library;
  const Recognizer* rec = &recognizer;
  return [lib, rec,
          X_WC](const Cluster& cluster) -> std::optional<RecognisedObject> {
    const Eigen::Isometry3d X_CW = X_WC.inverse();
    const Eigen::Matrix3Xd points_C = X_CW * cluster.points_W;
    const Eigen::Vector3d viewpoint_C = X_CW * cluster.sensor_W;
    const RecognitionResult r = rec->Recognize(points_C, viewpoint_C);
    if (r.status != RecognitionStatus::kRecognised || r.model_index < 0 ||
        r.model_index >= lib->size()) {
      return std::nullopt;
    }
    const LibraryEntry& entry = lib->entry(r.model_index);
    RecognisedObject object{
        entry.name,
        ConvertObstacle<3>(entry.PlacedObstacle(X_WC * r.pose_CO, entry.name)),
        std::nullopt, std::nullopt, r.fitness};
    if (entry.preferences.safety_factor) {
      object.safety_factor = *entry.preferences.safety_factor;
    }
    object.reactivity = entry.preferences.reactivity;
    return object;
  };
}

}  // namespace dsavoid
