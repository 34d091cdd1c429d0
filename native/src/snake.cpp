// Stage 5 of SPEC 4: snake movement (Jung & Kim 2004 with the learned function, thesis
// algorithm 6), refining a closed boundary loop on the mesh.
#include <string>

#include "meshseg/errors.h"
#include "segmentation_internal.h"

namespace meshseg {
namespace {

using detail::MeshTables;

/// Weight of E_ext, the mean of -H over a vertex's edges normalised to [0, 1] (thesis 4.3.2).
constexpr double kExternalWeight = 1.0;
/// Unit of the lengths in E_int, in mean edge lengths (not in the thesis, whose lengths are in
/// each model's own units): 1 - RI 16.2% (fold 1) with lengths on the unit-scale mesh, where
/// E_int is negligible and the snake chases noise in H, 13.4-13.8% for any unit from 2 to 16.
constexpr double kLengthUnitEdges = 4.0;
/// Iterations at most; the snake usually stops earlier, when no vertex moves.
constexpr int kMaxIterations = 200;
/// Rings the snake may move away from its starting loop: it refines a boundary locally and must
/// not slide off a part and contract to nothing (not in the thesis, which runs few iterations).
constexpr int kMaxDriftRings = 4;
/// A move must lower the energy by more than this (no moves back and forth on rounding).
constexpr double kMinEnergyGain = 1e-9;

/// The loop being moved, with what its moves look up.
class Snake {
 public:
  /// rings_ and on_loop_ are the scratch's depth (-1) and on_loop (0), set around the loop
  /// and reset on destruction.
  Snake(const Mesh& mesh, const MeshTables& tables, const VectorXd& external,
        const VertexPath& loop, const SnakeOptions& options, detail::CompletionScratch& scratch)
      : mesh_(mesh), tables_(tables), external_(external), options_(options),
        rings_(scratch.depth), ring_list_(scratch.depth_list), current_(loop),
        on_loop_(scratch.on_loop),
        unit_(kLengthUnitEdges > 0 ? kLengthUnitEdges * tables.mean_edge_length : 1.0) {
    mark_rings();
    for (const int v : current_) on_loop_[v] = 1;
  }
  ~Snake() {
    for (const int v : ring_list_) rings_[v] = -1;
    ring_list_.clear();
    for (const int v : current_) on_loop_[v] = 0;
  }
  Snake(const Snake&) = delete;
  Snake& operator=(const Snake&) = delete;

  /// One pass over the loop; false when no vertex moved.
  bool pass() {
    bool moved = false;
    for (size_t i = 0; i < current_.size(); ++i) moved |= move_vertex(i);
    return moved;
  }
  const VertexPath& loop() const { return current_; }

 private:
  bool adjacent(int u, int v) const { return tables_.edge_between(mesh_, u, v) >= 0; }

  /// Ring distance (edge hops) from the starting loop up to kMaxDriftRings, as ring_depths
  /// gives it; -1 farther away. Breadth first: the list is the queue.
  void mark_rings() {
    const auto& off = mesh_.adjacency_offsets();
    const auto& targets = mesh_.adjacency_targets();
    for (const int v : current_)
      if (rings_[v] < 0) {
        rings_[v] = 0;
        ring_list_.push_back(v);
      }
    for (size_t k = 0; k < ring_list_.size(); ++k) {
      const int v = ring_list_[k];
      if (rings_[v] >= kMaxDriftRings) continue;
      for (int i = off[v]; i < off[v + 1]; ++i)
        if (rings_[targets[i]] < 0) {
          rings_[targets[i]] = rings_[v] + 1;
          ring_list_.push_back(targets[i]);
        }
    }
  }

  double internal(int prev, int v, int next) const {
    const auto& P = mesh_.normalized_positions();
    const Eigen::RowVector3d a = P.row(prev), b = P.row(v), c = P.row(next);
    return (options_.alpha * (b - a).norm() + options_.beta * (c - 2.0 * b + a).norm()) / unit_;
  }

  /// A free vertex joining u and w (a common neighbour not on the loop), least E_ext first.
  int connector(int u, int w, int exclude) const {
    const auto& off = mesh_.adjacency_offsets();
    const auto& targets = mesh_.adjacency_targets();
    int best = -1;
    for (int k = off[u]; k < off[u + 1]; ++k) {
      const int x = targets[k];
      if (x == exclude || x == w || on_loop_[x] || rings_[x] < 0 || !adjacent(x, w)) continue;
      if (best < 0 || external_(x) < external_(best)) best = x;
    }
    return best;
  }

