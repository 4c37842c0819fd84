#include "dsavoid/sim/safety_soak.h"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <Eigen/LU>
#include <Eigen/QR>

#include "dsavoid/core/modulator.h"
#include "dsavoid/core/obstacle.h"
#include "dsavoid/core/polytope.h"
#include "dsavoid/core/superellipsoid.h"
#include "dsavoid/core/superquadric.h"
#include "dsavoid/sim/linear_dynamics.h"
#include "dsavoid/sim/simulator.h"

namespace dsavoid {
namespace {

constexpr int kDimensions[3] = {2, 3, 7};
constexpr double kStepSizes[4] = {0.005, 0.01, 0.02, 0.05};
// Half-width of the box the targets are drawn from; starts come from a box
// 1.4 times as wide.
constexpr double kHalfWidth = 5.0;
constexpr int kMaxObstacles = 20;
// Gaps between bounding balls (scene units).
constexpr double kTargetGap = 0.1;
constexpr double kSeparationGap = 0.05;
// A start must have Gamma (eta included) above this for every obstacle.
constexpr double kStartGamma = 1.05;
// Round-off allowed below Gamma = 1 before a point counts as inside.
constexpr double kInsideTolerance = 1e-9;

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) +
         1e-9 * static_cast<double>(ts.tv_nsec);
}

// How scene k is run: a pure function of k (the scene's obstacles and
// points come from its own random stream).
struct SceneKind {
  int dimension_index;  // into kDimensions
  Integrator integrator;
  double dt;
  bool separated;
};

SceneKind KindOf(std::int64_t scene) {
  SceneKind kind;
  kind.dimension_index = static_cast<int>(scene % 3);
  kind.integrator =
      (scene / 3) % 2 == 0 ? Integrator::kEuler : Integrator::kRk4;
  kind.dt = kStepSizes[(scene / 6) % 4];
  // One scene in four may have touching safety margins.
  kind.separated = (scene / 24) % 4 != 3;
  return kind;
}

std::mt19937_64 SceneRandom(std::uint64_t seed, std::int64_t scene) {
  const auto u = static_cast<std::uint64_t>(scene);
  std::seed_seq seq{static_cast<std::uint32_t>(seed),
                    static_cast<std::uint32_t>(seed >> 32),
                    static_cast<std::uint32_t>(u),
                    static_cast<std::uint32_t>(u >> 32), 0x50a6u};
  return std::mt19937_64(seq);
}

double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}
int UniformInt(std::mt19937_64& rng, int lo, int hi) {
  return std::uniform_int_distribution<int>(lo, hi)(rng);
}
bool Coin(std::mt19937_64& rng, double p = 0.5) {
  return std::bernoulli_distribution(p)(rng);
}

// A rotation drawn from the Haar measure on SO(d): Q of a Gaussian matrix,
// signs fixed by R's diagonal, det made +1.
Eigen::MatrixXd RandomRotation(std::mt19937_64& rng, int d) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd g(d, d);
  for (int i = 0; i < d; ++i) {
    for (int j = 0; j < d; ++j) g(i, j) = normal(rng);
  }
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(g);
  Eigen::MatrixXd q = qr.householderQ();
  const Eigen::MatrixXd r = qr.matrixQR().triangularView<Eigen::Upper>();
  for (int j = 0; j < d; ++j) {
    if (r(j, j) < 0) q.col(j) = -q.col(j);
  }
  if (q.determinant() < 0) q.col(0) = -q.col(0);
  return q;
}

// A random convex shape in d dimensions and the radius of a ball around
// its reference point that contains it (eta = 1).
struct RandomShape {
  std::unique_ptr<Shape> shape;
  double radius = 0.0;
  enum Kind { kSuperellipsoid, kPolytope, kSuperquadric } kind;
  bool asymmetric = false;
};

