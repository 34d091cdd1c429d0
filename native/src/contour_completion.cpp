// Stage 4 of SPEC 4: contour completion (Lee et al. 2005 with the learned function), closing an
// open contour by the cheapest path between its end points.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>
#include <limits>
#include <queue>
#include <string>

#include "meshseg/errors.h"
#include "segmentation_internal.h"

namespace meshseg {
namespace {

using detail::MeshTables;

/// Exponents of cost(e) = eta_d^w_d * eta_n^w_n * eta_e^w_e: the thesis' values (4.3.2).
constexpr double kDistanceWeight = 1.0;
constexpr double kNormalWeight = 1.0;
constexpr double kFeatureWeight = 0.4;
/// The closing path keeps more than this many rings away from the contour's interior where it
/// can (not in the thesis): inside the interest region H is high, so the cost is low, and
/// without this the path runs back alongside the contour and closes a sliver instead of going
/// round the part. When no path exists at this distance, only the contour itself is avoided.
constexpr int kAvoidRings = 2;
/// Added to every edge cost, so that zero-cost edges do not make ties arbitrary.
constexpr double kCostFloor = 1e-6;

/// Points per leaf of PointTree, and contour vertices per box in the bounds of eta_d.
constexpr int kTreeLeaf = 16;
constexpr int kContourChunk = 8;
/// Relative slack on the box bounds, far above their rounding error (a box is visited a little
/// more often, never skipped wrongly).
constexpr double kBoundSlack = 1e-9;
/// Relative slack on the ellipse a bounded search keeps to (its paths are longer than the bound
/// by more than rounding).
constexpr double kEllipseSlack = 1e-6;

double slack(double bound) { return kBoundSlack * std::abs(bound) + 1e-300; }

/// The exact minimum (want_max false) or maximum of value(point) over the tree's points;
/// bound(node) gives (lower, upper) bounds over a node's box. Best-first over the boxes.
template <class Bound, class Value>
double tree_extreme(const detail::PointTree& tree, bool want_max, const Bound& bound,
                    const Value& value) {
  // Search for the maximum as for the minimum of -value.
  const double sign = want_max ? -1.0 : 1.0;
  auto key = [&](int node) {
    const auto [lo, hi] = bound(node);
    const double k = want_max ? -hi : lo;
    return k - slack(k);
  };
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  double best = std::numeric_limits<double>::infinity();
  queue.emplace(key(0), 0);
  while (!queue.empty()) {
    const auto [k, n] = queue.top();
    queue.pop();
    if (k > best) break;  // every box left is above the best value
    const auto& node = tree.nodes[n];
    if (node.left < 0) {
      for (int i = node.begin; i < node.end; ++i)
        best = std::min(best, sign * value(tree.order[i]));
      continue;
    }
    for (const int child : {node.left, node.right}) {
      const double ck = key(child);
      if (ck <= best) queue.emplace(ck, child);
    }
  }
  return sign * best;
}

/// Lower and upper bounds of u . x over a box of x.
std::pair<double, double> dot_bounds(const Eigen::Array3d& u, const Eigen::Array3d& lo,
                                     const Eigen::Array3d& hi) {
  const Eigen::Array3d a = u * lo, b = u * hi;
  return {a.min(b).sum(), a.max(b).sum()};
}

/// Least and greatest distance between points of two boxes.
std::pair<double, double> box_distances(const Eigen::Array3d& lo0, const Eigen::Array3d& hi0,
                                        const Eigen::Array3d& lo1, const Eigen::Array3d& hi1) {
  const Eigen::Array3d gap = (lo1 - hi0).max(lo0 - hi1).max(0.0);
  const Eigen::Array3d span = (hi1 - lo0).abs().max((hi0 - lo1).abs());
  return {std::sqrt(gap.square().sum()), std::sqrt(span.square().sum())};
}

/// The per-vertex factors of one contour's completion cost, eta_d and eta_n, each normalised to
/// [0, 1] over the whole mesh, as the thesis defines them. Evaluated only at the vertices a
/// search reaches (and cached in the scratch); their range over the mesh comes from the trees.
class ContourFactors {
 public:
  ContourFactors(const Mesh& mesh, const MeshTables& tables,
                 const detail::EdgeFunctionTables& h_tables, const VertexPath& contour,
                 detail::CompletionScratch& scratch)
      : mesh_(mesh), contour_(contour), scratch_(scratch),
        floor_distance_(0.5 * tables.mean_edge_length) {
    if (++scratch.contour == std::numeric_limits<int>::max()) {  // stamps wrap: start again
      for (auto& v : scratch.vertex) v.stamp = 0;
      scratch.contour = 1;
    }
    const auto& P = mesh.normalized_positions();
    const auto n = static_cast<Eigen::Index>(contour.size());
    cx_.resize(n), cy_.resize(n), cz_.resize(n);
    for (Eigen::Index i = 0; i < n; ++i)
      cx_(i) = P(contour[i], 0), cy_(i) = P(contour[i], 1), cz_(i) = P(contour[i], 2);
    for (Eigen::Index i = 0; i < n; i += kContourChunk) {
      const Eigen::Index m = std::min<Eigen::Index>(kContourChunk, n - i);
      Chunk c;
      c.count = static_cast<double>(m);
      c.lo << cx_.segment(i, m).minCoeff(), cy_.segment(i, m).minCoeff(),
          cz_.segment(i, m).minCoeff();
      c.hi << cx_.segment(i, m).maxCoeff(), cy_.segment(i, m).maxCoeff(),
          cz_.segment(i, m).maxCoeff();
      chunks_.push_back(c);
    }
    terms_.resize(n);
    // eta_d's range: near the contour for the maximum, far from it for the minimum.
    const auto& ptree = h_tables.position_tree;
    auto distance_bounds = [&](int node) {
      const auto& box = ptree.nodes[node];
      double lo = 0.0, hi = 0.0;
      for (const auto& c : chunks_) {
        const auto [near, far] = box_distances(box.lo, box.hi, c.lo, c.hi);
        lo += c.count / std::max(far, floor_distance_);
        hi += c.count / std::max(near, floor_distance_);
      }
      return std::make_pair(lo, hi);
    };
    auto raw_d = [&](int v) { return raw_nearness(v); };
    d_lo_ = tree_extreme(ptree, false, distance_bounds, raw_d);
    d_hi_ = tree_extreme(ptree, true, distance_bounds, raw_d);
    // eta_n is non-decreasing in the agreement with the contour's normal: its range is that of
    // the least and greatest agreement.
    const auto& N = mesh.vertex_normals();
    contour_normal_.setZero();
    for (const int c : contour) contour_normal_ += N.row(c);
    if (contour_normal_.norm() > 0) contour_normal_.normalize();
    cos_alpha_ = std::clamp(N.row(contour.front()).dot(N.row(contour.back())), -1.0 + 1e-9, 1.0);
    const auto& ntree = h_tables.normal_tree;
    const Eigen::Array3d u = contour_normal_.transpose().array();
    auto normal_bounds = [&](int node) {
      return dot_bounds(u, ntree.nodes[node].lo, ntree.nodes[node].hi);
    };
    auto agreement = [&](int v) { return agreement_of(v); };
    n_lo_ = agreement_factor(tree_extreme(ntree, false, normal_bounds, agreement));
    n_hi_ = agreement_factor(tree_extreme(ntree, true, normal_bounds, agreement));
  }

