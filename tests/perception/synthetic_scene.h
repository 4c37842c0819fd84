#pragma once
// Synthetic tabletop scenes for the pipeline tests: a table plane and a few
// superquadric-like objects standing on it, seen from one viewpoint (only
// the surfaces facing the sensor are sampled), with noise and outliers.

#include <random>
#include <vector>

#include <Eigen/Dense>

#include "dsavoid/io/point_cloud.h"
#include "synthetic_shapes.h"

namespace dsavoid {
namespace testing {

// One object of a scene, in the world (= cloud) frame C.
struct SceneObject {
  TrueShape shape;
  Eigen::Vector3d center_C;
  double yaw = 0.0;  // rotation about the table normal (+z)
  int num_points = 1500;
};

struct TableScene {
  // Table: the rectangle |x| <= half.x, |y| <= half.y at z = 0.
  Eigen::Vector2d table_half{0.6, 0.4};
  int table_points = 20000;
  std::vector<SceneObject> objects;
  Eigen::Vector3d viewpoint_C{0.0, -1.0, 1.0};
  double noise_sigma = 0.001;
  // Uniform outliers in the box over the table (fraction of all points).
  double outlier_fraction = 0.01;
  bool with_table = true;
};

// The three objects of the default test scene, standing on z = 0.
inline std::vector<SceneObject> DefaultObjects() {
  std::vector<SceneObject> objects(3);
  objects[0].shape.kind = TrueShape::kBox;
  objects[0].shape.half = Eigen::Vector3d(0.05, 0.04, 0.08);
  objects[0].center_C = Eigen::Vector3d(-0.3, 0.1, 0.08);
  objects[0].yaw = 0.4;
  objects[1].shape.kind = TrueShape::kCylinder;
  objects[1].shape.half = Eigen::Vector3d(0.04, 0.04, 0.06);
  objects[1].center_C = Eigen::Vector3d(0.0, 0.2, 0.06);
  objects[2].shape.kind = TrueShape::kSuperquadric;
  objects[2].shape.half = Eigen::Vector3d(0.07, 0.05, 0.05);
  objects[2].shape.eps1 = 0.5;
  objects[2].shape.eps2 = 1.0;
  objects[2].center_C = Eigen::Vector3d(0.3, -0.1, 0.05);
  objects[2].yaw = -0.7;
  return objects;
}

inline PointCloud MakeTableScene(const TableScene& scene, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<Eigen::Vector3d> points;
  std::normal_distribution<double> noise(0.0, scene.noise_sigma);
  if (scene.with_table) {
    std::uniform_real_distribution<double> ux(-scene.table_half.x(),
                                              scene.table_half.x());
    std::uniform_real_distribution<double> uy(-scene.table_half.y(),
                                              scene.table_half.y());
    for (int i = 0; i < scene.table_points; ++i) {
      points.emplace_back(ux(rng), uy(rng), noise(rng));
    }
  }
  for (const SceneObject& object : scene.objects) {
    ClusterSpec spec;
    spec.shape = object.shape;
    spec.num_points = object.num_points;
    spec.noise_sigma = scene.noise_sigma;
    spec.partial = true;
    spec.viewpoint_C = scene.viewpoint_C;
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(object.yaw, Eigen::Vector3d::UnitZ())
            .toRotationMatrix();
    const Cluster cluster = MakeCluster(spec, object.center_C, R, &rng);
    for (Eigen::Index i = 0; i < cluster.points_C.cols(); ++i) {
      points.push_back(cluster.points_C.col(i));
    }
  }
  const int num_outliers = static_cast<int>(scene.outlier_fraction *
                                            static_cast<double>(points.size()));
  std::uniform_real_distribution<double> ox(-scene.table_half.x(),
                                            scene.table_half.x());
  std::uniform_real_distribution<double> oy(-scene.table_half.y(),
                                            scene.table_half.y());
  std::uniform_real_distribution<double> oz(0.02, 0.3);
  for (int i = 0; i < num_outliers; ++i) {
    points.emplace_back(ox(rng), oy(rng), oz(rng));
  }
  PointCloud cloud;
  cloud.points.resize(3, static_cast<Eigen::Index>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) {
    cloud.points.col(static_cast<Eigen::Index>(i)) = points[i];
  }
  cloud.width = cloud.points.cols();
  cloud.height = 1;
  cloud.viewpoint_origin = scene.viewpoint_C;
  cloud.stats.points_declared = cloud.points.cols();
  cloud.stats.points_valid = cloud.points.cols();
  return cloud;
}

}  // namespace testing
}  // namespace dsavoid
