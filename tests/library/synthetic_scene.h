#pragma once
// Synthetic observations of moving analytic obstacles for the library
// tests: spheres on straight lines, seen from a sensor, with Gaussian noise
// on the centroid (the perception output, without a point cloud).

#include <memory>
#include <random>
#include <vector>

#include "dsavoid/core/sphere.h"
#include "dsavoid/library/tracker.h"

namespace dsavoid {
namespace testing_scene {

struct MovingSphere {
  Vec<3> start_W;
  Vec<3> velocity_W;
  double radius;
  Vec<3> At(double t) const { return start_W + t * velocity_W; }
};

// The observation of `sphere` at time t: its centre with noise of standard
// deviation `sigma` (m) per axis, its bounding box, a sphere envelope.
inline ObservedObject Observe(const MovingSphere& sphere, double t,
                              double sigma, std::mt19937* rng,
                              const Vec<3>& sensor_W = Vec<3>::Zero()) {
  std::normal_distribution<double> noise(0.0, sigma);
  ObservedObject o;
  o.centroid_W = sphere.At(t);
  for (int i = 0; i < 3; ++i) o.centroid_W[i] += noise(*rng);
  o.half_extent_W = Vec<3>::Constant(sphere.radius);
  Obstacle<3> envelope(std::make_unique<Sphere>(3, sphere.radius));
  envelope.SetPose(o.centroid_W, Mat<3>::Identity());
  o.envelope = std::move(envelope);
  o.fit_residual = 0.002;
  o.sensor_W = sensor_W;
  return o;
}

}  // namespace testing_scene
}  // namespace dsavoid
