#pragma once
/// @file
/// From perception's output to the tracker's input: one segmented cluster
/// (points, envelope) becomes an ObservedObject in the world frame W.

#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dsavoid/core/obstacle.h"
#include "dsavoid/core/types.h"
#include "dsavoid/library/tracker.h"
#include "dsavoid/perception/pipeline.h"

namespace dsavoid {

/// How well an envelope covers a set of points, with the first-order
/// distance d(p) = (Gamma(p) - 1) / |grad Gamma(p)| (m, W; the clearance of
/// WorldModel::Query: exact on the surface, > 0 outside).
struct EnvelopeCoverage {
  /// RMS of |d| over the points (m). Inside the envelope d is only a
  /// first-order estimate: it grows without bound towards the reference
  /// point, where the gradient vanishes (an ellipsoid of half-size a gives
  /// d = -a^2 / (2 r) at a distance r from its centre).
  double rms_distance = 0.0;
  /// RMS of max(0, d) over the points (m): the fit error that can leave the
  /// object uncovered, ObservedObject::fit_residual. A point inside the
  /// envelope is covered and counts 0 (the rule of docs/world_model.md,
  /// term 2: a loose envelope is not an inaccurate one).
  double rms_outside = 0.0;
  /// Largest d over the points outside (Gamma > 1), 0 if none (m):
  /// ObservedObject::coverage_margin.
  double max_outside = 0.0;
  /// Points with Gamma > 1.
  int num_outside = 0;
  /// Points evaluated.
  int num_points = 0;
};

/// The coverage of `points_W` (3 x n, W, m) by `envelope` (its eta
/// included). Every point is evaluated (one Gamma and gradient each).
/// @throws std::invalid_argument if a point is not finite.
EnvelopeCoverage MeasureCoverage(
    const Obstacle<3>& envelope,
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_W);

/// The ObservedObject of one cluster: centroid and axis-aligned half-sizes
/// of `points_W` (3 x n, n >= 1, W, m), the envelope (in W) if given, with
/// its fit residual and coverage margin measured on the points
/// (MeasureCoverage), and the sensor origin `sensor_W`. No preferences.
/// @throws std::invalid_argument if there is no point or a value is not
///   finite.
ObservedObject ObserveCluster(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_W,
    const std::optional<Obstacle<3>>& envelope_W, const Vec<3>& sensor_W);

/// `obstacle` (pose in C) placed in W by the camera pose T_WC
/// (x_W = T_WC x_C): centre T_WC c, rotation R_WC R_CO; shape, eta, rho,
/// tail effect and name kept, velocity rotated.
/// @throws std::invalid_argument if T_WC's linear part is not a rotation or
///   the obstacle is not 3-D.
Obstacle<3> ToWorld(const Obstacle<Eigen::Dynamic>& obstacle,
                    const Eigen::Isometry3d& T_WC);

/// One perceived object (perception/pipeline.h, everything in the camera
/// frame C) as the tracker's observation in W, given the camera pose T_WC
/// and the sensor origin in C (the PCD VIEWPOINT; zero for a depth camera):
/// the points and the envelope (PerceivedObject::obstacle, if any) are
/// moved to W and measured by ObserveCluster.
/// @throws std::invalid_argument as ObserveCluster and ToWorld.
ObservedObject ToObservedObject(const PerceivedObject& object,
                                const Eigen::Isometry3d& T_WC,
                                const Vec<3>& sensor_C = Vec<3>::Zero());

/// Every object of a perception result, in its order.
/// @throws std::invalid_argument as ToObservedObject.
std::vector<ObservedObject> ToObservedObjects(
    const PerceptionResult& result, const Eigen::Isometry3d& T_WC,
    const Vec<3>& sensor_C = Vec<3>::Zero());

}  // namespace dsavoid
