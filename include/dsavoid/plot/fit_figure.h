#pragma once
// The figure of `dsavoid fit --plot`: top and side views of the filtered
// cloud, points coloured by cluster, and the outline (silhouette) of every
// envelope.

#include <cstdint>
#include <vector>

#include "dsavoid/geometry/mesh.h"
#include "dsavoid/perception/pipeline.h"
#include "dsavoid/plot/image.h"

namespace dsavoid {

/// Colour of object `id` (a fixed palette of 10, then repeating).
plot::Rgb ObjectColour(int id);
/// Colour of the table envelope and its points.
inline constexpr plot::Rgb kTableColour{120, 140, 170};

/// The surface meshes of the envelopes, in S: the plane's first (if any),
/// then each object's with an envelope, in order; `colours` gets the
/// matching colours.
std::vector<Mesh> EnvelopeMeshes(const PerceptionResult& result,
                                 std::vector<plot::Rgb>* colours);

/// Renders the figure: two panels side by side, each `panel_width` x
/// `panel_height` pixels. With a plane, both are drawn in the plane frame P
/// (p1, p2 in-plane, p3 the table normal): top = p1-p2 seen from above,
/// side = p1-p3. Without one, in the cloud frame: x1-x2 and x1-x3 (for a
/// camera frame with z forward and y down, the image view and a view from
/// above).
/// The window holds the objects and the table (other points are drawn
/// where they fall inside it). `meshes` / `colours` as EnvelopeMeshes.
/// @throws std::invalid_argument on sizes outside [200, 4000].
plot::Image RenderFitPlot(const PerceptionResult& result,
                          const std::vector<Mesh>& meshes,
                          const std::vector<plot::Rgb>& colours,
                          const std::string& title, int panel_width = 800,
                          int panel_height = 640);

}  // namespace dsavoid
