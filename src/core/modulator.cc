#include "dsavoid/core/modulator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

#include "dsavoid/core/check.h"
#include "dsavoid/core/literal_modulation.h"
#include "dsavoid/core/weights.h"

namespace dsavoid {

bool ModulationOptions::IsValid(std::string* why) const {
  if (!(std::isfinite(relevance_threshold) && relevance_threshold >= 0)) {
    if (why != nullptr) {
      *why = "relevance_threshold must be finite and >= 0, got " +
             std::to_string(relevance_threshold);
    }
    return false;
  }
  if (ignore_irrelevant && !(relevance_threshold > 0.0)) {
    if (why != nullptr) {
      *why = "ignore_irrelevant needs relevance_threshold > 0";
    }
    return false;
  }
  return true;
}

namespace {

// Relative margin of the pre-filter over rounding (Gamma, |x - c|^2, pow).
constexpr double kPrefilterMargin = 1e-6;

// Ignoring: obstacles within this many cull radii of the anchor stay
// candidates; the others give the anchor ball its radius (>= 0.5 r_cull).
constexpr double kCandidateBand = 1.5;

// 1 / Gamma^(1/rho) for Gamma = 1 + gap in [1, kGammaMax]; in log form for
// rho != 1, so that no rho overflows.
double GammaPowerTerm(double gap, double rho) {
  const double gamma = std::min(gap + 1.0, kGammaMax);
  return rho == 1.0 ? 1.0 / gamma : std::exp(-std::log(gamma) / rho);
}

// M(x) applied to f - v_o, plus v_o: M_k of the obstacles indices[0..count)
// (0..count) if null) in order, skipping omega = 0 (M_k = I exactly) and
// those `eigenvalues` culls.
template <typename Vector, typename Eigenvalues, typename Apply>
Vector ApplyInOrder(const Vector& f_W, const Vector& v_o, const int* indices,
                    int count, const double* omega,
                    const Eigenvalues& eigenvalues, const Apply& apply) {
  Vector v = f_W - v_o;
  const Vector f_rel = v;
  for (int j = 0; j < count; ++j) {
    const int k = indices != nullptr ? indices[j] : j;
    if (omega[k] == 0.0) continue;
    double lambda_1 = 1.0;
    double lambda_t = 1.0;
    if (!eigenvalues(k, f_rel, &lambda_1, &lambda_t)) continue;
    apply(k, lambda_1, lambda_t, &v);
  }
  return v + v_o;
}

}  // namespace

template <int D>
Modulator<D>::Modulator(std::vector<Obstacle<D>> obstacles,
                        ModulationOptions options)
    : obstacles_(std::move(obstacles)), options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) {
    throw std::invalid_argument("ModulationOptions: " + why);
  }
  if (!obstacles_.empty()) dimension_ = obstacles_.front().dimension();
  if (D != Eigen::Dynamic) dimension_ = D;
  for (size_t k = 0; k < obstacles_.size(); ++k) {
    const int d = obstacles_[k].dimension();
    DSAVOID_THROW_UNLESS(d == dimension_, k, d, dimension_);
  }
  const size_t K = obstacles_.size();
  gamma_.assign(K, 0.0);
  gm1_.assign(K, 0.0);
  omega_.assign(K, 0.0);
  inverse_gap_.assign(K, 0.0);
  normal_.assign(K, Vector::Zero(dimension_));
  prefilter_.assign(K, Prefilter{});
  distance_sq_.assign(K, 0.0);
  far_.assign(K, 0);
  candidate_.assign(K, 0);
  evaluated_.assign(K, 0);
  relevant_.assign(K, 0);
  relevant_gap_.assign(K, 0.0);
  relevant_inverse_gap_.assign(K, 0.0);
  anchor_ = Vector::Zero(dimension_);
}

template <int D>
const Obstacle<D>& Modulator<D>::obstacle(int k) const {
  DSAVOID_THROW_UNLESS(k >= 0 && k < num_obstacles(), k, num_obstacles());
  return obstacles_[k];
}

