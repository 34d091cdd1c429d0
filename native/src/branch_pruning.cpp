// Stage 3 of SPEC 4: branch pruning (thesis 4.3.2, figure 4.7), from a thinned region to
// contours: a closed loop round every part the region's cycles cut off, or one open path.
#include <algorithm>
#include <deque>
#include <limits>
#include <numeric>

#include "segmentation_internal.h"
#include "union_find.h"

namespace meshseg {
namespace {

using detail::MeshTables;

/// Far above the rounding of a sum of face areas: areas closer than this are not told apart.
constexpr double kAreaMargin = 1e-9;
/// Weight of every tree edge besides max(H, 0), so that among equal H the longer path wins.
constexpr double kTreeEdgeWeight = 1e-3;

using Adjacency = std::vector<std::vector<std::pair<int, int>>>;  // vertex -> (neighbour, edge)

/// Neighbours in the graph formed by a set of mesh edges. The per-vertex lists live in the
/// level's RegionScratch, emptied again at the region's vertices on destruction: a region costs
/// its own size, not the mesh's.
struct EdgeGraph {
  Adjacency& adjacency;
  std::vector<int> vertices;

  EdgeGraph(const Mesh& mesh, const EdgeSet& edges, detail::RegionScratch& scratch)
      : adjacency(scratch.adjacency) {
    for (const int e : edges) {
      const int a = mesh.edges()(e, 0), b = mesh.edges()(e, 1);
      if (adjacency[a].empty()) vertices.push_back(a);
      if (adjacency[b].empty()) vertices.push_back(b);
      adjacency[a].emplace_back(b, e);
      adjacency[b].emplace_back(a, e);
    }
    std::sort(vertices.begin(), vertices.end());
  }
  ~EdgeGraph() {
    for (const int v : vertices) adjacency[v].clear();
  }
  EdgeGraph(const EdgeGraph&) = delete;
  EdgeGraph& operator=(const EdgeGraph&) = delete;
  int degree(int v) const { return static_cast<int>(adjacency[v].size()); }
};

/// Rims (cut edges in index order) of the pieces numbered by `piece` on the cut edges' faces,
/// in `order`, leaving out `largest` and pieces without a rim.
std::vector<std::vector<int>> rims_of(const MeshTables& tables, const std::vector<int>& cut_edges,
                                      const std::vector<int>& piece, int num_pieces, int largest,
                                      const std::vector<int>& order) {
  std::vector<std::vector<int>> rim(num_pieces);
  for (const int e : cut_edges) {
    const auto [f0, f1] = tables.edge_faces[e];
    if (f1 < 0 || piece[f0] == piece[f1]) continue;
    rim[piece[f0]].push_back(e);
    rim[piece[f1]].push_back(e);
  }
  std::vector<std::vector<int>> out;
  for (const int c : order)
    if (c != largest && !rim[c].empty()) out.push_back(std::move(rim[c]));
  return out;
}

/// The pieces grown from the cut edges' faces all together, one face of each in turn: growths
/// that meet are one piece and join; growing stops once each connected component has at most
/// one piece still growing, the rest of that component (usually the largest piece, and the
/// only one not grown whole). The work is then about the pieces' but the largest, not the
/// mesh's.
struct Growths {
  struct Growth {
    std::vector<int> stack;  // faces reached, not grown yet; empty: the piece is complete
    int lowest_face = 0;
    int component = 0;
    double area = 0.0;  // when complete, as face_pieces sums it (set by rims_from_growths)
  };
  std::vector<Growth> growths;  // indexed by growth; a joined one's root holds the piece
  std::vector<int>& growth;     // per face, the growth that reached it, or -1 (scratch)
  std::vector<int> reached;     // the faces given a growth
  UnionFind joined;

