#include "meshseg/skeleton.h"

#include "edge_path_distance.h"

#include "kabsch.h"
#include "union_find.h"
#include "meshseg/errors.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <queue>
#include <sstream>
#include <utility>

namespace meshseg {
namespace {

using LabelPair = std::pair<int, int>;

LabelPair ordered(int a, int b) { return {std::min(a, b), std::max(a, b)}; }

void check_face_labels(const Mesh& mesh, const VectorXi& face_labels) {
  if (face_labels.size() != mesh.num_faces())
    throw InvalidInput("face_labels must have one label per face (" +
                       std::to_string(mesh.num_faces()) + "), got " +
                       std::to_string(face_labels.size()));
  if (face_labels.size() && face_labels.minCoeff() < 0)
    throw InvalidInput("face_labels has a negative label");
}

double edge_length(const Mesh& mesh, int e) {
  return (mesh.positions().row(mesh.edges()(e, 0)) - mesh.positions().row(mesh.edges()(e, 1)))
      .norm();
}

/// Face areas in input units.
VectorXd input_face_areas(const Mesh& mesh) {
  return mesh.face_areas() * (mesh.scale() * mesh.scale());
}

/// Border length (input units) between every pair of different labels that touch.
std::map<LabelPair, double> border_lengths(const Mesh& mesh, const std::vector<int>& label) {
  std::map<LabelPair, double> border;
  for (int e = 0; e < mesh.num_edges(); ++e) {
    const auto [f0, f1] = mesh.edge_faces(e);
    if (f1 < 0 || label[f0] == label[f1]) continue;
    border[ordered(label[f0], label[f1])] += edge_length(mesh, e);
  }
  return border;
}

/// Vertex label: the label of the largest area among the vertex's faces (ties: smaller label).
/// Vertex labels of face labels; a vertex that no face uses joins segment 0.
VectorXi vertex_labels_of(const Mesh& mesh, const VectorXi& face_labels) {
  VectorXi out = vertex_labels_of_faces(mesh, face_labels);
  for (Eigen::Index v = 0; v < out.size(); ++v)
    if (out(v) < 0) out(v) = 0;
  return out;
}

/// Labels renumbered 0.. by decreasing area, a vertex that no face uses in segment 0.
Labels renumbered(const Mesh& mesh, const std::vector<int>& label) {
  Labels out = labels_by_area(mesh, label);
  for (Eigen::Index v = 0; v < out.vertex_labels.size(); ++v)
    if (out.vertex_labels(v) < 0) out.vertex_labels(v) = 0;
  return out;
}

}  // namespace

Labels merge_segments(const Mesh& reference, const Eigen::Ref<const FrameMatrix>& frames,
                      const VectorXi& face_labels, const SegmentMergeOptions& options) {
  check_face_labels(reference, face_labels);
  validate_frames(frames, reference.num_vertices());
  if (!(options.min_area_fraction >= 0.0 && options.min_area_fraction < 1.0))
    throw InvalidInput("min_area_fraction must be in [0, 1)");
  if (!(options.rigid_tolerance >= 0.0) || !std::isfinite(options.rigid_tolerance))
    throw InvalidInput("rigid_tolerance must be >= 0");
  const int nf = reference.num_faces();
  std::vector<int> label(face_labels.data(), face_labels.data() + nf);
  const VectorXd& A = reference.face_areas();
  const double total = A.sum();

  // 1. Small segments into the neighbour with the longest common border, smallest first.
  for (;;) {
    const int n = *std::max_element(label.begin(), label.end()) + 1;
    std::vector<double> area(n, 0.0);
    for (int f = 0; f < nf; ++f) area[label[f]] += A(f);
    const auto border = border_lengths(reference, label);
    int smallest = -1;
    for (int l = 0; l < n; ++l)
      if (area[l] > 0.0 && area[l] < options.min_area_fraction * total &&
          (smallest < 0 || area[l] < area[smallest])) {
        // Only a segment that has a neighbour can be merged.
        bool has_neighbour = false;
        for (const auto& [pair, len] : border)
          if (pair.first == l || pair.second == l) has_neighbour = true;
        if (has_neighbour) smallest = l;
      }
    if (smallest < 0) break;
    int target = -1;
    double longest = -1.0;
    for (const auto& [pair, len] : border) {
      if (pair.first != smallest && pair.second != smallest) continue;
      const int other = pair.first == smallest ? pair.second : pair.first;
      if (len > longest) longest = len, target = other;
    }
    for (int& l : label)
      if (l == smallest) l = target;
  }

  // 2. Segments that move as one. Rigid-fit statistics per segment and frame are additive, so
  // a merge costs a sum; the union is merged when one rigid motion fits it within tolerance.
  const int K = static_cast<int>(frames.rows());
  if (options.rigid_tolerance > 0.0 && K > 1) {
    Labels current = renumbered(reference, label);
    const int S = current.num_segments, nv = reference.num_vertices();
    for (int f = 0; f < nf; ++f) label[f] = current.face_labels(f);
    std::vector<std::vector<detail::RigidStats>> stats(S, std::vector<detail::RigidStats>(K));
    const MatrixX3d& X = reference.positions();
    const VectorXd& w = reference.vertex_areas();
    tbb::parallel_for(0, K, [&](int k) {
      for (int v = 0; v < nv; ++v) {
        const Eigen::Vector3d y(frames(k, 3 * v), frames(k, 3 * v + 1), frames(k, 3 * v + 2));
        stats[current.vertex_labels(v)][k].add(w(v), X.row(v).transpose(), y);
      }
    });
    const auto residual = [&](const std::vector<detail::RigidStats>& s) {
      double r = 0.0;
      for (const auto& sk : s) r += detail::fit_rigid(sk).residual;
      return r;
    };
    std::vector<double> weight(S, 0.0);
    for (int v = 0; v < nv; ++v) weight[current.vertex_labels(v)] += w(v);
    const double tolerance = options.rigid_tolerance * reference.bbox_diagonal();
    for (;;) {
      std::map<LabelPair, double> border = border_lengths(reference, label);
      double best_cost = tolerance;
      LabelPair best{-1, -1};
      std::vector<detail::RigidStats> best_stats;
      for (const auto& [pair, len] : border) {
        const auto [a, b] = pair;
        std::vector<detail::RigidStats> u = stats[a];
        for (int k = 0; k < K; ++k) u[k] += stats[b][k];
        const double wsum = (weight[a] + weight[b]) * K;
        if (!(wsum > 0.0)) continue;
        // The union's own RMS residual, not its increase over the parts': increases are
        // small at every step of a chain of merges and would add up until one segment is left.
        const double cost = std::sqrt(residual(u) / wsum);
        if (cost < best_cost) best_cost = cost, best = pair, best_stats = std::move(u);
      }
      if (best.first < 0) break;
      const auto [a, b] = best;
      stats[a] = std::move(best_stats);
      weight[a] += weight[b];
      for (int& l : label)
        if (l == b) l = a;
    }
  }
  return renumbered(reference, label);
}

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// Edge-path (Dijkstra) distance from `sources`, moving only between vertices with inside[v].
std::vector<double> distance_within(const Mesh& mesh, const std::vector<char>& inside,
                                    const std::vector<int>& sources) {
  std::vector<double> dist(mesh.num_vertices(), kInfinity);
  for (const int v : sources) dist[v] = 0.0;
  edge_path_distances(mesh, dist, [&](int, int w) { return inside[w] != 0; });
  return dist;
}

/// The edges in `cut` (edge indices) as vertex trails that use every edge once: open paths
/// between the vertices of odd degree first (a cut that ends on the segment's border with
/// another segment, or on a hole), then closed loops.
std::vector<VertexPath> cut_trails(const Mesh& mesh, const std::vector<int>& cut) {
  std::map<int, std::vector<std::pair<int, int>>> at;  // vertex -> (edge slot, other vertex)
  for (std::size_t i = 0; i < cut.size(); ++i) {
    const int a = mesh.edges()(cut[i], 0), b = mesh.edges()(cut[i], 1);
    at[a].emplace_back(static_cast<int>(i), b);
    at[b].emplace_back(static_cast<int>(i), a);
  }
  std::vector<char> used(cut.size(), 0);
  std::map<int, std::size_t> next_slot;
  const auto step = [&](int v) {
    auto& list = at[v];
    for (std::size_t& i = next_slot[v]; i < list.size(); ++i)
      if (!used[list[i].first]) {
        used[list[i].first] = 1;
        return list[i].second;
      }
    return -1;
  };
  const auto walk = [&](int start) {
    VertexPath trail{start};
    for (int cur = step(start); cur >= 0; cur = step(cur)) {
      if (cur == start) break;  // closed: the start is not repeated
      trail.push_back(cur);
    }
    return trail;
  };
  std::vector<VertexPath> out;
  for (const auto& [v, list] : at)
    if (list.size() % 2)
      while (next_slot[v] < list.size() && std::any_of(list.begin(), list.end(), [&](const auto& p) {
               return !used[p.first];
             }))
        out.push_back(walk(v));
  for (const auto& [v, list] : at)
    while (std::any_of(list.begin(), list.end(), [&](const auto& p) { return !used[p.first]; }))
      out.push_back(walk(v));
  return out;
}

}  // namespace

