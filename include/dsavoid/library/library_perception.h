#pragma once
/// @file
/// The perception pipeline with an object library in front of the envelope
/// fit (the paper's Fig. 11: "first the raw output of the vision system is
/// sent to an object recognition module to identify the object(s). When the
/// objects are recognized, their corresponding properties such as the
/// analytical formulation of the boundary, safety factor, etc. are sent to
/// the obstacle avoidance module"; the others get "a simple convex envelope
/// around the point cloud"). `dsavoid fit --library DIR`.
///
/// Per cluster of RunPerception (pipeline.h, steps 1-3 as there):
/// - the Recognizer (perception/recognition.h) is asked first; if it
///   recognises library entry k at pose_CO, the object's obstacle is entry
///   k's envelope placed at pose_CO with the entry's preferences
///   (LibraryEntry::PlacedObstacle), named `object<id>`; no envelope is
///   fitted;
/// - otherwise the envelope is fitted exactly as RunPerception fits it
///   (single-view completion from the VIEWPOINT, down to the plane if one
///   was found).
///
/// The pipeline has no per-cluster hook, so clusters are first segmented by
/// RunPerception with every envelope fit skipped (fit.envelope.min_points
/// set above any cluster size: each cluster then gets the cheap convex-hull
/// placeholder, never the superquadric fit), and the unrecognised clusters
/// are fitted afterwards.

#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "dsavoid/io/point_cloud.h"
#include "dsavoid/library/object_library.h"
#include "dsavoid/perception/perception_config.h"
#include "dsavoid/perception/pipeline.h"
#include "dsavoid/perception/recognition.h"

namespace dsavoid {

/// The recognition models of a library, one per entry in entry order (so
/// a RecognitionResult's model_index is the entry index): the stored
/// samples of a `from: points` entry, or `descriptor.samples` samples of
/// the envelope surface of a `from: envelope` entry (DescriptorSamples).
/// @throws std::invalid_argument if an envelope cannot be sampled.
std::vector<RecognitionModel> MakeRecognitionModels(
    const ObjectLibrary& library, std::uint64_t seed = 1);

/// What happened to one object.
struct LibraryObject {
  /// The recognizer's verdict (status, fitness, rms, time, reason).
  RecognitionResult recognition;
  /// The entry recognised, or -1 (fitted).
  int entry_index = -1;
  /// Its name, empty if not recognised.
  std::string entry_name;
  /// Pose of the entry's frame O in C (valid if recognised).
  Eigen::Isometry3d pose_CO = Eigen::Isometry3d::Identity();
  /// Share of the cluster's points inside the placed library envelope
  /// (Gamma <= 1 without eta); for a fitted object the fit's coverage.
  double coverage = 0.0;
};

/// The pipeline's result (objects in its order, each with its obstacle)
/// and, per object, the library's part.
struct LibraryPerceptionResult {
  PerceptionResult perception;
  std::vector<LibraryObject> objects;
  int recognised = 0;
  /// Sum of the Recognize calls, ms.
  double recognition_ms = 0.0;
  /// Sum of the envelope fits of the unrecognised objects, ms (what
  /// perception.timing.fit_ms is set to).
  double fit_ms = 0.0;
};

/// Runs the pipeline with `library` and its `recognizer` (built from
/// MakeRecognitionModels(library)) as described in the file comment.
/// @throws std::invalid_argument if `config` is invalid or the recognizer
///   does not have one model per entry.
LibraryPerceptionResult RunPerceptionWithLibrary(const PointCloud& cloud,
                                                 const PerceptionConfig& config,
                                                 const ObjectLibrary& library,
                                                 const Recognizer& recognizer);

}  // namespace dsavoid
