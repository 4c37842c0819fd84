#pragma once
/// @file
/// Output files that are either complete or absent: data is written to a
/// temporary file in the destination's folder and renamed over the
/// destination only when complete (rename is atomic within one file system),
/// so a failure never leaves a partial file and never touches an existing
/// one.

#include <string>

namespace dsavoid {

/// An output file being written. Use:
///
///   AtomicFile file(path);   // creates <folder>/.<name>.tmp.XXXXXX
///   file.Write(text);        // any number of times
///   file.Commit();           // flush, close, rename over `path`
///
/// If Commit is not reached (an exception, an early return), the destructor
/// removes the temporary file and `path` is left as it was.
class AtomicFile {
 public:
  /// @throws InputError `<path>: (file): cannot create: <reason>` if the
  ///   temporary file cannot be created (missing folder, no permission).
  explicit AtomicFile(std::string path);
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile();

  const std::string& path() const { return path_; }

  /// Appends `data`.
  /// @throws InputError if the write fails (e.g. disk full).
  void Write(const std::string& data);

  /// Makes the file appear at `path` with everything written so far.
  /// @throws InputError if flushing or renaming fails (the temporary file is
  ///   removed, `path` untouched).
  void Commit();

 private:
  void Discard();

  std::string path_;
  std::string temp_path_;
  int fd_ = -1;
};

/// Writes `contents` to `path` through an AtomicFile.
/// @throws InputError as AtomicFile.
void WriteFileAtomically(const std::string& path, const std::string& contents);

}  // namespace dsavoid