template <int D>
bool Modulator<D>::prefiltered(int k) const {
  DSAVOID_THROW_UNLESS(k >= 0 && k < num_obstacles(), k, num_obstacles());
  return far_[k] != 0;
}

template <int D>
Obstacle<D>& Modulator<D>::mutable_obstacle(int k) {
  DSAVOID_THROW_UNLESS(k >= 0 && k < num_obstacles(), k, num_obstacles());
  anchor_valid_ = false;  // the candidate list may no longer hold
  return obstacles_[k];
}

template <int D>
int Modulator<D>::relevant(int j) const {
  DSAVOID_THROW_UNLESS(j >= 0 && j < num_relevant_, j, num_relevant_);
  return relevant_[j];
}

template <int D>
void Modulator<D>::CheckInput(const Vector& x_W, const Vector& f_W) const {
  if (dimension_ > 0) {
    DSAVOID_THROW_UNLESS(x_W.size() == dimension_, x_W.size(), dimension_);
  }
  DSAVOID_THROW_UNLESS(f_W.size() == x_W.size(), f_W.size(), x_W.size());
  if (!x_W.allFinite() || !f_W.allFinite()) {
    const Eigen::IOFormat row(Eigen::FullPrecision, Eigen::DontAlignCols, ", ",
                              ", ", "", "", "[", "]");
    std::ostringstream message;
    message << "Modulator: non-finite input x = " << x_W.transpose().format(row)
            << ", f = " << f_W.transpose().format(row);
    throw std::invalid_argument(message.str());
  }
}

template <int D>
double Modulator<D>::MinGamma(const Vector& x_W, int* closest) const {
  double gamma_min = std::numeric_limits<double>::infinity();
  int arg = -1;
  for (int k = 0; k < num_obstacles(); ++k) {
    const double gamma = obstacles_[k].Gamma(x_W);
    if (gamma < gamma_min) {
      gamma_min = gamma;
      arg = k;
    }
  }
  if (closest != nullptr) *closest = arg;
  return gamma_min;
}

template <int D>
double Modulator<D>::Evaluate(int k, const Vector& x_W) const {
  const Obstacle<D>& obstacle = obstacles_[k];
  Vector& n = normal_[k];
  const double gamma = obstacle.GammaAndNormal(x_W, &n);
  const double norm = n.norm();
  if (norm > 0.0 && std::isfinite(norm)) {
    n /= norm;
  } else {
    // Only at the reference point (inside): any direction is as good.
    n = obstacle.rotation().col(0);
  }
  gamma_[k] = gamma;
  gm1_[k] = std::max(gamma, 1.0) - 1.0;
  return gamma;
}

template <int D>
double Modulator<D>::Prepare(const Vector& x_W, int* closest) const {
  double gamma_min = std::numeric_limits<double>::infinity();
  *closest = -1;
  for (int k = 0; k < num_obstacles(); ++k) {
    const double gamma = Evaluate(k, x_W);
    if (gamma < gamma_min) {
      gamma_min = gamma;
      *closest = k;
    }
  }
  return gamma_min;
}