SegmentSplit split_nonrigid_segments(const Mesh& reference,
                                     const Eigen::Ref<const FrameMatrix>& frames,
                                     const VectorXi& face_labels,
                                     const SegmentSplitOptions& options) {
  check_face_labels(reference, face_labels);
  validate_frames(frames, reference.num_vertices());
  if (!(options.split_tolerance >= 0.0) || !std::isfinite(options.split_tolerance))
    throw InvalidInput("split_tolerance must be >= 0");
  if (!(options.split_frame_tolerance >= 0.0) || !std::isfinite(options.split_frame_tolerance))
    throw InvalidInput("split_frame_tolerance must be >= 0");
  if (!(options.split_max_ratio > 0.0 && options.split_max_ratio < 1.0))
    throw InvalidInput("split_max_ratio must be in (0, 1)");
  if (!(options.min_area_fraction >= 0.0 && options.min_area_fraction < 0.5))
    throw InvalidInput("split min_area_fraction must be in [0, 0.5)");
  if (options.max_splits < 0) throw InvalidInput("max_splits must be >= 0");
  if (options.cut_candidates < 2 || options.cut_candidates > 10000)
    throw InvalidInput("cut_candidates must be in [2, 10000]");
  const int nf = reference.num_faces(), nv = reference.num_vertices();
  const int K = static_cast<int>(frames.rows());
  std::vector<int> label(face_labels.data(), face_labels.data() + nf);
  SegmentSplit out;
  if (options.split_tolerance == 0.0 || options.max_splits == 0 || K < 2 || nf == 0) {
    out.labels = renumbered(reference, label);
    return out;
  }
  const MatrixX3d& X = reference.positions();
  const VectorXd& w = reference.vertex_areas();
  const double diag = reference.bbox_diagonal(), total_area = w.sum();
  const auto& off = reference.adjacency_offsets();
  const auto& tgt = reference.adjacency_targets();
  const MatrixX3i& F = reference.faces();
  const auto y_of = [&](int k, int v) {
    return Eigen::Vector3d(frames(k, 3 * v), frames(k, 3 * v + 1), frames(k, 3 * v + 2));
  };
  int next_label = *std::max_element(label.begin(), label.end()) + 1;
  std::vector<int> todo;
  for (int l = next_label - 1; l >= 0; --l) todo.push_back(l);

  // One attempt on segment s; true when it was cut.
  const auto try_split = [&](int s, const VectorXi& vlabel) {
    std::vector<int> members;
    std::vector<char> inside(nv, 0);
    for (int v = 0; v < nv; ++v)
      if (vlabel(v) == s) members.push_back(v), inside[v] = 1;
    if (members.size() < 8) return false;
    double wsum = 0.0;
    for (const int v : members) wsum += w(v);
    if (!(wsum > 0.0)) return false;
    // The segment's own residual.
    std::vector<double> whole(K, 0.0);
    tbb::parallel_for(0, K, [&](int k) {
      detail::RigidStats st;
      for (const int v : members) st.add(w(v), X.row(v).transpose(), y_of(k, v));
      whole[k] = detail::fit_rigid(st).residual;
    });
    const double whole_sum = std::accumulate(whole.begin(), whole.end(), 0.0);
    const double rms = std::sqrt(whole_sum / (wsum * K));
    double worst = 0.0;
    for (const double r : whole) worst = std::max(worst, r);
    worst = std::sqrt(worst / wsum);
    if (!(rms > options.split_tolerance * diag) &&
        !(options.split_frame_tolerance > 0.0 && worst > options.split_frame_tolerance * diag))
      return false;
    // Sources: the segment's border with each neighbour, else a geodesic diameter end.
    std::map<int, std::vector<int>> border;
    for (const int v : members)
      for (int i = off[v]; i < off[v + 1]; ++i)
        if (vlabel(tgt[i]) != s) {
          auto& b = border[vlabel(tgt[i])];
          if (b.empty() || b.back() != v) b.push_back(v);
        }
    std::vector<std::vector<int>> sources;
    for (auto& [n, b] : border) sources.push_back(std::move(b));
    if (sources.empty()) {
      const std::vector<double> d0 = distance_within(reference, inside, {members[0]});
      int far = members[0];
      for (const int v : members)
        if (std::isfinite(d0[v]) && d0[v] > d0[far]) far = v;
      sources.push_back({far});
    }
    const int B = options.cut_candidates;
    double best_cost = kInfinity, best_t = 0.0;
    std::vector<double> best_dist;
    for (const auto& source : sources) {
      std::vector<double> dist = distance_within(reference, inside, source);
      std::vector<double> sorted;
      for (const int v : members)
        if (std::isfinite(dist[v])) sorted.push_back(dist[v]);
      std::sort(sorted.begin(), sorted.end());
      std::vector<double> cuts;  // candidate thresholds t: near = dist < t
      for (int i = 1; i < B; ++i) {
        const double t = sorted[static_cast<std::size_t>(i) * (sorted.size() - 1) / B];
        if (t > 0.0 && (cuts.empty() || t > cuts.back())) cuts.push_back(t);
      }
      if (cuts.empty()) continue;
      const int nb = static_cast<int>(cuts.size()) + 1;  // bins: [0, t0), [t0, t1), ..., [t_last, inf]
      std::vector<int> bin(members.size());
      std::vector<double> bin_area(nb, 0.0);
      for (std::size_t i = 0; i < members.size(); ++i) {
        const double d = dist[members[i]];
        bin[i] = static_cast<int>(std::upper_bound(cuts.begin(), cuts.end(), d) - cuts.begin());
        bin_area[bin[i]] += w(members[i]);
      }
      // cost[k][c]: residual of frame k with the cut at cuts[c].
      std::vector<std::vector<double>> cost(K, std::vector<double>(cuts.size(), 0.0));
      tbb::parallel_for(0, K, [&](int k) {
        std::vector<detail::RigidStats> bins(nb);
        for (std::size_t i = 0; i < members.size(); ++i)
          bins[bin[i]].add(w(members[i]), X.row(members[i]).transpose(), y_of(k, members[i]));
        std::vector<detail::RigidStats> suffix(nb + 1);
        for (int b = nb - 1; b >= 0; --b) {
          suffix[b] = suffix[b + 1];
          suffix[b] += bins[b];
        }
        detail::RigidStats near;
        for (std::size_t c = 0; c < cuts.size(); ++c) {
          near += bins[c];
          cost[k][c] = detail::fit_rigid(near).residual + detail::fit_rigid(suffix[c + 1]).residual;
        }
      });
      double near_area = 0.0;
      for (std::size_t c = 0; c < cuts.size(); ++c) {
        near_area += bin_area[c];
        const double min_area = options.min_area_fraction * total_area;
        if (near_area < min_area || wsum - near_area < min_area) continue;
        double sum = 0.0;
        for (int k = 0; k < K; ++k) sum += cost[k][c];
        if (sum < best_cost) best_cost = sum, best_t = cuts[c], best_dist = dist;
      }
    }
    if (best_dist.empty() ||
        !(std::sqrt(best_cost / (wsum * K)) <= options.split_max_ratio * rms))
      return false;
    // Faces of s: near when the mean distance of their vertices in s is below the cut.
    std::vector<int> side(nf, -1);  // 0 near, 1 far, -1 not in s
    for (int f = 0; f < nf; ++f) {
      if (label[f] != s) continue;
      double sum = 0.0;
      int n = 0;
      for (int c = 0; c < 3; ++c)
        if (std::isfinite(best_dist[F(f, c)])) sum += best_dist[F(f, c)], ++n;
      side[f] = n && sum / n < best_t ? 0 : 1;
    }
    std::vector<int> cut;
    for (int e = 0; e < reference.num_edges(); ++e) {
      const auto [f0, f1] = reference.edge_faces(e);
      if (f1 >= 0 && side[f0] >= 0 && side[f1] >= 0 && side[f0] != side[f1]) cut.push_back(e);
    }
    if (cut.empty()) return false;
    std::vector<VertexPath> trails = cut_trails(reference, cut);
    // Each connected part of either side becomes a segment (the first near part keeps s).
    std::vector<int> component(nf, -1);
    bool kept = false;
    for (int f0 = 0; f0 < nf; ++f0) {
      if (side[f0] < 0 || component[f0] >= 0) continue;
      const int l = side[f0] == 0 && !kept ? s : next_label++;
      if (l == s) kept = true;
      std::vector<int> stack{f0};
      component[f0] = l;
      while (!stack.empty()) {
        const int f = stack.back();
        stack.pop_back();
        label[f] = l;
        for (const auto gh : reference.om().ff_range(reference.om().face_handle(f))) {
          const int g = gh.idx();
          if (component[g] < 0 && side[g] == side[f]) {
            component[g] = l;
            stack.push_back(g);
          }
        }
      }
      todo.push_back(l);
    }
    for (auto& t : trails) out.loops.push_back(std::move(t));
    return true;
  };

  VectorXi vlabel = vertex_labels_of(reference, Eigen::Map<const VectorXi>(label.data(), nf));
  while (!todo.empty() && out.num_splits < options.max_splits) {
    const int s = todo.back();
    todo.pop_back();
    if (try_split(s, vlabel)) {
      ++out.num_splits;
      vlabel = vertex_labels_of(reference, Eigen::Map<const VectorXi>(label.data(), nf));
    }
  }
  out.labels = renumbered(reference, label);
  return out;
}