RandomShape MakeRandomShape(std::mt19937_64& rng, int d) {
  RandomShape out;
  const double size = Uniform(rng, 0.3, 1.5);
  const double pick = Uniform(rng, 0.0, 1.0);
  if (pick < 0.25) {
    // A box cut by up to 2d further random planes, rounded (the fallback
    // envelope of the perception stage).
    const int extra = UniformInt(rng, 0, 2 * d);
    Eigen::MatrixXd normals(d, 2 * d + extra);
    Eigen::VectorXd offsets(2 * d + extra);
    double radius_sq = 0.0;
    for (int i = 0; i < d; ++i) {
      const double plus = size * Uniform(rng, 0.4, 1.0);
      const double minus = size * Uniform(rng, 0.4, 1.0);
      normals.col(2 * i).setZero();
      normals(i, 2 * i) = 1.0;
      offsets(2 * i) = plus;
      normals.col(2 * i + 1).setZero();
      normals(i, 2 * i + 1) = -1.0;
      offsets(2 * i + 1) = minus;
      radius_sq += std::max(plus, minus) * std::max(plus, minus);
    }
    std::normal_distribution<double> normal(0.0, 1.0);
    for (int j = 2 * d; j < 2 * d + extra; ++j) {
      for (int i = 0; i < d; ++i) normals(i, j) = normal(rng);
      normals.col(j).normalize();
      offsets(j) = size * Uniform(rng, 0.3, 1.0);
    }
    const double smoothing = Uniform(rng, 0.02, 0.2);
    out.shape = std::make_unique<Polytope>(normals, offsets, smoothing);
    out.radius = (1.0 + smoothing) * std::sqrt(radius_sq);
    out.kind = RandomShape::kPolytope;
    return out;
  }
  if (d == 3 && pick < 0.5) {
    const Eigen::Vector3d axes(size * Uniform(rng, 0.4, 1.0),
                               size * Uniform(rng, 0.4, 1.0),
                               size * Uniform(rng, 0.4, 1.0));
    out.shape = std::make_unique<Superquadric>(
        axes, Uniform(rng, kSuperquadricEpsMin, kSuperquadricEpsMax),
        Uniform(rng, kSuperquadricEpsMin, kSuperquadricEpsMax));
    out.radius = axes.norm();
    out.kind = RandomShape::kSuperquadric;
    return out;
  }
  // Superellipsoid with powers 1-4, asymmetric (piecewise) on some axes.
  std::vector<double> a(d), p(d), an(d), pn(d);
  double radius_sq = 0.0;
  const bool asymmetric = Coin(rng);
  for (int i = 0; i < d; ++i) {
    a[i] = size * Uniform(rng, 0.4, 1.0);
    p[i] = UniformInt(rng, 1, 4);
    an[i] = asymmetric && Coin(rng) ? size * Uniform(rng, 0.4, 1.0) : a[i];
    pn[i] = asymmetric && Coin(rng) ? UniformInt(rng, 1, 4) : p[i];
    radius_sq += std::max(a[i], an[i]) * std::max(a[i], an[i]);
  }
  auto shape = std::make_unique<Superellipsoid>(a, p, an, pn);
  out.asymmetric = shape->is_asymmetric();
  out.shape = std::move(shape);
  out.radius = std::sqrt(radius_sq);
  out.kind = RandomShape::kSuperellipsoid;
  return out;
}

// Checks every state of a run, and the midpoint of every step, against the
// true obstacles (shape Gamma, eta = 1) and their safety margins.
template <int D>
class TrueGeometryCheck final : public StepObserver<D> {
 public:
  explicit TrueGeometryCheck(const std::vector<Obstacle<D>>& obstacles)
      : obstacles_(obstacles) {}

  void Reset() {
    has_previous_ = false;
    min_true_gamma_ = std::numeric_limits<double>::infinity();
    state_inside_ = false;
    margin_violated_ = false;
    chord_cuts_ = 0;
    straight_chord_cuts_ = 0;
    previous_split_ = false;
  }

  // info.x is the state the step starts from; the chord that ends there is
  // the previous step's.
  void OnStep(const StepInfo<D>& info) override {
    Visit(info.x);
    previous_split_ = info.substeps > 0;
  }
  void OnFinish(const StepInfo<D>& last) override { Visit(last.x); }

  double min_true_gamma() const { return min_true_gamma_; }
  bool state_inside() const { return state_inside_; }
  bool margin_violated() const { return margin_violated_; }
  long chord_cuts() const { return chord_cuts_; }
  long straight_chord_cuts() const { return straight_chord_cuts_; }

