#include "dsavoid/io/field_io.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <new>
#include <stdexcept>
#include <utility>

#include "dsavoid/io/input_error.h"
#include "dsavoid/io/text_file.h"
#include "io/field_table.h"

namespace dsavoid {
namespace {

constexpr std::size_t kHugePage = std::size_t{2} << 20;
// Below this a buffer takes ordinary pages (a huge page would cost its
// 2 MiB of zeroing for a small table).
constexpr std::size_t kHugePageThreshold = std::size_t{1} << 20;

std::size_t RoundUp(std::size_t bytes, std::size_t to) {
  return (bytes + to - 1) / to * to;
}

}  // namespace

void* MapLargeMemory(std::size_t bytes, std::size_t* mapped_bytes) {
  *mapped_bytes = 0;
  if (bytes == 0) return nullptr;
  const bool huge = bytes >= kHugePageThreshold;
  const std::size_t page = static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
  const std::size_t length = RoundUp(bytes, huge ? kHugePage : page);
  // Over-map by one huge page and cut the unaligned ends off.
  const std::size_t over = length + (huge ? kHugePage : 0);
  void* mapped = ::mmap(nullptr, over, PROT_READ | PROT_WRITE,
                        MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (mapped == MAP_FAILED) throw std::bad_alloc();
  char* begin = static_cast<char*>(mapped);
  if (huge) {
    const auto address = reinterpret_cast<std::uintptr_t>(begin);
    char* aligned = begin + (RoundUp(address, kHugePage) - address);
    if (aligned > begin) ::munmap(begin, aligned - begin);
    char* const end = aligned + length;
    char* const mapped_end = begin + over;
    if (mapped_end > end) ::munmap(end, mapped_end - end);
    begin = aligned;
    // Advice only: without transparent huge pages the memory still works.
    ::madvise(begin, length, MADV_HUGEPAGE);
  }
  *mapped_bytes = length;
  return begin;
}

void UnmapLargeMemory(void* memory, std::size_t mapped_bytes) {
  if (memory != nullptr) ::munmap(memory, mapped_bytes);
}

LargeBuffer ReadFileIntoLargeBuffer(const std::string& path,
                                    std::uint64_t max_bytes) {
  const std::uint64_t size = RegularFileSize(path);
  if (size > max_bytes) {
    throw InputError(
        path, kWholeFile,
        "cannot read: larger than " + std::to_string(max_bytes >> 20) + " MiB");
  }
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    throw InputError(path, kWholeFile,
                     std::string("cannot read: ") + std::strerror(errno));
  }
  // One byte more than the size stat gave, to see whether the file grew.
  LargeBuffer buffer(static_cast<std::size_t>(size) + 1);
  std::size_t have = 0;
  while (have < buffer.size()) {
    const ssize_t got = ::read(fd, buffer.data() + have, buffer.size() - have);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) {
      const std::string reason = std::strerror(errno);
      ::close(fd);
      throw InputError(path, kWholeFile, "cannot read: " + reason);
    }
    if (got == 0) break;
    have += static_cast<std::size_t>(got);
  }
  ::close(fd);
  if (have != size) {
    throw InputError(path, kWholeFile,
                     "cannot read: the file changed while it was read");
  }
  buffer.Shrink(have);
  return buffer;
}

FieldTable::FieldTable(int dimension, Eigen::Index size)
    : dimension_(dimension), size_(size) {
  if (dimension < 1 || size < 0) {
    throw std::invalid_argument(
        "FieldTable: dimension must be >= 1 and size >= 0, got " +
        std::to_string(dimension) + " and " + std::to_string(size));
  }
  const std::size_t bytes = static_cast<std::size_t>(size) *
                            static_cast<std::size_t>(stride()) * sizeof(double);
  mapping_ = MapLargeMemory(bytes, &mapping_bytes_);
  data_ = static_cast<double*>(mapping_);
}

FieldTable::FieldTable(FieldTable&& other) noexcept {
  *this = std::move(other);
}

FieldTable& FieldTable::operator=(FieldTable&& other) noexcept {
  if (this != &other) {
    Release();
    dimension_ = std::exchange(other.dimension_, 0);
    size_ = std::exchange(other.size_, 0);
    data_ = std::exchange(other.data_, nullptr);
    mapping_ = std::exchange(other.mapping_, nullptr);
    mapping_bytes_ = std::exchange(other.mapping_bytes_, 0);
  }
  return *this;
}

FieldTable::~FieldTable() { Release(); }

void FieldTable::Release() {
  UnmapLargeMemory(mapping_, mapping_bytes_);
  mapping_ = nullptr;
  data_ = nullptr;
}

void FieldTable::Shrink(Eigen::Index size) {
  if (size < 0 || size > size_) {
    throw std::invalid_argument("FieldTable::Shrink: size must be in [0, " +
                                std::to_string(size_) + "], got " +
                                std::to_string(size));
  }
  size_ = size;
}

}  // namespace dsavoid
