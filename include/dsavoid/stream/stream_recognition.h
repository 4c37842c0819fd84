#pragma once
/// @file
/// The object library as the loop's recognition step (`dsavoid stream
/// --library DIR`): a RecognizeFunction (library/object_pipeline.h) that
/// moves each cluster from W into the camera frame C (x_C = X_WC^-1 x_W),
/// asks the Recognizer there (it works in the sensor's frame, like `fit
/// --library`), and places a recognised entry's envelope in W
/// (X_WC pose_CO) with the entry's preferences.

#include <Eigen/Geometry>

#include "dsavoid/library/object_library.h"
#include "dsavoid/library/object_pipeline.h"
#include "dsavoid/perception/recognition.h"

namespace dsavoid {

/// The recognition step of `library` with `recognizer` (one model per
/// entry, MakeRecognitionModels(library)); both must outlive the function.
/// @throws std::invalid_argument if the recognizer does not have one model
///   per entry or X_WC is not finite.
RecognizeFunction LibraryRecognizeFunction(const ObjectLibrary& library,
                                           const Recognizer& recognizer,
                                           const Eigen::Isometry3d& X_WC);

}  // namespace dsavoid
