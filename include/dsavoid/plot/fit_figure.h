#pragma once
/// @file
/// The figure of a perception result (`dsavoid fit --plot`, and the stream
/// and validation reports): top and side views of a cloud, points coloured
/// by label, and the outline (silhouette) of every envelope mesh. Plain
/// data in, no perception types: callers convert.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dsavoid/geometry/mesh.h"
#include "dsavoid/plot/image.h"

namespace dsavoid {
namespace plot {

/// Colour of object `id` (a fixed palette of 10, then repeating).
Rgb ObjectColour(int id);
/// Colour of the table envelope and its points.
inline constexpr Rgb kTableColour{120, 140, 170};
/// Colour of points that belong to no object and no plane.
inline constexpr Rgb kUnassignedColour{205, 205, 205};

/// Point labels of FitFigureData that are not object ids.
inline constexpr int kFitLabelPlane = -1;
inline constexpr int kFitLabelUnassigned = -2;

/// The plane frame P of a supporting plane in the cloud frame C:
/// x_C = origin_C + R_CP x_P (p1, p2 in-plane, p3 the plane normal).
struct FitFigurePlane {
  Eigen::Matrix3d R_CP = Eigen::Matrix3d::Identity();
  Eigen::Vector3d origin_C = Eigen::Vector3d::Zero();
};

/// What the figure shows, all in the cloud frame C (metres).
struct FitFigureData {
  /// Points p_C (3 x n).
  Eigen::Matrix3Xd points_C;
  /// One label per point: an object id >= 0 (drawn in ObjectColour(id),
  /// on top), kFitLabelPlane (kTableColour) or kFitLabelUnassigned.
  std::vector<int> labels;
  /// Envelope surfaces in C (geometry/envelope_mesh.h), each outlined in
  /// a darker shade of its colour.
  std::vector<Mesh> meshes_C;
  std::vector<Rgb> colours;
  /// The supporting plane, if any: the views are then in its frame P.
  std::optional<FitFigurePlane> plane;
  /// Appended to each panel's title (e.g. the input file name).
  std::string title;
};

/// Renders the figure: two panels side by side, each `panel_width` x
/// `panel_height` pixels. With a plane, both are drawn in the plane frame P:
/// top = p1-p2 seen from above, side = p1-p3. Without one, in the cloud
/// frame: x1-x2 and x1-x3 (for a camera frame with z forward and y down,
/// the image view and a view from above). The window holds the meshes and
/// the labelled points (all points if there is no mesh); other points are
/// drawn where they fall inside it.
/// @throws std::invalid_argument on sizes outside [200, 4000], a label
///   count other than the point count, or a colour count other than the
///   mesh count.
Image RenderFitFigure(const FitFigureData& data, int panel_width = 800,
                      int panel_height = 640);

}  // namespace plot
}  // namespace dsavoid