  Growths(detail::RegionScratch& scratch, int max_growths)
      : growth(scratch.growth), joined(max_growths) {}
  ~Growths() {
    for (const int f : reached) growth[f] = -1;
  }
  Growths(const Growths&) = delete;
  Growths& operator=(const Growths&) = delete;
  void reach(int f, int c) {
    growth[f] = c;
    reached.push_back(f);
    growths[c].stack.push_back(f);
  }
};

void grow_from_cut_edges(const MeshTables& tables, const std::vector<char>& cut,
                         const std::vector<int>& cut_edges, Growths& out) {
  std::vector<int> growing(tables.component_area.size(), 0);  // per component
  int excess = 0;  // growths beyond one per component still growing
  auto count = [&](int component, int change) {
    excess -= std::max(growing[component] - 1, 0);
    growing[component] += change;
    excess += std::max(growing[component] - 1, 0);
  };
  std::vector<int> active;
  for (const int e : cut_edges)
    for (const int seed : {tables.edge_faces[e].first, tables.edge_faces[e].second}) {
      if (seed < 0 || out.growth[seed] >= 0) continue;
      const int c = static_cast<int>(out.growths.size());
      out.growths.push_back({{}, seed, tables.face_component[seed], 0.0});
      out.reach(seed, c);
      count(out.growths[c].component, 1);
      active.push_back(c);
    }
  std::vector<int> next;
  std::vector<char> queued(out.growths.size(), 0);
  while (excess > 0 && !active.empty()) {
    next.clear();
    for (int c : active) {
      // Joined another (grown as part of its root), or completed by a growth that joined it
      // earlier in this round.
      if (out.joined.find(c) != c || out.growths[c].stack.empty()) continue;
      auto& stack = out.growths[c].stack;
      const int f = stack.back();
      stack.pop_back();
      out.growths[c].lowest_face = std::min(out.growths[c].lowest_face, f);
      for (int k = 0; k < 3; ++k) {
        const int h = tables.face_neighbours[f][k];
        if (cut[tables.face_edges[f][k]] || h < 0) continue;
        if (out.growth[h] < 0) {
          out.reach(h, c);
          continue;
        }
        const int other = out.joined.find(out.growth[h]);
        if (other == c) continue;
        // Two growths of one piece (both still growing: a complete one has no neighbour
        // outside it): the root keeps both stacks.
        out.joined.unite(c, other);
        const int root = out.joined.find(c), gone = root == c ? other : c;
        auto& kept = out.growths[root];
        auto& moved = out.growths[gone];
        kept.stack.insert(kept.stack.end(), moved.stack.begin(), moved.stack.end());
        moved.stack.clear();
        kept.lowest_face = std::min(kept.lowest_face, moved.lowest_face);
        count(kept.component, -1);
        c = root;
      }
      if (out.growths[c].stack.empty()) {
        count(out.growths[c].component, -1);  // complete
      } else if (!queued[c]) {
        queued[c] = 1;
        next.push_back(c);
      }
    }
    std::swap(active, next);
    for (const int c : active) queued[c] = 0;
  }
}

/// The rims when the growths tell the largest piece for sure; false when they cannot (several
/// components with a piece still growing, or one within rounding of a complete piece).
bool rims_from_growths(const Mesh& mesh, const MeshTables& tables, const std::vector<char>& cut,
                       const std::vector<int>& cut_edges, Growths& grown,
                       detail::RegionScratch& scratch, std::vector<std::vector<int>>& rims) {
  auto& growths = grown.growths;
  std::vector<int> roots, complete;
  int open = -1;  // the root still growing
  for (size_t c = 0; c < growths.size(); ++c) {
    if (grown.joined.find(static_cast<int>(c)) != static_cast<int>(c)) continue;
    roots.push_back(static_cast<int>(c));
    if (growths[c].stack.empty()) {
      complete.push_back(static_cast<int>(c));
    } else {
      if (open >= 0) return false;
      open = static_cast<int>(c);
    }
  }
  std::vector<double> cut_off_area(tables.component_area.size(), 0.0);
  // A complete growth reached its whole piece, so grow_piece marks only faces in `reached`.
  auto& marks = scratch.piece;
  for (const int c : complete) {
    auto& g = growths[c];
    g.area = detail::grow_piece(mesh, tables, cut, g.lowest_face, 0, marks);
    cut_off_area[g.component] += g.area;
  }
  for (const int f : grown.reached) marks[f] = -1;
  // Candidates for the largest piece: the complete pieces, the components not cut (whole
  // pieces, measured as face_pieces measures them) and the piece still growing, as (area,
  // lowest face); the largest area wins, the lowest face on a tie (face_pieces order).
  std::vector<char> is_cut(tables.component_area.size(), 0);
  for (const int c : roots) is_cut[growths[c].component] = 1;
  double best_area = -1.0;
  int best_face = -1;  // the lowest face of the largest piece
  for (size_t k = 0; k < is_cut.size(); ++k)
    if (!is_cut[k] && tables.component_area[k] > best_area) {
      best_area = tables.component_area[k];
      best_face = tables.component_first_face[k];
    }
  for (const int c : complete) {
    const auto& g = growths[c];
    if (g.area > best_area || (g.area == best_area && g.lowest_face < best_face)) {
      best_area = g.area;
      best_face = g.lowest_face;
    }
  }
  if (open >= 0) {
    const int component = growths[open].component;
    const double open_area =  // within rounding
        tables.component_area[component] - cut_off_area[component];
    if (!(open_area > (1.0 + kAreaMargin) * best_area)) return false;
  }
  // Number the complete pieces by lowest face, as face_pieces does; the open piece, the
  // largest, last.
  std::vector<int> order = complete;
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return growths[a].lowest_face < growths[b].lowest_face;
  });
  const int open_piece = static_cast<int>(growths.size());
  int largest = open_piece;
  if (open < 0)
    for (const int c : order)
      if (growths[c].lowest_face == best_face) largest = c;
  auto& piece = scratch.face_value;  // written at every face of a cut edge, read only there
  for (const int e : cut_edges)
    for (const int f : {tables.edge_faces[e].first, tables.edge_faces[e].second})
      if (f >= 0) {
        const int root = grown.joined.find(grown.growth[f]);
        piece[f] = root == open ? open_piece : root;
      }
  rims = rims_of(tables, cut_edges, piece, open_piece + 1, largest, order);
  return true;
}

