#pragma once
/// \file surface_ball.h
/// \brief The vertices of a fixed surface radius around a point (features in surface units):
/// a breadth-first search over mesh edges from seed vertices that keeps a vertex when it lies
/// within `radius` of the centre or within `min_rings` rings of the seeds. The rings keep a
/// coarse mesh's neighbourhood what it was (its edges are longer than the radius); the radius
/// makes a fine mesh's neighbourhood cover the same surface however finely it is sampled.

#include "meshseg/mesh.h"

#include <initializer_list>
#include <vector>

namespace meshseg::detail {

/// Per-thread search state: a stamp per vertex instead of clearing a visited array per search.
struct BallScratch {
  std::vector<int> stamp;
  std::vector<int> queue;  ///< the vertices found, seeds first, in breadth-first order
  int current = 0;
  explicit BallScratch(int num_vertices = 0) : stamp(num_vertices, -1) {}
};

/// Fills scratch.queue with the seeds and every vertex reached from them through kept vertices
/// that lies within `radius` of `center` (positions P) or within `min_rings` rings.
inline void collect_ball(const Mesh& mesh, const MatrixX3d& P, std::initializer_list<int> seeds,
                         const Eigen::Vector3d& center, double radius, int min_rings,
                         BallScratch& scratch) {
  const std::vector<int>& offsets = mesh.adjacency_offsets();
  const std::vector<int>& targets = mesh.adjacency_targets();
  const int stamp = ++scratch.current;
  scratch.queue.clear();
  for (const int s : seeds)
    if (scratch.stamp[s] != stamp) {
      scratch.stamp[s] = stamp;
      scratch.queue.push_back(s);
    }
  const double radius2 = radius * radius;
  std::size_t ring_begin = 0;
  for (int ring = 0; ring_begin < scratch.queue.size(); ++ring) {
    const std::size_t ring_end = scratch.queue.size();
    for (std::size_t q = ring_begin; q < ring_end; ++q) {
      const int w = scratch.queue[q];
      for (int i = offsets[w]; i < offsets[w + 1]; ++i) {
        const int x = targets[i];
        if (scratch.stamp[x] == stamp) continue;
        if (ring >= min_rings && (P.row(x).transpose() - center).squaredNorm() > radius2) continue;
        scratch.stamp[x] = stamp;
        scratch.queue.push_back(x);
      }
    }
    ring_begin = ring_end;
  }
}

}  // namespace meshseg::detail
