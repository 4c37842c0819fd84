// Recognition + pose of one segmented cluster against the five-model
// library of tests/perception/recognition_test.cc (box, can, handle mug,
// Fig. 9 drawer, Fig. 9 mug), per library object, with the baseline of one
// point-to-plane-free PCL-style ICP alone: pcl::IterativeClosestPoint of
// the cluster onto the true model from the cluster's centroid (no
// recognition, no global pose), in the same run.
//
//   build/bin/perception_recognition_bench --benchmark_min_time=1

#include <random>
#include <vector>

#include <benchmark/benchmark.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>

#include "../tests/perception/recognition_views.h"
#include "dsavoid/perception/recognition.h"

namespace dsavoid {
namespace {

constexpr int kViews = 8;

struct Fixture {
  std::vector<testing::TestObject> objects = testing::LibraryObjects();
  std::vector<RecognitionModel> models;
  std::unique_ptr<Recognizer> recognizer;
  std::vector<std::vector<Eigen::Matrix3Xd>> views;  // per object

  Fixture() {
    unsigned seed = 100;
    for (const testing::TestObject& o : objects) {
      const int n = static_cast<int>(std::min(
          12000.0, 2000 * std::max(1.0, std::pow(o.diagonal / 0.4, 2))));
      models.push_back(testing::ModelOf(o, n, seed++));
    }
    recognizer = std::make_unique<Recognizer>(models);
    std::mt19937 rng(77);
    for (const testing::TestObject& o : objects) {
      views.emplace_back();
      for (int v = 0; v < kViews; ++v) {
        views.back().push_back(
            testing::View(o, testing::RandomViewPose(o, &rng),
                          Eigen::Vector3d::Zero(), 1500, 0.002, &rng));
      }
    }
  }
};

const Fixture& Get() {
  static const Fixture* fixture = new Fixture();
  return *fixture;
}

pcl::PointCloud<pcl::PointXYZ>::Ptr ToCloud(const Eigen::Matrix3Xd& p) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (Eigen::Index i = 0; i < p.cols(); ++i) {
    cloud->push_back(pcl::PointXYZ(static_cast<float>(p(0, i)),
                                   static_cast<float>(p(1, i)),
                                   static_cast<float>(p(2, i))));
  }
  return cloud;
}

void BM_Recognize(benchmark::State& state) {
  const Fixture& f = Get();
  const int k = static_cast<int>(state.range(0));
  int v = 0;
  int recognised = 0;
  int calls = 0;
  for (auto _ : state) {
    const RecognitionResult r =
        f.recognizer->Recognize(f.views[k][static_cast<std::size_t>(v)]);
    benchmark::DoNotOptimize(r.fitness);
    recognised +=
        r.status == RecognitionStatus::kRecognised && r.model_index == k;
    ++calls;
    v = (v + 1) % kViews;
  }
  state.SetLabel(f.objects[static_cast<std::size_t>(k)].name);
  state.counters["recognised"] = double(recognised) / std::max(1, calls);
}
BENCHMARK(BM_Recognize)->DenseRange(0, 4)->Unit(benchmark::kMillisecond);

// Baseline: one ICP (PCL, 30 iterations, 3 cm correspondences) of the
// cluster onto the right model, started at the cluster's centroid.
void BM_IcpAloneBaseline(benchmark::State& state) {
  const Fixture& f = Get();
  const int k = static_cast<int>(state.range(0));
  const auto target = ToCloud(f.models[static_cast<std::size_t>(k)].points_O);
  std::vector<pcl::PointCloud<pcl::PointXYZ>::Ptr> sources;
  for (const Eigen::Matrix3Xd& view : f.views[static_cast<std::size_t>(k)]) {
    const Eigen::Vector3d c = view.rowwise().mean();
    sources.push_back(ToCloud(view.colwise() - c));
  }
  int v = 0;
  for (auto _ : state) {
    pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
    icp.setInputSource(sources[static_cast<std::size_t>(v)]);
    icp.setInputTarget(target);
    icp.setMaximumIterations(30);
    icp.setMaxCorrespondenceDistance(0.03);
    pcl::PointCloud<pcl::PointXYZ> aligned;
    icp.align(aligned);
    benchmark::DoNotOptimize(icp.getFitnessScore());
    v = (v + 1) % kViews;
  }
  state.SetLabel(f.objects[static_cast<std::size_t>(k)].name);
}
BENCHMARK(BM_IcpAloneBaseline)->DenseRange(0, 4)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace dsavoid

BENCHMARK_MAIN();
