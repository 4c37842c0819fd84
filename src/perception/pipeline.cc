#include "dsavoid/perception/pipeline.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include "dsavoid/core/check.h"
#include "dsavoid/core/timer.h"
#include "dsavoid/perception/envelope_fit.h"
#include "dsavoid/perception/organized_segmentation.h"
#include "perception/decomposed_object.h"
#include "perception/pcl_util.h"
#include "perception/plane_footprint.h"
#include "perception/small_clusters.h"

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

// Steps 4-7 for one cluster: its outliers (if enabled), the view mode
// (if detected), the envelope.
PerceivedObject FitObject(int id, Eigen::Matrix3Xd points_C,
                          const FitConfig& config,
                          const EnvelopeOptions& options) {
  PerceivedObject object;
  object.id = id;
  object.outliers = FindObjectOutliers(points_C, config.outliers);
  if (object.outliers.count > 0) {
    Eigen::Matrix3Xd kept(3, points_C.cols() - object.outliers.count);
    for (Eigen::Index i = 0, k = 0; i < points_C.cols(); ++i) {
      if (!object.outliers.mask[static_cast<std::size_t>(i)]) {
        kept.col(k++) = points_C.col(i);
      }
    }
    points_C = std::move(kept);
  }
  object.points_C = std::move(points_C);
  EnvelopeOptions cluster_options = options;
  if (!options.partial_view.enabled) {
    object.view.mode = ViewMode::kFullView;
    object.view.reason = "single-view completion disabled";
  } else if (config.detect_full_view) {
    object.view = DecideViewMode(
        object.points_C, options.partial_view.viewpoint_C, config.view_mode);
    cluster_options.partial_view.enabled =
        object.view.mode == ViewMode::kSingleView;
  } else {
    object.view.mode = ViewMode::kSingleView;
    object.view.reason = "full-view detection disabled";
  }
  if (!config.envelopes) return object;  // the caller fits (FitConfig)
  if (config.decomposition.max_parts > 1) {
    AttachDecomposition(config.decomposition, cluster_options, &object);
  } else {
    object.envelope = FitEnvelope(object.points_C, cluster_options);
  }
  Obstacle<Eigen::Dynamic> obstacle =
      ConvertObstacle<Eigen::Dynamic>(object.envelope.MakeObstacle());
  obstacle.set_name("object" + std::to_string(id));
  object.obstacle = std::move(obstacle);
  NamePartObstacles(&object);
  return object;
}

}  // namespace

void AttachDecomposition(const DecompositionOptions& options,
                         const EnvelopeOptions& envelope_options,
                         PerceivedObject* object) {
  DecomposedEnvelope decomposition =
      FitDecomposedEnvelope(object->points_C, options, envelope_options);
  object->envelope = decomposition.whole;
  object->part_obstacles.clear();
  if (decomposition.decomposed) {
    for (const Obstacle<3>& part : DecomposedObstacles(decomposition, "")) {
      object->part_obstacles.push_back(ConvertObstacle<Eigen::Dynamic>(part));
    }
  }
  object->decomposition = std::move(decomposition);
}

void NamePartObstacles(PerceivedObject* object) {
  for (std::size_t k = 0; k < object->part_obstacles.size(); ++k) {
    object->part_obstacles[k].set_name("object" + std::to_string(object->id) +
                                       "_part" + std::to_string(k));
  }
}

const char* ToString(SegmentationPath path) {
  return path == SegmentationPath::kOrganized ? "organized" : "unorganized";
}

