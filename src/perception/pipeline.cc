#include "dsavoid/perception/pipeline.h"

#include <cmath>
#include <stdexcept>
#include <utility>

#include "dsavoid/perception/envelope_fit.h"
#include "perception/pcl_util.h"

namespace dsavoid {
namespace {

Eigen::Matrix3Xd Gather(const Eigen::Matrix3Xd& points,
                        const std::vector<int>& indices) {
  Eigen::Matrix3Xd out(3, static_cast<Eigen::Index>(indices.size()));
  for (std::size_t k = 0; k < indices.size(); ++k) {
    out.col(static_cast<Eigen::Index>(k)) = points.col(indices[k]);
  }
  return out;
}

// Steps 4-7 for one cluster.
PerceivedObject FitObject(int id, Eigen::Matrix3Xd points_S,
                          const EnvelopeOptions& options) {
  PerceivedObject object;
  object.id = id;
  object.points_S = std::move(points_S);
  const EnvelopeResult envelope = FitEnvelope(object.points_S, options);
  object.envelope_type = envelope.type;
  object.center_S = envelope.center_C;
  object.R_SO = envelope.R_CE;
  if (envelope.superquadric) {
    object.axes = envelope.superquadric->axes();
    object.eps = Eigen::Vector2d(envelope.superquadric->eps1(),
                                 envelope.superquadric->eps2());
  } else {
    for (Eigen::Index i = 0; i < envelope.hull.vertices_C.cols(); ++i) {
      object.axes = object.axes.cwiseMax(
          (envelope.hull.vertices_C.col(i) - envelope.center_C).cwiseAbs());
    }
  }
  object.coverage = envelope.coverage;
  object.volume = envelope.volume;
  object.hull_volume = envelope.hull_volume;
  object.volume_ratio = envelope.volume_ratio;
  object.fit_ms = envelope.time_ms;
  object.iterations = envelope.fit.iterations;
  object.fit_status = ToString(envelope.fit.status);
  object.virtual_points = envelope.num_virtual_points;
  if (!envelope.fallback_reason.empty()) {
    object.fallback_reason = envelope.fallback_reason;
  }
  Obstacle<Eigen::Dynamic> obstacle =
      ConvertObstacle<Eigen::Dynamic>(envelope.MakeObstacle());
  obstacle.set_name("object" + std::to_string(id));
  object.obstacle = std::move(obstacle);
  return object;
}

}  // namespace

std::vector<Obstacle<Eigen::Dynamic>> PerceptionResult::Obstacles() const {
  std::vector<Obstacle<Eigen::Dynamic>> obstacles;
  if (plane) obstacles.push_back(plane->envelope.ToObstacle("table"));
  for (const PerceivedObject& object : objects) {
    if (object.obstacle) obstacles.push_back(*object.obstacle);
  }
  return obstacles;
}

PerceptionResult RunPerception(const PointCloud& cloud,
                               const PerceptionConfig& config) {
  const internal::Clock::time_point start = internal::Clock::now();
  std::string why;
  if (!config.IsValid(&why)) {
    throw std::invalid_argument("RunPerception: invalid config: " + why);
  }
  PerceptionResult result;
  result.counts.input = static_cast<int>(cloud.size());
  const auto finish = [&]() -> PerceptionResult {
    result.timing.segment_ms =
        result.timing.plane_ms + result.timing.cluster_ms;
    result.timing.total_ms = internal::MillisecondsSince(start);
    return std::move(result);
  };

  // 1. Filter.
  FilterResult filtered = FilterCloud(cloud.points, config.filter);
  result.timing.filter_ms = filtered.time_ms;
  result.counts.filter = filtered.counts;
  if (filtered.status != FilterStatus::kOk) {
    result.status = PerceptionStatus::kFailed;
    result.message = filtered.message;
    return finish();
  }
  result.filtered_points_S = std::move(filtered.points);
  const Eigen::Matrix3Xd& points = result.filtered_points_S;
  result.labels.assign(static_cast<std::size_t>(points.cols()),
                       kLabelUnassigned);

  // 2. Supporting plane.
  const Eigen::Vector3d viewpoint_S = cloud.viewpoint_origin;
  PlaneSegmentationResult segmented =
      SegmentSupportingPlane(points, viewpoint_S, config.plane);
  result.timing.plane_ms = segmented.time_ms;
  result.plane_status = segmented.status;
  result.plane_message = segmented.message;
  if (segmented.plane) {
    const internal::Clock::time_point envelope_start = internal::Clock::now();
    PerceivedPlane plane{
        *segmented.plane,
        MakePlaneEnvelope(*segmented.plane, Gather(points, segmented.inliers),
                          config.plane)};
    result.plane = std::move(plane);
    result.timing.plane_ms += internal::MillisecondsSince(envelope_start);
    for (int i : segmented.inliers) result.labels[i] = kLabelPlane;
    result.counts.plane_inliers = static_cast<int>(segmented.inliers.size());
  }
  const Eigen::Matrix3Xd object_points =
      Gather(points, segmented.object_indices);
  result.counts.object_points = static_cast<int>(object_points.cols());

  // 3. Clusters.
  ClusteringResult clusters = ExtractClusters(object_points, config.clustering);
  result.timing.cluster_ms = clusters.time_ms;

  // 4-7. Envelopes.
  EnvelopeOptions envelope_options = config.fit.envelope;
  envelope_options.partial_view.viewpoint_C = viewpoint_S;
  if (result.plane) {
    const SupportingPlane& plane = result.plane->plane;
    envelope_options.partial_view.support_plane_C << plane.normal_S,
        plane.offset;
  } else {
    envelope_options.partial_view.extend_to_support_plane = false;
  }
  const internal::Clock::time_point fit_start = internal::Clock::now();
  for (std::size_t k = 0; k < clusters.clusters.size(); ++k) {
    const int id = static_cast<int>(k);
    std::vector<int> indices;
    indices.reserve(clusters.clusters[k].size());
    for (int j : clusters.clusters[k]) {
      const int i = segmented.object_indices[j];
      indices.push_back(i);
      result.labels[i] = id;
    }
    result.counts.clustered_points += static_cast<int>(indices.size());
    result.objects.push_back(
        FitObject(id, Gather(points, indices), envelope_options));
  }
  result.timing.fit_ms = internal::MillisecondsSince(fit_start);
  clusters.clusters.clear();
  result.clustering = std::move(clusters);
  return finish();
}

}  // namespace dsavoid
