#pragma once
/// @file
/// Approximate convex decomposition of a point cluster (issue 11): one
/// convex envelope wastes the inside of mugs, lamps, chairs and L-shaped
/// walls, so a cluster whose convex hull is loose is split into up to N
/// roughly convex parts, each enclosed by its own envelope (FitEnvelope:
/// superquadric with the hull fallback), the union enclosing every point.
/// The parts enter the modulation as separate obstacles (the paper's
/// multi-obstacle weights, Eq. 25); where two parts meet the union is
/// concave, the saddle of Fig. 8d that the simulator's Algorithm 1 handles.
///
/// The method (docs/perception.md, "Convex decomposition"): greedy
/// recursive splitting by planes on the points themselves, no mesh and no
/// voxels. The volume a part wastes is estimated by its convex hull: a
/// split of a part P by a plane into A and B removes
///
///   gain = V(hull P) - V(hull A) - V(hull B)
///
/// of hull volume. Each part's best plane is searched over candidate
/// normals (its three principal axes and the normals of the largest faces
/// of its hull, which find the cut of an L that the principal axes of a
/// symmetric L miss) and `positions` evenly spaced offsets across the part,
/// then refined around the best offset. The part with the largest gain is
/// split while gain >= min_gain V(hull of the cluster) and there are fewer
/// than max_parts parts. So the looseness test of a cluster is its first
/// split: a cluster is "loose" when one plane cut removes at least min_gain
/// of its hull volume.
///
/// No gaps: the parts are closed across each cut. For every neighbour pair
/// (i, j) of points on opposite sides of a split plane (j among the 12
/// nearest points of i within 4 h, or within h of it), the point where the
/// segment i-j crosses the plane is added to both parts as a cut point:
/// between samples the surface is the triangles of nearby samples, and a
/// triangle across the cut is split at the plane into a piece in the hull
/// of each part, so the union of the parts' envelopes covers the surface
/// across the cut, not only the samples (a band of points shared by both
/// parts left the triangles whose edge across the cut was longer than the
/// band to neither: PSB coverage 0.9996). The cut points lie on the plane,
/// so a part grows only up to it (the inner face of an L lies in its
/// cutting plane, but its points' neighbours are on the face, not across
/// it, and add nothing). h = overlap_ratio * s, s = sqrt(A / n) the mean
/// spacing of the cluster's n points spread over the area A of its hull (a
/// surface sample's spacing; an underestimate for a concave object, whose
/// surface is larger than its hull's, which the 12 nearest neighbours make
/// up for). The plane search itself splits without cut points.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "dsavoid/core/obstacle.h"
#include "dsavoid/perception/envelope_fit.h"

namespace dsavoid {

/// The largest accepted max_parts.
inline constexpr int kMaxDecompositionParts = 64;

/// Options of DecomposeCluster, with their defaults.
struct DecompositionOptions {
  /// Parts at most, in [1, kMaxDecompositionParts]. 1 turns decomposition
  /// off (every cluster is one part, one envelope).
  int max_parts = 1;
  /// A split is made only if it removes at least this fraction of the
  /// cluster's hull volume (see the file comment). In (0, 1).
  double min_gain = 0.05;
  /// The neighbour radius h of the cut points (see the file comment), in
  /// units of the mean spacing s; 0 adds no cut points (the parts may
  /// leave gaps between their samples across a cut). >= 0.
  double overlap_ratio = 1.0;
  /// Neither side of a split may have fewer points (>= 4).
  int min_part_points = 30;
  /// Evenly spaced plane offsets tried per normal (>= 1).
  int positions = 8;
  /// Largest hull faces whose normals are tried besides the principal
  /// axes (>= 0).
  int face_normals = 4;
  /// The plane search evaluates hull volumes on at most this many points
  /// of a part (an even subsample); the chosen split is then evaluated on
  /// all of them. >= 20.
  int max_search_points = 300;

