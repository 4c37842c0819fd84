#pragma once
/// @file
/// A 2-D slice through a d-dimensional state space, and the outline of a
/// convex region {Gamma < 1} in that slice. Pure Eigen: no OpenCV.

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dsavoid/core/obstacle.h"
#include "dsavoid/plot/frame.h"

namespace dsavoid {
namespace plot {

/// The plane { x in R^d : x_k = point_k for k != axis_x, axis_y } of a
/// d-dimensional space, drawn with coordinate `axis_x` to the right and
/// `axis_y` upwards. Axes are 0-based here (the CLI's --axes are 1-based).
struct SliceView {
  int axis_x = 0;
  int axis_y = 1;
  /// The slice point, size d. Its components axis_x and axis_y are ignored.
  Eigen::VectorXd point = Eigen::VectorXd::Zero(2);

  int dimension() const { return static_cast<int>(point.size()); }
  /// True if d >= 2, the axes are distinct and in [0, d), and the point is
  /// finite; otherwise `why` (if non-null) says what is wrong.
  bool IsValid(std::string* why) const;
  /// The state at plane coordinates p.
  Eigen::VectorXd Lift(const Eigen::Vector2d& p) const;
  /// The plane coordinates of a state x (its axis_x and axis_y components):
  /// the slice point for points in the slice, the orthogonal projection
  /// onto the plotted axes for any other state.
  Eigen::Vector2d Project(const Eigen::Ref<const Eigen::VectorXd>& x) const;
};

/// A scalar function on R^d whose sublevel set {g < 1} is convex.
using GammaFunction = std::function<double(const Eigen::VectorXd&)>;

/// The closed outline of {p in plane : g(Lift(p)) < 1}, the slice of a
/// convex region, as `num_points` plane points in counter-clockwise order
/// (the last point is not repeated). The region is found from an interior
/// point: the best of `hint` (e.g. the obstacle centre projected onto the
/// plane) and a 48 x 48 grid over `search`, refined by a pattern search;
/// the outline is then found by bisection along rays from it, which is
/// exact for convex regions. Empty if no point with g < 1 is found (the
/// slice misses the region, or it is thinner than the grid everywhere the
/// pattern search can reach).
/// @throws std::invalid_argument if the view or range is invalid, the hint
///   is not finite, or num_points < 8.
std::vector<Eigen::Vector2d> SliceOutline(const GammaFunction& g,
                                          const SliceView& view,
                                          const Eigen::Vector2d& hint,
                                          const PlotRange& search,
                                          int num_points = 720);

/// The slice outlines of one obstacle: its body Gamma(R^T (x - c)) = 1 and,
/// where the safety factor is not 1, the inflated boundary
/// Gamma(R^T (x - c) ./ eta) = 1 (Eq. 21). Both empty if the slice misses.
struct ObstacleOutline {
  std::vector<Eigen::Vector2d> body;
  std::vector<Eigen::Vector2d> margin;  ///< Empty when eta = 1.
};

/// Computes ObstacleOutline for `obstacle` in `view` (sizes must match).
/// @throws std::invalid_argument on a dimension mismatch, or as
///   SliceOutline.
ObstacleOutline OutlineObstacle(const Obstacle<Eigen::Dynamic>& obstacle,
                                const SliceView& view, const PlotRange& search,
                                int num_points = 720);

}  // namespace plot
}  // namespace dsavoid
