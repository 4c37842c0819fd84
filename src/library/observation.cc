#include "dsavoid/library/observation.h"

#include <algorithm>
#include <cmath>

#include "dsavoid/core/check.h"

namespace dsavoid {

EnvelopeCoverage MeasureCoverage(
    const Obstacle<3>& envelope,
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_W) {
  DSAVOID_THROW_UNLESS(points_W.allFinite(), points_W.cols());
  EnvelopeCoverage coverage;
  coverage.num_points = static_cast<int>(points_W.cols());
  double sum_sq = 0.0;
  double sum_sq_outside = 0.0;
  for (Eigen::Index j = 0; j < points_W.cols(); ++j) {
    Vec<3> n_W;
    const Vec<3> p = points_W.col(j);
    const double gamma = envelope.GammaAndNormal(p, &n_W);
    const double slope = n_W.norm();
    // At the reference point the gradient vanishes: deep inside, distance
    // taken as 0 to the RMS (it cannot be outside).
    const double distance =
        slope > 0.0 && std::isfinite(slope) ? (gamma - 1.0) / slope : 0.0;
    sum_sq += distance * distance;
    if (distance > 0.0) sum_sq_outside += distance * distance;
    if (gamma > 1.0) {
      ++coverage.num_outside;
      coverage.max_outside = std::max(coverage.max_outside, distance);
    }
  }
  if (coverage.num_points > 0) {
    coverage.rms_distance = std::sqrt(sum_sq / coverage.num_points);
    coverage.rms_outside = std::sqrt(sum_sq_outside / coverage.num_points);
  }
  return coverage;
}

ObservedObject ObserveCluster(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_W,
    const std::optional<Obstacle<3>>& envelope_W, const Vec<3>& sensor_W) {
  DSAVOID_THROW_UNLESS(points_W.cols() >= 1, points_W.cols());
  DSAVOID_THROW_UNLESS(points_W.allFinite(), points_W.cols());
  DSAVOID_THROW_UNLESS(sensor_W.allFinite(), sensor_W.transpose());
  ObservedObject o;
  o.centroid_W = points_W.rowwise().mean();
  o.half_extent_W =
      0.5 * (points_W.rowwise().maxCoeff() - points_W.rowwise().minCoeff());
  o.sensor_W = sensor_W;
  if (envelope_W) {
    const EnvelopeCoverage coverage = MeasureCoverage(*envelope_W, points_W);
    o.envelope = envelope_W;
    o.fit_residual = coverage.rms_outside;
    o.coverage_margin = coverage.max_outside;
  }
  return o;
}

Obstacle<3> ToWorld(const Obstacle<Eigen::Dynamic>& obstacle,
                    const Eigen::Isometry3d& T_WC) {
  DSAVOID_THROW_UNLESS(obstacle.dimension() == 3, obstacle.dimension());
  Obstacle<3> out = ConvertObstacle<3>(obstacle);
  const Mat<3> R_WC = T_WC.linear();
  const Vec<3> center_W = T_WC * out.center();
  const Mat<3> R_WO = R_WC * out.rotation();
  out.SetPose(center_W, R_WO);  // checks that R_WO is a rotation
  out.set_velocity(R_WC * out.velocity());
  return out;
}

ObservedObject ToObservedObject(const PerceivedObject& object,
                                const Eigen::Isometry3d& T_WC,
                                const Vec<3>& sensor_C) {
  DSAVOID_THROW_UNLESS(T_WC.matrix().allFinite(), T_WC.matrix());
  const Eigen::Matrix3Xd points_W = T_WC * object.points_C;
  std::optional<Obstacle<3>> envelope_W;
  if (object.obstacle) envelope_W = ToWorld(*object.obstacle, T_WC);
  return ObserveCluster(points_W, envelope_W, T_WC * sensor_C);
}

std::vector<ObservedObject> ToObservedObjects(const PerceptionResult& result,
                                              const Eigen::Isometry3d& T_WC,
                                              const Vec<3>& sensor_C) {
  std::vector<ObservedObject> observations;
  observations.reserve(result.objects.size());
  for (const PerceivedObject& object : result.objects) {
    observations.push_back(ToObservedObject(object, T_WC, sensor_C));
  }
  return observations;
}

}  // namespace dsavoid
