#include "dsavoid/io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <string>
#include <system_error>
#include <thread>
#include <utility>

#include "dsavoid/io/input_error.h"

namespace dsavoid {
namespace {

std::string ErrnoText() { return std::strerror(errno); }

// The folder and file name parts of `path` ("" folder for a bare name).
void SplitPath(const std::string& path, std::string* folder,
               std::string* name) {
  const size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) {
    folder->clear();
    *name = path;
  } else {
    *folder = path.substr(0, slash + 1);
    *name = path.substr(slash + 1);
  }
}

// The stream `path` names, or null.
std::FILE* StandardStream(const std::string& path) {
  if (path == "-" || path == "/dev/stdout") return stdout;
  if (path == "/dev/stderr") return stderr;
  return nullptr;
}

// Bytes between starts of the disk writes (sync_file_range), and between
// background flushes (fdatasync), of a large output.
constexpr size_t kWritebackBytes = size_t{2} << 20;
constexpr size_t kSyncBytes = size_t{8} << 20;

}  // namespace

// fdatasync(fd) on a thread of its own whenever asked, one at a time (a
// request during a flush makes one more flush after it), so the writer never
// waits for the disk before Commit. On this machine the disk's flush of 37
// MB written in a burst took 23-32 ms in Commit's fsync; flushed in 8 MiB
// steps meanwhile, the last fsync takes 3-8 ms.
class AtomicFile::Syncer {
 public:
  // Throws std::system_error if the thread cannot be started.
  explicit Syncer(int fd) : fd_(fd), thread_([this] { Run(); }) {}
  Syncer(const Syncer&) = delete;
  Syncer& operator=(const Syncer&) = delete;
  ~Syncer() { Stop(); }

  void Request() {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      requested_ = true;
    }
    wake_.notify_one();
  }

  // Waits for the flush in progress (no further one) and returns the errno
  // of the first flush that failed, 0 if none did. fdatasync reports a
  // write error once per open file, so an error seen here would be missed
  // by Commit's fsync.
  int Stop() {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_one();
    if (thread_.joinable()) thread_.join();
    return error_;
  }

 private:
  void Run() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      wake_.wait(lock, [this] { return requested_ || stop_; });
      if (stop_) return;
      requested_ = false;
      lock.unlock();
      const int error = ::fdatasync(fd_) == 0 ? 0 : errno;
      lock.lock();
      if (error != 0 && error_ == 0) error_ = error;
    }
  }

  const int fd_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool requested_ = false;
  bool stop_ = false;
  int error_ = 0;
  std::thread thread_;  // last: starts once the members above exist
};

bool IsStandardStream(const std::string& path) {
  return StandardStream(path) != nullptr;
}

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  stream_ = StandardStream(path_);
  if (stream_ != nullptr) return;
  std::string folder, name;
  SplitPath(path_, &folder, &name);
  if (name.empty() || name == "." || name == "..") {
    throw InputError(path_, kWholeFile, "cannot create: not a file name");
  }
  struct stat info;
  if (::stat(path_.c_str(), &info) == 0) {
    if (S_ISDIR(info.st_mode)) {
      throw InputError(path_, kWholeFile, "cannot create: is a directory");
    }
    // Renaming over a device or pipe would replace it, not write to it.
    if (!S_ISREG(info.st_mode)) {
      throw InputError(path_, kWholeFile,
                       "cannot create: exists and is not a regular file");
    }
  }
  // A fresh name, created exclusively with open()'s normal permissions
  // (mkstemp would make it 0600, and changing the umask is process-wide).
  static std::atomic<unsigned> counter{0};
  for (int attempt = 0; attempt < 100 && fd_ < 0; ++attempt) {
    const auto stamp = static_cast<unsigned long long>(
        std::chrono::steady_clock::now().time_since_epoch().count());
    temp_path_ = folder + "." + name + ".tmp." + std::to_string(::getpid()) +
                 "." + std::to_string(counter++) + "." +
                 std::to_string(stamp % 1000000);
    fd_ = ::open(temp_path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC,
                 0666);
    if (fd_ < 0 && errno != EEXIST) break;
  }
  if (fd_ < 0) {
    const std::string reason = ErrnoText();
    temp_path_.clear();
    throw InputError(path_, kWholeFile, "cannot create: " + reason);
  }
}