std::vector<Obstacle<Eigen::Dynamic>> PerceptionResult::Obstacles() const {
  std::vector<Obstacle<Eigen::Dynamic>> obstacles;
  if (plane) obstacles.push_back(plane->envelope.ToObstacle("table"));
  for (std::size_t k = 0; k < other_planes.size(); ++k) {
    obstacles.push_back(
        other_planes[k].envelope.ToObstacle("plane" + std::to_string(k + 1)));
  }
  for (const PerceivedObject& object : objects) {
    if (!object.part_obstacles.empty()) {
      obstacles.insert(obstacles.end(), object.part_obstacles.begin(),
                       object.part_obstacles.end());
    } else if (object.obstacle) {
      obstacles.push_back(*object.obstacle);
    }
  }
  for (const SmallCluster& small : small_clusters) {
    if (small.obstacle) obstacles.push_back(*small.obstacle);
  }
  return obstacles;
}

void AssignObjectIds(const std::vector<int>& ids, PerceptionResult* result) {
  DSAVOID_THROW_UNLESS(result != nullptr);
  std::vector<PerceivedObject>& objects = result->objects;
  DSAVOID_THROW_UNLESS(ids.size() == objects.size(), ids.size(),
                       objects.size());
  std::unordered_map<int, int> new_id;  // old id -> new id
  std::unordered_set<int> seen;
  for (std::size_t k = 0; k < ids.size(); ++k) {
    DSAVOID_THROW_UNLESS(ids[k] >= 0, k, ids[k]);
    if (!seen.insert(ids[k]).second) {
      throw std::invalid_argument("AssignObjectIds: id " +
                                  std::to_string(ids[k]) + " given twice");
    }
    new_id[objects[k].id] = ids[k];
  }
  for (int& label : result->labels) {
    if (label >= 0) label = new_id.at(label);
  }
  for (std::size_t k = 0; k < ids.size(); ++k) {
    objects[k].id = ids[k];
    if (objects[k].obstacle) {
      objects[k].obstacle->set_name("object" + std::to_string(ids[k]));
    }
    NamePartObstacles(&objects[k]);
  }
}

namespace {

// True if every point of `points_C` lies on one of the result's planes:
// within its noise band (plane.fragment_bands inlier bands) and over its
// footprint grown by plane.footprint_margin. Such a cluster is a fragment of
// the plane or noise on it, with no hidden side behind it.
bool OnPerceivedPlane(const Eigen::Matrix3Xd& points_C,
                      const PerceptionConfig& config,
                      const PerceptionResult& result) {
  const auto on = [&](const SupportingPlane& plane) {
    const double band =
        config.plane.fragment_bands *
        std::max(config.plane.distance_threshold, plane.rms_distance);
    for (Eigen::Index i = 0; i < points_C.cols(); ++i) {
      const Eigen::Vector3d p = points_C.col(i);
      if (!(std::abs(plane.Height(p)) <= band) ||
          !internal::OverFootprint(plane, p, config.plane.footprint_margin)) {
        return false;
      }
    }
    return true;
  };
  if (result.plane && on(result.plane->plane)) return true;
  for (const PerceivedPlane& plane : result.other_planes) {
    if (on(plane.plane)) return true;
  }
  return false;
}

}  // namespace

void AppendSmallClusters(const Eigen::Matrix3Xd& points,
                         const std::vector<std::vector<int>>& components,
                         const PerceptionConfig& config,
                         const Eigen::Vector3d& viewpoint_C,
                         PerceptionResult* result) {
  const ClusteringConfig& cc = config.clustering;
  const EnvelopeOptions& envelope_options = config.fit.envelope;
  for (const std::vector<int>& indices : components) {
    SmallCluster small;
    small.points_C = Gather(points, indices);
    small.num_points = static_cast<int>(indices.size());
    const PrincipalAxes pa = ComputePrincipalAxes(small.points_C);
    small.center_C = pa.box_center_C;
    small.extent = 2.0 * pa.box_half_extents;
    small.noise = small.num_points < cc.noise_points &&
                  small.extent.maxCoeff() < cc.noise_extent;
    if (small.noise) {
      ++result->counts.small_noise;
    } else if (cc.enclose_small) {
      Eigen::Matrix3Xd enclosed = small.points_C;
      // A single view's fragment has a hidden side, completed along the
      // rays, unless it lies on a plane (a piece of the plane, or noise on
      // it: completing it would extend it behind the plane).
      if (envelope_options.partial_view.enabled &&
          !OnPerceivedPlane(small.points_C, config, *result)) {
        PartialViewOptions rays = envelope_options.partial_view;
        rays.mode = CompletionMode::kRays;
        rays.viewpoint_C = viewpoint_C;
        enclosed = CompletePartialView(small.points_C, rays).points_C;
      }
      small.envelope =
          EnclosingEllipsoid(enclosed, envelope_options.noise_margin,
                             std::max(envelope_options.noise_margin,
                                      envelope_options.min_thickness));
      Obstacle<Eigen::Dynamic> obstacle =
          ConvertObstacle<Eigen::Dynamic>(small.envelope->MakeObstacle());
      obstacle.set_name("small" +
                        std::to_string(result->small_clusters.size()));
      small.obstacle = std::move(obstacle);
      ++result->counts.small_enclosed;
    }
    result->small_clusters.push_back(std::move(small));
  }
}

