#pragma once
/// @file
/// Recognition of one segmented cluster against a library of known objects:
/// which object it is (or none), and where (the pose of the object's frame O
/// in the cloud frame C). The method, its thresholds and its measured
/// accuracy are in docs/perception.md, section "Recognition", and
/// docs/library.md (the shipped library):
///
/// 0. Noise: sigma = sigma(z) of the sensor at the range z of the cluster's
///    centroid (RecognitionOptions: the Kinect axial model by default); the
///    inlier distance is tau = max(inlier_distance, inlier_sigmas sigma).
///    Clusters above max_cluster_points are reduced (fixed stride).
/// 1. Gate (per model, O(n)): the cluster's extents along its principal
///    axes, e_1 >= e_2 >= e_3, against the model's, E_1 >= E_2 >= E_3. A
///    view sees part of the surface, so the cluster cannot be larger than
///    the model, and the front of a convex object spans its silhouette, so
///    it cannot be much smaller:
///      |e| <= gate_max_size_ratio |E| + 4 sigma   (diagonals) and
///      e_1 >= gate_min_extent_ratio E_2.
/// 2. Pose (per model that passed): normals of the cluster by PCA of the
///    neighbours, oriented to the viewpoint. Hypotheses: the best
///    `pose_hypotheses` poses by votes of Drost et al.'s point pair feature
///    voting (OpenCV surface_matching, PPF3DDetector, trained once per
///    model) on a coarse voxel copy of the cluster, and `rotation_starts`
///    rotations spread over SO(3), each placed so that the centroid of the
///    model samples facing the viewpoint lies on the cluster's centroid.
///    Every hypothesis gets a short point-to-plane ICP; the
///    `refined_hypotheses` best by inlier fraction are refined by a full
///    ICP against the model samples and scored.
/// 3. Score, at a refined pose:
///    - inlier fraction (the cluster explained by the model): the share of
///      cluster points (a fixed-stride subset of at most score_max_points)
///      whose distance to the model surface, max(|n . (x - p)|, |x - p| -
///      r_p) with p the nearest model sample, n its normal and r_p the
///      radius of the surface patch p stands for (the distance to its 6th
///      nearest other sample), is at most tau. In a segmented cluster every
///      point is the object's, so a point the model does not explain (in
///      front of it, or seen through where the model says there is
///      surface) counts against the model;
///    - coverage (the model's prediction seen in the cluster): the share of
///      the model samples that the viewpoint would see at that pose (normal
///      facing the viewpoint by more than coverage_min_cosine, not behind
///      another part of the model in a z-buffer) that have a cluster point
///      within tau of their tangent plane and within the lateral radius
///      max(tau, coverage_radius_relative x the cluster's point spacing);
///    - fitness = min(inlier fraction, coverage): high only if the cluster
///      lies on the model AND shows the part of the model that should be
///      visible (a small box's corner lies perfectly on a large box's
///      corner; coverage refuses it; a 0.8x copy of the can lies inside the
///      can's tangent planes only where they touch);
///    - rms: root mean square of the distances of the inliers.
/// 4. Decide: the best model by fitness is recognised if fitness >=
///    min_fitness and rms <= min(max_rms, max_rms_sigmas sigma); but if
///    another model also passes and its fitness is within ambiguity_margin
///    of the best, and the two models placed at their poses are different
///    surfaces (the larger one-way 95th percentile of the closest point
///    distances > same_shape_distance: a part only one has counts), the result
///    is kAmbiguous: an unknown or doubtful object is refused, never forced
///    onto an entry. Two entries that are the same surface up to symmetry are
///    not ambiguous: the better one is returned.
///
/// The thresholds assume the noise model is the sensor's: a cloud noisier
/// than sigma(z) says is refused (set noise_sigma / noise_quadratic for
/// another sensor).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dsavoid/core/shape.h"
#include "dsavoid/geometry/mesh.h"