/// Rims of the pieces a cut makes of the surface (faces joined across edges not cut), every
/// piece but the largest, in face_pieces order (by lowest face); each rim is its cut edges in
/// index order. `cut_edges` lists the cut edges in index order.
///
/// Most cuts cut small parts off a large rest, so the pieces are grown from the cut edges until
/// only the rest is left growing (Growths): the work is the small pieces', not the mesh's.
/// Where that cannot tell the largest piece for sure (several components left growing, areas
/// within rounding of each other), every piece is measured as face_pieces does.
std::vector<std::vector<int>> rims_but_largest(const Mesh& mesh, const MeshTables& tables,
                                               const std::vector<char>& cut,
                                               const std::vector<int>& cut_edges,
                                               detail::RegionScratch& scratch) {
  std::vector<std::vector<int>> rims;
  {
    Growths grown(scratch, 2 * static_cast<int>(cut_edges.size()));
    grow_from_cut_edges(tables, cut, cut_edges, grown);
    if (rims_from_growths(mesh, tables, cut, cut_edges, grown, scratch, rims)) return rims;
  }
  const detail::FacePieces pieces = detail::face_pieces(mesh, tables, cut);
  const auto& area = pieces.area;
  const int largest = static_cast<int>(std::max_element(area.begin(), area.end()) - area.begin());
  std::vector<int> order(area.size());
  std::iota(order.begin(), order.end(), 0);
  return rims_of(tables, cut_edges, pieces.piece, static_cast<int>(area.size()), largest, order);
}

/// Vertex path from `from` to `to` in a tree given by BFS parents rooted at `to`.
VertexPath path_to_root(int from, const std::vector<int>& parent) {
  VertexPath path{from};
  while (parent[path.back()] != path.back()) path.push_back(parent[path.back()]);
  return path;
}

/// Of the independent cycles of a graph (BFS tree plus one non-tree edge each), the one of
/// largest H sum. `removed` marks vertices that are not part of the graph any more.
VertexPath heaviest_cycle(const Mesh& mesh, const MeshTables& tables, const VectorXd& H,
                          const EdgeGraph& graph, const std::vector<char>& removed,
                          const std::vector<int>& vertices, detail::RegionScratch& scratch) {
  const Adjacency& adjacency = graph.adjacency;
  // Only the graph's vertices and edges are read: set there.
  auto& parent = scratch.vertex_a;
  auto& level = scratch.vertex_b;
  auto& seen_edge = scratch.edge_flag;
  for (const int v : graph.vertices) {
    parent[v] = level[v] = -1;
    for (const auto& [w, e] : adjacency[v]) seen_edge[e] = 0;
  }
  std::vector<int> non_tree;
  for (const int root : vertices) {
    if (level[root] >= 0) continue;
    level[root] = 0;
    parent[root] = root;
    std::deque<int> queue{root};
    while (!queue.empty()) {
      const int v = queue.front();
      queue.pop_front();
      for (const auto& [w, e] : adjacency[v]) {
        if (removed[w] || seen_edge[e]) continue;
        seen_edge[e] = 1;
        if (level[w] < 0) {
          level[w] = level[v] + 1;
          parent[w] = v;
          queue.push_back(w);
        } else {
          non_tree.push_back(e);
        }
      }
    }
  }
  VertexPath best;
  double best_weight = -std::numeric_limits<double>::infinity();
  for (const int e : non_tree) {
    int a = mesh.edges()(e, 0), b = mesh.edges()(e, 1);
    VertexPath up_a{a}, up_b{b};
    while (a != b) {
      if (level[a] >= level[b]) up_a.push_back(a = parent[a]);
      else up_b.push_back(b = parent[b]);
    }
    VertexPath cycle = up_a;  // e.a .. lowest common ancestor .. e.b
    for (int i = static_cast<int>(up_b.size()) - 2; i >= 0; --i) cycle.push_back(up_b[i]);
    if (cycle.size() < 3) continue;
    double weight = 0.0;
    for (size_t i = 0; i < cycle.size(); ++i) weight += H(tables.loop_edge(mesh, cycle, i));
    if (weight > best_weight) {
      best_weight = weight;
      best = std::move(cycle);
    }
  }
  return best;
}

