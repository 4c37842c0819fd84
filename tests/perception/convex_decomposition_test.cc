#include "dsavoid/perception/convex_decomposition.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "concave_shapes.h"
#include "dsavoid/geometry/primitive_mesh.h"
#include "dsavoid/geometry/surface_sampling.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;
using ::testing::ThrowsMessage;

DecompositionOptions Parts(int max_parts) {
  DecompositionOptions options;
  options.max_parts = max_parts;
  return options;
}

// Fraction of the points inside at least one envelope.
double UnionCoverage(const std::vector<EnvelopeResult>& parts,
                     const Eigen::Matrix3Xd& points_C) {
  int inside = 0;
  for (Eigen::Index i = 0; i < points_C.cols(); ++i) {
    for (const EnvelopeResult& e : parts) {
      const Eigen::Vector3d x_E =
          e.R_CE.transpose() * (points_C.col(i) - e.center_C);
      if (e.shape().Gamma(x_E) <= 1.0) {
        ++inside;
        break;
      }
    }
  }
  return double(inside) / points_C.cols();
}

// Every index in [0, n) is in some part; the parts are ascending.
void ExpectPartition(const DecompositionResult& r, int n) {
  std::vector<int> seen(n, 0);
  for (const std::vector<int>& part : r.parts) {
    for (std::size_t k = 0; k < part.size(); ++k) {
      ASSERT_GE(part[k], 0);
      ASSERT_LT(part[k], n);
      if (k > 0) EXPECT_LT(part[k - 1], part[k]);
      ++seen[part[k]];
    }
  }
  for (int i = 0; i < n; ++i) EXPECT_GE(seen[i], 1) << "point " << i;
}

TEST(DecompositionOptionsTest, RejectsBadValues) {
  const auto why = [](const DecompositionOptions& o) {
    std::string message;
    EXPECT_FALSE(o.IsValid(&message));
    return message;
  };
  DecompositionOptions o;
  EXPECT_TRUE(o.IsValid(nullptr));
  o.max_parts = 0;
  EXPECT_EQ(why(o), "max_parts must be in [1, 64], got 0");
  o.max_parts = kMaxDecompositionParts + 1;
  EXPECT_EQ(why(o), "max_parts must be in [1, 64], got 65");
  o = {};
  o.min_gain = 0.0;
  EXPECT_EQ(why(o), "min_gain must be in (0, 1), got 0");
  o.min_gain = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(why(o), StartsWith("min_gain must be in (0, 1)"));
  o = {};
  o.overlap_ratio = -1;
  EXPECT_EQ(why(o), "overlap_ratio must be >= 0, got -1");
  o = {};
  o.min_part_points = 3;
  EXPECT_EQ(why(o), "min_part_points must be >= 4, got 3");
  o = {};
  o.positions = 0;
  EXPECT_EQ(why(o), "positions must be >= 1, got 0");
  o = {};
  o.face_normals = -1;
  EXPECT_EQ(why(o), "face_normals must be >= 0, got -1");
  o = {};
  o.max_search_points = 19;
  EXPECT_EQ(why(o), "max_search_points must be >= 20, got 19");
}

TEST(DecomposeClusterTest, ThrowsOnBadInput) {
  const Eigen::Matrix3Xd points =
      testing::SampleBoxUnion(testing::LShape(), 500, 1);
  EXPECT_THAT([&] { DecomposeCluster(points, Parts(0)); },
              ThrowsMessage<std::invalid_argument>(
                  "DecomposeCluster: options: max_parts must be in [1, 64], "
                  "got 0"));
  EXPECT_THAT(
      [&] { DecomposeCluster(Eigen::Matrix3Xd(3, 0), Parts(2)); },
      ThrowsMessage<std::invalid_argument>("DecomposeCluster: no points"));
  Eigen::Matrix3Xd bad = points;
  bad(1, 7) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT([&] { DecomposeCluster(bad, Parts(2)); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("DecomposeCluster: point 7 is not finite")));
}