AtomicFile::~AtomicFile() { Discard(); }

int AtomicFile::StopSyncer() {
  if (syncer_ == nullptr) return 0;
  const int error = syncer_->Stop();
  syncer_.reset();
  return error;
}

void AtomicFile::Discard() {
  StopSyncer();  // before the descriptor goes
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  if (!temp_path_.empty()) {
    ::unlink(temp_path_.c_str());
    temp_path_.clear();
  }
}

void AtomicFile::Write(const std::string& data) {
  Write(data.data(), data.size());
}

void AtomicFile::Write(const char* data, size_t size) {
  if (stream_ != nullptr) {
    if (committed_) {
      throw InputError(path_, kWholeFile, "cannot write: already committed");
    }
    stream_data_.append(data, size);
    return;
  }
  if (fd_ < 0) {
    throw InputError(path_, kWholeFile, "cannot write: file already closed");
  }
  const char* cursor = data;
  size_t left = size;
  while (left > 0) {
    const ssize_t written = ::write(fd_, cursor, left);
    if (written < 0) {
      if (errno == EINTR) continue;
      const std::string reason = ErrnoText();
      Discard();
      throw InputError(path_, kWholeFile, "cannot write: " + reason);
    }
    cursor += written;
    left -= static_cast<size_t>(written);
  }
  written_ += size;
  // Large outputs: start the disk writes of every 2 MiB written so far
  // now (asynchronous, SYNC_FILE_RANGE_WRITE only), while the caller
  // computes the rest, instead of all of them in Commit's fsync (37 MB of
  // CSV: 40-70 ms of waiting on this machine). Advice only: errors are left
  // to fsync.
  if (written_ - writeback_started_ >= kWritebackBytes) {
    ::sync_file_range(fd_, static_cast<off_t>(writeback_started_),
                      static_cast<off_t>(written_ - writeback_started_),
                      SYNC_FILE_RANGE_WRITE);
    writeback_started_ = written_;
  }
  // And flush them in the background (Syncer): the disk's flush is then
  // spread over the writing, not all in Commit.
  if (written_ - sync_requested_ >= kSyncBytes) {
    sync_requested_ = written_;
    if (syncer_ == nullptr) {
      try {
        syncer_ = std::make_unique<Syncer>(fd_);
      } catch (const std::system_error&) {
        // No thread now: Commit's fsync flushes what this one would have.
        return;
      }
    }
    syncer_->Request();
  }
}

void AtomicFile::Commit() {
  if (stream_ != nullptr) {
    if (committed_) {
      throw InputError(path_, kWholeFile, "cannot write: already committed");
    }
    committed_ = true;
    const std::string data = std::move(stream_data_);
    stream_data_.clear();
    if (std::fwrite(data.data(), 1, data.size(), stream_) != data.size() ||
        std::fflush(stream_) != 0) {
      throw InputError(path_ == "-" ? "(stdout)" : path_, kWholeFile,
                       "cannot write: " + ErrnoText());
    }
    return;
  }
  if (fd_ < 0) {
    throw InputError(path_, kWholeFile, "cannot write: file already closed");
  }
  const int background_error = StopSyncer();
  const bool synced = background_error == 0 && ::fsync(fd_) == 0;
  std::string reason = background_error != 0 ? std::strerror(background_error)
                       : synced              ? ""
                                             : ErrnoText();
  const bool closed = ::close(fd_) == 0;
  if (synced && !closed) reason = ErrnoText();
  fd_ = -1;
  if (!synced || !closed) {
    Discard();
    throw InputError(path_, kWholeFile, "cannot write: " + reason);
  }
  if (::rename(temp_path_.c_str(), path_.c_str()) != 0) {
    const std::string reason = ErrnoText();
    Discard();
    throw InputError(path_, kWholeFile, "cannot write: " + reason);
  }
  temp_path_.clear();
}

void WriteFileAtomically(const std::string& path, const std::string& contents) {
  AtomicFile file(path);
  file.Write(contents);
  file.Commit();
}

}  // namespace dsavoid