template <int D>
const typename Modulator<D>::Prefilter& Modulator<D>::PrefilterOf(
    int k, double rho) const {
  const Obstacle<D>& obstacle = obstacles_[k];
  Prefilter& p = prefilter_[k];
  if (rho <= 0.0) rho = obstacle.reactivity();
  if (p.revision == obstacle.revision() && p.rho == rho) return p;
  p.revision = obstacle.revision();
  p.rho = rho;
  const double eta_max = obstacle.safety_factor().maxCoeff();
  p.cull_distance_sq = std::numeric_limits<double>::infinity();
  p.inv_radius_sq = 0.0;
  p.half_degree = 1.0;
  double radius = 0.0;
  double degree = 0.0;
  if (!obstacle.shape().RadialLowerBound(&radius, &degree) ||
      !(std::isfinite(radius) && radius > 0.0 && std::isfinite(degree) &&
        degree > 0.0)) {
    return p;
  }
  // Gamma >= threshold proves Gamma^(-1/rho) <= sigma (1 - margin), and
  // Gamma >= 2 keeps the point off the interior and contact cases.
  const double sigma = options_.relevance_threshold;
  const double threshold = std::max(
      2.0, std::exp(-rho * std::log(sigma * (1.0 - kPrefilterMargin))));
  if (!(threshold < 1e290)) return p;  // too far to matter; never culled
  // |x~| >= |x - c| / eta_max, and Gamma >= (|x~| / R)^q for |x~| >= R.
  const double scaled_radius = eta_max * radius;
  const double distance = scaled_radius * std::pow(threshold, 1.0 / degree) *
                          (1.0 + kPrefilterMargin);
  if (!(std::isfinite(distance * distance) &&
        std::isfinite(1.0 / (scaled_radius * scaled_radius)))) {
    return p;
  }
  p.cull_distance_sq = distance * distance;
  p.inv_radius_sq = 1.0 / (scaled_radius * scaled_radius);
  p.half_degree = 0.5 * degree;
  return p;
}

template <int D>
double Modulator<D>::GammaLowerBound(int k, double d2) const {
  const Prefilter& p = prefilter_[k];
  const double t2 = d2 * p.inv_radius_sq;  // >= 1 for a far obstacle
  const double bound = p.half_degree == 1.0 ? t2 : std::pow(t2, p.half_degree);
  return std::min(bound, kGammaMax) * (1.0 - kPrefilterMargin);
}

template <int D>
double Modulator<D>::PrepareFiltered(const Vector& x_W, int* closest,
                                     bool* relevant) const {
  const double sigma = options_.relevance_threshold;
  double gamma_min = std::numeric_limits<double>::infinity();
  *closest = -1;
  *relevant = false;
  int num_far = 0;
  const int K = num_obstacles();
  for (int k = 0; k < K; ++k) {
    const Obstacle<D>& obstacle = obstacles_[k];
    const double d2 = (x_W - obstacle.center()).squaredNorm();
    if (d2 >= PrefilterOf(k).cull_distance_sq) {
      far_[k] = 1;
      distance_sq_[k] = d2;
      ++num_far;
      continue;
    }
    far_[k] = 0;
    const double gamma = Evaluate(k, x_W);
    if (gamma < gamma_min) {
      gamma_min = gamma;
      *closest = k;
    }
    *relevant =
        *relevant || GammaPowerTerm(gm1_[k], obstacle.reactivity()) > sigma;
  }
  if (num_far == 0) return gamma_min;
  // The smallest Gamma over (gamma, index), as Prepare's first strict
  // minimum in index order.
  const auto take = [&](int k, double gamma) {
    gamma_[k] = gamma;
    gm1_[k] = std::max(gamma, 1.0) - 1.0;
    if (gamma < gamma_min || (gamma == gamma_min && k < *closest)) {
      gamma_min = gamma;
      *closest = k;
    }
  };
  if (*relevant) {
    // Eq. (25) weighs every relevant obstacle by the gaps of all others.
    for (int k = 0; k < K; ++k) {
      if (far_[k]) take(k, obstacles_[k].Gamma(x_W));
    }
    return gamma_min;
  }
  // Nothing relevant: the velocity is f; only gamma_min needs Gamma, and
  // only of far obstacles whose lower bound does not exceed it.
  int best = -1;
  for (int k = 0; k < K; ++k) {
    if (!far_[k]) continue;
    gm1_[k] = kGammaMax;  // placeholder: never a contact
    distance_sq_[k] = GammaLowerBound(k, distance_sq_[k]);
    if (best < 0 || distance_sq_[k] < distance_sq_[best]) best = k;
  }
  if (!(distance_sq_[best] > gamma_min)) {
    take(best, obstacles_[best].Gamma(x_W));
  }
  for (int k = 0; k < K; ++k) {
    if (far_[k] && k != best && !(distance_sq_[k] > gamma_min)) {
      take(k, obstacles_[k].Gamma(x_W));
    }
  }
  return gamma_min;
}

