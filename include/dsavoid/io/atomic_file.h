#pragma once
/// @file
/// Output files that are either complete or absent: data is written to a
/// temporary file in the destination's folder and renamed over the
/// destination only when complete (rename is atomic within one file system),
/// so a failure never leaves a partial file and never touches an existing
/// one.
///
/// Durability: Commit flushes the data to the disk (fsync) before the
/// rename, the standard order, so after a crash `path` holds either the old
/// file or the complete new one, on any file system. Large outputs do not
/// wait for all of it there: every 2 MiB written the disk writes are started
/// (sync_file_range), and every 8 MiB a background thread flushes what was
/// written so far (fdatasync), while the caller computes and writes the
/// rest; Commit's fsync is left the tail (docs/performance.md, "`dsavoid
/// field` end to end").
///
/// The standard streams are outputs too: `-` and `/dev/stdout` name stdout,
/// `/dev/stderr` stderr (IsStandardStream). Their data is held in memory
/// and written to the stream at Commit, so a failed command prints nothing
/// of an output it did not complete.

#include <cstddef>
#include <cstdio>
#include <memory>
#include <string>

namespace dsavoid {

/// True for the paths that name a standard stream: `-` and `/dev/stdout`
/// (stdout), `/dev/stderr` (stderr).
bool IsStandardStream(const std::string& path);

/// An output file being written. Use:
///
///   AtomicFile file(path);   // creates <folder>/.<name>.tmp.XXXXXX
///   file.Write(text);        // any number of times
///   file.Commit();           // flush, close, rename over `path`
///
/// If Commit is not reached (an exception, an early return), the destructor
/// removes the temporary file and `path` is left as it was. For a standard
/// stream (IsStandardStream), Write keeps the data in memory and Commit
/// writes it to the stream; nothing is written without Commit.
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
  /// Write of `size` bytes at `data`.
  void Write(const char* data, size_t size);

  /// Makes the file appear at `path` with everything written so far.
  /// @throws InputError if flushing or renaming fails (the temporary file is
  ///   removed, `path` untouched).
  void Commit();

 private:
  class Syncer;

  void Discard();
  // Stops the background flushes; the errno of the first one that failed,
  // 0 if none did.
  int StopSyncer();

  std::string path_;
  std::string temp_path_;
  int fd_ = -1;
  // Bytes written to fd_, and the part of them whose writeback to the disk
  // was started (see Write).
  std::size_t written_ = 0;
  std::size_t writeback_started_ = 0;
  // The background flushes (fdatasync) of a large output, started at its
  // first 8 MiB; the bytes written when the last one was asked for.
  std::unique_ptr<Syncer> syncer_;
  std::size_t sync_requested_ = 0;
  // The standard stream `path_` names (stdout or stderr), or null for a
  // file; its data waits in `stream_data_` until Commit.
  std::FILE* stream_ = nullptr;
  std::string stream_data_;
  bool committed_ = false;
};

/// Writes `contents` to `path` through an AtomicFile.
/// @throws InputError as AtomicFile.
void WriteFileAtomically(const std::string& path, const std::string& contents);

}  // namespace dsavoid