TEST(DecomposeClusterTest, OnePartWhenOff) {
  const Eigen::Matrix3Xd points =
      testing::SampleBoxUnion(testing::LShape(), 1000, 2);
  const DecompositionResult r = DecomposeCluster(points, Parts(1));
  EXPECT_EQ(r.status, DecompositionStatus::kSinglePart);
  EXPECT_EQ(r.reason, "max_parts = 1");
  ASSERT_EQ(r.parts.size(), 1u);
  EXPECT_EQ(r.parts[0].size(), static_cast<std::size_t>(points.cols()));
}

TEST(DecomposeClusterTest, SplitsAnLAtItsInnerCorner) {
  const testing::BoxUnion l = testing::LShape();
  const Eigen::Matrix3Xd points = testing::SampleBoxUnion(l, 3000, 3);
  const DecompositionResult r = DecomposeCluster(points, Parts(2));
  ASSERT_EQ(r.status, DecompositionStatus::kDecomposed) << r.reason;
  ASSERT_EQ(r.parts.size(), 2u);
  ExpectPartition(r, static_cast<int>(points.cols()));
  // The hull of the L is 0.007 m^3, the L 0.005; two boxes (with the
  // overlap band) get close to the L.
  EXPECT_NEAR(r.metrics.hull_volume, 0.007, 2e-4);
  EXPECT_LT(r.metrics.part_hull_ratio, 0.8);
  EXPECT_GT(r.metrics.part_hull_ratio, 0.5 / 0.7 - 0.01);
  EXPECT_GT(r.metrics.first_gain, 0.2);
  EXPECT_GT(r.metrics.overlap, 0.0);
  // Each point is in one part; the two parts share the cut points, on the
  // cut plane between neighbours across it.
  EXPECT_EQ(r.parts[0].size() + r.parts[1].size(),
            static_cast<std::size_t>(points.cols()));
  ASSERT_EQ(r.cut_points.size(), 2u);
  EXPECT_GT(r.cut_points[0].cols(), 0);
  EXPECT_EQ(r.cut_points[0], r.cut_points[1]);
}

TEST(DecomposeClusterTest, ConvexBoxIsNotLoose) {
  testing::BoxUnion box{"box", {{{0, 0, 0}, {0.3, 0.2, 0.1}}}};
  const Eigen::Matrix3Xd points = testing::SampleBoxUnion(box, 2000, 4);
  const DecompositionResult r = DecomposeCluster(points, Parts(8));
  EXPECT_EQ(r.status, DecompositionStatus::kSinglePart);
  EXPECT_THAT(r.reason, StartsWith("not loose: the best split removes "));
  EXPECT_THAT(r.reason, HasSubstr("< 5 %"));
  EXPECT_LT(r.metrics.first_gain, 0.05);
  ASSERT_EQ(r.parts.size(), 1u);
}

TEST(DecomposeClusterTest, TooFewPoints) {
  const Eigen::Matrix3Xd points =
      testing::SampleBoxUnion(testing::LShape(), 40, 5);
  const DecompositionResult r = DecomposeCluster(points, Parts(4));
  EXPECT_EQ(r.status, DecompositionStatus::kSinglePart);
  EXPECT_THAT(r.reason, StartsWith("too few points: "));
}

TEST(DecomposeClusterTest, TableSplitsIntoTopAndLegs) {
  const testing::BoxUnion table = testing::TableShape();
  const Eigen::Matrix3Xd points = testing::SampleBoxUnion(table, 6000, 6);
  const DecompositionResult r = DecomposeCluster(points, Parts(8));
  ASSERT_EQ(r.status, DecompositionStatus::kDecomposed) << r.reason;
  // Top, and the legs in pairs or singly: splitting a pair of legs removes
  // about 5.6 % of the table's hull, at the min_gain threshold.
  EXPECT_GE(r.parts.size(), 4u);
  EXPECT_LE(r.parts.size(), 8u);
  ExpectPartition(r, static_cast<int>(points.cols()));
  // The table is 0.1 of its hull; top and legs get below 0.3.
  EXPECT_LT(r.metrics.part_hull_ratio, 0.3);
}

