#include "meshseg/segmentation.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <numeric>
#include <queue>
#include <sstream>
#include <utility>

#include <tbb/parallel_for.h>

#include "meshseg/edge_features.h"
#include "meshseg/errors.h"
#include "union_find.h"

namespace meshseg {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

void check_edge_function(const Mesh& mesh, const VectorXd& H) {
  if (H.size() != mesh.num_edges()) {
    std::ostringstream s;
    s << "H has " << H.size() << " values, the mesh has " << mesh.num_edges() << " edges";
    throw InvalidInput(s.str());
  }
  for (Eigen::Index e = 0; e < H.size(); ++e)
    if (!std::isfinite(H(e)))
      throw InvalidInput("H of edge " + std::to_string(e) + " is not finite");
}

/// Connectivity that the stages look up in their inner loops, as flat arrays: OpenMesh's
/// find_halfedge and circulators cost more than the work around them. Built once per segment()
/// call and only read afterwards, so the levels that run in parallel share it.
struct MeshTables {
  std::vector<std::array<int, 3>> face_edges;       ///< in OpenMesh's halfedge order
  std::vector<std::array<int, 3>> face_neighbours;  ///< the face across each of face_edges, or -1
  std::vector<std::pair<int, int>> edge_faces;      ///< as Mesh::edge_faces
  /// Edge to each neighbour, parallel to Mesh::adjacency_targets().
  std::vector<int> adjacency_edges;
  double mean_edge_length = 1.0;  ///< on the normalised mesh
  /// x, y and z of the normalised positions, each contiguous (for vectorised loops).
  std::array<Eigen::ArrayXd, 3> coordinates;
  /// Connected components of the faces: each face's, and each one's area (as face_pieces sums
  /// it) and lowest face.
  std::vector<int> face_component;
  std::vector<double> component_area;
  std::vector<int> component_first_face;

  explicit MeshTables(const Mesh& mesh);

  /// Edge index of the mesh edge joining u and v, or -1.
  int edge_between(const Mesh& mesh, int u, int v) const {
    const auto& off = mesh.adjacency_offsets();
    const auto& targets = mesh.adjacency_targets();
    for (int i = off[u]; i < off[u + 1]; ++i)
      if (targets[i] == v) return adjacency_edges[i];
    return -1;
  }
  /// Edge from the i-th vertex of a closed loop to the next one (the last to the first).
  int loop_edge(const Mesh& mesh, const VertexPath& loop, size_t i) const {
    return edge_between(mesh, loop[i], loop[(i + 1) % loop.size()]);
  }
};

/// Every loop's vertices are in range and consecutive ones (the last and the first too) are
/// joined by a mesh edge.
void check_loops(const Mesh& mesh, const MeshTables& tables, const std::vector<VertexPath>& loops) {
  const int nv = mesh.num_vertices();
  for (size_t l = 0; l < loops.size(); ++l) {
    const auto& loop = loops[l];
    for (size_t i = 0; i < loop.size(); ++i) {
      const int u = loop[i], v = loop[(i + 1) % loop.size()];
      if (u < 0 || u >= nv || v < 0 || v >= nv)
        throw InvalidInput("boundary loop " + std::to_string(l) + " has a vertex out of range");
      if (tables.edge_between(mesh, u, v) < 0)
        throw InvalidInput("boundary loop " + std::to_string(l) + ": vertices " +
                           std::to_string(u) + " and " + std::to_string(v) +
                           " are not joined by an edge");
    }
  }
}

/// Ring distance (edge hops) of every vertex from `sources`, up to `rings`; -1 farther away.
std::vector<int> ring_depths(const Mesh& mesh, const std::vector<int>& sources, int rings) {
  const auto& off = mesh.adjacency_offsets();
  const auto& targets = mesh.adjacency_targets();
  std::vector<int> depth(mesh.num_vertices(), -1);
  std::deque<int> queue;
  for (const int v : sources) {
    depth[v] = 0;
    queue.push_back(v);
  }
  while (!queue.empty()) {
    const int v = queue.front();
    queue.pop_front();
    if (depth[v] >= rings) continue;
    for (int i = off[v]; i < off[v + 1]; ++i)
      if (depth[targets[i]] < 0) {
        depth[targets[i]] = depth[v] + 1;
        queue.push_back(targets[i]);
      }
  }
  return depth;
}

/// Faces joined across edges that are not cut: the piece of every face and each piece's area.
struct FacePieces {
  std::vector<int> piece;
  std::vector<double> area;
};

/// Labels the piece of `start` (faces joined across edges not cut, and not labelled yet) `c`
/// and returns its area. A piece's area is summed in this order from its lowest face, so a
/// piece measured on its own from there has the very same area as in face_pieces.
double grow_piece(const Mesh& mesh, const MeshTables& tables, const std::vector<char>& cut,
                  int start, int c, std::vector<int>& piece) {
  double area = 0.0;
  std::vector<int> stack{start};
  piece[start] = c;
  while (!stack.empty()) {
    const int g = stack.back();
    stack.pop_back();
    area += mesh.face_areas()(g);
    for (int k = 0; k < 3; ++k) {
      if (cut[tables.face_edges[g][k]]) continue;
      const int opposite = tables.face_neighbours[g][k];
      if (opposite >= 0 && piece[opposite] < 0) {
        piece[opposite] = c;
        stack.push_back(opposite);
      }
    }
  }
  return area;
}

FacePieces face_pieces(const Mesh& mesh, const MeshTables& tables, const std::vector<char>& cut) {
  FacePieces out;
  out.piece.assign(mesh.num_faces(), -1);
  for (int f = 0; f < mesh.num_faces(); ++f)
    if (out.piece[f] < 0)
      out.area.push_back(
          grow_piece(mesh, tables, cut, f, static_cast<int>(out.area.size()), out.piece));
  return out;
}

MeshTables::MeshTables(const Mesh& mesh) {
  const auto& om = mesh.om();
  const int ne = mesh.num_edges(), nf = mesh.num_faces();
  edge_faces.resize(ne);
  for (int e = 0; e < ne; ++e) edge_faces[e] = mesh.edge_faces(e);
  face_edges.resize(nf);
  face_neighbours.resize(nf);
  for (const auto fh : om.faces()) {
    int k = 0;
    for (const auto heh : om.fh_range(fh)) {
      const int e = om.edge_handle(heh).idx();
      const auto opposite = om.face_handle(om.opposite_halfedge_handle(heh));
      face_edges[fh.idx()][k] = e;
      face_neighbours[fh.idx()][k] = opposite.is_valid() ? opposite.idx() : -1;
      ++k;
    }
  }
  // The same fill order as Mesh's adjacency rows (edge order), so the slots line up.
  adjacency_edges.resize(mesh.adjacency_targets().size());
  std::vector<int> fill(mesh.adjacency_offsets().begin(), mesh.adjacency_offsets().end() - 1);
  for (int e = 0; e < ne; ++e) {
    adjacency_edges[fill[mesh.edges()(e, 0)]++] = e;
    adjacency_edges[fill[mesh.edges()(e, 1)]++] = e;
  }
  double sum = 0.0;
  const auto& P = mesh.normalized_positions();
  for (int e = 0; e < ne; ++e)
    sum += (P.row(mesh.edges()(e, 0)) - P.row(mesh.edges()(e, 1))).norm();
  mean_edge_length = ne > 0 ? sum / ne : 1.0;
  for (int k = 0; k < 3; ++k) coordinates[k] = P.col(k).array();
  FacePieces components = face_pieces(mesh, *this, std::vector<char>(ne, 0));
  face_component = std::move(components.piece);
  component_area = std::move(components.area);
  component_first_face.assign(component_area.size(), -1);
  for (int f = nf - 1; f >= 0; --f) component_first_face[face_component[f]] = f;
}

/// Per-vertex mean of H over the vertex's edges.
VectorXd vertex_mean_edge_function(const Mesh& mesh, const VectorXd& H) {
  VectorXd sum = VectorXd::Zero(mesh.num_vertices());
  Eigen::VectorXi count = Eigen::VectorXi::Zero(mesh.num_vertices());
  for (int e = 0; e < mesh.num_edges(); ++e)
    for (int k = 0; k < 2; ++k) {
      sum(mesh.edges()(e, k)) += H(e);
      ++count(mesh.edges()(e, k));
    }
  for (int v = 0; v < mesh.num_vertices(); ++v)
    if (count(v) > 0) sum(v) /= count(v);
  return sum;
}

/// Min-max normalisation into [0, 1] (a constant field becomes 0).
VectorXd normalized01(const VectorXd& x) {
  const double lo = x.minCoeff(), hi = x.maxCoeff();
  if (!(hi > lo)) return VectorXd::Zero(x.size());
  return (x.array() - lo) / (hi - lo);
}

/// 1 - the vertex mean of H normalised to [0, 1]: low where the learned function is high.
VectorXd low_edge_function(const Mesh& mesh, const VectorXd& H) {
  return VectorXd::Ones(mesh.num_vertices()) - normalized01(vertex_mean_edge_function(mesh, H));
}

/// Length of a vertex path on the normalised mesh (closed: with the last-to-first step).
double path_length(const Mesh& mesh, const VertexPath& path, bool closed) {
  const auto& P = mesh.normalized_positions();
  double length = 0.0;
  for (size_t i = 0; i + 1 < path.size(); ++i) length += (P.row(path[i]) - P.row(path[i + 1])).norm();
  if (closed && path.size() > 2) length += (P.row(path.back()) - P.row(path.front())).norm();
  return length;
}

/// Area of the smaller side of a loop, over the area of the disc of the loop's length: about 1
/// for a patch on a flat or gently curved surface, 2 for a hemispherical cap, 1 + 2h/r for a
/// cylinder of length h and radius r. Infinity when the loop alone separates nothing (a ring
/// around a handle).
double part_compactness(const Mesh& mesh, const MeshTables& tables, const VertexPath& loop) {
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  std::vector<char> cut(mesh.num_edges(), 0);
  for (size_t i = 0; i < loop.size(); ++i) {
    const int e = tables.loop_edge(mesh, loop, i);
    if (e >= 0) cut[e] = 1;
  }
  // The loop's two sides are the pieces on either side of its first edge. They grow one face
  // at a time each, so that the work is about twice the smaller side's, not the whole mesh:
  // a complete side that has less area than the other has grown already is the smaller one.
  const auto [f0, f1] = tables.edge_faces[tables.edge_between(mesh, loop[0], loop[1])];
  if (f1 < 0) return kInfinity;
  std::vector<int> side(mesh.num_faces(), -1);
  std::array<std::vector<int>, 2> stack{std::vector<int>{f0}, std::vector<int>{f1}}, faces;
  std::array<double, 2> grown{0.0, 0.0};
  side[f0] = 0;
  side[f1] = 1;
  auto grow_one_face = [&](int s) {  // false when the sides meet: the loop separates nothing
    const int g = stack[s].back();
    stack[s].pop_back();
    faces[s].push_back(g);
    grown[s] += mesh.face_areas()(g);
    for (int k = 0; k < 3; ++k) {
      const int h = tables.face_neighbours[g][k];
      if (cut[tables.face_edges[g][k]] || h < 0) continue;
      if (side[h] == 1 - s) return false;
      if (side[h] < 0) {
        side[h] = s;
        stack[s].push_back(h);
      }
    }
    return true;
  };
  // The area face_pieces gives a side: summed from its lowest face (the growth above sums in
  // another order, and is only compared with a margin far above its rounding).
  auto exact_area = [&](int s) {
    std::vector<int> piece(mesh.num_faces(), -1);
    return grow_piece(mesh, tables, cut, *std::min_element(faces[s].begin(), faces[s].end()), 0,
                      piece);
  };
  constexpr double kMargin = 1e-9;
  double smaller = kInfinity;
  while (smaller == kInfinity) {
    for (int s = 0; s < 2; ++s)
      if (!stack[s].empty() && !grow_one_face(s)) return kInfinity;
    if (stack[0].empty() && stack[1].empty())
      smaller = std::min(exact_area(0), exact_area(1));
    else
      for (int s = 0; s < 2; ++s)
        if (stack[s].empty() && grown[s] < (1.0 - kMargin) * grown[1 - s]) smaller = exact_area(s);
  }
  const double length = path_length(mesh, loop, true);
  return smaller / (length * length / (4.0 * M_PI));
}

/// Neighbours in the graph formed by a set of mesh edges.
struct EdgeGraph {
  std::vector<std::vector<std::pair<int, int>>> adjacency;  // vertex -> (neighbour, edge)
  std::vector<int> vertices;