/// Splits a set of edges in which every vertex has even degree (the rim of a piece of surface)
/// into simple cycles: walk unused edges until the walk comes back to a vertex it has visited,
/// cut that cycle off, go on.
std::vector<VertexPath> simple_cycles(const Mesh& mesh, const std::vector<int>& edges,
                                      detail::RegionScratch& scratch) {
  // The rim's vertices numbered 0, 1, ... (scratch.vertex_index, reset on return); the
  // adjacency lists hold (neighbour, position of the edge in `edges`), in the order of `edges`.
  auto& local = scratch.vertex_index;
  std::vector<int> vertices;
  auto local_of = [&](int v) {
    if (local[v] < 0) {
      local[v] = static_cast<int>(vertices.size());
      vertices.push_back(v);
    }
    return local[v];
  };
  std::vector<std::vector<std::pair<int, int>>> adjacency;
  for (size_t i = 0; i < edges.size(); ++i) {
    const int a = local_of(mesh.edges()(edges[i], 0)), b = local_of(mesh.edges()(edges[i], 1));
    adjacency.resize(vertices.size());
    adjacency[a].emplace_back(mesh.edges()(edges[i], 1), static_cast<int>(i));
    adjacency[b].emplace_back(mesh.edges()(edges[i], 0), static_cast<int>(i));
  }
  std::vector<char> used(edges.size(), 0);
  std::vector<int> position(vertices.size(), -1);  // per local vertex
  auto at = [&](int v) -> int& { return position[local[v]]; };
  std::vector<VertexPath> cycles;
  for (size_t start = 0; start < edges.size(); ++start) {
    if (used[start]) continue;
    VertexPath walk{mesh.edges()(edges[start], 0)};
    at(walk[0]) = 0;
    int v = walk[0];
    while (true) {
      int next = -1;
      for (const auto& [w, i] : adjacency[local[v]])
        if (!used[i]) {
          used[i] = 1;
          next = w;
          break;
        }
      if (next < 0) break;  // an open trail (odd degrees): nothing to close
      if (at(next) >= 0) {
        // Cut off the cycle next .. v .. next.
        VertexPath cycle(walk.begin() + at(next), walk.end());
        for (size_t i = 1; i < cycle.size(); ++i) at(cycle[i]) = -1;
        walk.resize(at(next) + 1);
        if (cycle.size() >= 3) cycles.push_back(std::move(cycle));
        v = next;
        continue;
      }
      at(next) = static_cast<int>(walk.size());
      walk.push_back(next);
      v = next;
    }
    for (const int w : walk) at(w) = -1;
  }
  for (const int v : vertices) local[v] = -1;
  return cycles;
}

/// 2-core by leaf stripping: marks the vertices stripped and returns what remains, the
/// region's loops.
std::vector<int> strip_spurs(const EdgeGraph& graph, std::vector<int>& degree,
                             std::vector<char>& stripped) {
  // Only the graph's vertices are read: set there.
  for (const int v : graph.vertices) {
    degree[v] = graph.degree(v);
    stripped[v] = 0;
  }
  std::vector<int> leaves;
  for (const int v : graph.vertices)
    if (degree[v] <= 1) leaves.push_back(v);
  while (!leaves.empty()) {
    const int v = leaves.back();
    leaves.pop_back();
    if (stripped[v]) continue;
    stripped[v] = 1;
    for (const auto& [w, e] : graph.adjacency[v])
      if (!stripped[w] && --degree[w] == 1) leaves.push_back(w);
  }
  std::vector<int> core;
  for (const int v : graph.vertices)
    if (!stripped[v]) core.push_back(v);
  return core;
}