  /// True if usable; otherwise `why` (if non-null) names the first bad
  /// field (`max_parts must be in [1, 64], got 0`).
  bool IsValid(std::string* why) const;
};

/// Outcome of DecomposeCluster.
enum class DecompositionStatus {
  kDecomposed,  ///< Two or more parts.
  kSinglePart,  ///< One part (the whole cluster); `reason` says why.
};

/// "decomposed" or "single_part".
const char* ToString(DecompositionStatus status);

/// Numbers of one decomposition.
struct DecompositionMetrics {
  /// Hull volume of the whole cluster, units^3 (0 if degenerate).
  double hull_volume = 0.0;
  /// Hull volume of each part (its points and cut points), in part order.
  std::vector<double> part_hull_volumes;
  /// Their sum over hull_volume (1 for one part; below 1 when the parts
  /// waste less than the one hull; the overlaps are counted twice).
  double part_hull_ratio = 1.0;
  /// The gain of the best first split over hull_volume (the looseness
  /// test; 0 when no split was possible).
  double first_gain = 0.0;
  /// s and h (the cut points' neighbour radius) of the file comment,
  /// units.
  double spacing = 0.0;
  double overlap = 0.0;
  /// Hull volumes computed by the plane search.
  int hull_evaluations = 0;
  double time_ms = 0.0;
};

/// The parts of a cluster.
struct DecompositionResult {
  DecompositionStatus status = DecompositionStatus::kSinglePart;
  /// Why there is one part ("max_parts = 1", "not loose: the best split
  /// removes 3.2 % of the hull volume < 10 %", "too few points: 41 < 2 x
  /// 30", "degenerate: ..."); empty when decomposed.
  std::string reason;
  /// Indices into the input points, ascending, one set per part; every
  /// point is in exactly one part.
  std::vector<std::vector<int>> parts;
  /// Per part, its cut points (3 x m, frame C): points on its split planes
  /// between neighbours on either side (see the file comment), shared with
  /// the part across the cut; the part's envelope encloses them too. Empty
  /// (3 x 0) for a single part.
  std::vector<Eigen::Matrix3Xd> cut_points;
  DecompositionMetrics metrics;
};

/// Splits the cluster `points_C` (3 x n, frame C, any length unit) into
/// parts as described in the file comment. Deterministic; never prints.
/// @throws std::invalid_argument on invalid options, no points or a point
///   that is not finite.
DecompositionResult DecomposeCluster(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
    const DecompositionOptions& options);

/// The envelopes of a decomposed cluster (FitDecomposedEnvelope).
struct DecomposedEnvelope {
  DecompositionResult decomposition;
  /// The single envelope of the whole cluster (FitEnvelope), always fitted:
  /// the baseline the parts must beat.
  EnvelopeResult whole;
  /// True if the part envelopes are used: two or more parts, and their
  /// union is at most (1 - min_gain) of whole.volume.
  bool decomposed = false;
  /// Why the whole envelope is used (the decomposition's reason, or
  /// "union 0.93 of the single envelope > 0.9"); empty when decomposed.
  std::string reason;
  /// The envelopes used: one per part when decomposed, else {whole}. Each
  /// encloses its part's points (coverage 1.0).
  std::vector<EnvelopeResult> parts;
  /// Volume of the union of the part envelopes (quasi-Monte-Carlo, 16384
  /// Halton points in their bounding box), units^3; whole.volume when not
  /// decomposed.
  double union_volume = 0.0;
  /// Fraction of the cluster's points with min over `parts` of Gamma <= 1:
  /// 1.0.
  double coverage = 0.0;
  /// Wall time of the whole call (decomposition and every fit), ms.
  double time_ms = 0.0;
};

/// DecomposeCluster, then FitEnvelope on the whole cluster and on each
/// part's points and cut points (with `envelope_options`). A partial view
/// completed by reflection (CompletionMode::kMirror) is completed per part,
/// each part being closer to the convex, centrally symmetric object that
/// completion assumes than the whole. A view completed along its viewing
/// rays (kRays) is decomposed on its visible points, and each part's points
/// and cut points are completed along their own rays to the back plane of
/// the whole view (CompletePartialView of all the points): the object lies
/// in the visible points' shadow up to that plane, and the parts' shadows
/// meet at the cuts (a cut point lies on the segment between two visible
/// neighbours, so its ray end lies on the segment between theirs: the
/// central projection keeps segments). Across a depth step (a part's
/// silhouette edge in front of another part) neighbouring rays meet points
/// that are not 3-D neighbours and get no cut point: the deeper point of
/// each such pair (rays within h of each other, measured sideways at the
/// nearer point's depth; h the cut points' radius) joins the nearer
/// point's part, so
/// the wedge of the whole view's shadow between the two rays lies in that
/// part. Decomposing the completed cloud instead would separate the
/// visible points from their ray ends and leave the shadow between them to
/// no part (PSB single views with up to 8 parts: 17 of 213 covered >=
/// 0.99, docs/validation.md). Never prints.
/// @throws std::invalid_argument as DecomposeCluster and FitEnvelope.
DecomposedEnvelope FitDecomposedEnvelope(
    const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
    const DecompositionOptions& options,
    const EnvelopeOptions& envelope_options = {});

/// One obstacle per envelope of `envelope.parts` (default eta, rho), named
/// `<name>_part<k>` (k from 0) when decomposed, `<name>` otherwise.
std::vector<Obstacle<3>> DecomposedObstacles(const DecomposedEnvelope& envelope,
                                             const std::string& name);

}  // namespace dsavoid
