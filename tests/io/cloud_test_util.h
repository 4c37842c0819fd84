#pragma once
// Helpers of the point cloud and mesh reader tests (their scratch folder
// is common/temp_dir.h): byte-exact fixture files, little-endian packing, the
// shared data folder.

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "common/shared_data.h"
#include "common/temp_dir.h"

namespace dsavoid {
namespace testing_util {

/// Appends the little-endian bytes of `value`.
template <typename T>
void Put(T value, std::string* out) {
  unsigned char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out->append(reinterpret_cast<const char*>(bytes), sizeof(T));
}

/// Appends the big-endian bytes of `value`.
template <typename T>
void PutBigEndian(T value, std::string* out) {
  unsigned char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  for (std::size_t i = sizeof(T); i > 0; --i) {
    out->push_back(static_cast<char>(bytes[i - 1]));
  }
}

}  // namespace testing_util
}  // namespace dsavoid