template <int D>
void Modulator<D>::Rebuild(const Vector& x_W) const {
  ++num_rebuilds_;
  anchor_ = x_W;
  num_candidates_ = 0;
  double min_slack = std::numeric_limits<double>::infinity();
  const int K = num_obstacles();
  // The common exponent rho* = max(1, max_k rho_k) of the relevance test
  // (see the class comment: it bounds the velocity step).
  common_rho_ = 1.0;
  for (int k = 0; k < K; ++k) {
    common_rho_ = std::max(common_rho_, obstacles_[k].reactivity());
  }
  for (int k = 0; k < K; ++k) {
    const Prefilter& p = PrefilterOf(k, common_rho_);
    far_[k] = 0;
    if (!(p.cull_distance_sq < std::numeric_limits<double>::infinity())) {
      candidate_[num_candidates_++] = k;  // no radial bound: always a candidate
      continue;
    }
    const double d2 = (x_W - obstacles_[k].center()).squaredNorm();
    if (!(d2 > kCandidateBand * kCandidateBand * p.cull_distance_sq)) {
      candidate_[num_candidates_++] = k;
      continue;
    }
    far_[k] = 1;
    const double distance = std::sqrt(d2);
    distance_sq_[k] = distance;  // here: the distance itself
    min_slack = std::min(min_slack, distance - std::sqrt(p.cull_distance_sq));
  }
  // Inside the ball |x - a| < radius, every non-candidate k is farther than
  // |a - c_k| - radius >= r_cull,k from x: Gamma_k >= its bound there.
  const double radius = min_slack * (1.0 - kPrefilterMargin);
  anchor_radius_sq_ = radius * radius;
  outside_lower_bound_ = std::numeric_limits<double>::infinity();
  outside_closest_ = -1;
  for (int k = 0; k < K; ++k) {
    if (!far_[k]) continue;
    const double nearest = distance_sq_[k] - radius;
    const double bound = GammaLowerBound(k, nearest * nearest);
    if (bound < outside_lower_bound_) {
      outside_lower_bound_ = bound;
      outside_closest_ = k;
    }
  }
  anchor_valid_ = true;
}

template <int D>
double Modulator<D>::PrepareIgnoring(const Vector& x_W, int* closest) const {
  if (!anchor_valid_ || !((x_W - anchor_).squaredNorm() < anchor_radius_sq_)) {
    Rebuild(x_W);
  }
  const double sigma = options_.relevance_threshold;
  double gamma_min = outside_lower_bound_;
  *closest = outside_closest_;
  num_evaluated_ = 0;
  num_relevant_ = 0;
  for (int j = 0; j < num_candidates_; ++j) {
    const int k = candidate_[j];
    const Obstacle<D>& obstacle = obstacles_[k];
    const Prefilter& p = prefilter_[k];
    const double d2 = (x_W - obstacle.center()).squaredNorm();
    if (d2 >= p.cull_distance_sq) {
      // Proved irrelevant, and Gamma >= 2 >= its bound: never the contact
      // or interior case.
      const double bound = GammaLowerBound(k, d2);
      if (bound < gamma_min) {
        gamma_min = bound;
        *closest = k;
      }
      continue;
    }
    const double gamma = Evaluate(k, x_W);
    evaluated_[num_evaluated_++] = k;
    if (gamma < gamma_min || (gamma == gamma_min && k < *closest)) {
      gamma_min = gamma;
      *closest = k;
    }
    if (GammaPowerTerm(gm1_[k], common_rho_) > sigma) {
      relevant_[num_relevant_++] = k;
    }
  }
  return gamma_min;
}

