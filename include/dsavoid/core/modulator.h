#pragma once
/// @file
/// The dynamic modulation of a nominal velocity around K obstacles: the
/// complete formulation of paper Table 1 (Eqs. 21-27).

#include <cstdint>
#include <string>
#include <vector>

#include "dsavoid/core/obstacle.h"
#include "dsavoid/core/types.h"

namespace dsavoid {

/// Points with 1 - kBoundaryTolerance <= Gamma < 1 count as on the boundary
/// (Gamma taken as 1), so that rounding in the pose transform of a point on
/// the surface never switches to the interior policy.
inline constexpr double kBoundaryTolerance = 1e-9;

/// What to do at a point inside an (inflated) obstacle, Gamma < 1, where
/// Theorem 2 no longer applies (integration error, a moving obstacle, a
/// start inside the safety margin).
enum class InteriorPolicy {
  /// Leave along the outward unit normal of the deepest obstacle (smallest
  /// Gamma) at the speed of the nominal velocity relative to it. Default.
  kEscapeNormal,
  /// The authors' reference code: clamp Gamma to 1 and modulate as on the
  /// boundary (lambda_1 = 0, lambda_i = 2 for a single obstacle), so the
  /// state slides but neither enters deeper nor leaves.
  kClamp,
};

/// Where the evaluated point lies.
enum class PointStatus {
  kFree,     ///< Gamma_k >= 1 for all k, at most one Gamma_k == 1.
  kInside,   ///< Gamma_k < 1 - kBoundaryTolerance for some k;
             ///< InteriorPolicy applied.
  kContact,  ///< On two or more boundaries at once (touching obstacles).
};

/// Options of the Modulator, with their defaults.
struct ModulationOptions {
  /// Relevance threshold sigma of footnote 7: an obstacle whose eigenvalues
  /// all satisfy |lambda_i - 1| <= sigma is skipped. 0 keeps every obstacle
  /// (exact). Must be finite and >= 0.
  double relevance_threshold = 0.0;
  InteriorPolicy interior_policy = InteriorPolicy::kEscapeNormal;
  /// With relevance_threshold > 0: skip obstacles proved irrelevant by a
  /// distance bound before evaluating their Gamma (see Modulator). Results
  /// are the same bit for bit either way; false only to measure it.
  bool prefilter = true;
  /// Footnote 7 taken literally: with relevance_threshold sigma > 0, an
  /// obstacle with Gamma_k^(-1/rho_k) <= sigma (so |lambda_i - 1| <= sigma
  /// whatever its weight) is left out of the obstacle set at this point
  /// altogether, also from the weights of Eq. (25) of the others, which are
  /// then computed over the relevant set only. The cost of an evaluation no
  /// longer grows with the far obstacles (see Modulator, "Ignoring"); the
  /// price is a small velocity step when an obstacle enters or leaves the
  /// relevant set (the paper's "small discontinuity", bounded in
  /// docs/world_model.md). False (the default) keeps the exact weights.
  bool ignore_irrelevant = false;