PerceptionResult RunPerception(const PointCloud& cloud,
                               const PerceptionConfig& config) {
  const Timer timer;
  std::string why;
  if (!config.IsValid(&why)) {
    throw std::invalid_argument("RunPerception: invalid config: " + why);
  }
  if (cloud.organized && config.organized.enabled) {
    return RunOrganizedPerception(cloud, config);
  }
  PerceptionResult result;
  result.counts.input = static_cast<int>(cloud.size());
  const auto finish = [&]() -> PerceptionResult {
    result.timing.segment_ms =
        result.timing.plane_ms + result.timing.cluster_ms;
    result.timing.total_ms = timer.ElapsedMs();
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
  result.filtered_points_C = std::move(filtered.points);
  const Eigen::Matrix3Xd& points = result.filtered_points_C;
  result.labels.assign(static_cast<std::size_t>(points.cols()),
                       kLabelUnassigned);

  // 2. Supporting plane.
  const Eigen::Vector3d viewpoint_C = cloud.viewpoint_origin;
  PlaneSegmentationResult segmented =
      SegmentSupportingPlane(points, viewpoint_C, config.plane);
  result.timing.plane_ms = segmented.time_ms;
  result.plane_status = segmented.status;
  result.plane_message = segmented.message;
  if (segmented.plane) {
    const Timer envelope_timer;
    PerceivedPlane plane{
        *segmented.plane,
        MakePlaneEnvelope(*segmented.plane, Gather(points, segmented.inliers),
                          config.plane)};
    result.plane = std::move(plane);
    result.timing.plane_ms += envelope_timer.ElapsedMs();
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
  envelope_options.partial_view.viewpoint_C = viewpoint_C;
  if (result.plane) {
    const SupportingPlane& plane = result.plane->plane;
    envelope_options.partial_view.support_plane_C << plane.normal_C,
        plane.offset;
  } else {
    envelope_options.partial_view.extend_to_support_plane = false;
  }
  const Timer fit_timer;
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
        FitObject(id, Gather(points, indices), config.fit, envelope_options));
    for (int i : result.objects.back().outliers.indices) {
      result.labels[indices[i]] = kLabelUnassigned;
    }
    result.counts.object_outliers += result.objects.back().outliers.count;
  }
  // Small clusters: reported, and enclosed unless noise.
  std::vector<std::vector<int>> small_indices;
  small_indices.reserve(clusters.small_components.size());
  for (const std::vector<int>& component : clusters.small_components) {
    std::vector<int>& indices = small_indices.emplace_back();
    indices.reserve(component.size());
    for (int j : component) indices.push_back(segmented.object_indices[j]);
  }
  AppendSmallClusters(points, small_indices, config, viewpoint_C, &result);
  result.timing.fit_ms = fit_timer.ElapsedMs();
  clusters.clusters.clear();
  clusters.small_components.clear();
  result.clustering = std::move(clusters);
  return finish();
}

}  // namespace dsavoid