KinematicSkeleton kinematic_skeleton(const Mesh& reference,
                                     const Eigen::Ref<const FrameMatrix>& frames,
                                     const VectorXi& face_labels,
                                     const std::vector<VertexPath>& boundary_loops) {
  check_face_labels(reference, face_labels);
  validate_frames(frames, reference.num_vertices());
  const int nf = reference.num_faces(), nv = reference.num_vertices();
  const int S = nf ? face_labels.maxCoeff() + 1 : 0;
  KinematicSkeleton out;
  out.num_segments = S;
  out.segment_area.setZero(S);
  const VectorXd area = input_face_areas(reference);
  for (int f = 0; f < nf; ++f) out.segment_area(face_labels(f)) += area(f);
  for (int s = 0; s < S; ++s)
    if (!(out.segment_area(s) > 0.0) &&
        std::find(face_labels.data(), face_labels.data() + nf, s) == face_labels.data() + nf)
      throw InvalidInput("face_labels skips label " + std::to_string(s) +
                         " (labels must be 0..S-1, each used)");

  // Joints: per loop, the label pair sharing most of its length (thesis figure 4.21).
  const auto& om = reference.om();
  struct Candidate {
    int loop;
    LabelPair segments;
    double length;
    std::vector<std::pair<int, double>> weights;  // vertex, weight (half edge lengths)
  };
  std::vector<Candidate> candidates;
  for (std::size_t i = 0; i < boundary_loops.size(); ++i) {
    const VertexPath& loop = boundary_loops[i];
    const int n = static_cast<int>(loop.size());
    std::map<LabelPair, double> share;
    std::map<LabelPair, std::map<int, double>> vertex_weight;
    for (int j = 0; j < n; ++j) {
      const int u = loop[j], v = loop[(j + 1) % n];
      if (u < 0 || u >= nv || v < 0 || v >= nv)
        throw InvalidInput("boundary loop " + std::to_string(i) + " has a vertex out of range");
      if (n < 3 && j == n - 1) break;  // a two-vertex "loop" has one edge
      const auto h = om.find_halfedge(om.vertex_handle(u), om.vertex_handle(v));
      // Last and first not neighbours: an open path (a motion cut ending on another boundary).
      if (j == n - 1 && !h.is_valid()) break;
      if (!h.is_valid())
        throw InvalidInput("boundary loop " + std::to_string(i) + ": vertices " +
                           std::to_string(u) + " and " + std::to_string(v) +
                           " are consecutive but not joined by an edge");
      const int e = om.edge_handle(h).idx();
      const auto [f0, f1] = reference.edge_faces(e);
      if (f1 < 0 || face_labels(f0) == face_labels(f1)) continue;
      const LabelPair pair = ordered(face_labels(f0), face_labels(f1));
      const double len = edge_length(reference, e);
      share[pair] += len;
      vertex_weight[pair][u] += 0.5 * len;
      vertex_weight[pair][v] += 0.5 * len;
    }
    if (share.empty()) {
      out.warnings.push_back("boundary loop " + std::to_string(i) +
                             " separates no two segments: no joint");
      continue;
    }
    const auto best = std::max_element(share.begin(), share.end(), [](const auto& a,
                                                                       const auto& b) {
      return a.second < b.second;
    });
    Candidate c{static_cast<int>(i), best->first, best->second, {}};
    for (const auto& [v, wv] : vertex_weight[best->first]) c.weights.emplace_back(v, wv);
    candidates.push_back(std::move(c));
  }

  // Maximum spanning tree under shared length (Kruskal), rooted at each part's largest segment.
  std::vector<int> order(candidates.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return candidates[a].length > candidates[b].length; });
  UnionFind sets(S);
  std::vector<std::vector<std::pair<int, int>>> adjacent(S);  // (other segment, candidate)
  for (const int c : order) {
    const auto [a, b] = candidates[c].segments;
    const int ra = sets.find(a), rb = sets.find(b);
    if (ra == rb) {
      out.warnings.push_back("boundary loop " + std::to_string(candidates[c].loop) +
                             " between segments " + std::to_string(a) + " and " +
                             std::to_string(b) + " closes a cycle: no joint (loop broken)");
      continue;
    }
    sets.unite(ra, rb);
    adjacent[a].emplace_back(b, c);
    adjacent[b].emplace_back(a, c);
  }
  out.segment_parent.setConstant(S, -1);
  out.segment_joint.setConstant(S, -1);
  std::vector<bool> seen(S, false);
  std::vector<int> joint_candidate;  // joint -> candidate, in BFS order
  std::vector<int> segment_order;
  std::vector<int> by_area(S);
  std::iota(by_area.begin(), by_area.end(), 0);
  std::stable_sort(by_area.begin(), by_area.end(),
                   [&](int a, int b) { return out.segment_area(a) > out.segment_area(b); });
  for (const int root : by_area) {
    if (seen[root]) continue;
    out.roots.push_back(root);
    std::queue<int> queue;
    queue.push(root);
    seen[root] = true;
    while (!queue.empty()) {
      const int s = queue.front();
      queue.pop();
      segment_order.push_back(s);
      for (const auto& [t, c] : adjacent[s]) {
        if (seen[t]) continue;
        seen[t] = true;
        out.segment_parent(t) = s;
        out.segment_joint(t) = static_cast<int>(joint_candidate.size());
        joint_candidate.push_back(c);
        queue.push(t);
      }
    }
  }
  const int J = static_cast<int>(joint_candidate.size());
  out.num_joints = J;
  out.joint_segments.resize(J, 2);
  for (int s = 0; s < S; ++s)
    if (out.segment_joint(s) >= 0) {
      out.joint_segments(out.segment_joint(s), 0) = out.segment_parent(s);
      out.joint_segments(out.segment_joint(s), 1) = s;
    }

  // Point weights: joints from their boundary vertices, nodes from the area of their faces.
  std::vector<std::vector<std::pair<int, double>>> point_weights(J + S);
  for (int j = 0; j < J; ++j) {
    point_weights[j] = candidates[joint_candidate[j]].weights;
    VertexPath vertices;
    for (const auto& [v, wv] : point_weights[j]) vertices.push_back(v);
    out.joint_vertices.push_back(std::move(vertices));
  }
  {
    std::vector<std::map<int, double>> node(S);
    const MatrixX3i& F = reference.faces();
    for (int f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k) node[face_labels(f)][F(f, k)] += area(f) / 3.0;
    for (int s = 0; s < S; ++s)
      point_weights[J + s].assign(node[s].begin(), node[s].end());
  }
  const auto point_at = [&](int p, const auto& position) {
    Eigen::RowVector3d sum = Eigen::RowVector3d::Zero();
    double wsum = 0.0;
    for (const auto& [v, wv] : point_weights[p]) {
      sum += wv * position(v);
      wsum += wv;
    }
    if (wsum > 0.0) return Eigen::RowVector3d(sum / wsum);
    // Zero-area segment: plain vertex mean.
    sum.setZero();
    for (const auto& [v, wv] : point_weights[p]) sum += position(v);
    return Eigen::RowVector3d(sum / std::max<std::size_t>(1, point_weights[p].size()));
  };
  out.C.resize(J + S, 3);
  for (int p = 0; p < J + S; ++p)
    out.C.row(p) = point_at(p, [&](int v) { return reference.positions().row(v); });
  const int K = static_cast<int>(frames.rows());
  out.C_frames.resize(K, 3 * (J + S));
  tbb::parallel_for(0, K, [&](int k) {
    for (int p = 0; p < J + S; ++p) {
      const Eigen::RowVector3d c = point_at(p, [&](int v) {
        return Eigen::RowVector3d(frames(k, 3 * v), frames(k, 3 * v + 1), frames(k, 3 * v + 2));
      });
      for (int d = 0; d < 3; ++d) out.C_frames(k, 3 * p + d) = c(d);
    }
  });

  // Bones: (node p -> joint j), (joint j -> node c), in BFS order of the child segments.
  std::vector<std::array<int, 2>> bones;
  std::vector<int> parents;
  std::vector<int> bone_into_node(S, -1);  // bone ending at node s
  for (const int s : segment_order) {
    const int j = out.segment_joint(s);
    if (j < 0) continue;
    const int p = out.segment_parent(s);
    bones.push_back({J + p, j});
    parents.push_back(bone_into_node[p]);
    bones.push_back({j, J + s});
    parents.push_back(static_cast<int>(bones.size()) - 2);
    bone_into_node[s] = static_cast<int>(bones.size()) - 1;
  }
  out.BE.resize(static_cast<Eigen::Index>(bones.size()), 2);
  out.P.resize(static_cast<Eigen::Index>(bones.size()));
  for (std::size_t b = 0; b < bones.size(); ++b) {
    out.BE(b, 0) = bones[b][0];
    out.BE(b, 1) = bones[b][1];
    out.P(b) = parents[b];
  }
  return out;
}

}  // namespace meshseg