TEST(DecomposeClusterTest, Deterministic) {
  const Eigen::Matrix3Xd points = testing::SampleLamp(3000, 7);
  const DecompositionResult a = DecomposeCluster(points, Parts(4));
  const DecompositionResult b = DecomposeCluster(points, Parts(4));
  EXPECT_EQ(a.parts, b.parts);
  ASSERT_EQ(a.metrics.part_hull_volumes.size(),
            b.metrics.part_hull_volumes.size());
  for (std::size_t k = 0; k < a.metrics.part_hull_volumes.size(); ++k) {
    EXPECT_NEAR(a.metrics.part_hull_volumes[k], b.metrics.part_hull_volumes[k],
                1e-12 * a.metrics.hull_volume);
  }
}

TEST(FitDecomposedEnvelopeTest, LUnionEnclosesEveryPointAndIsTighter) {
  const testing::BoxUnion l = testing::LShape();
  const Eigen::Matrix3Xd points = testing::SampleBoxUnion(l, 3000, 8);
  const DecomposedEnvelope d = FitDecomposedEnvelope(points, Parts(4));
  ASSERT_TRUE(d.decomposed) << d.reason;
  EXPECT_GE(d.parts.size(), 2u);
  EXPECT_EQ(d.coverage, 1.0);
  EXPECT_EQ(UnionCoverage(d.parts, points), 1.0);
  for (std::size_t k = 0; k < d.parts.size(); ++k) {
    EXPECT_EQ(d.parts[k].coverage, 1.0) << "part " << k;
  }
  EXPECT_LT(d.union_volume, 0.9 * d.whole.volume);
  // The union against the true L (0.005 m^3) and its hull (0.007): tighter
  // than the hull (the part envelopes are superquadrics a little larger
  // than their boxes).
  EXPECT_LT(d.union_volume / d.decomposition.metrics.hull_volume, 1.0);
  EXPECT_GT(d.union_volume, l.Volume());
  // No gap at the crease: fresh samples of the surface (another seed) are
  // covered as well as by the single envelope.
  const Eigen::Matrix3Xd fresh = testing::SampleBoxUnion(l, 20000, 99);
  EXPECT_GE(UnionCoverage(d.parts, fresh),
            UnionCoverage({d.whole}, fresh) - 0.002);
  EXPECT_GE(UnionCoverage(d.parts, fresh), 0.995);
}

TEST(FitDecomposedEnvelopeTest, ConvexObjectKeepsTheSingleEnvelope) {
  const Eigen::Matrix3Xd points =
      SampleMeshSurface(CylinderMesh(0.05, 0.2), 2000, 9).points;
  const DecomposedEnvelope d = FitDecomposedEnvelope(points, Parts(4));
  EXPECT_FALSE(d.decomposed);
  EXPECT_FALSE(d.reason.empty());
  ASSERT_EQ(d.parts.size(), 1u);
  EXPECT_EQ(d.parts[0].volume, d.whole.volume);
  EXPECT_EQ(d.union_volume, d.whole.volume);
  EXPECT_EQ(d.coverage, 1.0);
  const std::vector<Obstacle<3>> obstacles = DecomposedObstacles(d, "object2");
  ASSERT_EQ(obstacles.size(), 1u);
  EXPECT_EQ(obstacles[0].name(), "object2");
}

TEST(FitDecomposedEnvelopeTest, ObstaclesNamedByPart) {
  const Eigen::Matrix3Xd points =
      testing::SampleBoxUnion(testing::UShape(), 3000, 10);
  const DecomposedEnvelope d = FitDecomposedEnvelope(points, Parts(3));
  ASSERT_TRUE(d.decomposed) << d.reason;
  ASSERT_EQ(d.parts.size(), 3u);
  const std::vector<Obstacle<3>> obstacles = DecomposedObstacles(d, "object3");
  ASSERT_EQ(obstacles.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(obstacles[k].name(), "object3_part" + std::to_string(k));
    // The obstacle is the part envelope: its points are inside.
    for (int i : d.decomposition.parts[k]) {
      ASSERT_LE(obstacles[k].Gamma(points.col(i)), 1.0);
    }
  }
}

