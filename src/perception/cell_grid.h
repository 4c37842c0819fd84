#pragma once
// A uniform grid of cubic cells over a point set (private to the perception
// stage): the exact neighbour searches of the statistical outlier removal
// (outlier_removal.cc), of recognition (recognition.cc) and of the rays
// across depth steps of a decomposed view (convex_decomposition.cc, on the
// unit-depth plane). A point set spans at most 2^21 cells per axis.

#include <algorithm>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace dsavoid {
namespace internal {

// Points bucketed into cubic cells of edge h: an open-addressing hash from
// cell to the range of its points in `order`.
class CellGrid {
 public:
  CellGrid(const std::vector<Eigen::Vector3f>& points, double h)
      : points_(points), h_(h) {
    lo_ = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
    for (const Eigen::Vector3f& p : points)
      lo_ = lo_.cwiseMin(p.cast<double>());
    const std::size_t n = points.size();
    std::vector<std::pair<std::uint64_t, int>> keyed(n);
    for (std::size_t i = 0; i < n; ++i) {
      keyed[i] = {Key(Cell(points[i])), static_cast<int>(i)};
    }
    std::sort(keyed.begin(), keyed.end());
    order_.resize(n);
    std::size_t distinct = 0;
    for (std::size_t i = 0; i < n; ++i) {
      order_[i] = keyed[i].second;
      if (i == 0 || keyed[i].first != keyed[i - 1].first) ++distinct;
    }
    std::size_t size = 16;
    while (size < 2 * distinct) size *= 2;
    mask_ = size - 1;
    slots_.assign(size, Slot{});
    for (std::size_t i = 0; i < n;) {
      std::size_t j = i;
      while (j < n && keyed[j].first == keyed[i].first) ++j;
      Insert(keyed[i].first, static_cast<int>(i), static_cast<int>(j));
      i = j;
    }
    occupied_ = distinct;
  }

  std::size_t occupied() const { return occupied_; }
  double h() const { return h_; }

  // The cell of p; coordinates are clamped to [-1, 2^21] so that far
  // query points fall into an empty cell instead of overflowing.
  Eigen::Vector3i Cell(const Eigen::Vector3f& p) const {
    const Eigen::Vector3d c = ((p.cast<double>() - lo_) / h_)
                                  .array()
                                  .floor()
                                  .max(-1.0)
                                  .min(static_cast<double>(kMask21) + 1.0);
    return c.cast<int>();
  }

  // Calls visit(cell, first, last) for every occupied cell, with the
  // range of its point indices.
  template <typename Visit>
  void ForEachCell(const Visit& visit) const {
    for (const Slot& slot : slots_) {
      if (slot.begin < 0) continue;
      const Eigen::Vector3i cell(static_cast<int>(slot.key >> 42),
                                 static_cast<int>((slot.key >> 21) & kMask21),
                                 static_cast<int>(slot.key & kMask21));
      visit(cell, order_.data() + slot.begin, order_.data() + slot.end);
    }
  }

  // Calls visit(index) for every point of cell c.
  // Cells outside [0, 2^21) on an axis hold no point.
  template <typename Visit>
  void ForEachIn(const Eigen::Vector3i& c, const Visit& visit) const {
    if ((c.array() < 0).any() || (c.array() > static_cast<int>(kMask21)).any())
      return;
    const std::uint64_t key = Key(c);
    for (std::size_t s = Hash(key) & mask_;; s = (s + 1) & mask_) {
      const Slot& slot = slots_[s];
      if (slot.begin < 0) return;
      if (slot.key == key) {
        for (int i = slot.begin; i < slot.end; ++i) visit(order_[i]);
        return;
      }
    }
  }

 private:
  static constexpr std::uint64_t kMask21 = (std::uint64_t{1} << 21) - 1;

  struct Slot {
    std::uint64_t key = 0;
    int begin = -1;
    int end = -1;
  };

  // 21 bits per axis (cells are non-negative; the grid spans at most 2^21
  // cells per axis, see StatisticalInliers).
  static std::uint64_t Key(const Eigen::Vector3i& c) {
    return (static_cast<std::uint64_t>(c.x()) << 42) |
           (static_cast<std::uint64_t>(c.y()) << 21) |
           static_cast<std::uint64_t>(c.z());
  }
  static std::uint64_t Hash(std::uint64_t key) {
    key ^= key >> 33;
    key *= 0xff51afd7ed558ccdULL;
    key ^= key >> 33;
    return key;
  }
  void Insert(std::uint64_t key, int begin, int end) {
    for (std::size_t s = Hash(key) & mask_;; s = (s + 1) & mask_) {
      if (slots_[s].begin < 0) {
        slots_[s] = Slot{key, begin, end};
        return;
      }
    }
  }

  const std::vector<Eigen::Vector3f>& points_;
  double h_;
  Eigen::Vector3d lo_;
  std::vector<int> order_;
  std::vector<Slot> slots_;
  std::size_t mask_ = 0;
  std::size_t occupied_ = 0;
};

}  // namespace internal
}  // namespace dsavoid