template <int D>
template <typename Apply>
Modulated<D> Modulator<D>::RunIgnoring(const Vector& x_W, const Vector& f_W,
                                       const Apply& apply) const {
  Modulated<D> out;
  out.velocity = f_W;
  out.gamma_min = PrepareIgnoring(x_W, &out.closest);
  if (HandleSpecial(f_W, &out, evaluated_.data(), num_evaluated_)) return out;
  const int R = num_relevant_;
  if (R == 0) return out;  // M = I, v_o = 0
  for (int j = 0; j < R; ++j) relevant_gap_[j] = gm1_[relevant_[j]];
  InverseGaps(relevant_gap_.data(), R, relevant_inverse_gap_.data());
  Vector v_o = Vector::Zero(x_W.size());
  for (int j = 0; j < R; ++j) {
    const int k = relevant_[j];
    // As in Run: an obstacle whose own Gamma^(-1/rho) <= sigma is culled
    // (omega = 0, not in v_o), yet its gap weighs the others.
    if (!(GammaPowerTerm(gm1_[k], obstacles_[k].reactivity()) >
          options_.relevance_threshold)) {
      omega_[k] = 0.0;
      continue;
    }
    omega_[k] =
        Weight(relevant_gap_.data(), relevant_inverse_gap_.data(), R, j);
    v_o += omega_[k] * obstacles_[k].velocity();
  }
  out.velocity = ApplyInOrder(
      f_W, v_o, relevant_.data(), R, omega_.data(),
      [this](int k, const Vector& f_rel, double* l1, double* lt) {
        return Eigenvalues(k, f_rel, l1, lt);
      },
      apply);
  return out;
}

template <int D>
bool Modulator<D>::HandleSpecial(const Vector& f_W, Modulated<D>* out,
                                 const int* evaluated, int count) const {
  if (out->gamma_min < 1.0 - kBoundaryTolerance) {
    out->status = PointStatus::kInside;
    if (options_.interior_policy == InteriorPolicy::kEscapeNormal) {
      const Obstacle<D>& deepest = obstacles_[out->closest];
      const Vector relative = f_W - deepest.velocity();
      out->velocity =
          deepest.velocity() + relative.norm() * normal_[out->closest];
      return true;
    }
  }
  const int n = evaluated != nullptr ? count : num_obstacles();
  const auto index = [evaluated](int j) {
    return evaluated != nullptr ? evaluated[j] : j;
  };
  int touching = 0;
  for (int j = 0; j < n; ++j) touching += gm1_[index(j)] == 0.0;
  if (touching < 2) return false;
  if (out->status == PointStatus::kFree) out->status = PointStatus::kContact;
  out->velocity.setZero();
  for (int j = 0; j < n; ++j) {
    const int k = index(j);
    if (gm1_[k] == 0.0) out->velocity += obstacles_[k].velocity();
  }
  out->velocity /= touching;
  return true;
}

template <int D>
bool Modulator<D>::Eigenvalues(int k, const Vector& f_rel, double* lambda_1,
                               double* lambda_t) const {
  const Obstacle<D>& obstacle = obstacles_[k];
  const double s = omega_[k] * GammaPowerTerm(gm1_[k], obstacle.reactivity());
  if (options_.relevance_threshold > 0.0 && s <= options_.relevance_threshold) {
    return false;  // every |lambda - 1| <= s <= sigma (footnote 7)
  }
  *lambda_t = 1.0 + s;
  *lambda_1 = 1.0 - s;
  if (!obstacle.tail_effect() && normal_[k].dot(f_rel) >= 0.0) {
    *lambda_1 = 1.0;  // moving away: Eq. (23)
  }
  return true;
}

