#pragma once
/// @file
/// Procedural point clouds of a 3-D scene, as one range sensor would see it:
/// points on the surfaces of analytic obstacles (and of an optional table
/// rectangle) that are visible from a viewpoint, with depth noise and
/// outliers. The seed of a CPU depth renderer; used by `dsavoid sample` to
/// feed the perception stage without external data.
///
/// Model, all in the world frame W (metres), which is also the
/// cloud frame C (the cloud's VIEWPOINT is the sensor position, with
/// identity orientation):
/// - The physical surface of obstacle k is the shape's Gamma(R_k^T (x - c_k))
///   = 1, WITHOUT the safety factor eta (a sensor sees the object, not its
///   margin). Points are drawn area-uniformly on it: uniform directions u
///   are projected onto the surface (Shape::SurfacePoint), and the radial
///   projection's density, proportional to (u . n) / r^2 per unit area
///   (r = |p|, n the unit outward normal), is undone by rejection.
/// - A surface point p is visible iff its outward normal faces the sensor,
///   n . (v - p) > 0, and the open segment from p to the viewpoint v meets
///   no obstacle (Gamma >= 1 along it, so p is not inside another obstacle
///   either). Gamma along a line is quasi-convex (convex sublevel sets), so
///   its minimum over the segment is found by golden-section search; a
///   bounding sphere per obstacle skips segments that pass far from it.
///   An obstacle never occludes its own front-facing points (convexity).
/// - The table is the rectangle x_min <= x <= x_max, y_min <= y <= y_max at
///   z = height, normal +z; it is sampled uniformly, seen only from above,
///   and occluded by the obstacles as above. It occludes nothing (the
///   obstacles stand on or above it).
/// - Noise: each point moves along its viewing ray by a normal deviate of
///   standard deviation noise_sigma (depth noise).
/// - Outliers: uniform in the axis-aligned bounding box of the surface
///   points, making up outlier_fraction of all the points.
/// Same inputs and seed give the same cloud (std::mt19937_64 with the
/// standard library's distributions).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dsavoid/core/obstacle.h"
#include "dsavoid/io/point_cloud.h"

namespace dsavoid {

/// A horizontal table top: x_min <= x <= x_max, y_min <= y <= y_max at
/// z = height (metres, W), outward normal +z.
struct TableRectangle {
  Eigen::Vector2d min_xy = Eigen::Vector2d(-0.5, -0.5);
  Eigen::Vector2d max_xy = Eigen::Vector2d(0.5, 0.5);
  double height = 0.0;
};

/// What to sample.
struct SceneCloudOptions {
  /// Sensor position v in W, metres; finite, outside every obstacle.
  Eigen::Vector3d viewpoint = Eigen::Vector3d(0.0, -1.0, 1.0);
  /// Visible points wanted on each obstacle, >= 0.
  int points_per_obstacle = 2000;
  /// The table, if any.
  std::optional<TableRectangle> table;
  /// Visible points wanted on the table, >= 0.
  int table_points = 20000;
  /// Standard deviation of the depth noise, metres, >= 0.
  double noise_sigma = 0.0;
  /// Outliers as a fraction of all points, in [0, 1).
  double outlier_fraction = 0.0;
  /// Seed of the random generator.
  std::uint64_t seed = 1;
  /// Surface draws allowed per wanted point before giving up on a surface
  /// that is (almost) hidden, >= 1.
  int max_draws_per_point = 50;

  /// True if every value is in the range documented above and the table,
  /// if any, is finite with x_min < x_max and y_min < y_max; otherwise
  /// `why` (if non-null) names the first bad field
  /// (`noise_sigma must be finite and >= 0, got -0.1`).
  bool IsValid(std::string* why) const;
};

/// Why a surface got fewer points than wanted.
enum class SceneCloudStatus {
  kOk,       ///< Every surface got its points.
  kPartial,  ///< Some surface is (almost) hidden: fewer points than wanted.
};

/// The draws on one surface (an obstacle or the table).
struct SurfaceSampleStats {
  std::string name;   ///< Obstacle name ("obstacle<k>" if unnamed) or "table".
  int requested = 0;  ///< Points wanted.
  int kept = 0;       ///< Visible points kept (<= requested).
  int draws = 0;      ///< Surface points drawn (after area rejection).
  int back_facing = 0;  ///< Drawn points facing away from the sensor.
  int occluded = 0;     ///< Front-facing points hidden by another obstacle.
};

/// A sampled cloud and how it was made.
struct SceneCloud {
  SceneCloudStatus status = SceneCloudStatus::kOk;
  /// Which surface fell short, empty when kOk.
  std::string message;
  /// The points (unorganized, height 1), viewpoint_origin = the sensor,
  /// identity orientation; stats filled (nothing dropped).
  PointCloud cloud;
  /// Per point: the index k of its obstacle, obstacles.size() for the
  /// table, -1 for an outlier. Same order as the cloud's columns.
  Eigen::VectorXi labels;
  /// One entry per obstacle (in order), then the table if any.
  std::vector<SurfaceSampleStats> surfaces;
  int outliers = 0;  ///< Outlier points in the cloud.
};

/// Samples the cloud of `obstacles` (and options.table) seen from
/// options.viewpoint (model in the file comment). Not a hot path.
/// @throws std::invalid_argument `SampleSceneCloud: options: <why>` unless
///   options.IsValid, or if the viewpoint is inside (Gamma < 1) an obstacle.
SceneCloud SampleSceneCloud(const std::vector<Obstacle<3>>& obstacles,
                            const SceneCloudOptions& options);

}  // namespace dsavoid