  /// True if the options are usable; otherwise `why` says what is wrong.
  bool IsValid(std::string* why) const;
};

/// The result of one modulation.
template <int D>
struct Modulated {
  Vec<D> velocity;         ///< Modulated velocity xdot in W.
  double gamma_min = 0.0;  ///< Smallest Gamma_k(x~_k) (unclamped below 1).
  int closest = -1;        ///< Index of that obstacle, -1 if K = 0.
  PointStatus status = PointStatus::kFree;
};

/// Modulates a nominal velocity f(t, x) around a fixed list of obstacles:
///
///   xdot = M(x) (f - v_o) + v_o,   M = M_K ... M_2 M_1   (Eq. 27),
///
/// each obstacle multiplying on the left in list order, with v_o =
/// sum_k omega_k v_k (= v_k on obstacle k's boundary; zero for static
/// obstacles, the paper's quasi-static case).
///
/// Per obstacle (Table 1): Gamma_k = Gamma(x~_k), unit normal n_k, weight
/// omega_k (Eq. 25), s_k = omega_k / Gamma_k^(1/rho_k), and
/// lambda_1 = 1 - s_k, lambda_i = 1 + s_k for i >= 2 (Eq. 22), with
/// lambda_1 = 1 where the tail effect is off and n_k . (f - v_o) >= 0
/// (Eq. 23). M_k = E D E^-1 (Eq. 26) does not depend on the choice of
/// tangent basis (Sec. 3.2): every tangent vector is an eigenvector of
/// eigenvalue lambda_i, so in closed form
///
///   M_k = lambda_i I + (lambda_1 - lambda_i) n_k n_k^T / (n_k^T n_k),
///
/// which needs no inverse, has no footnote-2 singularity, and costs O(d) to
/// apply. The whole evaluation is O(K^2 + K d) (the weights are O(K^2)).
///
/// Culling (footnote 7): with sigma > 0, an obstacle with
/// Gamma_k^(-1/rho_k) <= sigma cannot be relevant (omega_k <= 1), so its
/// weight is never computed: the cost falls to O(K_near K + K d).
///
/// Pre-filter (with sigma > 0): a shape with a radial lower bound
/// (Shape::RadialLowerBound: Gamma >= (|x~| / R)^q) gives, since
/// |x~| >= |x - c| / max_i eta_i, a distance r_cull per obstacle beyond
/// which Gamma^(-1/rho) <= sigma is proved without evaluating Gamma (with a
/// 1e-6 relative margin over rounding, and only where that proves Gamma >=
/// 2). Such an obstacle gets omega = 0 directly; its Gamma alone (no
/// gradient) is still evaluated when some other obstacle is relevant,
/// because Eq. (25) weighs every obstacle by every other one; when none is,
/// nothing of it is evaluated (gamma_min stays exact through the same lower
/// bound). The velocity, gamma_min, closest and status are bit-for-bit
/// those without the pre-filter (tests/core/modulator_prefilter_test.cc).
/// r_cull is computed once per obstacle and recomputed only when its
/// shape, eta or rho changed (Obstacle::revision).
///
/// Ignoring (ModulationOptions::ignore_irrelevant, sigma > 0): the weights
/// are those of Eq. (25) over the relevant set R(x) = {k : Gamma_k^(-1/rho*)
/// > sigma} only, as footnote 7 proposes, with one exponent rho* = max(1,
/// max_k rho_k) for every obstacle: then, when one obstacle i enters or
/// leaves R, each s_k = omega_k Gamma_k^(-1/rho_k) changes by at most sigma
/// (s_k g_k / g_i <= u (u^-rho* - 1) / (sigma^-rho* - 1) <= sigma for
/// u = Gamma_k^(-1/rho*) in (sigma, 1], rho* >= 1), and so the velocity by
/// at most (|R| + 1) sigma |f| prod_j (1 + Gamma_j^(-1/rho_j)) (static
/// obstacles; docs/world_model.md). An obstacle of R whose own s_k <= sigma
/// is culled as usual. An evaluation then touches only
/// the obstacles that may be relevant: a candidate list is kept around an
/// anchor point a (every obstacle within 1.5 r_cull of a, and those without
/// a radial bound); any other obstacle k stays farther than r_cull from x
/// while |x - a| < min_k (|a - c_k| - r_cull,k), and the list is rebuilt
/// (O(K)) only when x leaves that ball. Between rebuilds an evaluation costs
/// O(candidates + |R|^2 + |R| d), however many far obstacles there are.
/// gamma_min and closest are exact where gamma_min < 2 (every left-out
/// obstacle has Gamma >= 2); elsewhere gamma_min is a lower bound of the
/// true minimum (from the radial bounds), never an overestimate.
/// mutable_obstacle() resets the candidate list: make changes through the
/// returned reference before the next evaluation.
///
/// Edge cases, each with a status and never a NaN: inside an obstacle (see
/// InteriorPolicy); on two boundaries at once, where Eq. (25) is 0/0, the
/// velocity relative to the touching obstacles is zero (the paper, Sec. 6,
/// stops there); at the reference point, where the gradient vanishes, the
/// normal is taken as the obstacle's first axis.
///
/// Evaluation allocates nothing. A Modulator keeps per-obstacle scratch, so
/// one object must not be evaluated from two threads at once: copy it.
template <int D>
class Modulator {
 public:
  using Vector = Vec<D>;
  using Matrix = Mat<D>;

