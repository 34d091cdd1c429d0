#pragma once
/// \file union_find.h
/// \brief Disjoint sets over 0 .. n-1 with path halving; the root of a set is its smallest
/// element, so results do not depend on the order of the unions. Internal to the library.

#include <algorithm>
#include <numeric>
#include <vector>

namespace meshseg {

class UnionFind {
 public:
  explicit UnionFind(int n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }

  int find(int x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }

  /// Joins the sets of a and b; false when they were one set already.
  bool unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a == b) return false;
    parent_[std::max(a, b)] = std::min(a, b);
    return true;
  }

 private:
  std::vector<int> parent_;
};

}  // namespace meshseg
