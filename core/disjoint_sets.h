#pragma once
/// \file
/// \brief Union–find over 0..n−1 with path halving: the one implementation behind connected
/// components of meshes (mesh/measures.h), non-manifold vertex checks (mesh/check.h) and
/// bone-heat components (rig/weights.h).

#include <numeric>
#include <vector>

namespace artimate {

class DisjointSets {
public:
  explicit DisjointSets(int n = 0) { reset(n); }

  /// \brief n singletons 0..n−1.
  void reset(int n) {
    parent_.resize(static_cast<std::size_t>(n));
    std::iota(parent_.begin(), parent_.end(), 0);
  }

  /// \brief The representative of x's set.
  int find(int x) {
    while (parent_[static_cast<std::size_t>(x)] != x) {
      // Path halving keeps the trees shallow.
      parent_[static_cast<std::size_t>(x)] =
          parent_[static_cast<std::size_t>(parent_[static_cast<std::size_t>(x)])];
      x = parent_[static_cast<std::size_t>(x)];
    }
    return x;
  }

  /// \brief Merges the sets of a and b; the representative of a's set stays.
  /// \returns true if they were different sets
  bool unite(int a, int b) {
    const int ra = find(a), rb = find(b);
    if (ra == rb) {
      return false;
    }
    parent_[static_cast<std::size_t>(rb)] = ra;
    return true;
  }

  int size() const { return static_cast<int>(parent_.size()); }

private:
  std::vector<int> parent_;
};

} // namespace artimate