template <int D>
template <typename Apply>
Modulated<D> Modulator<D>::Run(const Vector& x_W, const Vector& f_W,
                               const Apply& apply) const {
  CheckInput(x_W, f_W);
  Modulated<D> out;
  out.velocity = f_W;
  const int K = num_obstacles();
  if (K == 0) {
    out.gamma_min = std::numeric_limits<double>::infinity();
    return out;
  }
  const double sigma = options_.relevance_threshold;
  if (options_.ignore_irrelevant) return RunIgnoring(x_W, f_W, apply);
  // The pre-filter runs whenever culling is on (see the class comment).
  const bool filtered = sigma > 0.0 && options_.prefilter;
  bool relevant = true;
  out.gamma_min = filtered ? PrepareFiltered(x_W, &out.closest, &relevant)
                           : Prepare(x_W, &out.closest);
  if (HandleSpecial(f_W, &out)) return out;

  if (!relevant) {
    // Every omega_k = 0: v_o = +0 and M = I, exactly as the loops below
    // would compute them.
    const Vector v_o = Vector::Zero(x_W.size());
    const Vector v = f_W - v_o;
    out.velocity = v + v_o;
    return out;
  }
  InverseGaps(gm1_.data(), K, inverse_gap_.data());
  Vector v_o = Vector::Zero(x_W.size());
  for (int k = 0; k < K; ++k) {
    const Obstacle<D>& obstacle = obstacles_[k];
    // Culling: omega_k <= 1, so Gamma^(-1/rho) <= sigma means irrelevant;
    // a far obstacle of the pre-filter is proved so.
    const bool candidate =
        sigma == 0.0 ||
        (!far_[k] && GammaPowerTerm(gm1_[k], obstacle.reactivity()) > sigma);
    if (!candidate && filtered) {
      // 0 v_k would add +-0 to v_o, which is never -0: nothing changes
      // (without the pre-filter the loop stays as it was: the reference of
      // tests/core/modulator_prefilter_test.cc).
      omega_[k] = 0.0;
      continue;
    }
    omega_[k] =
        candidate ? Weight(gm1_.data(), inverse_gap_.data(), K, k) : 0.0;
    v_o += omega_[k] * obstacle.velocity();
  }
  out.velocity = ApplyInOrder(
      f_W, v_o, nullptr, K, omega_.data(),
      [this](int k, const Vector& f_rel, double* l1, double* lt) {
        return Eigenvalues(k, f_rel, l1, lt);
      },
      apply);
  return out;
}

template <int D>
Modulated<D> Modulator<D>::Modulate(const Vector& x_W,
                                    const Vector& f_W) const {
  return Run(x_W, f_W,
             [this](int k, double lambda_1, double lambda_t, Vector* v) {
               const Vector& n = normal_[k];
               const double normal_part = (lambda_1 - lambda_t) * n.dot(*v);
               *v *= lambda_t;
               *v += normal_part * n;
             });
}

template <int D>
Modulated<D> Modulator<D>::ModulateLiteral(const Vector& x_W,
                                           const Vector& f_W) const {
  return Run(
      x_W, f_W, [this](int k, double lambda_1, double lambda_t, Vector* v) {
        const Vector& n = normal_[k];
        int pivot = 0;
        n.cwiseAbs().maxCoeff(&pivot);  // footnote 2
        Matrix M;
        // A unit n has |n_pivot| >= 1/sqrt(d): E is always regular.
        DSAVOID_DEMAND(
            LiteralModulationMatrix<D>(n, lambda_1, lambda_t, pivot, &M));
        *v = M * (*v);
      });
}

template <int D>
typename Modulator<D>::Matrix Modulator<D>::ModulationMatrix(
    const Vector& x_W, const Vector& f_W) const {
  const int d = static_cast<int>(x_W.size());
  Matrix M = Matrix::Identity(d, d);
  const Modulated<D> result =
      Run(x_W, f_W,
          [this, &M, d](int k, double lambda_1, double lambda_t, Vector* v) {
            const Vector& n = normal_[k];
            const Matrix M_k = lambda_t * Matrix::Identity(d, d) +
                               (lambda_1 - lambda_t) * n * n.transpose();
            M = M_k * M;
            *v = M_k * (*v);
          });
  if (result.status != PointStatus::kFree) {
    throw std::invalid_argument(
        "Modulator::ModulationMatrix: x is not a free point (gamma_min = " +
        std::to_string(result.gamma_min) + ")");
  }
  return M;
}

template class Modulator<2>;
template class Modulator<3>;
template class Modulator<Eigen::Dynamic>;

}  // namespace dsavoid