 private:
  void Visit(const Vec<D>& x) {
    const double state_gamma = TrueGamma(x);
    if (state_gamma < 1.0 - kInsideTolerance) state_inside_ = true;
    for (const Obstacle<D>& obstacle : obstacles_) {
      if (obstacle.Gamma(x) < 1.0 - kInsideTolerance) margin_violated_ = true;
    }
    if (has_previous_) {
      const Vec<D> mid = 0.5 * (previous_ + x);
      if (TrueGamma(mid) < 1.0 - kInsideTolerance) {
        ++chord_cuts_;
        if (!previous_split_) ++straight_chord_cuts_;
      }
    }
    previous_ = x;
    has_previous_ = true;
  }

  double TrueGamma(const Vec<D>& x) {
    double lowest = std::numeric_limits<double>::infinity();
    for (const Obstacle<D>& obstacle : obstacles_) {
      const Vec<D> local =
          obstacle.rotation().transpose() * (x - obstacle.center());
      lowest = std::min(lowest, obstacle.shape().Gamma(local));
    }
    min_true_gamma_ = std::min(min_true_gamma_, lowest);
    return lowest;
  }

  const std::vector<Obstacle<D>>& obstacles_;
  Vec<D> previous_;
  bool has_previous_ = false;
  double min_true_gamma_ = std::numeric_limits<double>::infinity();
  bool state_inside_ = false;
  bool margin_violated_ = false;
  long chord_cuts_ = 0;
  long straight_chord_cuts_ = 0;
  bool previous_split_ = false;  // the step ending at the next state was split
};

template <int D>
Vec<D> RandomPoint(std::mt19937_64& rng, int d, double half_width) {
  Vec<D> x(d);
  for (int i = 0; i < d; ++i) x[i] = Uniform(rng, -half_width, half_width);
  return x;
}

