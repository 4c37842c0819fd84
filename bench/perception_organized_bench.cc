// The organized path (organized_segmentation.h) beside PCL's own organized
// pipeline at full resolution (integral-image normals AVERAGE_3D_GRADIENT,
// OrganizedMultiPlaneSegmentation, OrganizedConnectedComponentSegmentation)
// and beside the unorganized path (voxel grid, outlier removal, RANSAC,
// Euclidean clusters), in the same run (issue 10), on PCL's table scene and
// on the synthetic 640 x 480 room (tests/perception/synthetic_room.h).
//
//   build*/bin/perception_organized_bench --benchmark_repetitions=5 \
//       --benchmark_report_aggregates_only=true
//
// Segmentation = steps 1-3 (filter / decimation, planes, objects), no
// envelopes; Pipeline = RunPerception (envelopes included); LoadAndPipeline
// adds the PCD reader (the table scene's `dsavoid fit` figure). The table
// scene is looked up in $DSAVOID_DATA/pcd, else ../shared/data.

#include <cstdlib>
#include <filesystem>
#include <string>

#include <benchmark/benchmark.h>

#include "../src/perception/pcl_organized_reference.h"
#include "../tests/perception/synthetic_room.h"
#include "dsavoid/io/pcd_reader.h"
#include "dsavoid/perception/cloud_filter.h"
#include "dsavoid/perception/clustering.h"
#include "dsavoid/perception/organized_segmentation.h"
#include "dsavoid/perception/pipeline.h"
#include "dsavoid/perception/plane_segmentation.h"
#include "shared_data_path.h"

namespace dsavoid {
namespace {

// 0: the table scene, 1: the synthetic room.
const PointCloud* Scene(int which) {
  static const PointCloud* table = [] {
    const std::string path = TableScenePath();
    return std::filesystem::exists(path) ? new PointCloud(ReadPcd(path))
                                         : nullptr;
  }();
  static const PointCloud* room =
      new PointCloud(testing_room::MakeRoom(7).cloud);
  return which == 0 ? table : room;
}

bool Ready(benchmark::State& state, const PointCloud* cloud) {
  if (cloud == nullptr) {
    state.SkipWithError("table scene not found (set DSAVOID_DATA)");
    return false;
  }
  state.SetLabel(state.range(0) == 0 ? "table scene" : "room");
  return true;
}

void BM_OrganizedSegmentation(benchmark::State& state) {
  const PointCloud* cloud = Scene(static_cast<int>(state.range(0)));
  if (!Ready(state, cloud)) return;
  PerceptionConfig config;
  config.organized.threads = static_cast<int>(state.range(1));
  OrganizedTiming sum;
  for (auto _ : state) {
    const OrganizedSegmentation s = SegmentOrganized(*cloud, config);
    benchmark::DoNotOptimize(s.objects.clusters.size());
    sum.decimate_ms += s.timing.decimate_ms;
    sum.normals_ms += s.timing.normals_ms;
    sum.planes_ms += s.timing.planes_ms;
    sum.objects_ms += s.timing.objects_ms;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["decimate_ms"] = sum.decimate_ms / n;
  state.counters["normals_ms"] = sum.normals_ms / n;
  state.counters["planes_ms"] = sum.planes_ms / n;
  state.counters["objects_ms"] = sum.objects_ms / n;
}
BENCHMARK(BM_OrganizedSegmentation)
    ->ArgsProduct({{0, 1}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_PclOrganizedSegmentation(benchmark::State& state) {
  const PointCloud* cloud = Scene(static_cast<int>(state.range(0)));
  if (!Ready(state, cloud)) return;
  const PerceptionConfig config;
  internal::PclOrganizedTiming sum;
  for (auto _ : state) {
    const internal::PclOrganizedResult r = internal::RunPclOrganizedReference(
        *cloud, 10000, 0.02, config.clustering.tolerance,
        config.clustering.min_points);
    benchmark::DoNotOptimize(r.components);
    sum.convert_ms += r.timing.convert_ms;
    sum.normals_ms += r.timing.normals_ms;
    sum.planes_ms += r.timing.planes_ms;
    sum.components_ms += r.timing.components_ms;
    state.counters["planes"] = r.planes;
    state.counters["components"] = r.components;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["convert_ms"] = sum.convert_ms / n;
  state.counters["normals_ms"] = sum.normals_ms / n;
  state.counters["planes_ms"] = sum.planes_ms / n;
  state.counters["components_ms"] = sum.components_ms / n;
}
BENCHMARK(BM_PclOrganizedSegmentation)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Today's steps 1-3 on the same cloud.
void BM_UnorganizedSegmentation(benchmark::State& state) {
  const PointCloud* cloud = Scene(static_cast<int>(state.range(0)));
  if (!Ready(state, cloud)) return;
  const PerceptionConfig config;
  double filter_ms = 0, plane_ms = 0, cluster_ms = 0;
  for (auto _ : state) {
    const FilterResult f = FilterCloud(cloud->points, config.filter);
    const PlaneSegmentationResult p =
        SegmentSupportingPlane(f.points, cloud->viewpoint_origin, config.plane);
    Eigen::Matrix3Xd objects(3, p.object_indices.size());
    for (std::size_t k = 0; k < p.object_indices.size(); ++k) {
      objects.col(k) = f.points.col(p.object_indices[k]);
    }
    const ClusteringResult c = ExtractClusters(objects, config.clustering);
    benchmark::DoNotOptimize(c.clusters.size());
    filter_ms += f.time_ms;
    plane_ms += p.time_ms;
    cluster_ms += c.time_ms;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["filter_ms"] = filter_ms / n;
  state.counters["plane_ms"] = plane_ms / n;
  state.counters["cluster_ms"] = cluster_ms / n;
}
BENCHMARK(BM_UnorganizedSegmentation)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// RunPerception, envelopes included; range(1): 1 = organized path.
void BM_Pipeline(benchmark::State& state) {
  const PointCloud* cloud = Scene(static_cast<int>(state.range(0)));
  if (!Ready(state, cloud)) return;
  PerceptionConfig config;
  config.organized.enabled = state.range(1) == 1;
  double fit_ms = 0;
  for (auto _ : state) {
    const PerceptionResult r = RunPerception(*cloud, config);
    benchmark::DoNotOptimize(r.objects.size());
    fit_ms += r.timing.fit_ms;
    state.counters["objects"] = static_cast<double>(r.objects.size());
  }
  state.counters["fit_ms"] = fit_ms / static_cast<double>(state.iterations());
}
BENCHMARK(BM_Pipeline)
    ->ArgsProduct({{0, 1}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The table scene file to envelopes, as `dsavoid fit` (organized path).
void BM_TableSceneLoadAndPipeline(benchmark::State& state) {
  const std::string path = TableScenePath();
  if (!std::filesystem::exists(path)) {
    state.SkipWithError("table scene not found (set DSAVOID_DATA)");
    return;
  }
  PerceptionConfig config;
  config.organized.enabled = state.range(0) == 1;
  for (auto _ : state) {
    const PointCloud cloud = ReadPcd(path);
    const PerceptionResult r = RunPerception(cloud, config);
    benchmark::DoNotOptimize(r.objects.size());
  }
}
BENCHMARK(BM_TableSceneLoadAndPipeline)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace dsavoid

BENCHMARK_MAIN();