  EdgeGraph(const Mesh& mesh, const EdgeSet& edges) : adjacency(mesh.num_vertices()) {
    for (const int e : edges) {
      const int a = mesh.edges()(e, 0), b = mesh.edges()(e, 1);
      if (adjacency[a].empty()) vertices.push_back(a);
      if (adjacency[b].empty()) vertices.push_back(b);
      adjacency[a].emplace_back(b, e);
      adjacency[b].emplace_back(a, e);
    }
    std::sort(vertices.begin(), vertices.end());
  }
  int degree(int v) const { return static_cast<int>(adjacency[v].size()); }
};

/// Rims of the pieces a cut makes of the surface (faces joined across edges not cut), every
/// piece but the largest, in face_pieces order (by lowest face); each rim is its cut edges in
/// index order. `cut_edges` lists the cut edges in index order.
///
/// Most cuts cut small parts off a large rest, so the pieces are grown from the cut edges and a
/// growth stops once it holds more than half of its connected component: that is the largest
/// piece there, and the work is the small pieces', not the mesh's. Where that cannot tell the
/// largest piece for sure (no piece over half, several components cut, areas within rounding
/// of each other), every piece is measured as face_pieces does.
std::vector<std::vector<int>> rims_but_largest(const Mesh& mesh, const MeshTables& tables,
                                               const std::vector<char>& cut,
                                               const std::vector<int>& cut_edges) {
  constexpr double kMargin = 1e-9;  // far above the rounding of a sum of face areas
  const int nf = mesh.num_faces();
  auto rims_of = [&](const std::vector<int>& piece, int num_pieces, int largest,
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
  };

  // Grow the piece of each cut edge's faces; `growth` labels the faces reached.
  struct Growth {
    bool complete = true;  // false: stopped, part of its component's piece over half
    int lowest_face = 0;
    double area = 0.0;  // when complete, as face_pieces sums it
  };
  std::vector<Growth> growths;
  std::vector<int> growth(nf, -1);
  std::vector<int> stack;
  int stopped_component = -1;
  bool several_stopped = false;
  for (const int e : cut_edges)
    for (const int seed : {tables.edge_faces[e].first, tables.edge_faces[e].second}) {
      if (seed < 0 || growth[seed] >= 0) continue;
      const int c = static_cast<int>(growths.size());
      const int component = tables.face_component[seed];
      const double half = 0.5 * (1.0 + kMargin) * tables.component_area[component];
      Growth g;
      g.lowest_face = seed;
      double grown = 0.0;
      stack.assign(1, seed);
      growth[seed] = c;
      while (!stack.empty() && g.complete) {
        const int f = stack.back();
        stack.pop_back();
        g.lowest_face = std::min(g.lowest_face, f);
        grown += mesh.face_areas()(f);
        if (grown > half) g.complete = false;
        for (int k = 0; k < 3 && g.complete; ++k) {
          const int h = tables.face_neighbours[f][k];
          if (cut[tables.face_edges[f][k]] || h < 0) continue;
          // A complete piece has no neighbour outside it: this is a stopped growth's piece.
          if (growth[h] >= 0 && growth[h] != c) g.complete = false;
          if (growth[h] < 0) {
            growth[h] = c;
            stack.push_back(h);
          }
        }
      }
      if (!g.complete) {
        several_stopped |= stopped_component >= 0 && stopped_component != component;
        stopped_component = component;
      }
      growths.push_back(g);
    }

  if (!several_stopped) {
    std::vector<int> scratch(nf, -1);
    std::vector<double> cut_off_area(tables.component_area.size(), 0.0);
    for (auto& g : growths)
      if (g.complete) {
        g.area = grow_piece(mesh, tables, cut, g.lowest_face, 0, scratch);
        cut_off_area[tables.face_component[g.lowest_face]] += g.area;
      }
    // Candidates for the largest piece: the complete pieces, the components not cut (whole
    // pieces, measured as face_pieces measures them) and the stopped piece, as (area, lowest
    // face); the largest area wins, the lowest face on a tie (face_pieces order).
    std::vector<char> is_cut(tables.component_area.size(), 0);
    for (const auto& g : growths) is_cut[tables.face_component[g.lowest_face]] = 1;
    double best_area = -1.0;
    int best_face = -1;  // the lowest face of the largest piece
    for (size_t k = 0; k < is_cut.size(); ++k)
      if (!is_cut[k] && tables.component_area[k] > best_area) {
        best_area = tables.component_area[k];
        best_face = tables.component_first_face[k];
      }
    for (const auto& g : growths)
      if (g.complete && (g.area > best_area || (g.area == best_area && g.lowest_face < best_face))) {
        best_area = g.area;
        best_face = g.lowest_face;
      }
    const bool stopped = stopped_component >= 0;
    const double stopped_area =  // within rounding
        stopped ? tables.component_area[stopped_component] - cut_off_area[stopped_component] : 0.0;
    if (!stopped || stopped_area > (1.0 + kMargin) * best_area) {
      // Number the complete pieces by lowest face, as face_pieces does; the stopped piece,
      // the largest, last.
      std::vector<int> order;
      for (size_t c = 0; c < growths.size(); ++c)
        if (growths[c].complete) order.push_back(static_cast<int>(c));
      std::sort(order.begin(), order.end(), [&](int a, int b) {
        return growths[a].lowest_face < growths[b].lowest_face;
      });
      const int stopped_piece = static_cast<int>(growths.size());
      int largest = stopped_piece;
      if (!stopped)
        for (const int c : order)
          if (growths[c].lowest_face == best_face) largest = c;
      std::vector<int> piece(nf, -1);
      for (const int e : cut_edges)
        for (const int f : {tables.edge_faces[e].first, tables.edge_faces[e].second})
          if (f >= 0) piece[f] = growths[growth[f]].complete ? growth[f] : stopped_piece;
      return rims_of(piece, stopped_piece + 1, largest, order);
    }
  }

  const FacePieces pieces = face_pieces(mesh, tables, cut);
  const auto& area = pieces.area;
  const int largest = static_cast<int>(std::max_element(area.begin(), area.end()) - area.begin());
  std::vector<int> order(area.size());
  std::iota(order.begin(), order.end(), 0);
  return rims_of(pieces.piece, static_cast<int>(area.size()), largest, order);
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
                          const std::vector<std::vector<std::pair<int, int>>>& adjacency,
                          const std::vector<char>& removed, const std::vector<int>& vertices) {
  const int nv = mesh.num_vertices();
  std::vector<int> parent(nv, -1), level(nv, -1);
  std::vector<char> seen_edge(mesh.num_edges(), 0);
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
    for (size_t i = 0; i < cycle.size(); ++i)
      weight += H(tables.loop_edge(mesh, cycle, i));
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
std::vector<VertexPath> simple_cycles(const Mesh& mesh, const std::vector<int>& edges) {
  std::vector<std::vector<std::pair<int, int>>> adjacency(mesh.num_vertices());
  for (const int e : edges) {
    adjacency[mesh.edges()(e, 0)].emplace_back(mesh.edges()(e, 1), e);
    adjacency[mesh.edges()(e, 1)].emplace_back(mesh.edges()(e, 0), e);
  }
  std::vector<char> used(mesh.num_edges(), 0);
  std::vector<int> position(mesh.num_vertices(), -1);
  std::vector<VertexPath> cycles;
  for (const int start_edge : edges) {
    if (used[start_edge]) continue;
    VertexPath walk{mesh.edges()(start_edge, 0)};
    position[walk[0]] = 0;
    int v = walk[0];
    while (true) {
      int next = -1;
      for (const auto& [w, e] : adjacency[v])
        if (!used[e]) {
          used[e] = 1;
          next = w;
          break;
        }
      if (next < 0) break;  // an open trail (odd degrees): nothing to close
      if (position[next] >= 0) {
        // Cut off the cycle next .. v .. next.
        VertexPath cycle(walk.begin() + position[next], walk.end());
        for (size_t i = 1; i < cycle.size(); ++i) position[cycle[i]] = -1;
        walk.resize(position[next] + 1);
        if (cycle.size() >= 3) cycles.push_back(std::move(cycle));
        v = next;
        continue;
      }
      position[next] = static_cast<int>(walk.size());
      walk.push_back(next);
      v = next;
    }
    for (const int w : walk) position[w] = -1;
  }
  return cycles;
}

}  // namespace

// ---- 1. interest regions -----------------------------------------------------------------

namespace {

/// What interest_regions refuses: H of the wrong size or not finite, a threshold that is not
/// finite, a user edge out of range.
void check_interest_region_input(const Mesh& mesh, const VectorXd& H,
                                 const InterestRegionOptions& options,
                                 const std::vector<EdgeSet>& user_regions) {
  check_edge_function(mesh, H);
  if (!std::isfinite(options.threshold)) throw InvalidInput("threshold must be finite");
  for (size_t r = 0; r < user_regions.size(); ++r)
    for (const int e : user_regions[r])
      if (e < 0 || e >= mesh.num_edges())
        throw InvalidInput("user region " + std::to_string(r) + " has edge " + std::to_string(e) +
                           " out of range [0, " + std::to_string(mesh.num_edges()) + ")");
}

}  // namespace

std::vector<EdgeSet> interest_regions(const Mesh& mesh, const VectorXd& H,
                                      const InterestRegionOptions& options,
                                      const std::vector<EdgeSet>& user_regions) {
  check_interest_region_input(mesh, H, options, user_regions);

  UnionFind components(mesh.num_vertices());
  std::vector<int> selected;
  for (int e = 0; e < mesh.num_edges(); ++e)
    if (H(e) > options.threshold) {
      selected.push_back(e);
      components.unite(mesh.edges()(e, 0), mesh.edges()(e, 1));
    }
  std::vector<int> region_of_root(mesh.num_vertices(), -1);
  std::vector<EdgeSet> regions;
  for (const int e : selected) {
    const int root = components.find(mesh.edges()(e, 0));
    if (region_of_root[root] < 0) {
      region_of_root[root] = static_cast<int>(regions.size());
      regions.emplace_back();
    }
    regions[region_of_root[root]].push_back(e);
  }
  regions.erase(std::remove_if(regions.begin(), regions.end(),
                               [&](const EdgeSet& r) {
                                 return static_cast<int>(r.size()) <
                                        std::max(1, options.min_region_edges);
                               }),
                regions.end());
  std::stable_sort(regions.begin(), regions.end(),
                   [](const EdgeSet& a, const EdgeSet& b) { return a.size() > b.size(); });
  for (const auto& user : user_regions) {
    EdgeSet region(user.begin(), user.end());
    std::sort(region.begin(), region.end());
    region.erase(std::unique(region.begin(), region.end()), region.end());
    if (!region.empty()) regions.push_back(std::move(region));
  }
  return regions;
}

// ---- 2. thinning -------------------------------------------------------------------------

namespace {

// The work is kept to the region and the few rings around it: the region's edges, vertices
// and holes are listed as they are found instead of scanning the whole mesh for them.
EdgeSet thin_region(const Mesh& mesh, const MeshTables& tables, const VectorXd& H,
                    const EdgeSet& region) {
  const int ne = mesh.num_edges(), nf = mesh.num_faces(), nv = mesh.num_vertices();
  if (region.empty()) return {};
  const auto& faces = tables.face_edges;
  const auto& off = mesh.adjacency_offsets();
  const auto& targets = mesh.adjacency_targets();
  const auto& slot_edges = tables.adjacency_edges;
  std::vector<char> in_region(ne, 0), region_vertex(nv, 0);
  std::vector<int> region_edges;     // every edge that was ever in the region, once
  std::vector<int> region_vertices;  // once each
  auto add_edge = [&](int e) {
    if (in_region[e]) return;
    in_region[e] = 1;
    region_edges.push_back(e);
  };
  for (const int e : region) {
    if (e < 0 || e >= ne) throw InvalidInput("region edge " + std::to_string(e) + " out of range");
    add_edge(e);
    for (int k = 0; k < 2; ++k) {
      const int v = mesh.edges()(e, k);
      if (!region_vertex[v]) region_vertices.push_back(v);
      region_vertex[v] = 1;
    }
  }
  // Close one-edge gaps: an edge between two region vertices belongs to the region.
  for (const int v : region_vertices)
    for (int i = off[v]; i < off[v + 1]; ++i)
      if (region_vertex[targets[i]]) add_edge(slot_edges[i]);

  auto covered = [&](int f) {
    return in_region[faces[f][0]] && in_region[faces[f][1]] && in_region[faces[f][2]];
  };
  // Fill small holes: components of faces not covered by the region (joined across non-region
  // edges) all of whose vertices lie within two rings of the region are holes in it (a few
  // below-threshold edges inside a boundary band), not the parts the region separates.
  {
    constexpr int kHoleRings = 2;
    // Mesh distance (in rings, up to kHoleRings) from the region: a component with a vertex
    // farther than that is no hole, since its own BFS below can only be longer.
    const std::vector<int> near_depth = ring_depths(mesh, region_vertices, kHoleRings);
    auto near_region = [&](int f) {
      return near_depth[mesh.faces()(f, 0)] >= 0 && near_depth[mesh.faces()(f, 1)] >= 0 &&
             near_depth[mesh.faces()(f, 2)] >= 0;
    };
    // Every component the region touches has a face on a region vertex: flood from those, and
    // stop a flood as soon as it leaves the rings (that component is no hole). A flood that
    // meets a face of a stopped one is in the same component, so it stops too.
    std::vector<int> component(nf, -1);
    std::vector<std::vector<int>> holes;
    int num_components = 0;
    std::vector<int> stack;
    for (const int v : region_vertices)
      for (int i = off[v]; i < off[v + 1]; ++i)
        for (const int seed : {tables.edge_faces[slot_edges[i]].first,
                               tables.edge_faces[slot_edges[i]].second}) {
          if (seed < 0 || component[seed] >= 0 || covered(seed)) continue;
          const int c = num_components++;
          std::vector<int> members;
          bool is_hole = true;
          stack.assign(1, seed);
          component[seed] = c;
          while (!stack.empty() && is_hole) {
            const int g = stack.back();
            stack.pop_back();
            members.push_back(g);
            if (!near_region(g)) is_hole = false;
            for (int k = 0; k < 3 && is_hole; ++k) {
              if (in_region[faces[g][k]]) continue;
              const int h = tables.face_neighbours[g][k];
              if (h < 0) continue;
              if (component[h] >= 0 && component[h] != c) is_hole = false;
              if (component[h] < 0) {
                component[h] = c;
                stack.push_back(h);
              }
            }
          }
          if (is_hole) holes.push_back(std::move(members));
        }
    std::vector<int> depth(nv, -1);
    std::vector<int> verts;
    for (const auto& hole : holes) {
      // Multi-source BFS from the region vertices of this component, over its own vertices.
      verts.clear();
      for (const int f : hole)
        for (int k = 0; k < 3; ++k) verts.push_back(mesh.faces()(f, k));
      std::sort(verts.begin(), verts.end());
      verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
      std::deque<int> queue;
      for (const int v : verts)
        if (region_vertex[v]) {
          depth[v] = 0;
          queue.push_back(v);
        }
      int max_depth = 0;
      while (!queue.empty()) {
        const int v = queue.front();
        queue.pop_front();
        max_depth = std::max(max_depth, depth[v]);
        if (max_depth > kHoleRings) break;
        for (int i = off[v]; i < off[v + 1]; ++i) {
          const int w = targets[i];
          if (depth[w] >= 0 || !std::binary_search(verts.begin(), verts.end(), w)) continue;
          depth[w] = depth[v] + 1;
          queue.push_back(w);
        }
      }
      const bool reached_all =
          std::all_of(verts.begin(), verts.end(), [&](int v) { return depth[v] >= 0; });
      if (max_depth <= kHoleRings && reached_all)
        for (const int f : hole)
          for (const int e : faces[f]) add_edge(e);
      for (const int v : verts) depth[v] = -1;
    }
  }

  // Peel: an edge on exactly one filled triangle (all three edges in the region) is a free
  // edge of the region; removing it opens that triangle, and the triangle's two other edges
  // keep the region connected (thesis figure 4.6b). Peeling goes from the region's border
  // inwards (depth), lowest H first at equal depth, so what is left runs along the middle of
  // the band and along the crest of H.
  auto filled = [&](int f) { return f >= 0 && covered(f); };
  auto filled_count = [&](int e) {
    const auto [f0, f1] = tables.edge_faces[e];
    return static_cast<int>(filled(f0)) + static_cast<int>(filled(f1));
  };
  // Depth of each region vertex: rings from the region's border (vertices with an edge out).
  // -1 (never reached) counts as 0.
  std::vector<int> vdepth(nv, -1);
  {
    std::deque<int> queue;
    for (const int v : region_vertices) {
      bool border = mesh.om().is_boundary(mesh.om().vertex_handle(v));
      for (int i = off[v]; i < off[v + 1] && !border; ++i) border = !in_region[slot_edges[i]];
      if (border) {
        vdepth[v] = 0;
        queue.push_back(v);
      }
    }
    while (!queue.empty()) {
      const int v = queue.front();
      queue.pop_front();
      for (int i = off[v]; i < off[v + 1]; ++i) {
        const int w = targets[i];
        if (vdepth[w] >= 0 || !in_region[slot_edges[i]]) continue;
        vdepth[w] = vdepth[v] + 1;
        queue.push_back(w);
      }
    }
  }
  auto depth_of = [&](int v) { return std::max(vdepth[v], 0); };
  // (depth, H, edge) orders the free edges totally, so the order they are pushed in does not
  // matter.
  using Key = std::tuple<int, double, int>;
  std::priority_queue<Key, std::vector<Key>, std::greater<Key>> free_edges;
  auto push_if_free = [&](int e) {
    if (in_region[e] && filled_count(e) == 1)
      free_edges.emplace(depth_of(mesh.edges()(e, 0)) + depth_of(mesh.edges()(e, 1)), H(e), e);
  };
  for (const int e : region_edges) push_if_free(e);
  while (true) {
    while (!free_edges.empty()) {
      const int e = std::get<2>(free_edges.top());
      free_edges.pop();
      if (!in_region[e] || filled_count(e) != 1) continue;  // stale entry
      in_region[e] = 0;
      const auto [f0, f1] = tables.edge_faces[e];
      for (const int f : {f0, f1})
        if (f >= 0)
          for (const int g : faces[f]) push_if_free(g);
    }
    // A region covering a whole closed component has no free edge: puncture it at its lowest
    // H edge (the lowest index among equal H) and go on, so that it too ends one edge wide.
    int puncture = -1;
    for (const int e : region_edges)
      if (in_region[e] && filled_count(e) == 2 &&
          (puncture < 0 || H(e) < H(puncture) || (H(e) == H(puncture) && e < puncture)))
        puncture = e;
    if (puncture < 0) break;
    in_region[puncture] = 0;
    const auto [f0, f1] = tables.edge_faces[puncture];
    for (const int f : {f0, f1})
      for (const int g : faces[f]) push_if_free(g);
  }
  EdgeSet out;
  for (const int e : region_edges)
    if (in_region[e]) out.push_back(e);
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

EdgeSet thin_region(const Mesh& mesh, const VectorXd& H, const EdgeSet& region) {
  check_edge_function(mesh, H);
  return thin_region(mesh, MeshTables(mesh), H, region);
}

// ---- 3. branch pruning -------------------------------------------------------------------

namespace {

std::vector<Contour> prune_branches(const Mesh& mesh, const MeshTables& tables, const VectorXd& H,
                                    const EdgeSet& thinned) {
  std::vector<Contour> out;
  if (thinned.empty()) return out;
  EdgeGraph graph(mesh, thinned);
  const int nv = mesh.num_vertices();

  // 2-core by leaf stripping: what remains are the region's loops.
  std::vector<int> degree(nv, 0);
  for (const int v : graph.vertices) degree[v] = graph.degree(v);
  std::vector<char> stripped(nv, 0);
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

  if (!core.empty()) {
    // The core's cycles cut the surface into pieces. Every piece but the largest is a part the
    // region surrounds (an arm it rings, each leg where a region covers the underside of an
    // octopus), and its rim is one closed boundary. Holes of a few faces were filled before
    // thinning; a piece still small becomes a tiny segment that merge_small_segments absorbs.
    std::vector<char> cut(mesh.num_edges(), 0);
    std::vector<int> cut_edges;
    for (const int v : core)
      for (const auto& [w, e] : graph.adjacency[v])
        if (!stripped[w] && !cut[e]) {
          cut[e] = 1;
          cut_edges.push_back(e);
        }
    std::sort(cut_edges.begin(), cut_edges.end());
    for (const auto& rim : rims_but_largest(mesh, tables, cut, cut_edges)) {
      for (auto& cycle : simple_cycles(mesh, rim)) {
        Contour loop;
        loop.closed = true;
        loop.vertices = std::move(cycle);
        out.push_back(std::move(loop));
      }
    }
    // A ring around a handle (a chair's back support, joined to the seat at both ends) cuts
    // nothing off on its own, yet it is a boundary: with the ring at the support's other end it
    // separates the support. Keep the region's heaviest cycle then.
    if (out.empty()) {
      Contour loop;
      loop.closed = true;
      loop.vertices = heaviest_cycle(mesh, tables, H, graph.adjacency, stripped, core);
      if (loop.vertices.size() >= 3) out.push_back(std::move(loop));
    }
    return out;
  }

  // A tree. The thesis keeps the two external branches with the largest sum of H and the
  // internal branches joining them (figure 4.7). After thinning a wide region the tree is a
  // spine with many short spurs, where "the branch to the first junction" is a spur even at the
  // spine's ends; so we keep the leaf-to-leaf path of largest H sum (the tree's heaviest path,
  // found by two farthest-point searches), which is the thesis' choice when spurs are short.
  // Every edge weighs at least a little, so that among equal H the longer path wins.
  auto heaviest_from = [&](int start, std::vector<int>& parent) {
    std::vector<double> weight(nv, -1.0);
    parent.assign(nv, -1);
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
          weight[w] = weight[v] + std::max(H(e), 0.0) + 1e-3;
          stack.push_back(w);
        }
    }
    return best;
  };
  std::vector<int> parent;
  const int first = heaviest_from(graph.vertices.front(), parent);
  const int second = heaviest_from(first, parent);
  if (first == second) return out;
  Contour path;
  path.vertices = path_to_root(second, parent);
  out.push_back(std::move(path));
  return out;
}

}  // namespace

std::vector<Contour> prune_branches(const Mesh& mesh, const VectorXd& H, const EdgeSet& thinned) {
  check_edge_function(mesh, H);
  return prune_branches(mesh, MeshTables(mesh), H, thinned);
}

// ---- 4. contour completion ---------------------------------------------------------------

namespace {

/// What completion and the snake derive from H alone: computed once per segment() call, not
/// once per contour, and only read afterwards (the levels share it).
struct EdgeFunctionTables {
  /// 1 - the vertex mean of H normalised to [0, 1]: eta_e of completion, E_ext of the snake.
  VectorXd low_h;
  /// Per edge, the eta_e factor of the completion cost: (mean low_h of its ends)^w_e.
  std::vector<double> feature_factor;

