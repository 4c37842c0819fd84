#pragma once
/// @file
/// Union-find over the integers 0..n-1 (path halving, no ranks): the
/// connected components of a mesh (SplitComponents, mesh_topology.h), the
/// faces of a convex hull from its coplanar triangles (perception's
/// ComputeConvexHull), the planar regions of organized segmentation.

#include <algorithm>
#include <cstddef>
#include <numeric>
#include <vector>

namespace dsavoid {

/// Disjoint sets of 0..n-1, each element at first a set of its own. Which
/// element is a set's root depends only on the joins made, never on the
/// Find calls between them (path halving shortens paths, it keeps roots).
class DisjointSets {
 public:
  /// n sets {0}, ..., {n-1} (n >= 0).
  explicit DisjointSets(int n) : parent_(static_cast<std::size_t>(n)) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }

  /// The root of i's set (0 <= i < n), halving the path on the way.
  int Find(int i) {
    while (parent_[i] != i) {
      parent_[i] = parent_[parent_[i]];
      i = parent_[i];
    }
    return i;
  }

  /// Joins the sets of a and b: the root of b's set becomes the root of
  /// both (nothing changes if they are one set already).
  void Join(int a, int b) {
    const int root_b = Find(b);
    parent_[Find(a)] = root_b;
  }

  /// Joins the sets of a and b under the smaller of their two roots: the
  /// root of a set is then its smallest element, whatever the order of the
  /// joins.
  void JoinUnderSmallerRoot(int a, int b) {
    const int root_a = Find(a);
    const int root_b = Find(b);
    parent_[std::max(root_a, root_b)] = std::min(root_a, root_b);
  }

 private:
  std::vector<int> parent_;
};

}  // namespace dsavoid
