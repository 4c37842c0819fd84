#include "dsavoid/perception/single_object.h"

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "superquadric_sampling.h"
#include "dsavoid/perception/perception_config.h"
#include "synthetic_shapes.h"

namespace dsavoid {
namespace {

using testing::Sampling;

// Fraction of points (frame C) inside the envelope.
double Coverage(const EnvelopeResult& r, const Eigen::Matrix3Xd& points_C) {
  int inside = 0;
  for (int i = 0; i < points_C.cols(); ++i) {
    const Eigen::Vector3d x_E =
        r.R_CE.transpose() * (points_C.col(i) - r.center_C);
    inside += r.shape().Gamma(x_E) <= 1.0;
  }
  return double(inside) / points_C.cols();
}

struct Case {
  Eigen::Vector3d axes;
  double eps1, eps2;
};

std::vector<Case> Cases() {
  return {{{0.10, 0.07, 0.12}, 0.3, 0.3}, {{0.06, 0.09, 0.12}, 0.6, 1.0},
          {{0.08, 0.11, 0.07}, 1.0, 1.0}, {{0.12, 0.08, 0.10}, 1.5, 0.6},
          {{0.07, 0.10, 0.09}, 1.0, 1.5}, {{0.09, 0.06, 0.13}, 0.3, 1.0},
          {{0.11, 0.09, 0.06}, 0.6, 0.3}, {{0.08, 0.12, 0.10}, 1.5, 1.5}};
}

TEST(FitSingleObjectTest, Explore) {
  std::mt19937 rng(1101);
  for (Sampling sampling : {Sampling::kAreaUniform, Sampling::kParametric}) {
    for (const Case& c : Cases()) {
      const Superquadric truth(c.axes, c.eps1, c.eps2);
      const Eigen::Matrix3d R = testing::RandomRotation3(&rng);
      const Eigen::Vector3d center(0.3, -0.2, 1.0);
      const Eigen::Matrix3Xd points =
          (R * testing::SampleSuperquadric(truth, 2000, sampling, &rng))
              .colwise() + center;
      const SingleObjectResult r = FitSingleObject(points);
      const EnvelopeResult& e = r.envelope;
      std::printf("%-12s e=(%.1f,%.1f) -> %s eps (%.3f, %.3f) vol/true %.3f "
                  "view %s (%s) outliers %d time %.1f ms cov %.3f %s\n",
                  ToString(sampling), c.eps1, c.eps2, ToString(e.type),
                  e.superquadric ? e.superquadric->eps1() : -1.0,
                  e.superquadric ? e.superquadric->eps2() : -1.0,
                  e.volume / truth.Volume(), ToString(r.view.mode),
                  r.view.reason.c_str(), r.outliers.count, r.timing.total_ms,
                  Coverage(e, points), e.fallback_reason.c_str());
    }
  }
}

}  // namespace
}  // namespace dsavoid
namespace dsavoid {
namespace {
TEST(FitSingleObjectTest, ExploreOutliers) {
  std::mt19937 rng(1103);
  for (Sampling sampling : {Sampling::kAreaUniform, Sampling::kParametric}) {
    for (const Case& c : Cases()) {
      const Superquadric truth(c.axes, c.eps1, c.eps2);
      const Eigen::Matrix3d R = testing::RandomRotation3(&rng);
      const Eigen::Vector3d center(0.3, -0.2, 1.0);
      const int n_in = 1600, n_out = 400;
      Eigen::Matrix3Xd points(3, n_in + n_out);
      points.leftCols(n_in) =
          (R * testing::SampleSuperquadric(truth, n_in, sampling, &rng))
              .colwise() + center;
      const Eigen::Vector3d lo = points.leftCols(n_in).rowwise().minCoeff();
      const Eigen::Vector3d hi = points.leftCols(n_in).rowwise().maxCoeff();
      std::uniform_real_distribution<double> u(0, 1);
      for (int i = n_in; i < n_in + n_out; ++i) {
        for (int k = 0; k < 3; ++k) points(k, i) = lo[k] + (hi[k] - lo[k]) * u(rng);
      }
      int outside_truth = 0;
      for (int i = n_in; i < n_in + n_out; ++i) {
        outside_truth += truth.Gamma(R.transpose() * (points.col(i) - center)) > 1;
      }
      const SingleObjectResult r = FitSingleObject(points);
      const EnvelopeResult& e = r.envelope;
      int removed_inliers = 0;
      for (int i : r.outliers.indices) removed_inliers += i < n_in;
      SingleObjectOptions off;
      off.outliers.enabled = false;
      const SingleObjectResult r0 = FitSingleObject(points, off);
      std::printf("%-12s e=(%.1f,%.1f) -> %s eps (%.3f, %.3f) vol/true %.3f (without removal %.2f) "
                  "view %s outliers %d (inliers among them %d, outliers outside the truth %d) time %.1f ms cov inliers %.3f\n",
                  ToString(sampling), c.eps1, c.eps2, ToString(e.type),
                  e.superquadric ? e.superquadric->eps1() : -1.0,
                  e.superquadric ? e.superquadric->eps2() : -1.0,
                  e.volume / truth.Volume(), r0.envelope.volume / truth.Volume(), ToString(r.view.mode),
                  r.outliers.count, removed_inliers, outside_truth, r.timing.total_ms,
                  Coverage(e, points.leftCols(n_in)));
    }
  }
}
TEST(FitSingleObjectTest, ExploreViews) {
  std::mt19937 rng(1105);
  const Superquadric truth(Eigen::Vector3d(0.05, 0.06, 0.07), 1.0, 1.0);
  const Eigen::Matrix3d R = testing::RandomRotation3(&rng);
  const Eigen::Vector3d center(0.1, 0.0, 0.8);
  Eigen::Matrix3Xd all = (R * testing::SampleSuperquadric(truth, 3000, Sampling::kAreaUniform, &rng)).colwise() + center;
  EnvelopeOptions old = DefaultEnvelopeOptions();
  old.partial_view.extend_to_support_plane = false;
  const EnvelopeResult before = FitEnvelope(all, old);
  std::printf("old partial fit of full view: eps (%.3f %.3f) vol/true %.2f\n", before.superquadric ? before.superquadric->eps1() : -1, before.superquadric ? before.superquadric->eps2() : -1, before.volume / truth.Volume());
  for (const Eigen::Vector3d o : {Eigen::Vector3d(0,0,0), Eigen::Vector3d(0.1, 0, 0.8), Eigen::Vector3d(0.1, 0, 2.0)}) {
    // single view: points facing o
    std::vector<int> vis;
    Eigen::VectorXd g(3);
    for (int i = 0; i < all.cols(); ++i) {
      const Eigen::Vector3d x = R.transpose() * (all.col(i) - center);
      truth.GammaAndGradient(x, g);
      if ((R * g).dot(o - all.col(i)) > 0) vis.push_back(i);
    }
    Eigen::Matrix3Xd single(3, vis.size());
    for (size_t k = 0; k < vis.size(); ++k) single.col(k) = all.col(vis[k]);
    SingleObjectOptions opt;
    opt.viewpoint_C = o;
    const SingleObjectResult full = FitSingleObject(all, opt);
    std::printf("o=(%g %g %g): full cloud -> %s (%s) eps (%.3f %.3f)\n", o[0], o[1], o[2], ToString(full.view.mode), full.view.reason.c_str(), full.envelope.superquadric ? full.envelope.superquadric->eps1() : -1, full.envelope.superquadric ? full.envelope.superquadric->eps2() : -1);
    if (vis.size() > 10 && (o - center).norm() > 0.2) {
      const SingleObjectResult sv = FitSingleObject(single, opt);
      std::printf("   single view (%zu pts) -> %s (%s), virtual %d, outliers %d\n", vis.size(), ToString(sv.view.mode), sv.view.reason.c_str(), sv.envelope.num_virtual_points, sv.outliers.count);
    }
  }
}
}  // namespace
}  // namespace dsavoid
namespace dsavoid { namespace {
TEST(FitSingleObjectTest, ExploreMakeCluster) {
  std::mt19937 rng(1111);
  testing::ClusterSpec spec;
  spec.shape.kind = testing::TrueShape::kSuperquadric;
  spec.shape.half = Eigen::Vector3d(0.05, 0.06, 0.07);
  spec.num_points = 3000;
  const testing::Cluster c = testing::MakeCluster(
      spec, Eigen::Vector3d(0.1, 0.0, 1.0), testing::RandomRotation3(&rng),
      &rng);
  const ViewDecision d = DecideViewMode(c.points_C, Eigen::Vector3d::Zero());
  printf("%s %s margin %g\n", ToString(d.mode), d.reason.c_str(), d.margin);
}
}}
namespace dsavoid { namespace {
TEST(FitSingleObjectTest, ExploreCli) {
  for (double e1 : {0.3, 0.6, 1.0}) for (double e2 : {0.3, 0.6, 1.0}) {
  std::mt19937 rng(21);
  const Superquadric truth(Eigen::Vector3d(0.08, 0.05, 0.11), e1, e2);
  const Eigen::Matrix3d R = testing::RandomRotation3(&rng);
  const Eigen::Vector3d center(0.1, 0.0, 1.0);
  for (Sampling s : {Sampling::kParametric, Sampling::kAreaUniform}) {
  const Eigen::Matrix3Xd p = (R * testing::SampleSuperquadric(truth, 1600, s, &rng)).colwise() + center;
  const ViewDecision d = DecideViewMode(p, Eigen::Vector3d::Zero());
  printf("e %.1f %.1f %s: %s %s margin %g\n", e1, e2, ToString(s), ToString(d.mode), d.reason.c_str(), d.margin);
  }}
}
}}
