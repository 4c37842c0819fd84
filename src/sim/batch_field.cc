#include "dsavoid/sim/batch_field.h"

#include <atomic>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "dsavoid/core/obstacle.h"

namespace dsavoid {
namespace {

// Points per task: enough to hide the scheduling cost (a point takes
// about 0.3 us at K = 10), small enough to balance two cores.
constexpr Eigen::Index kGrainSize = 512;

template <int D>
struct Worker {
  Modulator<D> modulator;
  std::unique_ptr<Dynamics> dynamics;
};

void CheckBatchInput(int modulator_dimension, const Dynamics& dynamics,
                     const Eigen::Ref<const Eigen::MatrixXd>& points_W,
                     const FieldBatchOutput& out,
                     const FieldBatchOptions& options) {
  const int d = dynamics.dimension();
  if (modulator_dimension != 0 && modulator_dimension != d) {
    throw std::invalid_argument("EvaluateFieldBatch: obstacles of dimension " +
                                std::to_string(modulator_dimension) +
                                " with a DS of dimension " + std::to_string(d));
  }
  if (points_W.rows() != d) {
    throw std::invalid_argument("EvaluateFieldBatch: points have " +
                                std::to_string(points_W.rows()) +
                                " coordinates, the scene " + std::to_string(d));
  }
  if (out.modulated == nullptr) {
    throw std::invalid_argument("EvaluateFieldBatch: no modulated output");
  }
  if (out.stride != 0 && out.stride < d) {
    throw std::invalid_argument(
        "EvaluateFieldBatch: stride must be 0 or >= " + std::to_string(d) +
        ", got " + std::to_string(out.stride));
  }
  if (options.max_threads < 0) {
    throw std::invalid_argument(
        "EvaluateFieldBatch: max_threads must be >= 0, got " +
        std::to_string(options.max_threads));
  }
  if (!points_W.allFinite()) {
    for (Eigen::Index j = 0; j < points_W.cols(); ++j) {
      if (!points_W.col(j).allFinite()) {
        throw std::invalid_argument("EvaluateFieldBatch: point " +
                                    std::to_string(j) + " is not finite");
      }
    }
  }
}

}  // namespace

template <int D>
FieldBatchResult EvaluateFieldBatch(
    const Modulator<D>& modulator, const Dynamics& dynamics, double t,
    const Eigen::Ref<const Eigen::MatrixXd>& points_W,
    const FieldBatchOutput& out, const FieldBatchOptions& options) {
  CheckBatchInput(modulator.dimension(), dynamics, points_W, out, options);
  const int d = dynamics.dimension();
  const Eigen::Index n = points_W.cols();
  constexpr Eigen::Index kNone = std::numeric_limits<Eigen::Index>::max();
  std::atomic<Eigen::Index> first_bad{kNone};

  tbb::enumerable_thread_specific<Worker<D>> workers([&] {
    return Worker<D>{modulator, dynamics.Clone()};
  });
  const Eigen::Index vector_stride = out.stride == 0 ? d : out.stride;
  const Eigen::Index gamma_stride = out.stride == 0 ? 1 : out.stride;
  const auto run = [&](const tbb::blocked_range<Eigen::Index>& range) {
    Worker<D>& worker = workers.local();
    Vec<D> x;
    Vec<D> f;
    for (Eigen::Index j = range.begin(); j != range.end(); ++j) {
      x = points_W.col(j);
      f.resize(d);
      worker.dynamics->Evaluate(t, x, f);
      if (out.nominal != nullptr) {
        Eigen::Map<Eigen::VectorXd>(out.nominal + j * vector_stride, d) = f;
      }
      Eigen::Map<Eigen::VectorXd> v(out.modulated + j * vector_stride, d);
      if (!f.allFinite()) {
        v.setConstant(std::numeric_limits<double>::quiet_NaN());
        if (out.gamma_min != nullptr) {
          out.gamma_min[j * gamma_stride] =
              std::numeric_limits<double>::quiet_NaN();
        }
        Eigen::Index seen = first_bad.load();
        while (j < seen && !first_bad.compare_exchange_weak(seen, j)) {
        }
        continue;
      }
      const Modulated<D> m = worker.modulator.Modulate(x, f);
      v = m.velocity;
      if (out.gamma_min != nullptr)
        out.gamma_min[j * gamma_stride] = m.gamma_min;
    }
  };
  tbb::task_arena arena(options.max_threads == 0 ? tbb::task_arena::automatic
                                                 : options.max_threads);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, n, kGrainSize), run);
  });
  FieldBatchResult result;
  if (first_bad.load() != kNone) result.first_nonfinite_nominal = first_bad;
  return result;
}

FieldBatchResult EvaluateSceneField(
    const Scene& scene, const Dynamics& dynamics, double t,
    const Eigen::Ref<const Eigen::MatrixXd>& points_W,
    const FieldBatchOutput& out, const FieldBatchOptions& options) {
  switch (scene.dimension) {
    case 2:
      return EvaluateFieldBatch<2>(
          Modulator<2>(ConvertObstacles<2>(scene.obstacles), scene.modulation),
          dynamics, t, points_W, out, options);
    case 3:
      return EvaluateFieldBatch<3>(
          Modulator<3>(ConvertObstacles<3>(scene.obstacles), scene.modulation),
          dynamics, t, points_W, out, options);
    default:
      return EvaluateFieldBatch<Eigen::Dynamic>(
          Modulator<Eigen::Dynamic>(scene.obstacles, scene.modulation),
          dynamics, t, points_W, out, options);
  }
}

template FieldBatchResult EvaluateFieldBatch<2>(
    const Modulator<2>&, const Dynamics&, double,
    const Eigen::Ref<const Eigen::MatrixXd>&, const FieldBatchOutput&,
    const FieldBatchOptions&);
template FieldBatchResult EvaluateFieldBatch<3>(
    const Modulator<3>&, const Dynamics&, double,
    const Eigen::Ref<const Eigen::MatrixXd>&, const FieldBatchOutput&,
    const FieldBatchOptions&);
template FieldBatchResult EvaluateFieldBatch<Eigen::Dynamic>(
    const Modulator<Eigen::Dynamic>&, const Dynamics&, double,
    const Eigen::Ref<const Eigen::MatrixXd>&, const FieldBatchOutput&,
    const FieldBatchOptions&);

}  // namespace dsavoid