  EdgeFunctionTables(const Mesh& mesh, const VectorXd& H, double feature_weight)
      : low_h(low_edge_function(mesh, H)), feature_factor(mesh.num_edges()) {
    for (int e = 0; e < mesh.num_edges(); ++e)
      feature_factor[e] =
          std::pow(0.5 * (low_h(mesh.edges()(e, 0)) + low_h(mesh.edges()(e, 1))), feature_weight);
  }
};

VertexPath complete_contour(const Mesh& mesh, const MeshTables& tables,
                            const EdgeFunctionTables& h_tables, const VertexPath& open_contour,
                            const ContourCompletionOptions& options) {
  const int nv = mesh.num_vertices();
  if (open_contour.size() < 2) return {};
  for (const int v : open_contour)
    if (v < 0 || v >= nv)
      throw InvalidInput("contour vertex " + std::to_string(v) + " out of range");
  const int source = open_contour.front(), target = open_contour.back();
  if (source == target) return {};
  const auto& P = mesh.normalized_positions();
  const auto& N = mesh.vertex_normals();

  // eta_d: sum of inverse distances to the contour, high near it. Distances are bounded below
  // by half an edge so the contour's own vertices stay finite.
  // One contour vertex at a time over all mesh vertices, so that Eigen vectorises it; each
  // vertex still adds its terms in contour order.
  const double floor_distance = 0.5 * tables.mean_edge_length;
  const auto& X = tables.coordinates;
  VectorXd eta_d = VectorXd::Zero(nv);
  for (const int c : open_contour)
    eta_d.array() += 1.0 / ((X[0] - P(c, 0)).square() + (X[1] - P(c, 1)).square() +
                            (X[2] - P(c, 2)).square())
                               .sqrt()
                               .max(floor_distance);
  eta_d = normalized01(eta_d);

  // eta_n: 1 where the normal agrees with the contour's mean normal within the angle between
  // the end points' normals, smaller towards the opposite side.
  Eigen::RowVector3d contour_normal = Eigen::RowVector3d::Zero();
  for (const int c : open_contour) contour_normal += N.row(c);
  if (contour_normal.norm() > 0) contour_normal.normalize();
  const double cos_alpha = std::clamp(N.row(source).dot(N.row(target)), -1.0 + 1e-9, 1.0);
  VectorXd eta_n(nv);
  for (int v = 0; v < nv; ++v) {
    const double agreement = contour_normal.dot(N.row(v));
    eta_n(v) = agreement >= cos_alpha ? 1.0 : (agreement + 1.0) / (cos_alpha + 1.0);
  }
  eta_n = normalized01(eta_n);

  // eta_e, low where the learned function is high, enters as h_tables.feature_factor.

  std::vector<char> contour_edge(mesh.num_edges(), 0);
  for (size_t i = 0; i + 1 < open_contour.size(); ++i) {
    const int e = tables.edge_between(mesh, open_contour[i], open_contour[i + 1]);
    if (e >= 0) contour_edge[e] = 1;
  }
  const auto& off = mesh.adjacency_offsets();
  const auto& targets = mesh.adjacency_targets();
  // Vertices within `rings` of `sources` (rings = 0: the sources themselves).
  auto within_rings = [&](const std::vector<int>& sources, int rings) {
    const std::vector<int> depth = ring_depths(mesh, sources, rings);
    std::vector<char> inside(nv, 0);
    for (int v = 0; v < nv; ++v) inside[v] = depth[v] >= 0;
    return inside;
  };
  const std::vector<int> interior(open_contour.begin() + 1, open_contour.end() - 1);

  // Dijkstra from target to source; a tiny constant keeps zero-cost edges from making ties
  // arbitrary.
  auto cheapest_path = [&](const std::vector<char>& blocked, std::vector<int>& previous) {
    constexpr double kCostFloor = 1e-6;
    // pow(x, 1) is x (glibc's pow is within 1 ULP), and the default weights are 1.
    auto weighted = [](double x, double weight) { return weight == 1.0 ? x : std::pow(x, weight); };
    std::vector<double> distance(nv, std::numeric_limits<double>::infinity());
    std::vector<char> settled(nv, 0);
    previous.assign(nv, -1);
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
    distance[target] = 0.0;
    queue.emplace(0.0, target);
    while (!queue.empty()) {
      const auto [d, v] = queue.top();
      queue.pop();
      if (d > distance[v]) continue;
      if (v == source) return true;
      settled[v] = 1;
      for (int i = off[v]; i < off[v + 1]; ++i) {
        const int w = targets[i];
        // A settled vertex gets no closer (costs are positive): its edge's cost is not needed.
        if (blocked[w] || settled[w]) continue;
        const int e = tables.adjacency_edges[i];
        if (contour_edge[e]) continue;
        const double cost =
            kCostFloor + weighted(0.5 * (eta_d(v) + eta_d(w)), options.distance_weight) *
                             weighted(0.5 * (eta_n(v) + eta_n(w)), options.normal_weight) *
                             h_tables.feature_factor[e];
        if (d + cost < distance[w]) {
          distance[w] = d + cost;
          previous[w] = v;
          queue.emplace(distance[w], w);
        }
      }
    }
    return false;
  };
  // First keep the path away from the contour's band (away from it by more than avoid_rings,
  // except near the end points it must leave from); where that leaves no way, only the contour
  // itself is avoided.
  std::vector<int> previous;
  bool found = false;
  if (options.avoid_rings > 0 && !interior.empty()) {
    std::vector<char> blocked = within_rings(interior, options.avoid_rings);
    const std::vector<char> near_ends = within_rings({source, target}, options.avoid_rings);
    for (int v = 0; v < nv; ++v)
      if (near_ends[v]) blocked[v] = 0;
    for (const int v : interior) blocked[v] = 1;
    found = cheapest_path(blocked, previous);
  }
  if (!found) found = cheapest_path(within_rings(interior, 0), previous);
  if (!found) return {};
  // Loop: the contour from source to target, then the path back (previous[] leads to target).
  VertexPath loop(open_contour.begin(), open_contour.end());
  std::vector<int> back;
  for (int v = previous[source]; v != target; v = previous[v]) back.push_back(v);
  // back runs from the vertex after source towards target; the loop returns target -> source.
  for (auto it = back.rbegin(); it != back.rend(); ++it) loop.push_back(*it);
  if (loop.size() < 3) return {};
  return loop;
}

}  // namespace

VertexPath complete_contour(const Mesh& mesh, const VectorXd& H, const VertexPath& open_contour,
                            const ContourCompletionOptions& options) {
  check_edge_function(mesh, H);
  return complete_contour(mesh, MeshTables(mesh), EdgeFunctionTables(mesh, H, options.feature_weight),
                          open_contour, options);
}

// ---- 5. snake ------------------------------------------------------------------------------

namespace {

/// `external`: E_ext of each vertex, EdgeFunctionTables::low_h.
VertexPath snake(const Mesh& mesh, const MeshTables& tables, const VectorXd& external,
                 const VertexPath& loop, const SnakeOptions& options) {
  if (options.max_iterations < 0) throw InvalidInput("snake max_iterations must be >= 0");
  if (options.max_drift_rings < 0) throw InvalidInput("snake max_drift_rings must be >= 0");
  const int nv = mesh.num_vertices();
  for (const int v : loop)
    if (v < 0 || v >= nv) throw InvalidInput("snake loop vertex " + std::to_string(v) + " out of range");
  if (loop.size() < 4) return loop;  // a triangle loop has nowhere to go
  const auto& P = mesh.normalized_positions();
  const auto& off = mesh.adjacency_offsets();
  const auto& targets = mesh.adjacency_targets();
  auto adjacent = [&](int u, int v) { return tables.edge_between(mesh, u, v) >= 0; };

  // The snake refines a boundary locally: it may not drift more than max_drift_rings from the
  // loop it started as (otherwise a loop could slide off a part and contract to nothing).
  const std::vector<int> rings = ring_depths(mesh, loop, options.max_drift_rings);

  VertexPath current = loop;
  std::vector<char> on_loop(nv, 0);
  for (const int v : current) on_loop[v] = 1;
  const double unit =
      options.length_unit_edges > 0 ? options.length_unit_edges * tables.mean_edge_length : 1.0;
  auto internal = [&](int prev, int v, int next) {
    const Eigen::RowVector3d a = P.row(prev), b = P.row(v), c = P.row(next);
    return (options.alpha * (b - a).norm() + options.beta * (c - 2.0 * b + a).norm()) / unit;
  };
  // A free vertex joining u and w (a common neighbour not on the loop), least E_ext first.
  auto connector = [&](int u, int w, int exclude) {
    int best = -1;
    for (int k = off[u]; k < off[u + 1]; ++k) {
      const int x = targets[k];
      if (x == exclude || x == w || on_loop[x] || rings[x] < 0 || !adjacent(x, w)) continue;
      if (best < 0 || external(x) < external(best)) best = x;
    }
    return best;
  };

  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    bool moved = false;
    for (size_t i = 0; i < current.size(); ++i) {
      const size_t n = current.size();
      const int prev = current[(i + n - 1) % n], v = current[i], next = current[(i + 1) % n];
      double best = internal(prev, v, next) + options.external_weight * external(v);
      VertexPath best_replacement;
      // Moving v to a neighbour w keeps the loop a closed edge path when prev and next reach w
      // directly or through one free vertex each (the local re-routing of Jung & Kim 2004).
      for (int k = off[v]; k < off[v + 1]; ++k) {
        const int w = targets[k];
        if (on_loop[w] || rings[w] < 0) continue;
        const int left = adjacent(prev, w) ? -2 : connector(prev, w, v);
        const int right = adjacent(w, next) ? -2 : connector(next, w, v);
        if (left == -1 || right == -1 || (left >= 0 && left == right)) continue;
        VertexPath replacement;
        if (left >= 0) replacement.push_back(left);
        replacement.push_back(w);
        if (right >= 0) replacement.push_back(right);
        double ext = 0.0;
        for (const int x : replacement) ext += external(x);
        const double e = internal(prev, w, next) +
                         options.external_weight * ext / static_cast<double>(replacement.size());
        if (e < best - 1e-9) {
          best = e;
          best_replacement = std::move(replacement);
        }
      }
      // Or drop v where prev and next are neighbours: a bump cut short (the loop stays a
      // closed edge path and gets shorter).
      bool remove = false;
      if (n > 3 && adjacent(prev, next)) {
        const Eigen::RowVector3d a = P.row(prev), c = P.row(next);
        const double e = options.alpha * (c - a).norm() / unit +
                         options.external_weight * 0.5 * (external(prev) + external(next));
        if (e < best - 1e-9) {
          best = e;
          remove = true;
        }
      }
      if (remove) {
        on_loop[v] = 0;
        current.erase(current.begin() + static_cast<std::ptrdiff_t>(i));
        --i;  // the next vertex now sits at i (unsigned wrap-around at 0 is undone by ++i)
        moved = true;
        continue;
      }
      if (best_replacement.empty()) continue;
      on_loop[v] = 0;
      for (const int x : best_replacement) on_loop[x] = 1;
      current.erase(current.begin() + static_cast<std::ptrdiff_t>(i));
      current.insert(current.begin() + static_cast<std::ptrdiff_t>(i), best_replacement.begin(),
                     best_replacement.end());
      i += best_replacement.size() - 1;
      moved = true;
    }
    if (!moved) break;
  }
  return current;
}

}  // namespace