template <int D>
void RunScene(std::int64_t scene, const SoakOptions& options, int d,
              const SceneKind& kind, SoakCounts* counts) {
  std::mt19937_64 rng = SceneRandom(options.seed, scene);
  const Vec<D> target = RandomPoint<D>(rng, d, kHalfWidth);
  std::vector<Vec<D>> starts;
  starts.reserve(options.starts_per_scene);
  for (int i = 0; i < options.starts_per_scene; ++i) {
    starts.push_back(RandomPoint<D>(rng, d, 1.4 * kHalfWidth));
  }
  const int wanted = UniformInt(rng, 1, kMaxObstacles);
  std::vector<Obstacle<D>> obstacles;
  std::vector<double> true_radii, margin_radii;
  for (int attempt = 0;
       attempt < 60 * wanted && static_cast<int>(obstacles.size()) < wanted;
       ++attempt) {
    RandomShape made = MakeRandomShape(rng, d);
    Obstacle<D> obstacle(std::move(made.shape));
    Vec<D> eta(d);
    for (int i = 0; i < d; ++i) eta[i] = Uniform(rng, 1.0, 1.5);
    obstacle.set_safety_factor(eta);
    obstacle.set_reactivity(Uniform(rng, 0.5, 3.0));
    obstacle.set_tail_effect(Coin(rng));
    // On the way from one of the starts to the target, off the line.
    const Vec<D>& from =
        starts[UniformInt(rng, 0, options.starts_per_scene - 1)];
    Vec<D> center = from + Uniform(rng, 0.15, 0.85) * (target - from);
    for (int i = 0; i < d; ++i) center[i] += Uniform(rng, -0.75, 0.75);
    obstacle.SetPose(center, RandomRotation(rng, d));
    const double true_radius = made.radius;
    const double margin_radius = made.radius * eta.maxCoeff();
    bool ok = (center - target).norm() > margin_radius + kTargetGap;
    for (std::size_t j = 0; j < obstacles.size() && ok; ++j) {
      const double gap = (center - obstacles[j].center()).norm();
      ok = kind.separated
               ? gap > margin_radius + margin_radii[j] + kSeparationGap
               : gap > true_radius + true_radii[j];
    }
    for (std::size_t i = 0; i < starts.size() && ok; ++i) {
      ok = obstacle.Gamma(starts[i]) > kStartGamma;
    }
    if (!ok) continue;
    ++counts->obstacles;
    if (made.kind == RandomShape::kPolytope) ++counts->polytopes;
    if (made.kind == RandomShape::kSuperquadric) ++counts->superquadrics;
    if (made.kind == RandomShape::kSuperellipsoid) ++counts->superellipsoids;
    if (made.asymmetric) ++counts->asymmetric;
    obstacles.push_back(std::move(obstacle));
    true_radii.push_back(true_radius);
    margin_radii.push_back(margin_radius);
  }

  ++counts->scenes;
  if (obstacles.empty()) {
    // Nothing could be placed (every try hit a start or the target): a
    // scene without obstacles proves nothing, so it is counted apart.
    ++counts->empty_scenes;
    return;
  }
  Eigen::VectorXd gain(d);
  for (int i = 0; i < d; ++i) gain[i] = Uniform(rng, 1.0, 2.0);
  SimulationOptions sim_options;
  sim_options.dt = kind.dt;
  sim_options.duration = options.duration;
  sim_options.integrator = kind.integrator;
  Simulator<D> simulator(LinearDynamics::FromGain(gain, target),
                         Modulator<D>(obstacles), sim_options);
  TrueGeometryCheck<D> check(obstacles);

  for (int i = 0; i < options.starts_per_scene; ++i) {
    check.Reset();
    const TrajectorySummary run = simulator.Run(starts[i], &check);
    ++counts->trajectories;
    ++counts->by_dimension[kind.dimension_index];
    ++(kind.integrator == Integrator::kEuler ? counts->euler : counts->rk4);
    switch (run.status) {
      case TrajectoryStatus::kReached:
        ++counts->reached;
        break;
      case TrajectoryStatus::kStalled:
        ++counts->stalled;
        break;
      case TrajectoryStatus::kRunning:
        ++counts->running;
        break;
      case TrajectoryStatus::kNonFinite:
        ++counts->non_finite;
        break;
    }
    if (kind.separated) {
      ++counts->separated;
      if (run.reached) ++counts->separated_reached;
    }
    counts->steps += run.steps;
    counts->substeps += run.substeps;
    counts->escapes += run.escapes;
    counts->chord_cuts += check.chord_cuts();
    if (check.chord_cuts() > 0) ++counts->trajectories_with_chord_cuts;
    counts->straight_chord_cuts += check.straight_chord_cuts();
    counts->min_true_gamma =
        std::min(counts->min_true_gamma, check.min_true_gamma());
    if (check.state_inside()) ++counts->penetrations;
    const bool margin =
        check.margin_violated() || run.gamma_min < 1.0 - kInsideTolerance;
    if (margin) ++counts->margin_violations;

    const char* kind_name = nullptr;
    if (check.state_inside()) {
      kind_name = "penetration";
    } else if (check.straight_chord_cuts() > 0) {
      kind_name = "chord_cut";
    } else if (margin) {
      kind_name = "margin";
    } else if (run.status == TrajectoryStatus::kNonFinite) {
      kind_name = "non_finite";
    } else if (run.status == TrajectoryStatus::kRunning) {
      kind_name = "running";
    } else if (kind.separated && !run.reached) {
      kind_name = "not_reached";
    }
    if (kind_name != nullptr) {
      ++counts->failure_count;
      if (static_cast<int>(counts->failures.size()) <
          SoakCounts::kMaxFailures) {
        SoakFailure failure;
        failure.scene = scene;
        failure.start = i;
        failure.dimension = d;
        failure.kind = kind_name;
        failure.status = TrajectoryStatusName(run.status);
        failure.stall_reason = StallReasonName(run.stall_reason);
        failure.final_distance =
            (run.final_state - Eigen::VectorXd(target)).norm();
        failure.min_true_gamma = check.min_true_gamma();
        counts->failures.push_back(std::move(failure));
      }
    }
  }
}

bool FailureBefore(const SoakFailure& a, const SoakFailure& b) {
  return a.scene != b.scene ? a.scene < b.scene : a.start < b.start;
}

}  // namespace