TEST(FitDecomposedEnvelopeTest, MugAndLampStayEnclosed) {
  for (const Eigen::Matrix3Xd& points :
       {testing::SampleMug(4000, 11), testing::SampleLamp(4000, 12)}) {
    const DecomposedEnvelope d = FitDecomposedEnvelope(points, Parts(8));
    EXPECT_EQ(d.coverage, 1.0);
    EXPECT_EQ(UnionCoverage(d.parts, points), 1.0);
    EXPECT_LE(d.union_volume, d.whole.volume * (1.0 + 1e-12));
  }
}

// The fitted cloud of a validation full view: area-uniform samples plus
// the vertices of the surface (without those, every envelope of the samples
// misses the slivers beyond the extreme samples, decomposed or not).
Eigen::Matrix3Xd WithVertices(const Eigen::Matrix3Xd& samples,
                              const Eigen::Matrix3Xd& vertices) {
  Eigen::Matrix3Xd out(3, samples.cols() + vertices.cols());
  out << samples, vertices;
  return out;
}

Eigen::Matrix3Xd BoxCorners(const testing::BoxUnion& shape) {
  Eigen::Matrix3Xd corners(3,
                           8 * static_cast<Eigen::Index>(shape.boxes.size()));
  Eigen::Index k = 0;
  for (const testing::Box& b : shape.boxes) {
    for (int c = 0; c < 8; ++c) {
      corners.col(k++) << (c & 1 ? b.hi : b.lo).x(), (c & 2 ? b.hi : b.lo).y(),
          (c & 4 ? b.hi : b.lo).z();
    }
  }
  return corners;
}

// The union of the parts covers the whole surface, not only the fitted
// samples: dense fresh samples (another seed, 25 x as many) have Gamma <= 1
// for some part, across every cut (issue 11: "a decomposed envelope is a
// union of parts and must cover too"). All of them on the L, the mug and
// the lamp. The U and the table keep a residual (measured 1.4e-4 and
// 6e-5): their cuts cross sharp convex edges that are edges of a part but
// not of the whole hull (an upright's inner edges, the legs' edges), and
// a cut point between samples on the two faces lies inside the edge by
// the chord's sag, up to a fraction of the spacing (about 10 mm here),
// which the 2 mm margin covers only where samples fall near the edge.
// Before the cut points (a band of shared points) the U, the table and the
// lamp gave 0.99928, 0.99906 and 0.99993.
TEST(FitDecomposedEnvelopeTest, UnionCoversTheWholeSurfaceAcrossTheCuts) {
  struct Case {
    std::string name;
    Eigen::Matrix3Xd fitted, fresh;
    double min_coverage = 1.0;
  };
  std::vector<Case> cases;
  std::uint64_t seed = 30;
  for (const testing::BoxUnion& shape :
       {testing::LShape(), testing::UShape(), testing::TableShape()}) {
    cases.push_back({shape.name,
                     WithVertices(testing::SampleBoxUnion(shape, 4000, seed),
                                  BoxCorners(shape)),
                     testing::SampleBoxUnion(shape, 100000, seed + 100),
                     shape.name == "L" ? 1.0 : 0.9998});
    seed += 10;
  }
  const Mesh mug = MugMesh(MugSize{});
  const Mesh lamp = LampMesh(LampSize{});
  cases.push_back(
      {"mug",
       WithVertices(SampleMeshSurface(mug, 4000, 61).points, mug.vertices),
       SampleMeshSurface(mug, 100000, 161).points});
  cases.push_back(
      {"lamp",
       WithVertices(SampleMeshSurface(lamp, 4000, 71).points, lamp.vertices),
       SampleMeshSurface(lamp, 100000, 171).points});
  int decomposed = 0;
  for (const Case& c : cases) {
    const DecomposedEnvelope d = FitDecomposedEnvelope(c.fitted, Parts(8));
    decomposed += d.decomposed;
    EXPECT_EQ(d.coverage, 1.0) << c.name;
    EXPECT_GE(UnionCoverage(d.parts, c.fresh), c.min_coverage)
        << c.name << ": " << d.parts.size() << " parts";
  }
  EXPECT_GE(decomposed, 4);
}

