#pragma once
// A synthetic organized depth scan of a room, ray-cast analytically (tests
// and bench/perception_organized_bench.cc): a 640 x 480 pinhole camera
// (f = 525, cx = 319.5, cy = 239.5, Kinect-like) looks at a floor, a back
// wall, a left wall, a table top and three boxes (two on the table, one on
// the floor), with the Kinect axial noise sigma(z) = 0.0012 + 0.0019
// (z - 0.4)^2 along each ray and a fraction of dropped pixels. Known answers
// come with it, in the camera frame C (x right, y down, z forward), which is
// the cloud frame (VIEWPOINT identity at the origin).

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "dsavoid/io/point_cloud.h"

namespace dsavoid {
namespace testing_room {

// An axis-aligned box in the world frame W (z up), metres.
struct Box {
  Eigen::Vector3d min_W;
  Eigen::Vector3d max_W;
  Eigen::Vector3d Center() const { return 0.5 * (min_W + max_W); }
};

struct Room {
  PointCloud cloud;
  // Camera pose: x_W = R_WC x_C + p_WC.
  Eigen::Matrix3d R_WC;
  Eigen::Vector3d p_WC;
  // The planes (floor, table top, back wall, left wall) as unit normals
  // pointing into the room, in C.
  std::vector<Eigen::Vector3d> plane_normals_C;
  // Index of the horizontal planes in plane_normals_C (floor, table).
  std::vector<int> horizontal;
  // The boxes standing on the table and floor, their centres in C.
  std::vector<Box> boxes_W;
  std::vector<Eigen::Vector3d> box_centers_C;

  Eigen::Vector3d ToC(const Eigen::Vector3d& x_W) const {
    return R_WC.transpose() * (x_W - p_WC);
  }
};

// Ray parameter of the entry into `box` along o + t d (t > 0), or inf.
inline double HitBox(const Box& box, const Eigen::Vector3d& o,
                     const Eigen::Vector3d& d) {
  double t0 = 0.0;
  double t1 = HUGE_VAL;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-12) {
      if (o[i] < box.min_W[i] || o[i] > box.max_W[i]) return HUGE_VAL;
      continue;
    }
    double a = (box.min_W[i] - o[i]) / d[i];
    double b = (box.max_W[i] - o[i]) / d[i];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  return t0 <= t1 && t0 > 0.0 ? t0 : HUGE_VAL;
}

// The room, scanned with `noise_scale` times the Kinect noise and
// `dropout` of the pixels missing; deterministic for a seed.
inline Room MakeRoom(unsigned seed, double noise_scale = 1.0,
                     double dropout = 0.01) {
  constexpr int kWidth = 640;
  constexpr int kHeight = 480;
  constexpr double kF = 525.0;
  constexpr double kCx = 319.5;
  constexpr double kCy = 239.5;
  // Room: floor z = 0 over x in [-1.4, 2.5], y in [-2, 2.2]; back wall
  // y = 2.2, left wall x = -1.4, both 2.5 m high.
  const double x_left = -1.4, x_right = 2.5, y_near = -2.0, y_back = 2.2;
  const double height = 2.5;
  const Box table{{-0.6, 0.9, 0.70}, {0.6, 1.7, 0.72}};
  const std::vector<Box> boxes = {
      {{-0.35, 1.2, 0.72}, {-0.15, 1.35, 0.84}},  // on the table
      {{0.20, 1.15, 0.72}, {0.32, 1.27, 0.92}},   // on the table
      {{0.30, 0.50, 0.0}, {0.70, 0.80, 0.30}},    // on the floor
  };

  Room room;
  room.p_WC = Eigen::Vector3d(0.3, -0.6, 1.4);
  const Eigen::Vector3d target(0.0, 1.3, 0.5);
  const Eigen::Vector3d forward = (target - room.p_WC).normalized();
  const Eigen::Vector3d right =
      forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d down = forward.cross(right);
  room.R_WC.col(0) = right;
  room.R_WC.col(1) = down;
  room.R_WC.col(2) = forward;
  room.boxes_W = boxes;
  for (const Box& box : boxes)
    room.box_centers_C.push_back(room.ToC(box.Center()));
  const Eigen::Matrix3d R_CW = room.R_WC.transpose();
  room.plane_normals_C = {
      R_CW * Eigen::Vector3d::UnitZ(), R_CW * Eigen::Vector3d::UnitZ(),
      R_CW * -Eigen::Vector3d::UnitY(), R_CW * Eigen::Vector3d::UnitX()};
  room.horizontal = {0, 1};

  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  PointCloud& cloud = room.cloud;
  cloud.width = kWidth;
  cloud.height = kHeight;
  cloud.organized = true;
  cloud.points.resize(3, kWidth * kHeight);
  cloud.pixels.resize(2, kWidth * kHeight);
  Eigen::Index n = 0;
  const Eigen::Vector3d& o = room.p_WC;
  for (int v = 0; v < kHeight; ++v) {
    for (int u = 0; u < kWidth; ++u) {
      const Eigen::Vector3d ray_C((u - kCx) / kF, (v - kCy) / kF, 1.0);
      const Eigen::Vector3d d = room.R_WC * ray_C;
      double t = HUGE_VAL;
      // Floor.
      if (d.z() < 0) {
        const double s = -o.z() / d.z();
        const Eigen::Vector3d p = o + s * d;
        if (p.x() >= x_left && p.x() <= x_right && p.y() >= y_near &&
            p.y() <= y_back) {
          t = std::min(t, s);
        }
      }
      // Back wall and left wall.
      if (d.y() > 0) {
        const double s = (y_back - o.y()) / d.y();
        const Eigen::Vector3d p = o + s * d;
        if (p.x() >= x_left && p.x() <= x_right && p.z() >= 0 &&
            p.z() <= height) {
          t = std::min(t, s);
        }
      }
      if (d.x() < 0) {
        const double s = (x_left - o.x()) / d.x();
        const Eigen::Vector3d p = o + s * d;
        if (p.y() >= y_near && p.y() <= y_back && p.z() >= 0 &&
            p.z() <= height) {
          t = std::min(t, s);
        }
      }
      t = std::min(t, HitBox(table, o, d));
      for (const Box& box : boxes) t = std::min(t, HitBox(box, o, d));
      // Every draw happens for every pixel: the noise of a pixel does not
      // depend on what the others hit.
      const double noise = gauss(rng);
      const bool dropped = uniform(rng) < dropout;
      if (!std::isfinite(t) || dropped) continue;
      // ray_C has unit z: t is the depth z_C.
      const double sigma = 0.0012 + 0.0019 * (t - 0.4) * (t - 0.4);
      const double z = t + noise_scale * sigma * noise;
      cloud.points.col(n) = z * ray_C;
      cloud.pixels.col(n) = Eigen::Vector2i(v, u);
      ++n;
    }
  }
  cloud.points.conservativeResize(3, n);
  cloud.pixels.conservativeResize(2, n);
  cloud.stats.points_declared = kWidth * kHeight;
  cloud.stats.points_valid = n;
  cloud.stats.points_dropped_nonfinite = kWidth * kHeight - n;
  return room;
}

}  // namespace testing_room
}  // namespace dsavoid