/// The core's cycles cut the surface into pieces. Every piece but the largest is a part the
/// region surrounds (an arm it rings, each leg where a region covers the underside of an
/// octopus), and its rim is one closed boundary. Holes of a few faces were filled before
/// thinning; a piece still small becomes a tiny segment that merge_small_segments absorbs.
std::vector<Contour> loops_of_core(const Mesh& mesh, const MeshTables& tables, const VectorXd& H,
                                   const EdgeGraph& graph, const std::vector<char>& stripped,
                                   const std::vector<int>& core, detail::RegionScratch& scratch) {
  std::vector<Contour> out;
  // All zero outside the calls; reset at cut_edges on return (or when an exception leaves the
  // scratch to be dropped).
  auto& cut = scratch.cut;
  std::vector<int> cut_edges;
  for (const int v : core)
    for (const auto& [w, e] : graph.adjacency[v])
      if (!stripped[w] && !cut[e]) {
        cut[e] = 1;
        cut_edges.push_back(e);
      }
  std::sort(cut_edges.begin(), cut_edges.end());
  const auto rims = rims_but_largest(mesh, tables, cut, cut_edges, scratch);
  for (const int e : cut_edges) cut[e] = 0;
  for (const auto& rim : rims)
    for (auto& cycle : simple_cycles(mesh, rim, scratch)) out.push_back({std::move(cycle), true});
  // A ring around a handle (a chair's back support, joined to the seat at both ends) cuts
  // nothing off on its own, yet it is a boundary: with the ring at the support's other end it
  // separates the support. Keep the region's heaviest cycle then.
  if (out.empty()) {
    Contour loop{heaviest_cycle(mesh, tables, H, graph, stripped, core, scratch), true};
    if (loop.vertices.size() >= 3) out.push_back(std::move(loop));
  }
  return out;
}

/// A tree. The thesis keeps the two external branches with the largest sum of H and the
/// internal branches joining them (figure 4.7). After thinning a wide region the tree is a
/// spine with many short spurs, where "the branch to the first junction" is a spur even at the
/// spine's ends; so we keep the leaf-to-leaf path of largest H sum (the tree's heaviest path,
/// found by two farthest-point searches), which is the thesis' choice when spurs are short.
std::vector<Contour> heaviest_path_of_tree(const VectorXd& H, const EdgeGraph& graph,
                                           detail::RegionScratch& scratch) {
  // Only the graph's vertices are read: set there.
  auto& weight = scratch.vertex_weight;
  auto heaviest_from = [&](int start, std::vector<int>& parent) {
    for (const int v : graph.vertices) {
      weight[v] = -1.0;
      parent[v] = -1;
    }
    weight[start] = 0.0;
    parent[start] = start;
    std::vector<int> stack{start};
    int best = start;
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      if (weight[v] > weight[best]) best = v;
      for (const auto& [w, e] : graph.adjacency[v])
        if (parent[w] < 0) {
          parent[w] = v;
          weight[w] = weight[v] + std::max(H(e), 0.0) + kTreeEdgeWeight;
          stack.push_back(w);
        }
    }
    return best;
  };
  auto& parent = scratch.vertex_a;
  const int first = heaviest_from(graph.vertices.front(), parent);
  const int second = heaviest_from(first, parent);
  if (first == second) return {};
  return {Contour{path_to_root(second, parent), false}};
}

}  // namespace

namespace detail {

std::vector<Contour> prune_branches(const Mesh& mesh, const MeshTables& tables, const VectorXd& H,
                                    const EdgeSet& thinned, RegionScratch& scratch) {
  if (thinned.empty()) return {};
  const EdgeGraph graph(mesh, thinned, scratch);
  const std::vector<char>& stripped = scratch.vertex_flag;
  const std::vector<int> core = strip_spurs(graph, scratch.vertex_b, scratch.vertex_flag);
  if (!core.empty()) return loops_of_core(mesh, tables, H, graph, stripped, core, scratch);
  return heaviest_path_of_tree(H, graph, scratch);
}

}  // namespace detail

std::vector<Contour> prune_branches(const Mesh& mesh, const VectorXd& H, const EdgeSet& thinned) {
  detail::check_edge_function(mesh, H);
  detail::RegionScratch scratch(mesh);
  return detail::prune_branches(mesh, detail::MeshTables(mesh), H, thinned, scratch);
}

}  // namespace meshseg