// The points of `surface` that a camera at o sees: the open segment from
// the point to o meets no box of `shape` inside (slab test, the box shrunk
// by 1e-7 so that a point on a face is not inside its own box).
Eigen::Matrix3Xd SeenFrom(const testing::BoxUnion& shape,
                          const Eigen::Matrix3Xd& surface,
                          const Eigen::Vector3d& o) {
  std::vector<int> seen;
  for (Eigen::Index i = 0; i < surface.cols(); ++i) {
    const Eigen::Vector3d p = surface.col(i);
    const Eigen::Vector3d d = o - p;
    bool hidden = false;
    for (const testing::Box& b : shape.boxes) {
      double t0 = 1e-9, t1 = 1.0;
      for (int k = 0; k < 3 && t0 < t1; ++k) {
        const double lo = b.lo[k] + 1e-7, hi = b.hi[k] - 1e-7;
        if (std::abs(d[k]) < 1e-15) {
          if (p[k] <= lo || p[k] >= hi) t1 = t0;
          continue;
        }
        double a = (lo - p[k]) / d[k], c = (hi - p[k]) / d[k];
        if (a > c) std::swap(a, c);
        t0 = std::max(t0, a);
        t1 = std::min(t1, c);
      }
      hidden = hidden || t0 < t1;
    }
    if (!hidden) seen.push_back(static_cast<int>(i));
  }
  Eigen::Matrix3Xd out(3, static_cast<Eigen::Index>(seen.size()));
  for (std::size_t k = 0; k < seen.size(); ++k) {
    out.col(static_cast<Eigen::Index>(k)) = surface.col(seen[k]);
  }
  return out;
}

// A view of `shape` (n samples, `seed`) seen from o, fitted with up to 4
// parts and completed along its rays, and the whole view's completion.
struct RayCompletedFit {
  Eigen::Matrix3Xd view;
  DecomposedEnvelope d;
  CompletedCloud whole;
};
RayCompletedFit FitSeenFrom(const testing::BoxUnion& shape, int n,
                            std::uint64_t seed, const Eigen::Vector3d& o) {
  RayCompletedFit fit;
  fit.view = SeenFrom(shape, testing::SampleBoxUnion(shape, n, seed), o);
  EnvelopeOptions envelope;
  envelope.partial_view.enabled = true;
  envelope.partial_view.mode = CompletionMode::kRays;
  envelope.partial_view.viewpoint_C = o;
  fit.d = FitDecomposedEnvelope(fit.view, Parts(4), envelope);
  fit.whole = CompletePartialView(fit.view, envelope.partial_view);
  return fit;
}
// The fit is decomposed, covers the view and was completed along its rays.
void ExpectDecomposedAlongRays(const RayCompletedFit& fit) {
  ASSERT_GT(fit.view.cols(), 1000);
  ASSERT_TRUE(fit.d.decomposed) << fit.d.reason;
  EXPECT_EQ(fit.d.coverage, 1.0);
  ASSERT_EQ(fit.whole.mode, CompletionMode::kRays);
}

// A view completed along its rays: the object lies in the shadow of the
// visible points up to the whole view's back plane, and every part keeps its
// share of it. Decomposing the completed cloud as a full view left the
// shadow between the visible points and their ray ends to no part; each
// part completing itself put each part's back plane at its own depth.
TEST(FitDecomposedEnvelopeTest, ARayCompletedViewKeepsTheWholeShadow) {
  const testing::BoxUnion l = testing::LShape();
  const RayCompletedFit fit = FitSeenFrom(l, 6000, 12, {0.9, 0.75, 0.7});
  const Eigen::Matrix3Xd& view = fit.view;
  const DecomposedEnvelope& d = fit.d;
  const CompletedCloud& whole = fit.whole;
  ASSERT_NO_FATAL_FAILURE(ExpectDecomposedAlongRays(fit));
  const Eigen::Index n = view.cols();
  Eigen::Matrix3Xd shadow(3, 4 * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (int k = 0; k < 4; ++k) {
      const double t = 0.25 * (k + 1);
      shadow.col(4 * i + k) =
          view.col(i) + t * (whole.points_C.col(n + i) - view.col(i));
    }
  }
  EXPECT_EQ(UnionCoverage({d.whole}, shadow), 1.0);
  EXPECT_EQ(UnionCoverage(d.parts, shadow), 1.0) << d.parts.size() << " parts";
  // And the object itself, its hidden side included, as the single
  // envelope covers it.
  const Eigen::Matrix3Xd object = testing::SampleBoxUnion(l, 20000, 112);
  EXPECT_GE(UnionCoverage(d.parts, object),
            UnionCoverage({d.whole}, object) - 0.002);
  EXPECT_LT(d.union_volume, 0.9 * d.whole.volume);
}