VertexPath snake(const Mesh& mesh, const VectorXd& H, const VertexPath& loop,
                 const SnakeOptions& options) {
  check_edge_function(mesh, H);
  return snake(mesh, MeshTables(mesh), low_edge_function(mesh, H), loop, options);
}

// ---- 6. labels -----------------------------------------------------------------------------

namespace {

Labels label_faces(const Mesh& mesh, const MeshTables& tables,
                   const std::vector<VertexPath>& boundary_loops) {
  check_loops(mesh, tables, boundary_loops);
  std::vector<char> cut(mesh.num_edges(), 0);
  for (const auto& loop : boundary_loops)
    for (size_t i = 0; i < loop.size(); ++i) cut[tables.loop_edge(mesh, loop, i)] = 1;
  return labels_by_area(mesh, face_pieces(mesh, tables, cut).piece);
}

}  // namespace

Labels label_faces(const Mesh& mesh, const std::vector<VertexPath>& boundary_loops) {
  return label_faces(mesh, MeshTables(mesh), boundary_loops);
}

Labels labels_by_area(const Mesh& mesh, const std::vector<int>& face_segment) {
  const int nf = mesh.num_faces();
  if (static_cast<int>(face_segment.size()) != nf)
    throw InvalidInput("face segments: " + std::to_string(face_segment.size()) +
                       " values for " + std::to_string(nf) + " faces");
  int n = 0;
  for (const int s : face_segment) {
    if (s < 0) throw InvalidInput("face segments: negative id " + std::to_string(s));
    n = std::max(n, s + 1);
  }
  std::vector<double> area(n, 0.0);
  std::vector<char> used(n, 0);
  for (int f = 0; f < nf; ++f) {
    area[face_segment[f]] += mesh.face_areas()(f);
    used[face_segment[f]] = 1;
  }
  std::vector<int> order;
  for (int s = 0; s < n; ++s)
    if (used[s]) order.push_back(s);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return area[a] > area[b]; });
  std::vector<int> rank(n, -1);
  for (size_t i = 0; i < order.size(); ++i) rank[order[i]] = static_cast<int>(i);
  Labels labels;
  labels.num_segments = static_cast<int>(order.size());
  labels.face_labels.resize(nf);
  for (int f = 0; f < nf; ++f) labels.face_labels(f) = rank[face_segment[f]];
  labels.vertex_labels = vertex_labels_of_faces(mesh, labels.face_labels);
  return labels;
}

