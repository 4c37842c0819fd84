#pragma once
// Internals shared by the writers and readers of the `dsavoid field` table
// (csv.cc, npy.cc, field_io.cc): the size check, and memory mapped from the
// OS with transparent huge pages for the large buffers.

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Core>

namespace dsavoid {

// Throws std::invalid_argument `<caller>: points, nominal, modulated must be
// d x N and gamma_min N` unless the sizes agree.
inline void CheckFieldTable(const char* caller, const Eigen::MatrixXd& points,
                            const Eigen::MatrixXd& nominal,
                            const Eigen::MatrixXd& modulated,
                            const Eigen::VectorXd& gamma_min) {
  const Eigen::Index d = points.rows();
  const Eigen::Index n = points.cols();
  if (nominal.rows() != d || nominal.cols() != n || modulated.rows() != d ||
      modulated.cols() != n || gamma_min.size() != n) {
    throw std::invalid_argument(
        std::string(caller) +
        ": points, nominal, modulated must be d x N and gamma_min N");
  }
}

// At least `bytes` of fresh anonymous memory, its start aligned to 2 MiB
// and transparent huge pages requested (madvise) when it is 1 MiB or more;
// *mapped_bytes receives the length to give UnmapLargeMemory. Null for 0
// bytes. Pages are not touched here.
// Throws std::bad_alloc if the memory cannot be mapped.
void* MapLargeMemory(std::size_t bytes, std::size_t* mapped_bytes);
void UnmapLargeMemory(void* memory, std::size_t mapped_bytes);

// A byte buffer in MapLargeMemory's memory (contents unspecified).
class LargeBuffer {
 public:
  LargeBuffer() = default;
  explicit LargeBuffer(std::size_t bytes)
      : data_(static_cast<char*>(MapLargeMemory(bytes, &mapped_))),
        size_(bytes) {}
  LargeBuffer(LargeBuffer&& other) noexcept { *this = std::move(other); }
  LargeBuffer& operator=(LargeBuffer&& other) noexcept {
    if (this != &other) {
      UnmapLargeMemory(data_, mapped_);
      data_ = other.data_;
      size_ = other.size_;
      mapped_ = other.mapped_;
      other.data_ = nullptr;
      other.size_ = other.mapped_ = 0;
    }
    return *this;
  }
  LargeBuffer(const LargeBuffer&) = delete;
  LargeBuffer& operator=(const LargeBuffer&) = delete;
  ~LargeBuffer() { UnmapLargeMemory(data_, mapped_); }

  char* data() { return data_; }
  const char* data() const { return data_; }
  std::size_t size() const { return size_; }
  // Keeps the first `size` bytes (size <= size()).
  void Shrink(std::size_t size) { size_ = size < size_ ? size : size_; }

 private:
  char* data_ = nullptr;
  std::size_t size_ = 0;
  std::size_t mapped_ = 0;
};

// The whole regular file `path` (at most `max_bytes`), read with one read
// into a LargeBuffer.
// Throws InputError `<path>: (file): cannot read: <reason>` as
// ReadTextFile does (missing, a directory or device, larger than
// max_bytes, unreadable, changed while read).
LargeBuffer ReadFileIntoLargeBuffer(const std::string& path,
                                    std::uint64_t max_bytes);

}  // namespace dsavoid