  /// @throws std::invalid_argument if the obstacles have different
  ///   dimensions, a dimension unsupported by D, or the options are invalid.
  explicit Modulator(std::vector<Obstacle<D>> obstacles,
                     ModulationOptions options = {});

  /// The state dimension d (0 if there are no obstacles and D is dynamic:
  /// then any dimension is accepted).
  int dimension() const { return dimension_; }
  int num_obstacles() const { return static_cast<int>(obstacles_.size()); }
  const Obstacle<D>& obstacle(int k) const;
  /// For pose, velocity and parameter updates between evaluations.
  Obstacle<D>& mutable_obstacle(int k);
  const ModulationOptions& options() const { return options_; }
  /// Whether obstacle k was culled by the pre-filter (without its Gamma
  /// being needed for the culling test) in the last evaluation on this
  /// object; false before any. For tests and diagnostics.
  bool prefiltered(int k) const;
  /// With ignore_irrelevant: the relevant set R of the last evaluation
  /// (obstacle indices, ascending), num_relevant() of them; otherwise 0.
  int num_relevant() const { return num_relevant_; }
  /// @throws std::invalid_argument unless 0 <= j < num_relevant().
  int relevant(int j) const;
  /// With ignore_irrelevant: how often the candidate list was rebuilt, and
  /// its size now (for tests and benchmarks).
  std::int64_t num_rebuilds() const { return num_rebuilds_; }
  int num_candidates() const { return num_candidates_; }

  /// xdot at `x_W` for the nominal velocity `f_W` (Table 1).
  /// @throws std::invalid_argument if x or f has a wrong size or a
  ///   non-finite entry.
  Modulated<D> Modulate(const Vector& x_W, const Vector& f_W) const;

  /// The same velocity computed literally as the paper writes it: E from
  /// Eq. (14), D from Eq. (22)/(23), M_k = E D E^-1 with an LU inverse. The
  /// pivot index of Eq. (14) is the largest |n_j| (footnote 2). For
  /// validation and benchmarks only; same contract as Modulate.
  Modulated<D> ModulateLiteral(const Vector& x_W, const Vector& f_W) const;

  /// The combined modulation matrix M(x) of Eq. (27) for nominal velocity
  /// f_W (f matters only through the tail-effect test). Free points only:
  /// at other points M is not defined by the paper.
  /// @throws std::invalid_argument as Modulate, or if x is not free.
  Matrix ModulationMatrix(const Vector& x_W, const Vector& f_W) const;

  /// min_k Gamma_k(x~_k), and its index in `closest` if non-null
  /// (+infinity and -1 with no obstacles). Cheaper than Modulate: no
  /// gradients. For step-size control.
  double MinGamma(const Vector& x_W, int* closest = nullptr) const;

 private:
  // Gamma, unit normal and gap of obstacle k into gamma_, normal_, gm1_.
  double Evaluate(int k, const Vector& x_W) const;
  // Fills gamma_, normal_ and gm1_ for every obstacle; returns gamma_min.
  double Prepare(const Vector& x_W, int* closest) const;
  void CheckInput(const Vector& x_W, const Vector& f_W) const;
  // Handles the inside and contact cases; returns true if `out` is final.
  // Contacts are counted over `evaluated` (count entries) if non-null,
  // else over every obstacle.
  bool HandleSpecial(const Vector& f_W, Modulated<D>* out,
                     const int* evaluated = nullptr, int count = 0) const;
  // Eigenvalue term s_k and lambdas; false if obstacle k is culled.
  bool Eigenvalues(int k, const Vector& f_rel, double* lambda_1,
                   double* lambda_t) const;
  // v_o = sum omega_k v_k over the kept obstacles.
  template <typename Apply>
  Modulated<D> Run(const Vector& x_W, const Vector& f_W,
                   const Apply& apply) const;