VectorXi vertex_labels_of_faces(const Mesh& mesh, const VectorXi& face_labels) {
  if (face_labels.size() != mesh.num_faces())
    throw InvalidInput("face labels do not match the mesh");
  const int nv = mesh.num_vertices();
  VectorXi out = VectorXi::Constant(nv, -1);
  std::vector<double> best_area(nv, -1.0);
  for (const auto vh : mesh.om().vertices()) {
    std::vector<std::pair<int, double>> share;  // (label, area of the vertex's faces with it)
    for (const auto fh : mesh.om().vf_range(vh)) {
      const int label = face_labels(fh.idx());
      auto it =
          std::find_if(share.begin(), share.end(), [&](const auto& s) { return s.first == label; });
      if (it == share.end())
        share.emplace_back(label, mesh.face_areas()(fh.idx()));
      else
        it->second += mesh.face_areas()(fh.idx());
    }
    for (const auto& [label, a] : share)
      if (a > best_area[vh.idx()] || (a == best_area[vh.idx()] && label < out(vh.idx()))) {
        best_area[vh.idx()] = a;
        out(vh.idx()) = label;
      }
  }
  return out;
}

// ---- clean-up of the boundaries (not in the thesis) ----------------------------------------

namespace {

/// Adds value(e) |e| over a closed loop's edges e to `sum` and |e| to `length` (normalised mesh).
template <class EdgeValue>
void add_loop_sum(const Mesh& mesh, const MeshTables& tables, const VertexPath& loop,
                  const EdgeValue& value, double& sum, double& length) {
  const auto& P = mesh.normalized_positions();
  for (size_t i = 0; i < loop.size(); ++i) {
    const double edge_length = (P.row(loop[i]) - P.row(loop[(i + 1) % loop.size()])).norm();
    sum += value(tables.loop_edge(mesh, loop, i)) * edge_length;
    length += edge_length;
  }
}

/// Mean of value(e) along a closed loop, weighted by edge length.
template <class EdgeValue>
double loop_mean(const Mesh& mesh, const MeshTables& tables, const VertexPath& loop,
                 const EdgeValue& value) {
  double sum = 0.0, length = 0.0;
  add_loop_sum(mesh, tables, loop, value, sum, length);
  return length > 0.0 ? sum / length : 0.0;
}

/// Mean of H along a closed loop, weighted by edge length.
double mean_loop_h(const Mesh& mesh, const MeshTables& tables, const VectorXd& H,
                   const VertexPath& loop) {
  return loop_mean(mesh, tables, loop, [&](int e) { return H(e); });
}

/// Mean signed dihedral angle along a closed loop, weighted by edge length (negative: concave).
double mean_loop_dihedral_angle(const Mesh& mesh, const MeshTables& tables, const VertexPath& loop) {
  return loop_mean(mesh, tables, loop, [&](int e) { return signed_dihedral_angle(mesh, e); });
}

/// Loops in decreasing order of priority; one running alongside a loop kept before it (each
/// along the other) is dropped. A small loop that touches a large one lies along it, but the
/// large one does not lie along the small one: both stay.
std::vector<VertexPath> drop_parallel_loops_in_order(const Mesh& mesh, std::vector<VertexPath> loops,
                                                     double distance) {
  if (!(distance > 0.0) || loops.size() < 2) return loops;
  const auto& P = mesh.normalized_positions();
  auto radius = [&](const VertexPath& loop) {  // of the circle of the loop's length
    double length = 0.0;
    for (size_t i = 0; i < loop.size(); ++i)
      length += (P.row(loop[i]) - P.row(loop[(i + 1) % loop.size()])).norm();
    return length / (2.0 * M_PI);
  };
  // Whether 80% of a's vertices lie within distance * radius(a) of b.
  auto runs_alongside = [&](const VertexPath& a, const VertexPath& b) {
    const double reach = distance * radius(a);
    int close = 0;
    for (const int v : a) {
      double nearest = std::numeric_limits<double>::infinity();
      for (const int w : b) nearest = std::min(nearest, (P.row(v) - P.row(w)).squaredNorm());
      close += nearest <= reach * reach;
    }
    return close >= 0.8 * static_cast<double>(a.size());
  };
  std::vector<VertexPath> kept;
  for (auto& loop : loops) {
    bool parallel = false;
    for (const auto& other : kept)
      parallel |= runs_alongside(loop, other) && runs_alongside(other, loop);
    if (!parallel) kept.push_back(std::move(loop));
  }
  return kept;
}

/// Strongest loops (highest mean H) first.
void sort_by_mean_h(const Mesh& mesh, const MeshTables& tables, const VectorXd& H,
                    std::vector<VertexPath>& loops) {
  std::vector<std::pair<double, size_t>> key(loops.size());
  for (size_t i = 0; i < loops.size(); ++i) key[i] = {mean_loop_h(mesh, tables, H, loops[i]), i};
  std::stable_sort(key.begin(), key.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<VertexPath> sorted(loops.size());
  for (size_t i = 0; i < key.size(); ++i) sorted[i] = std::move(loops[key[i].second]);
  loops = std::move(sorted);
}

std::vector<VertexPath> drop_parallel_loops(const Mesh& mesh, const MeshTables& tables,
                                            const VectorXd& H, std::vector<VertexPath> loops,
                                            double distance) {
  sort_by_mean_h(mesh, tables, H, loops);
  return drop_parallel_loops_in_order(mesh, std::move(loops), distance);
}

}  // namespace

std::vector<VertexPath> drop_parallel_loops(const Mesh& mesh, const VectorXd& H,
                                            std::vector<VertexPath> loops, double distance) {
  check_edge_function(mesh, H);
  const MeshTables tables(mesh);
  check_loops(mesh, tables, loops);
  return drop_parallel_loops(mesh, tables, H, std::move(loops), distance);
}

Labels merge_small_segments(const Mesh& mesh, const Labels& labels, double min_area_fraction) {
  const int nf = mesh.num_faces();
  if (labels.face_labels.size() != nf) throw InvalidInput("face labels do not match the mesh");
  const int n = labels.num_segments;
  std::vector<double> area(n, 0.0);
  for (int f = 0; f < nf; ++f) area[labels.face_labels(f)] += mesh.face_areas()(f);
  const double min_area = min_area_fraction * mesh.total_area();
  // Shared boundary length between segments.
  std::vector<std::vector<std::pair<int, double>>> shared(n);
  const auto& P = mesh.normalized_positions();
  for (int e = 0; e < mesh.num_edges(); ++e) {
    const auto [f0, f1] = mesh.edge_faces(e);
    if (f1 < 0) continue;
    const int a = labels.face_labels(f0), b = labels.face_labels(f1);
    if (a == b) continue;
    const double length = (P.row(mesh.edges()(e, 0)) - P.row(mesh.edges()(e, 1))).norm();
    for (const auto& [x, y] : {std::pair<int, int>{a, b}, std::pair<int, int>{b, a}}) {
      auto it = std::find_if(shared[x].begin(), shared[x].end(), [&](const auto& s) { return s.first == y; });
      if (it == shared[x].end()) shared[x].emplace_back(y, length);
      else it->second += length;
    }
  }
  UnionFind merged(n);
  std::vector<double> merged_area = area;
  // Smallest first, each into the neighbour it shares the longest boundary with.
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return area[a] < area[b]; });
  for (const int s : order) {
    const int root = merged.find(s);
    if (merged_area[root] >= min_area) continue;
    int best = -1;
    double best_length = 0.0;
    for (const auto& [t, length] : shared[s])
      if (merged.find(t) != root && length > best_length) {
        best = t;
        best_length = length;
      }
    if (best < 0) continue;  // an isolated component stays a segment of its own
    const int other = merged.find(best);
    const double total = merged_area[root] + merged_area[other];
    merged.unite(root, other);
    merged_area[merged.find(root)] = total;
  }
  // Renumber by decreasing area.
  std::vector<double> final_area(n, 0.0);
  for (int s = 0; s < n; ++s) final_area[merged.find(s)] += area[s];
  std::vector<int> roots;
  for (int s = 0; s < n; ++s)
    if (merged.find(s) == s) roots.push_back(s);
  std::stable_sort(roots.begin(), roots.end(), [&](int a, int b) { return final_area[a] > final_area[b]; });
  std::vector<int> rank(n, -1);
  for (size_t i = 0; i < roots.size(); ++i) rank[roots[i]] = static_cast<int>(i);
  Labels out;
  out.num_segments = static_cast<int>(roots.size());
  out.face_labels.resize(nf);
  for (int f = 0; f < nf; ++f) out.face_labels(f) = rank[merged.find(labels.face_labels(f))];
  out.vertex_labels.resize(labels.vertex_labels.size());
  for (Eigen::Index v = 0; v < labels.vertex_labels.size(); ++v)
    out.vertex_labels(v) = labels.vertex_labels(v) < 0 ? -1 : rank[merged.find(labels.vertex_labels(v))];
  return out;
}

