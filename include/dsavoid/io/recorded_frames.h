#pragma once
/// @file
/// The frames of a recorded depth sequence: a folder of PCD files, one per
/// frame, and the time of each (`dsavoid stream --replay DIR`).

#include <string>
#include <vector>

namespace dsavoid {

/// One recorded frame: its file and its time.
struct RecordedFrame {
  /// The PCD file (the folder joined with the file name).
  std::string path;
  /// Seconds since the first frame (0 for the first).
  double time_s = 0.0;
};

/// The `.pcd` files (extension in any case; regular files or links to
/// them) of `dir`, sorted by name. Times come from the names when every
/// name holds a timestamp in ISO 8601 basic form, date `T` time with
/// optional fraction, e.g. `frame_20121214T142255.814212.pcd` (UTC is
/// assumed; seconds since the first frame's stamp); otherwise frame k is at
/// k / rate_hz.
/// @throws std::invalid_argument naming `dir` if it is missing or not a
///   directory, holds no `.pcd` file, if rate_hz is not finite and > 0, or
///   if the timestamps of the names are not strictly increasing in name
///   order (naming the two files).
std::vector<RecordedFrame> ListRecordedFrames(const std::string& dir,
                                              double rate_hz);

}  // namespace dsavoid