  // The pre-filter of one obstacle (see the class comment), valid for the
  // obstacle revision (shape, eta, rho) it was computed for.
  struct Prefilter {
    std::uint64_t revision = 0;     // 0: never computed (revisions start at 1)
    double cull_distance_sq = 0.0;  // |x - c|^2 >= this: culled (may be inf)
    double inv_radius_sq = 0.0;     // 1 / (eta_max R)^2, 0 without a bound
    double half_degree = 1.0;       // q / 2
    double rho = 0.0;               // the reactivity it was computed for
  };
  // Refreshes prefilter_[k] if obstacle k changed since it was computed or
  // was computed for another reactivity; rho <= 0: the obstacle's own.
  const Prefilter& PrefilterOf(int k, double rho = 0.0) const;
  // Prepare with the pre-filter: far obstacles are marked in far_, and
  // `relevant` says whether any other obstacle passes the culling test
  // (then the far ones' Gamma is evaluated too, for the weights).
  double PrepareFiltered(const Vector& x_W, int* closest, bool* relevant) const;
  // A lower bound of Gamma_k at squared distance d2 from its centre (far
  // obstacles only).
  double GammaLowerBound(int k, double d2) const;
  // Ignoring: rebuilds the candidate list around `x_W`.
  void Rebuild(const Vector& x_W) const;
  // Ignoring: evaluates the candidates, fills evaluated_ and relevant_;
  // returns gamma_min (a lower bound where >= 2).
  double PrepareIgnoring(const Vector& x_W, int* closest) const;
  template <typename Apply>
  Modulated<D> RunIgnoring(const Vector& x_W, const Vector& f_W,
                           const Apply& apply) const;

  std::vector<Obstacle<D>> obstacles_;
  ModulationOptions options_;
  int dimension_ = 0;
  // Per-obstacle scratch, sized once in the constructor.
  mutable std::vector<double> gamma_;
  mutable std::vector<double> gm1_;
  mutable std::vector<double> omega_;
  mutable std::vector<double> inverse_gap_;
  mutable std::vector<Vector> normal_;  // unit normals in W
  mutable std::vector<Prefilter> prefilter_;
  mutable std::vector<double> distance_sq_;  // |x - c_k|^2 of far obstacles
  mutable std::vector<char> far_;            // culled by the pre-filter
  // Ignoring: the candidate list (ascending indices) around anchor_, valid
  // while |x - anchor_|^2 < anchor_radius_sq_; a lower bound of Gamma of
  // every non-candidate (and which one) inside that ball; the evaluated
  // and the relevant obstacles of the last evaluation, and the relevant
  // ones' gaps and inverse gaps for Eq. (25).
  mutable std::vector<int> candidate_;
  mutable int num_candidates_ = 0;
  mutable bool anchor_valid_ = false;
  mutable Vector anchor_;
  mutable double anchor_radius_sq_ = 0.0;
  mutable double outside_lower_bound_ = 0.0;
  mutable int outside_closest_ = -1;
  mutable std::int64_t num_rebuilds_ = 0;
  mutable double common_rho_ = 1.0;  // rho* of the relevance test
  mutable std::vector<int> evaluated_;
  mutable int num_evaluated_ = 0;
  mutable std::vector<int> relevant_;
  mutable int num_relevant_ = 0;
  mutable std::vector<double> relevant_gap_;
  mutable std::vector<double> relevant_inverse_gap_;
};

extern template class Modulator<2>;
extern template class Modulator<3>;
extern template class Modulator<Eigen::Dynamic>;

}  // namespace dsavoid