// Across a depth step (the table's top seen from above and in front, its
// far legs behind the top's edge), neighbouring rays of two parts meet
// points that are not 3-D neighbours, so no cut point closes the wedge
// hull(p, p', q, q') of the whole view's shadow between the rays (p', q'
// their ends on the back plane): the union covered 0.969 of the wedges'
// points (109 pairs). The deeper point now joins the front part.
TEST(FitDecomposedEnvelopeTest,
     ARayCompletedViewCoversTheShadowAcrossDepthSteps) {
  const Eigen::Vector3d o(0.3, -1.0, 1.0);
  const RayCompletedFit fit = FitSeenFrom(testing::TableShape(), 6000, 21, o);
  const Eigen::Matrix3Xd& view = fit.view;
  const DecomposedEnvelope& d = fit.d;
  const CompletedCloud& whole = fit.whole;
  ASSERT_NO_FATAL_FAILURE(ExpectDecomposedAlongRays(fit));
  const Eigen::Index n = view.cols();
  std::vector<int> part_of(static_cast<std::size_t>(n), -1);
  for (std::size_t k = 0; k < d.decomposition.parts.size(); ++k) {
    for (int i : d.decomposition.parts[k]) part_of[i] = static_cast<int>(k);
  }
  // Pairs of points of two parts whose rays pass within h of each other
  // at the nearer point's depth, more than 4 h apart in 3-D.
  const double h = d.decomposition.metrics.overlap;
  const Eigen::Vector3d& v = whole.depth_direction_C;
  std::vector<Eigen::Vector3d> wedges;
  int pairs = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) {
      if (part_of[i] == part_of[j]) continue;
      const Eigen::Vector3d p = view.col(i), q = view.col(j);
      const double z_p = v.dot(p - o), z_q = v.dot(q - o);
      if (z_p > z_q || (p - q).norm() <= 4.0 * h) continue;
      const Eigen::Vector3d q_at_p = o + (q - o) * (z_p / z_q);
      if ((q_at_p - p).norm() > h) continue;
      ++pairs;
      const Eigen::Vector3d p_end = whole.points_C.col(n + i);
      const Eigen::Vector3d q_end = whole.points_C.col(n + j);
      for (double a : {0.25, 0.5, 0.75}) {
        for (double b : {0.0, 0.5, 1.0}) {
          wedges.push_back((1 - a) * (p + b * (p_end - p)) +
                           a * (q + b * (q_end - q)));
        }
      }
    }
  }
  ASSERT_GT(pairs, 50);
  Eigen::Matrix3Xd wedge(3, static_cast<Eigen::Index>(wedges.size()));
  for (std::size_t k = 0; k < wedges.size(); ++k) {
    wedge.col(static_cast<Eigen::Index>(k)) = wedges[k];
  }
  EXPECT_EQ(UnionCoverage({d.whole}, wedge), 1.0);
  EXPECT_EQ(UnionCoverage(d.parts, wedge), 1.0)
      << pairs << " pairs, " << d.parts.size() << " parts";
  // The parts grow only by the slivers: the union stays well below the
  // single envelope.
  EXPECT_LT(d.union_volume, 0.7 * d.whole.volume);
}

}  // namespace
}  // namespace dsavoid