std::string SoakOptions::Validate() const {
  std::ostringstream out;
  if (scenes < 0) {
    out << "SoakOptions: scenes: must be >= 0, got " << scenes;
  } else if (starts_per_scene < 1 || starts_per_scene > 1000) {
    out << "SoakOptions: starts_per_scene: must be in [1, 1000], got "
        << starts_per_scene;
  } else if (shard_count < 1 || shard_index < 0 || shard_index >= shard_count) {
    out << "SoakOptions: shard: expected 0 <= index < count, got "
        << shard_index << "/" << shard_count;
  } else if (max_threads < 0) {
    out << "SoakOptions: max_threads: must be >= 0, got " << max_threads;
  } else if (!(std::isfinite(duration) && duration > 0 && duration <= 1e4)) {
    out << "SoakOptions: duration: must be finite and in (0, 1e4] s, got "
        << duration;
  }
  return out.str();
}

void SoakCounts::Add(const SoakCounts& other) {
  scenes += other.scenes;
  empty_scenes += other.empty_scenes;
  trajectories += other.trajectories;
  for (int i = 0; i < 3; ++i) by_dimension[i] += other.by_dimension[i];
  euler += other.euler;
  rk4 += other.rk4;
  reached += other.reached;
  stalled += other.stalled;
  running += other.running;
  non_finite += other.non_finite;
  separated += other.separated;
  separated_reached += other.separated_reached;
  penetrations += other.penetrations;
  margin_violations += other.margin_violations;
  chord_cuts += other.chord_cuts;
  trajectories_with_chord_cuts += other.trajectories_with_chord_cuts;
  straight_chord_cuts += other.straight_chord_cuts;
  obstacles += other.obstacles;
  polytopes += other.polytopes;
  superquadrics += other.superquadrics;
  superellipsoids += other.superellipsoids;
  asymmetric += other.asymmetric;
  steps += other.steps;
  substeps += other.substeps;
  escapes += other.escapes;
  min_true_gamma = std::min(min_true_gamma, other.min_true_gamma);
  cpu_seconds += other.cpu_seconds;
  failure_count += other.failure_count;
  failures.insert(failures.end(), other.failures.begin(), other.failures.end());
  std::sort(failures.begin(), failures.end(), FailureBefore);
  if (static_cast<int>(failures.size()) > kMaxFailures) {
    failures.resize(kMaxFailures);
  }
}

SoakCounts RunSoakScene(std::int64_t scene, const SoakOptions& options) {
  const std::string problem = options.Validate();
  if (!problem.empty()) throw std::invalid_argument(problem);
  if (scene < 0) {
    throw std::invalid_argument("RunSoakScene: scene must be >= 0, got " +
                                std::to_string(scene));
  }
  const double cpu0 = ThreadCpuSeconds();
  SoakCounts counts;
  const SceneKind kind = KindOf(scene);
  const int d = kDimensions[kind.dimension_index];
  if (d == 2) {
    RunScene<2>(scene, options, d, kind, &counts);
  } else if (d == 3) {
    RunScene<3>(scene, options, d, kind, &counts);
  } else {
    RunScene<Eigen::Dynamic>(scene, options, d, kind, &counts);
  }
  counts.cpu_seconds = ThreadCpuSeconds() - cpu0;
  return counts;
}

SoakCounts RunSoak(const SoakOptions& options) {
  const std::string problem = options.Validate();
  if (!problem.empty()) throw std::invalid_argument(problem);
  const std::int64_t first = options.shard_index;
  const std::int64_t stride = options.shard_count;
  const std::int64_t mine = first < options.scenes
                                ? (options.scenes - first + stride - 1) / stride
                                : 0;
  tbb::enumerable_thread_specific<SoakCounts> partial;
  auto body = [&] {
    tbb::parallel_for(std::int64_t{0}, mine, [&](std::int64_t k) {
      partial.local().Add(RunSoakScene(first + k * stride, options));
    });
  };
  if (options.max_threads > 0) {
    tbb::task_arena arena(options.max_threads);
    arena.execute(body);
  } else {
    body();
  }
  SoakCounts total;
  for (const SoakCounts& counts : partial) total.Add(counts);
  return total;
}

}  // namespace dsavoid