namespace dsavoid {

/// A known object as recognition sees it: surface samples in the object's
/// own frame O (metres).
struct RecognitionModel {
  std::string name;
  /// Surface samples, one per column (e.g. 500-5000), area-uniform.
  Eigen::Matrix3Xd points_O;
  /// Unit outward normals, same count as points_O; may be empty, then they
  /// are estimated from the points (PCA of 12 neighbours) and oriented away
  /// from the samples' centroid, which is right for star-shaped objects.
  Eigen::Matrix3Xd normals_O;
};

/// Thresholds of recognition, with the defaults used in docs/perception.md.
struct RecognitionOptions {
  /// Gate: the cluster's principal-extent diagonal may exceed the model's by
  /// this factor (plus 4 noise_sigma), >= 1.
  double gate_max_size_ratio = 1.15;
  /// Gate: the cluster's largest principal extent must be at least this
  /// share of the model's middle one, in [0, 1].
  double gate_min_extent_ratio = 0.5;
  /// The sensor's depth noise (standard deviation, metres) at the range z
  /// of the cluster's centroid from the viewpoint:
  ///   sigma(z) = noise_sigma + noise_quadratic max(0, z -
  ///   noise_reference_range)^2,
  /// by default the Kinect axial model 0.0012 + 0.0019 (z - 0.4)^2 (Nguyen,
  /// Izadi, Lovell 2012; sensor/sensor_noise.h). It sets the inlier
  /// distance and the rms bound; the gate allows 4 sigma. Each >= 0.
  double noise_sigma = 0.0012;
  double noise_quadratic = 0.0019;
  double noise_reference_range = 0.4;
  /// Clusters with more points are reduced to this many (a fixed-stride
  /// subset) before anything else, >= 100.
  int max_cluster_points = 1500;
  /// Voxel size of the cluster and of the PPF model sampling, relative to
  /// the diagonal of the cluster's (model's) principal extents, in
  /// [0.01, 0.2].
  double sampling_step_relative = 0.04;
  /// Voxel size of the PPF model and of the PPF scene (a coarser copy of
  /// the cluster), relative to the same diagonals, in [0.02, 0.25]. The
  /// cost of PPF voting grows with the square of the model's point count
  /// (and more on planar faces, whose point pairs share a few features):
  /// coarse voting, then ICP on the finer points.
  double ppf_sampling_step_relative = 0.15;
  /// Quantisation of the point pair angles of PPF (subdivisions of 2 pi),
  /// >= 4.
  int ppf_angles = 30;
  /// Share of the downsampled cluster points used as PPF reference points,
  /// in (0, 1].
  double ppf_reference_fraction = 1.0;
  /// Voxel size of the PPF scene (the cluster's reference points), relative
  /// to the cluster's diagonal, in [0.02, 0.25]: finer than the model's
  /// sampling, so that voting has reference points on every part.
  double ppf_scene_step_relative = 0.15;
  /// PPF pose hypotheses (by votes) per model, >= 0.
  int pose_hypotheses = 10;
  /// Further pose hypotheses per model: this many rotations spread evenly
  /// over SO(3) (super-Fibonacci), each translated so that the centroid of
  /// the model samples facing the viewpoint lies on the cluster's
  /// centroid, in [0, 10000]; pose_hypotheses + rotation_starts >= 1. PPF
  /// alone returns one or two clustered poses for small, symmetric or
  /// planar objects, often the wrong one.
  int rotation_starts = 24;
  /// Every hypothesis gets a short ICP (6 steps, 60 points); this many, the
  /// best by inlier fraction, are refined (icp_iterations) and scored, >= 1.
  int refined_hypotheses = 4;
  /// Point-to-plane ICP iterations per hypothesis, >= 1 (it stops earlier
  /// when a step moves the cluster by less than 1e-5 of its diagonal).
  int icp_iterations = 20;
  /// ICP uses at most this many cluster points (a fixed-stride subset),
  /// >= 10.
  int icp_max_points = 200;
  /// The inlier fraction is measured on at most this many cluster points (a
  /// fixed-stride subset), >= 10.
  int score_max_points = 500;
  /// A cluster point is an inlier if it is within
  /// tau = max(inlier_distance, inlier_sigmas sigma(z)) of the model
  /// surface; metres and sigmas, each > 0.
  double inlier_distance = 0.003;
  double inlier_sigmas = 3.0;
  /// A visible model sample counts as seen if a cluster point lies within
  /// tau of its tangent plane and within max(tau, coverage_radius_relative x
  /// the cluster's point spacing) of it, > 0.
  double coverage_radius_relative = 1.5;
  /// A model sample faces the viewpoint if the cosine between its normal
  /// and the direction to the viewpoint exceeds this, in [0, 1).
  double coverage_min_cosine = 0.15;
  /// Accept if fitness >= this, in (0, 1]. Library objects score >= 0.95
  /// at their pose, unknown objects up to 0.946 (a glass against the can)
  /// in docs/library.md's evaluation.
  double min_fitness = 0.95;
  /// Accept only if the inliers' rms <= min(max_rms, max_rms_sigmas
  /// sigma(z)); metres and sigmas, each > 0.
  double max_rms = 0.02;
  double max_rms_sigmas = 1.5;
  /// Two accepted models whose fitness differ by less than this are
  /// ambiguous (unless they are the same surface), in [0, 1].
  double ambiguity_margin = 0.05;
  /// Two models placed at their poses are the same surface if the larger
  /// of the one-way 95th percentiles of their closest-point distances is
  /// below this, metres, > 0.
  double same_shape_distance = 0.01;
  /// Clusters with fewer finite points are refused (kTooFewPoints), >= 10.
  int min_points = 50;

