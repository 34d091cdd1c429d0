#pragma once
/// \file edge_path_distance.h
/// \brief Multi-source Dijkstra along mesh edges (internal to the library): the geodesic
/// distances that motion cuts (skeleton.cpp) and rig weights (rig.cpp) measure inside a part.

#include "meshseg/mesh.h"

#include <functional>
#include <limits>
#include <queue>
#include <utility>
#include <vector>

namespace meshseg {

/// Edge-path distances from seeds. On entry `dist` holds each seed's start distance and infinity
/// elsewhere; a step v -> w is taken only where may_step(v, w) is true; vertices are not expanded
/// beyond `limit`. When `source` is given (one value per vertex, set at the seeds), every vertex
/// reached takes the source of the seed it was reached from.
template <class MayStep>
void edge_path_distances(const Mesh& mesh, std::vector<double>& dist, MayStep may_step,
                         std::vector<int>* source = nullptr,
                         double limit = std::numeric_limits<double>::infinity()) {
  const auto& off = mesh.adjacency_offsets();
  const auto& tgt = mesh.adjacency_targets();
  const MatrixX3d& X = mesh.positions();
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  for (int v = 0; v < static_cast<int>(dist.size()); ++v)
    if (dist[v] < std::numeric_limits<double>::infinity()) queue.emplace(dist[v], v);
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > dist[v] || d > limit) continue;
    for (int i = off[v]; i < off[v + 1]; ++i) {
      const int w = tgt[i];
      if (!may_step(v, w)) continue;
      const double nd = d + (X.row(v) - X.row(w)).norm();
      if (nd < dist[w]) {
        dist[w] = nd;
        if (source) (*source)[w] = (*source)[v];
        queue.emplace(nd, w);
      }
    }
  }
}

}  // namespace meshseg