// ---- the pipeline --------------------------------------------------------------------------

namespace {

double boundary_evidence(const Mesh& mesh, const MeshTables& tables, const VectorXd& H,
                         const std::vector<VertexPath>& loops) {
  double evidence = 0.0, length = 0.0;
  for (const auto& loop : loops)
    add_loop_sum(mesh, tables, loop, [&](int e) { return H(e); }, evidence, length);
  return evidence;
}

/// Labels from closed loops given in decreasing priority, with the clean-up that is not in the
/// thesis: loops alongside an earlier one are dropped, small segments merged, and the loops kept
/// that still separate two segments along most of their length. Sets labels, boundary_loops and
/// boundary_evidence of `out`.
void label_and_clean(const Mesh& mesh, const MeshTables& tables, const VectorXd& H,
                     const SegmentationOptions& options, std::vector<VertexPath> loops,
                     Segmentation& out) {
  loops = drop_parallel_loops_in_order(mesh, std::move(loops), options.parallel_loop_distance);
  out.labels =
      merge_small_segments(mesh, label_faces(mesh, tables, loops), options.min_segment_area);
  out.boundary_loops.clear();
  for (auto& loop : loops) {
    int cuts = 0;
    for (size_t i = 0; i < loop.size(); ++i) {
      const auto [f0, f1] = tables.edge_faces[tables.loop_edge(mesh, loop, i)];
      cuts += f1 >= 0 && out.labels.face_labels(f0) != out.labels.face_labels(f1);
    }
    if (2 * cuts >= static_cast<int>(loop.size())) out.boundary_loops.push_back(std::move(loop));
  }
  out.boundary_evidence = boundary_evidence(mesh, tables, H, out.boundary_loops);
}

/// One level's segmentation and the closed loops it was made from (before the clean-up), which
/// the other levels may borrow.
struct LevelResult {
  Segmentation segmentation;
  std::vector<VertexPath> closed_loops;
};

// The pipeline at one threshold (options.regions.threshold). The tables are shared with the
// other levels, read-only.
LevelResult segment_at_level(const Mesh& mesh, const MeshTables& tables,
                             const EdgeFunctionTables& h_tables, const VectorXd& H,
                             const SegmentationOptions& options,
                             const std::vector<EdgeSet>& user_regions) {
  LevelResult result;
  Segmentation& out = result.segmentation;
  auto start = Clock::now();
  const auto regions = interest_regions(mesh, H, options.regions, user_regions);
  out.num_regions = static_cast<int>(regions.size());
  out.seconds.emplace_back("regions", seconds_since(start));

  // interest_regions puts the non-empty user regions last.
  const size_t first_user_region =
      regions.size() - static_cast<size_t>(std::count_if(
                           user_regions.begin(), user_regions.end(),
                           [](const EdgeSet& region) { return !region.empty(); }));
  double thinning = 0, completion = 0, snaking = 0;
  for (size_t r = 0; r < regions.size(); ++r) {
    start = Clock::now();
    const auto contours =
        prune_branches(mesh, tables, H, thin_region(mesh, tables, H, regions[r]));
    thinning += seconds_since(start);
    if (contours.empty()) {
      out.warnings.push_back("region " + std::to_string(r) + " (" +
                             std::to_string(regions[r].size()) +
                             " edges) thinned to no contour; dropped");
      continue;
    }
    for (const auto& contour : contours) {
      VertexPath loop = contour.vertices;
      if (!contour.closed) {
        start = Clock::now();
        loop = complete_contour(mesh, tables, h_tables, contour.vertices, options.completion);
        completion += seconds_since(start);
        if (loop.empty()) {
          out.warnings.push_back("region " + std::to_string(r) +
                                 ": the open contour could not be closed; dropped");
          continue;
        }
        // A small blob of H > 0 gives a short contour whose completion would invent nearly
        // the whole boundary: that is noise, not a boundary a person would draw.
        if (path_length(mesh, contour.vertices, false) <
            options.min_contour_fraction * path_length(mesh, loop, true))
          continue;
      }
      if (options.use_snake) {
        start = Clock::now();
        loop = snake(mesh, tables, h_tables.low_h, loop, options.snake);
        snaking += seconds_since(start);
      }
      // A boundary the user painted stays wherever it is. (This one pass over the loop goes
      // before the compactness test, which grows the loop's smaller side.)
      if (r < first_user_region &&
          mean_loop_dihedral_angle(mesh, tables, loop) > options.max_loop_dihedral_angle)
        continue;
      if (options.min_part_compactness > 0 &&
          part_compactness(mesh, tables, loop) < options.min_part_compactness)
        continue;
      out.boundary_loops.push_back(std::move(loop));
    }
  }
  out.seconds.emplace_back("thinning", thinning);
  out.seconds.emplace_back("completion", completion);
  out.seconds.emplace_back("snake", snaking);
  start = Clock::now();
  result.closed_loops = out.boundary_loops;
  sort_by_mean_h(mesh, tables, H, out.boundary_loops);
  label_and_clean(mesh, tables, H, options, std::move(out.boundary_loops), out);
  out.seconds.emplace_back("labels", seconds_since(start));
  out.threshold = options.regions.threshold;
  return result;
}

std::vector<VertexPath> add_strong_loops(const Mesh& mesh, const MeshTables& tables,
                                         const VectorXd& H, std::vector<VertexPath> kept,
                                         const std::vector<VertexPath>& other_levels,
                                         double min_mean_h, double distance) {
  std::vector<std::pair<double, const VertexPath*>> strong;
  for (const auto& loop : other_levels) {
    const double mean_h = mean_loop_h(mesh, tables, H, loop);
    if (mean_h >= min_mean_h) strong.emplace_back(mean_h, &loop);
  }
  std::stable_sort(strong.begin(), strong.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  for (const auto& [mean_h, loop] : strong) kept.push_back(*loop);
  return drop_parallel_loops_in_order(mesh, std::move(kept), distance);
}

}  // namespace

double boundary_evidence(const Mesh& mesh, const VectorXd& H, const std::vector<VertexPath>& loops) {
  check_edge_function(mesh, H);
  const MeshTables tables(mesh);
  check_loops(mesh, tables, loops);
  return boundary_evidence(mesh, tables, H, loops);
}

std::vector<VertexPath> add_strong_loops(const Mesh& mesh, const VectorXd& H,
                                         std::vector<VertexPath> kept,
                                         const std::vector<VertexPath>& other_levels,
                                         double min_mean_h, double distance) {
  check_edge_function(mesh, H);
  const MeshTables tables(mesh);
  check_loops(mesh, tables, kept);
  check_loops(mesh, tables, other_levels);
  return add_strong_loops(mesh, tables, H, std::move(kept), other_levels, min_mean_h, distance);
}

Segmentation segment(const Mesh& mesh, const VectorXd& H, const SegmentationOptions& options,
                     const std::vector<EdgeSet>& user_regions) {
  const auto& level = options.level_selection;
  if (level.levels < 1) throw InvalidInput("level_selection.levels must be at least 1");
  if (!(level.step > 0) || !std::isfinite(level.step))
    throw InvalidInput("level_selection.step must be positive and finite");
  if (level.levels_below < 0) throw InvalidInput("level_selection.levels_below must be at least 0");
  if (std::isnan(options.max_loop_dihedral_angle))
    throw InvalidInput("max_loop_dihedral_angle must be a number (pi or more keeps every loop)");
  // Validate H, the threshold and the user regions once, before the levels run in parallel
  // (an exception inside a parallel task would still reach the caller, but later).
  check_interest_region_input(mesh, H, options.regions, user_regions);
  const MeshTables tables(mesh);
  const EdgeFunctionTables h_tables(mesh, H, options.completion.feature_weight);
  std::vector<LevelResult> results(static_cast<size_t>(level.levels));
  tbb::parallel_for(0, level.levels, [&](int k) {
    SegmentationOptions at = options;
    at.regions.threshold =
        options.regions.threshold + (level.levels > 1 ? k - level.levels_below : 0) * level.step;
    results[static_cast<size_t>(k)] = segment_at_level(mesh, tables, h_tables, H, at, user_regions);
  });
  size_t best = 0;
  for (size_t k = 1; k < results.size(); ++k)
    if (results[k].segmentation.boundary_evidence > results[best].segmentation.boundary_evidence)
      best = k;
  Segmentation out = std::move(results[best].segmentation);
  if (level.levels > 1 && level.added_loop_min_mean_h <= 1.0) {
    const auto start = Clock::now();
    std::vector<VertexPath> other_levels;
    for (size_t k = 0; k < results.size(); ++k)
      if (k != best)
        other_levels.insert(other_levels.end(), results[k].closed_loops.begin(),
                            results[k].closed_loops.end());
    const std::vector<VertexPath> kept_loops = out.boundary_loops;
    label_and_clean(mesh, tables, H, options,
                    add_strong_loops(mesh, tables, H, kept_loops, other_levels,
                                     level.added_loop_min_mean_h, options.parallel_loop_distance),
                    out);
    out.added_loops = static_cast<int>(std::count_if(
        out.boundary_loops.begin(), out.boundary_loops.end(), [&](const VertexPath& loop) {
          return std::find(kept_loops.begin(), kept_loops.end(), loop) == kept_loops.end();
        }));
    out.seconds.back().second += seconds_since(start);  // part of "labels"
  }
  if (level.levels > 1) {
    // Stage times summed over the levels: the work done, whichever level was kept.
    for (size_t k = 0; k < results.size(); ++k)
      if (k != best)
        for (size_t s = 0; s < out.seconds.size() && s < results[k].segmentation.seconds.size(); ++s)
          out.seconds[s].second += results[k].segmentation.seconds[s].second;
  }
  return out;
}

}  // namespace meshseg