  /// True if every value is in the range documented above; otherwise `why`
  /// (if non-null) names the first bad field and its value.
  bool IsValid(std::string* why) const;
};

/// The verdict of Recognizer::Recognize.
enum class RecognitionStatus {
  kRecognised,    ///< One model fits: model_index and pose_CO are valid.
  kNoCandidate,   ///< The descriptor gate refused every model.
  kBelowFitness,  ///< The best alignment's fitness or rms misses a threshold.
  kAmbiguous,     ///< Two different models fit about equally well.
  kTooFewPoints,  ///< Fewer than min_points points (or too few after
                  ///< downsampling to estimate normals and a pose).
};

/// "recognised", "no_candidate", "below_fitness", "ambiguous",
/// "too_few_points".
const char* ToString(RecognitionStatus status);

/// What Recognize found.
struct RecognitionResult {
  RecognitionStatus status = RecognitionStatus::kTooFewPoints;
  /// Index into the models given to the Recognizer; -1 unless recognised.
  int model_index = -1;
  /// x_C = pose_CO * x_O; valid if recognised (else the best alignment
  /// found, or identity if none).
  Eigen::Isometry3d pose_CO = Eigen::Isometry3d::Identity();
  /// min(inlier_fraction, coverage) of the accepted (or best) alignment, in
  /// [0, 1]; 0 if no model was aligned.
  double fitness = 0.0;
  /// Share of the downsampled cluster points within inlier_distance of the
  /// model surface at pose_CO.
  double inlier_fraction = 0.0;
  /// Share of the model samples visible at pose_CO that the cluster covers.
  double coverage = 0.0;
  /// Rms distance of the inliers to the model surface, metres.
  double rms = 0.0;
  /// The sensor noise sigma(z) at the cluster's range, and the inlier
  /// distance tau it gave, metres (0 before the gate).
  double noise_sigma = 0.0;
  double inlier_distance = 0.0;
  /// Index of the best aligned model (also when refused), -1 if none.
  int best_model_index = -1;
  /// Index of the runner-up when kAmbiguous, else -1.
  int second_model_index = -1;
  /// Models that passed the gate.
  int candidates = 0;
  /// Wall time of Recognize, milliseconds.
  double time_ms = 0.0;
  /// Why it was refused (empty when recognised), human-readable.
  std::string reason;
};

/// Recognises clusters against a fixed set of models. Construction trains
/// one PPF detector per model (tens of ms per model); Recognize is then a
/// few ms per candidate model.
class Recognizer {
 public:
  /// @throws std::invalid_argument if options are invalid (message from
  ///   IsValid), there is no model, or a model has fewer than 50 points, a
  ///   non-finite point or normal, a normal count different from its point
  ///   count, or a zero normal.
  explicit Recognizer(std::vector<RecognitionModel> models,
                      RecognitionOptions options = {});
  ~Recognizer();
  Recognizer(Recognizer&&) noexcept;
  Recognizer& operator=(Recognizer&&) noexcept;
  Recognizer(const Recognizer&) = delete;
  Recognizer& operator=(const Recognizer&) = delete;

  /// Recognises the cluster `points_C` (3 x n, metres, one view or a full
  /// view of one object) seen from `viewpoint_C` (the sensor origin in C).
  /// Thread-compatible: concurrent calls on one Recognizer are safe (each
  /// model's PPF detector is locked while it votes).
  /// @throws std::invalid_argument if a point or the viewpoint is not finite.
  RecognitionResult Recognize(
      const Eigen::Ref<const Eigen::Matrix3Xd>& points_C,
      const Eigen::Vector3d& viewpoint_C = Eigen::Vector3d::Zero()) const;

  int num_models() const;
  /// @throws std::out_of_range unless 0 <= i < num_models().
  const RecognitionModel& model(int i) const;
  const RecognitionOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Surface samples (with outward normals) of the Gamma = 1 surface of an
/// obstacle's 3-D shape in its own frame, area-uniform (SampleShapeSurface),
/// so that an entry defined only by an analytic envelope (the paper's Fig. 9
/// drawer and mug) can be recognised: "we use this analytical descriptor of
/// the envelope both to detect the object and for our obstacle avoidance
/// module" (paper Sec. 7).
/// @throws std::invalid_argument if the shape is not 3-D or num_points < 50.
RecognitionModel MakeModelFromShape(std::string name, const Shape& shape,
                                    int num_points, std::uint64_t seed);

/// Surface samples of a triangle mesh in its own frame (SampleMeshSurface:
/// area-uniform, normals of the triangles, outward if they are
/// counter-clockwise seen from outside).
/// @throws std::invalid_argument as SampleMeshSurface, or num_points < 50.
RecognitionModel MakeModelFromMesh(std::string name, const Mesh& mesh,
                                   int num_points, std::uint64_t seed);

/// The distance between the surface of `model` placed at `pose_a_CO` and at
/// `pose_b_CO`, metres: the mean over the model samples placed at pose_a of
/// the distance to the closest model sample placed at pose_b (ADD-S,
/// Hinterstoisser et al. 2012). Zero for poses equivalent under a symmetry
/// of the sampled surface, up to the sample spacing. O(n^2) in the samples:
/// for tests and evaluation, not a hot path.
double SurfaceDistance(const RecognitionModel& model,
                       const Eigen::Isometry3d& pose_a_CO,
                       const Eigen::Isometry3d& pose_b_CO);

}  // namespace dsavoid
