// The whole perception pipeline on a table scene (issue 4 target: <= 200 ms
// for PCL's table_scene_mug_stereo_textured.pcd, load included), and on a
// synthetic tabletop that needs no data. Stages are timed separately too.
//
//   build*/bin/perception_table_bench --benchmark_repetitions=5 \
//       --benchmark_report_aggregates_only=true
//
// The real scan is looked up in $DSAVOID_DATA/pcd, else in ../shared/data
// next to the source tree; its benchmarks report an error without it.
// Links dsavoid_perception (bench/perception_*_bench.cc, see CMakeLists.txt).

#include <cstdlib>
#include <filesystem>
#include <string>

#include <benchmark/benchmark.h>

#include "../src/perception/outlier_removal.h"
#include "../tests/perception/synthetic_scene.h"
#include "dsavoid/core/timer.h"
#include "dsavoid/io/pcd_reader.h"
#include "dsavoid/perception/pipeline.h"
#include "shared_data_path.h"

namespace dsavoid {
namespace {

// Load + pipeline, as `dsavoid fit` runs them (outputs excluded).
void BM_TableSceneLoadAndPipeline(benchmark::State& state) {
  const std::string path = TableScenePath();
  if (!std::filesystem::exists(path)) {
    state.SkipWithError(("no " + path).c_str());
    return;
  }
  const PerceptionConfig config;
  double load = 0, filter = 0, segment = 0, fit = 0;
  for (auto _ : state) {
    const Timer timer;
    const PointCloud cloud = ReadPcd(path);
    load += timer.ElapsedMs();
    const PerceptionResult r = RunPerception(cloud, config);
    benchmark::DoNotOptimize(r.objects.size());
    filter += r.timing.filter_ms;
    segment += r.timing.segment_ms;
    fit += r.timing.fit_ms;
  }
  const auto avg = [](double v) {
    return benchmark::Counter(v, benchmark::Counter::kAvgIterations);
  };
  state.counters["load_ms"] = avg(load);
  state.counters["filter_ms"] = avg(filter);
  state.counters["segment_ms"] = avg(segment);
  state.counters["fit_ms"] = avg(fit);
}
BENCHMARK(BM_TableSceneLoadAndPipeline)->Unit(benchmark::kMillisecond);

// Each stage alone on the table scene (its CPU time is the figure to read
// on a loaded machine).
enum Stage { kLoad, kVoxel, kOutliers, kPlane, kCluster, kFit, kPclOutliers };

void BM_TableSceneStage(benchmark::State& state) {
  const std::string path = TableScenePath();
  if (!std::filesystem::exists(path)) {
    state.SkipWithError(("no " + path).c_str());
    return;
  }
  const PerceptionConfig config;
  const PointCloud cloud = ReadPcd(path);
  const FilterResult filtered = FilterCloud(cloud.points, config.filter);
  FilterConfig voxel_only = config.filter;
  voxel_only.outlier_removal = false;
  FilterConfig outliers_only = config.filter;
  outliers_only.voxel_size = 0.0;
  const Eigen::Matrix3Xd voxelized =
      FilterCloud(cloud.points, voxel_only).points;
  std::vector<Eigen::Vector3f> voxel_points;
  for (Eigen::Index i = 0; i < voxelized.cols(); ++i) {
    voxel_points.push_back(voxelized.col(i).cast<float>());
  }
  const PlaneSegmentationResult plane = SegmentSupportingPlane(
      filtered.points, cloud.viewpoint_origin, config.plane);
  Eigen::Matrix3Xd objects(
      3, static_cast<Eigen::Index>(plane.object_indices.size()));
  for (std::size_t k = 0; k < plane.object_indices.size(); ++k) {
    objects.col(static_cast<Eigen::Index>(k)) =
        filtered.points.col(plane.object_indices[k]);
  }
  const ClusteringResult clusters = ExtractClusters(objects, config.clustering);
  EnvelopeOptions envelope = config.fit.envelope;
  envelope.partial_view.viewpoint_C = cloud.viewpoint_origin;
  envelope.partial_view.support_plane_C << plane.plane->normal_C,
      plane.plane->offset;
  for (auto _ : state) {
    switch (state.range(0)) {
      case kLoad:
        benchmark::DoNotOptimize(ReadPcd(path).size());
        break;
      case kVoxel:
        benchmark::DoNotOptimize(
            FilterCloud(cloud.points, voxel_only).points.cols());
        break;
      case kOutliers:
        benchmark::DoNotOptimize(
            FilterCloud(voxelized, outliers_only).points.cols());
        break;
      case kPlane:
        benchmark::DoNotOptimize(SegmentSupportingPlane(filtered.points,
                                                        cloud.viewpoint_origin,
                                                        config.plane)
                                     .inliers.size());
        break;
      case kCluster:
        benchmark::DoNotOptimize(
            ExtractClusters(objects, config.clustering).clusters.size());
        break;
      case kPclOutliers:
        benchmark::DoNotOptimize(
            internal::PclStatisticalInliers(voxel_points,
                                            config.filter.outlier_neighbours,
                                            config.filter.outlier_std_ratio)
                .size());
        break;
      case kFit:
        for (const std::vector<int>& cluster : clusters.clusters) {
          Eigen::Matrix3Xd points(3, static_cast<Eigen::Index>(cluster.size()));
          for (std::size_t k = 0; k < cluster.size(); ++k) {
            points.col(static_cast<Eigen::Index>(k)) = objects.col(cluster[k]);
          }
          benchmark::DoNotOptimize(FitEnvelope(points, envelope).volume);
        }
        break;
    }
  }
}
// Arg: 0 load (PCD reader), 1 voxel grid (all 209,280 points), 2 outlier
// removal (on the 32,921 voxels), 3 plane, 4 clustering, 5 envelopes,
// 6 pcl::StatisticalOutlierRemoval itself on the same voxels (what 2
// replaces, same decisions).
BENCHMARK(BM_TableSceneStage)
    ->DenseRange(kLoad, kPclOutliers)
    ->Unit(benchmark::kMillisecond);

// A synthetic table (20,000 points) with a box, a cylinder and a
// superquadric seen from one viewpoint (tests/perception/synthetic_scene.h).
void BM_SyntheticTablePipeline(benchmark::State& state) {
  testing::TableScene scene;
  scene.objects = testing::DefaultObjects();
  const PointCloud cloud = testing::MakeTableScene(scene, 7);
  const PerceptionConfig config;
  double fit = 0;
  for (auto _ : state) {
    const PerceptionResult r = RunPerception(cloud, config);
    benchmark::DoNotOptimize(r.objects.size());
    fit += r.timing.fit_ms;
  }
  state.counters["fit_ms"] =
      benchmark::Counter(fit, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_SyntheticTablePipeline)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace dsavoid

BENCHMARK_MAIN();