  /// eta_d and eta_n of vertex v.
  std::pair<double, double> operator()(int v) {
    auto& r = scratch_.vertex[v];
    if (r.stamp != scratch_.contour) {
      r.stamp = scratch_.contour;
      r.eta_d = d_hi_ > d_lo_ ? (raw_nearness(v) - d_lo_) / (d_hi_ - d_lo_) : 0.0;
      r.eta_n = n_hi_ > n_lo_ ? (agreement_factor(agreement_of(v)) - n_lo_) / (n_hi_ - n_lo_)
                              : 0.0;
    }
    return {r.eta_d, r.eta_n};
  }

 private:
  struct Chunk {
    Eigen::Array3d lo, hi;
    double count;
  };

  /// Sum of inverse distances to the contour's vertices (each at least half an edge, so that
  /// the contour's own vertices stay finite), added in contour order.
  double raw_nearness(int v) {
    const auto& P = mesh_.normalized_positions();
    terms_ = 1.0 / ((cx_ - P(v, 0)).square() + (cy_ - P(v, 1)).square() +
                    (cz_ - P(v, 2)).square())
                       .sqrt()
                       .max(floor_distance_);
    double sum = 0.0;
    for (Eigen::Index i = 0; i < terms_.size(); ++i) sum += terms_(i);
    return sum;
  }
  double agreement_of(int v) const {
    return contour_normal_.dot(mesh_.vertex_normals().row(v));
  }
  /// 1 where the normal agrees with the contour's mean normal within the angle between the end
  /// points' normals, smaller towards the opposite side.
  double agreement_factor(double agreement) const {
    return agreement >= cos_alpha_ ? 1.0 : (agreement + 1.0) / (cos_alpha_ + 1.0);
  }