  /// Moves (or drops) the i-th vertex where that lowers the energy; i then indexes the last
  /// vertex of what replaced it (unsigned wrap-around at 0 is undone by the caller's ++i).
  bool move_vertex(size_t& i) {
    const auto& off = mesh_.adjacency_offsets();
    const auto& targets = mesh_.adjacency_targets();
    const size_t n = current_.size();
    const int prev = current_[(i + n - 1) % n], v = current_[i], next = current_[(i + 1) % n];
    double best = internal(prev, v, next) + kExternalWeight * external_(v);
    VertexPath best_replacement;
    // Moving v to a neighbour w keeps the loop a closed edge path when prev and next reach w
    // directly or through one free vertex each (the local re-routing of Jung & Kim 2004).
    for (int k = off[v]; k < off[v + 1]; ++k) {
      const int w = targets[k];
      if (on_loop_[w] || rings_[w] < 0) continue;
      const int left = adjacent(prev, w) ? -2 : connector(prev, w, v);
      const int right = adjacent(w, next) ? -2 : connector(next, w, v);
      if (left == -1 || right == -1 || (left >= 0 && left == right)) continue;
      VertexPath replacement;
      if (left >= 0) replacement.push_back(left);
      replacement.push_back(w);
      if (right >= 0) replacement.push_back(right);
      double ext = 0.0;
      for (const int x : replacement) ext += external_(x);
      const double e = internal(prev, w, next) +
                       kExternalWeight * ext / static_cast<double>(replacement.size());
      if (e < best - kMinEnergyGain) {
        best = e;
        best_replacement = std::move(replacement);
      }
    }
    // Or drop v where prev and next are neighbours: a bump cut short (the loop stays a closed
    // edge path and gets shorter).
    if (n > 3 && adjacent(prev, next)) {
      const auto& P = mesh_.normalized_positions();
      const Eigen::RowVector3d a = P.row(prev), c = P.row(next);
      const double e = options_.alpha * (c - a).norm() / unit_ +
                       kExternalWeight * 0.5 * (external_(prev) + external_(next));
      if (e < best - kMinEnergyGain) {
        on_loop_[v] = 0;
        current_.erase(current_.begin() + static_cast<std::ptrdiff_t>(i));
        --i;  // the next vertex now sits at i
        return true;
      }
    }
    if (best_replacement.empty()) return false;
    on_loop_[v] = 0;
    for (const int x : best_replacement) on_loop_[x] = 1;
    current_.erase(current_.begin() + static_cast<std::ptrdiff_t>(i));
    current_.insert(current_.begin() + static_cast<std::ptrdiff_t>(i), best_replacement.begin(),
                    best_replacement.end());
    i += best_replacement.size() - 1;
    return true;
  }

  const Mesh& mesh_;
  const MeshTables& tables_;
  const VectorXd& external_;
  const SnakeOptions& options_;
  std::vector<int>& rings_;
  std::vector<int>& ring_list_;
  VertexPath current_;
  std::vector<char>& on_loop_;
  const double unit_;
};

}  // namespace

namespace detail {

VertexPath snake(const Mesh& mesh, const MeshTables& tables, const VectorXd& external,
                 const VertexPath& loop, const SnakeOptions& options,
                 CompletionScratch& scratch) {
  const int nv = mesh.num_vertices();
  for (const int v : loop)
    if (v < 0 || v >= nv) throw InvalidInput("snake loop vertex " + std::to_string(v) + " out of range");
  if (loop.size() < 4) return loop;  // a triangle loop has nowhere to go
  Snake s(mesh, tables, external, loop, options, scratch);
  for (int iteration = 0; iteration < kMaxIterations && s.pass(); ++iteration) {
  }
  return s.loop();
}

}  // namespace detail

VertexPath snake(const Mesh& mesh, const VectorXd& H, const VertexPath& loop,
                 const SnakeOptions& options) {
  detail::check_edge_function(mesh, H);
  detail::CompletionScratch scratch(mesh);
  return detail::snake(mesh, detail::MeshTables(mesh), detail::low_edge_function(mesh, H), loop,
                       options, scratch);
}

}  // namespace meshseg