  const Mesh& mesh_;
  const VertexPath& contour_;
  detail::CompletionScratch& scratch_;
  const double floor_distance_;
  Eigen::ArrayXd cx_, cy_, cz_, terms_;
  std::vector<Chunk> chunks_;
  Eigen::RowVector3d contour_normal_;
  double cos_alpha_ = 1.0;
  double d_lo_ = 0, d_hi_ = 0, n_lo_ = 0, n_hi_ = 0;
};

/// Calls visit(v) for every vertex within `rings` of `sources` (rings = 0: the sources).
template <class Visit>
void for_within_rings(const Mesh& mesh, const std::vector<int>& sources, int rings,
                      detail::CompletionScratch& s, const Visit& visit) {
  const auto& off = mesh.adjacency_offsets();
  const auto& targets = mesh.adjacency_targets();
  for (const int v : sources)
    if (s.depth[v] < 0) {
      s.depth[v] = 0;
      s.depth_list.push_back(v);
    }
  for (size_t k = 0; k < s.depth_list.size(); ++k) {  // breadth first: the list is the queue
    const int v = s.depth_list[k];
    if (s.depth[v] >= rings) continue;
    for (int i = off[v]; i < off[v + 1]; ++i)
      if (s.depth[targets[i]] < 0) {
        s.depth[targets[i]] = s.depth[v] + 1;
        s.depth_list.push_back(targets[i]);
      }
  }
  for (const int v : s.depth_list) {
    visit(v);
    s.depth[v] = -1;
  }
  s.depth_list.clear();
}

void block(detail::CompletionScratch& s, int v) {
  if (!s.vertex[v].blocked) s.blocked_list.push_back(v);
  s.vertex[v].blocked = 1;
}

void unblock_all(detail::CompletionScratch& s) {
  for (const int v : s.blocked_list) s.vertex[v].blocked = 0;
  s.blocked_list.clear();
}

struct SearchResult {
  bool found = false;
  /// The search left out a vertex beyond the ellipse before it settled the source (or, when it
  /// did not, at all): an unbounded search might have gone another way.
  bool cut = false;
  /// Distance of the first vertex settled with a neighbour left out (infinity if none): every
  /// path that leaves the ellipse costs at least this much on its way out.
  double exit_distance = std::numeric_limits<double>::infinity();
};

/// Dijkstra from `from` towards `to` over vertices not blocked (scratch.blocked) and edges not on
/// the contour; scratch.previous then leads back to `from`. With a finite `reach`, only vertices
/// whose distances to source and target sum to at most `reach` are entered. With to = -1, it
/// stops at the first vertex with a neighbour left out or beyond distance `stop_above`.
SearchResult cheapest_path(const Mesh& mesh, const MeshTables& tables,
                           const std::vector<double>& slot_feature_factor, ContourFactors& factors,
                           int from, int to, const Eigen::RowVector3d& ps,
                           const Eigen::RowVector3d& pt, double reach, double stop_above,
                           detail::CompletionScratch& s) {
  const auto& off = mesh.adjacency_offsets();
  const auto& targets = mesh.adjacency_targets();
  const auto& P = mesh.normalized_positions();
  const auto& N = mesh.vertex_normals();
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  const bool bounded = reach < kInfinity;
  // pow(x, 1) is x (glibc's pow is within 1 ULP), and the default weights are 1.
  auto weighted = [](double x, double weight) { return weight == 1.0 ? x : std::pow(x, weight); };
  for (const int v : s.touched) {
    s.vertex[v].distance = kInfinity;
    s.vertex[v].previous = -1;
    s.vertex[v].settled = 0;
  }
  s.touched.clear();
  s.heap.clear();
  const auto later = std::greater<std::pair<double, int>>();
  SearchResult result;
  s.vertex[from].distance = 0.0;
  s.touched.push_back(from);
  s.heap.emplace_back(0.0, from);
  while (!s.heap.empty()) {
    std::pop_heap(s.heap.begin(), s.heap.end(), later);
    const auto [d, v] = s.heap.back();
    s.heap.pop_back();
    if (d > s.vertex[v].distance) continue;
    if (v == to) {
      result.found = true;
      return result;
    }
    if (to < 0 && d > stop_above) return result;
    s.vertex[v].settled = 1;
    const bool v_on_contour = s.vertex[v].on_contour;
    // The neighbours' records, positions and normals are far apart in memory on a large mesh:
    // ask for all of them at once rather than wait for each in turn.
    for (int i = off[v]; i < off[v + 1]; ++i) {
      const int w = targets[i];
      __builtin_prefetch(&s.vertex[w]);
      __builtin_prefetch(P.data() + 3 * static_cast<std::ptrdiff_t>(w));
      __builtin_prefetch(N.data() + 3 * static_cast<std::ptrdiff_t>(w));
    }
    const auto [dv, nv] = factors(v);
    for (int i = off[v]; i < off[v + 1]; ++i) {
      const int w = targets[i];
      auto& sw = s.vertex[w];
      // A settled vertex gets no closer (costs are positive): its edge's cost is not needed.
      if (sw.blocked || sw.settled) continue;
      // Both ends of a contour edge are on the contour: the edge table is read only then.
      if (v_on_contour && sw.on_contour && s.contour_edge[tables.adjacency_edges[i]]) continue;
      if (bounded && sw.distance == kInfinity &&
          (P.row(w) - ps).norm() + (P.row(w) - pt).norm() > reach) {
        if (!result.cut) result.exit_distance = d;
        result.cut = true;
        if (to < 0) return result;
        continue;
      }
      const auto [dw, nw] = factors(w);
      const double c = kCostFloor + weighted(0.5 * (dv + dw), kDistanceWeight) *
                                        weighted(0.5 * (nv + nw), kNormalWeight) *
                                        slot_feature_factor[i];
      if (d + c < sw.distance) {
        if (sw.distance == kInfinity) s.touched.push_back(w);
        sw.distance = d + c;
        sw.previous = v;
        s.heap.emplace_back(sw.distance, w);
        std::push_heap(s.heap.begin(), s.heap.end(), later);
      }
    }
  }
  return result;
}

/// The contour from source to target, then the path back (previous[] leads to target).
VertexPath loop_of(const VertexPath& open_contour, const detail::CompletionScratch& s) {
  const int source = open_contour.front(), target = open_contour.back();
  VertexPath loop(open_contour.begin(), open_contour.end());
  std::vector<int> back;
  for (int v = s.vertex[source].previous; v != target; v = s.vertex[v].previous)
    back.push_back(v);
  // back runs from the vertex after source towards target; the loop returns target -> source.
  for (auto it = back.rbegin(); it != back.rend(); ++it) loop.push_back(*it);
  return loop;
}

/// 0, 1, ..., n - 1.
std::vector<int> iota(int n) {
  std::vector<int> v(n);
  for (int i = 0; i < n; ++i) v[i] = i;
  return v;
}

}  // namespace

namespace detail {

PointTree::PointTree(const MatrixX3d& points) : order(iota(static_cast<int>(points.rows()))) {
  if (order.empty()) {
    nodes.push_back({Eigen::Array3d::Zero(), Eigen::Array3d::Zero(), 0, 0});
    return;
  }
  // Split at the median of the box's longest side until leaves hold kTreeLeaf points.
  std::vector<int> stack{0};
  nodes.push_back({Eigen::Array3d::Zero(), Eigen::Array3d::Zero(), 0, static_cast<int>(order.size())});
  while (!stack.empty()) {
    const int n = stack.back();
    stack.pop_back();
    const int begin = nodes[n].begin, end = nodes[n].end;
    Eigen::Array3d lo = points.row(order[begin]).transpose().array(), hi = lo;
    for (int i = begin + 1; i < end; ++i) {
      lo = lo.min(points.row(order[i]).transpose().array());
      hi = hi.max(points.row(order[i]).transpose().array());
    }
    nodes[n].lo = lo;
    nodes[n].hi = hi;
    if (end - begin <= kTreeLeaf) continue;
    int axis = 0;
    (hi - lo).maxCoeff(&axis);
    const int mid = begin + (end - begin) / 2;
    std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end,
                     [&](int a, int b) { return points(a, axis) < points(b, axis); });
    const int left = static_cast<int>(nodes.size());
    nodes.push_back({Eigen::Array3d::Zero(), Eigen::Array3d::Zero(), begin, mid});
    nodes.push_back({Eigen::Array3d::Zero(), Eigen::Array3d::Zero(), mid, end});
    nodes[n].left = left;
    nodes[n].right = left + 1;
    stack.push_back(left);
    stack.push_back(left + 1);
  }
}

EdgeFunctionTables::EdgeFunctionTables(const Mesh& mesh, const VectorXd& H)
    : low_h(low_edge_function(mesh, H)), feature_factor(mesh.num_edges()),
      slot_feature_factor(mesh.adjacency_targets().size()),
      position_tree(mesh.normalized_positions()), normal_tree(mesh.vertex_normals()) {
  // Slots are filled in edge order, as Mesh's adjacency rows (and MeshTables::adjacency_edges).
  std::vector<int> fill(mesh.adjacency_offsets().begin(), mesh.adjacency_offsets().end() - 1);
  for (int e = 0; e < mesh.num_edges(); ++e) {
    feature_factor[e] =
        std::pow(0.5 * (low_h(mesh.edges()(e, 0)) + low_h(mesh.edges()(e, 1))), kFeatureWeight);
    for (int k = 0; k < 2; ++k) slot_feature_factor[fill[mesh.edges()(e, k)]++] = feature_factor[e];
  }
}

CompletionScratch::CompletionScratch(const Mesh& mesh)
    : vertex(mesh.num_vertices()),
      contour_edge(mesh.num_edges(), 0),
      depth(mesh.num_vertices(), -1),
      on_loop(mesh.num_vertices(), 0),
      cut(mesh.num_edges(), 0),
      side(mesh.num_faces(), -1),
      piece(mesh.num_faces(), -1) {}

VertexPath complete_contour(const Mesh& mesh, const MeshTables& tables,
                            const EdgeFunctionTables& h_tables, const VertexPath& open_contour,
                            CompletionScratch& scratch, double max_invented_length,
                            bool* too_long) {
  const int nv = mesh.num_vertices();
  if (too_long) *too_long = false;
  if (open_contour.size() < 2) return {};
  for (const int v : open_contour)
    if (v < 0 || v >= nv)
      throw InvalidInput("contour vertex " + std::to_string(v) + " out of range");
  const int source = open_contour.front(), target = open_contour.back();
  if (source == target) return {};
  auto& s = scratch;
  ContourFactors factors(mesh, tables, h_tables, open_contour, s);
  std::vector<int> contour_edges;
  for (size_t i = 0; i + 1 < open_contour.size(); ++i) {
    const int e = tables.edge_between(mesh, open_contour[i], open_contour[i + 1]);
    if (e >= 0) {
      s.contour_edge[e] = 1;
      contour_edges.push_back(e);
    }
  }
  for (const int v : open_contour) s.vertex[v].on_contour = 1;
  const std::vector<int> interior(open_contour.begin() + 1, open_contour.end() - 1);
  // A path that leaves the ellipse is longer than max_invented_length (with slack for rounding).
  const double reach = max_invented_length * (1.0 + kEllipseSlack) + 1e-12;
  const double unbounded = std::numeric_limits<double>::infinity();
  const auto& P = mesh.normalized_positions();
  const Eigen::RowVector3d ps = P.row(source), pt = P.row(target);
  // The cheapest path with the blocked vertices set: 1 found (in `loop`), 0 none, -1 dropped as
  // too long. A bounded search that was not cut did what the unbounded one does. One that was
  // cut is still exact when its path costs less than any path that leaves the ellipse: such a
  // path's way out costs at least the cut search's exit distance, its way back to the source at
  // least the first exit distance of a bounded search from the source (each part lies inside).
  // Otherwise it is trusted only to drop a contour whose completion would be dropped whichever
  // way it went (the ellipse holds every path that is kept).
  // When that fails, the search runs again in an ellipse twice as long, up to one holding the
  // whole mesh (the unbounded search).
  const auto& root = h_tables.position_tree.nodes[0];
  const double whole_mesh = 2.0 * std::sqrt((root.hi - root.lo).square().sum()) + 1e-9;
  VertexPath loop;
  auto search = [&]() -> int {
    for (double r = std::min(reach, whole_mesh);; r *= 2.0) {
      const bool last = r >= whole_mesh;
      const SearchResult res = cheapest_path(mesh, tables, h_tables.slot_feature_factor, factors,
                                             target, source, ps, pt, last ? unbounded : r,
                                             unbounded, s);
      if (res.found) loop = loop_of(open_contour, s);
      if (!res.cut || last) return res.found ? 1 : 0;
      if (!res.found || loop.size() < 3) continue;
      if (completion_invents_most(mesh, open_contour, loop)) return -1;
      const double needed = s.vertex[source].distance / (1.0 - kBoundSlack) - res.exit_distance;
      const SearchResult back = cheapest_path(mesh, tables, h_tables.slot_feature_factor, factors,
                                              source, -1, ps, pt, r, needed, s);
      if (!back.cut || back.exit_distance > needed) return 1;
    }
  };
  // First keep the path away from the contour's band (except near the end points it must leave
  // from); where that leaves no way, only the contour itself is avoided.
  int found = 0;
  if (kAvoidRings > 0 && !interior.empty()) {
    for_within_rings(mesh, interior, kAvoidRings, s, [&](int v) { block(s, v); });
    for_within_rings(mesh, {source, target}, kAvoidRings, s,
                     [&](int v) { s.vertex[v].blocked = 0; });
    for (const int v : interior) block(s, v);
    found = search();
    unblock_all(s);
  }
  if (found == 0) {
    for (const int v : interior) block(s, v);
    found = search();
    unblock_all(s);
  }
  for (const int e : contour_edges) s.contour_edge[e] = 0;
  for (const int v : open_contour) s.vertex[v].on_contour = 0;
  if (found < 0 && too_long) *too_long = true;
  if (found <= 0 || loop.size() < 3) return {};
  return loop;
}

}  // namespace detail

VertexPath complete_contour(const Mesh& mesh, const VectorXd& H, const VertexPath& open_contour) {
  detail::check_edge_function(mesh, H);
  detail::CompletionScratch scratch(mesh);
  return detail::complete_contour(mesh, detail::MeshTables(mesh),
                                  detail::EdgeFunctionTables(mesh, H), open_contour, scratch);
}

}  // namespace meshseg
