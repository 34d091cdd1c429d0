// Stage 2 of SPEC 4: thinning of an interest region to a one-edge-wide graph (Hubeli & Gross
// 2001, thesis algorithm 5). The work is kept to the region and the few rings around it: the
// region's edges, vertices and holes are listed as they are found instead of scanning the whole
// mesh for them.
#include <algorithm>
#include <deque>
#include <functional>
#include <queue>
#include <string>
#include <tuple>

#include "meshseg/errors.h"
#include "segmentation_internal.h"

namespace meshseg {
namespace {

using detail::MeshTables;

/// Components of uncovered faces within this many rings of the region are holes in it (a few
/// below-threshold edges inside a boundary band), filled before peeling.
constexpr int kHoleRings = 2;

using ThinningTables = detail::RegionScratch;

/// The region as it is thinned: which edges are in it now, and every edge and vertex it ever had.
struct Region {
  std::vector<char>& in_region;
  std::vector<char>& is_vertex;
  std::vector<int> edges;     // every edge that was ever in the region, once
  std::vector<int> vertices;  // once each

  explicit Region(ThinningTables& t) : in_region(t.in_region), is_vertex(t.is_vertex) {}
  ~Region() {
    for (const int e : edges) in_region[e] = 0;
    for (const int v : vertices) is_vertex[v] = 0;
  }
  Region(const Region&) = delete;
  Region& operator=(const Region&) = delete;
  void add_edge(int e) {
    if (in_region[e]) return;
    in_region[e] = 1;
    edges.push_back(e);
  }
  /// All three edges of face f are in the region.
  bool covers(const MeshTables& tables, int f) const {
    const auto& fe = tables.face_edges[f];
    return in_region[fe[0]] && in_region[fe[1]] && in_region[fe[2]];
  }
};

/// The region's edges and vertices, with one-edge gaps closed: an edge between two region
/// vertices belongs to the region.
void collect_region(const Mesh& mesh, const MeshTables& tables, const EdgeSet& edges,
                    Region& region) {
  for (const int e : edges) {
    region.add_edge(e);
    for (int k = 0; k < 2; ++k) {
      const int v = mesh.edges()(e, k);
      if (!region.is_vertex[v]) region.vertices.push_back(v);
      region.is_vertex[v] = 1;
    }
  }
  const auto& off = mesh.adjacency_offsets();
  const auto& targets = mesh.adjacency_targets();
  for (const int v : region.vertices)
    for (int i = off[v]; i < off[v + 1]; ++i)
      if (region.is_vertex[targets[i]]) region.add_edge(tables.adjacency_edges[i]);
}

/// Components of faces not covered by the region (joined across non-region edges) whose faces
/// all lie within kHoleRings of the region. Every component the region touches has a face on a
/// region vertex: flood from those, and stop a flood as soon as it leaves the rings (that
/// component is no hole). A flood that meets a face of a stopped one is in the same component,
/// so it stops too.
std::vector<std::vector<int>> hole_candidates(const Mesh& mesh, const MeshTables& tables,
                                              const Region& region, ThinningTables& t) {
  const auto& off = mesh.adjacency_offsets();
  const auto& targets = mesh.adjacency_targets();
  // Mesh distance (in rings, up to kHoleRings) from the region: a component with a vertex
  // farther than that is no hole, since its own BFS in fills_within_rings can only be longer.
  auto& near_depth = t.near_depth;
  std::vector<int> near_list;
  for (const int v : region.vertices) {
    near_depth[v] = 0;
    near_list.push_back(v);
  }
  for (size_t k = 0; k < near_list.size(); ++k) {  // breadth first: the list is the queue
    const int v = near_list[k];
    if (near_depth[v] >= kHoleRings) continue;
    for (int i = off[v]; i < off[v + 1]; ++i)
      if (near_depth[targets[i]] < 0) {
        near_depth[targets[i]] = near_depth[v] + 1;
        near_list.push_back(targets[i]);
      }
  }
  auto near_region = [&](int f) {
    return near_depth[mesh.faces()(f, 0)] >= 0 && near_depth[mesh.faces()(f, 1)] >= 0 &&
           near_depth[mesh.faces()(f, 2)] >= 0;
  };
  auto& component = t.component;
  std::vector<int> component_list;
  std::vector<std::vector<int>> holes;
  int num_components = 0;
  std::vector<int> stack;
  for (const int v : region.vertices)
    for (int i = off[v]; i < off[v + 1]; ++i)
      for (const int seed : {tables.edge_faces[tables.adjacency_edges[i]].first,
                             tables.edge_faces[tables.adjacency_edges[i]].second}) {
        if (seed < 0 || component[seed] >= 0 || region.covers(tables, seed)) continue;
        const int c = num_components++;
        std::vector<int> members;
        bool is_hole = true;
        stack.assign(1, seed);
        component[seed] = c;
        component_list.push_back(seed);
        while (!stack.empty() && is_hole) {
          const int g = stack.back();
          stack.pop_back();
          members.push_back(g);
          if (!near_region(g)) is_hole = false;
          for (int k = 0; k < 3 && is_hole; ++k) {
            if (region.in_region[tables.face_edges[g][k]]) continue;
            const int h = tables.face_neighbours[g][k];
            if (h < 0) continue;
            if (component[h] >= 0 && component[h] != c) is_hole = false;
            if (component[h] < 0) {
              component[h] = c;
              component_list.push_back(h);
              stack.push_back(h);
            }
          }
        }
        if (is_hole) holes.push_back(std::move(members));
      }
  for (const int v : near_list) near_depth[v] = -1;
  for (const int f : component_list) component[f] = -1;
  return holes;
}

/// Whether every vertex of a candidate hole is within kHoleRings of the region by a path over
/// the hole's own vertices (multi-source BFS from its region vertices). `depth` is scratch of
/// -1s, left as it was.
bool fills_within_rings(const Mesh& mesh, const Region& region, const std::vector<int>& hole,
                        std::vector<int>& depth) {
  const auto& off = mesh.adjacency_offsets();
  const auto& targets = mesh.adjacency_targets();
  std::vector<int> verts;
  for (const int f : hole)
    for (int k = 0; k < 3; ++k) verts.push_back(mesh.faces()(f, k));
  std::sort(verts.begin(), verts.end());
  verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
  std::deque<int> queue;
  for (const int v : verts)
    if (region.is_vertex[v]) {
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
  for (const int v : verts) depth[v] = -1;
  return max_depth <= kHoleRings && reached_all;
}

/// Small holes join the region, so that they do not turn into spurious loops.
void fill_small_holes(const Mesh& mesh, const MeshTables& tables, Region& region,
                      ThinningTables& t) {
  const auto holes = hole_candidates(mesh, tables, region, t);
  for (const auto& hole : holes)
    if (fills_within_rings(mesh, region, hole, t.depth))
      for (const int f : hole)
        for (const int e : tables.face_edges[f]) region.add_edge(e);
}

/// Depth of each region vertex (in `depth`, -1 elsewhere): rings from the region's border
/// (vertices with an edge out, or on the mesh boundary) over region edges; -1 (never reached)
/// counts as 0. `reached` lists the vertices given a depth (hole vertices too).
void border_depths(const Mesh& mesh, const MeshTables& tables, const Region& region,
                   std::vector<int>& depth, std::vector<int>& reached) {
  const auto& off = mesh.adjacency_offsets();
  const auto& targets = mesh.adjacency_targets();
  const auto& slot_edges = tables.adjacency_edges;
  std::deque<int> queue;
  for (const int v : region.vertices) {
    bool border = mesh.om().is_boundary(mesh.om().vertex_handle(v));
    for (int i = off[v]; i < off[v + 1] && !border; ++i) border = !region.in_region[slot_edges[i]];
    if (border) {
      depth[v] = 0;
      queue.push_back(v);
      reached.push_back(v);
    }
  }
  while (!queue.empty()) {
    const int v = queue.front();
    queue.pop_front();
    for (int i = off[v]; i < off[v + 1]; ++i) {
      const int w = targets[i];
      if (depth[w] >= 0 || !region.in_region[slot_edges[i]]) continue;
      depth[w] = depth[v] + 1;
      queue.push_back(w);
      reached.push_back(w);
    }
  }
}

/// Peel: an edge on exactly one filled triangle (all three edges in the region) is a free edge
/// of the region; removing it opens that triangle, and the triangle's two other edges keep the
/// region connected (thesis figure 4.6b). Peeling goes from the region's border inwards
/// (depth), lowest H first at equal depth, so what is left runs along the middle of the band
/// and along the crest of H.
void peel(const Mesh& mesh, const MeshTables& tables, const VectorXd& H,
          const std::vector<int>& depth, Region& region) {
  auto filled = [&](int f) { return f >= 0 && region.covers(tables, f); };
  auto filled_count = [&](int e) {
    const auto [f0, f1] = tables.edge_faces[e];
    return static_cast<int>(filled(f0)) + static_cast<int>(filled(f1));
  };
  // (depth, H, edge) orders the free edges totally, so the order they are pushed in does not
  // matter.
  using Key = std::tuple<int, double, int>;
  std::priority_queue<Key, std::vector<Key>, std::greater<Key>> free_edges;
  auto push_if_free = [&](int e) {
    if (region.in_region[e] && filled_count(e) == 1)
      free_edges.emplace(std::max(depth[mesh.edges()(e, 0)], 0) +
                             std::max(depth[mesh.edges()(e, 1)], 0),
                         H(e), e);
  };
  for (const int e : region.edges) push_if_free(e);
  while (true) {
    while (!free_edges.empty()) {
      const int e = std::get<2>(free_edges.top());
      free_edges.pop();
      if (!region.in_region[e] || filled_count(e) != 1) continue;  // stale entry
      region.in_region[e] = 0;
      const auto [f0, f1] = tables.edge_faces[e];
      for (const int f : {f0, f1})
        if (f >= 0)
          for (const int g : tables.face_edges[f]) push_if_free(g);
    }
    // A region covering a whole closed component has no free edge: puncture it at its lowest
    // H edge (the lowest index among equal H) and go on, so that it too ends one edge wide.
    int puncture = -1;
    for (const int e : region.edges)
      if (region.in_region[e] && filled_count(e) == 2 &&
          (puncture < 0 || H(e) < H(puncture) || (H(e) == H(puncture) && e < puncture)))
        puncture = e;
    if (puncture < 0) break;
    region.in_region[puncture] = 0;
    const auto [f0, f1] = tables.edge_faces[puncture];
    for (const int f : {f0, f1})
      for (const int g : tables.face_edges[f]) push_if_free(g);
  }
}

}  // namespace

namespace detail {

RegionScratch::RegionScratch(const Mesh& mesh)
    : in_region(mesh.num_edges(), 0),
      is_vertex(mesh.num_vertices(), 0),
      near_depth(mesh.num_vertices(), -1),
      depth(mesh.num_vertices(), -1),
      border_depth(mesh.num_vertices(), -1),
      component(mesh.num_faces(), -1),
      adjacency(mesh.num_vertices()),
      cut(mesh.num_edges(), 0),
      growth(mesh.num_faces(), -1),
      piece(mesh.num_faces(), -1),
      face_value(mesh.num_faces()),
      vertex_index(mesh.num_vertices(), -1),
      vertex_a(mesh.num_vertices()),
      vertex_b(mesh.num_vertices()),
      vertex_weight(mesh.num_vertices()),
      vertex_flag(mesh.num_vertices()),
      edge_flag(mesh.num_edges()) {}

EdgeSet thin_region(const Mesh& mesh, const MeshTables& tables, const VectorXd& H,
                    const EdgeSet& edges, RegionScratch& t) {
  if (edges.empty()) return {};
  for (const int e : edges)
    if (e < 0 || e >= mesh.num_edges())
      throw InvalidInput("region edge " + std::to_string(e) + " out of range");
  Region region(t);
  collect_region(mesh, tables, edges, region);
  fill_small_holes(mesh, tables, region, t);
  std::vector<int> reached;
  border_depths(mesh, tables, region, t.border_depth, reached);
  peel(mesh, tables, H, t.border_depth, region);
  for (const int v : reached) t.border_depth[v] = -1;
  EdgeSet out;
  for (const int e : region.edges)
    if (region.in_region[e]) out.push_back(e);
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace detail

EdgeSet thin_region(const Mesh& mesh, const VectorXd& H, const EdgeSet& region) {
  detail::check_edge_function(mesh, H);
  detail::RegionScratch scratch(mesh);
  return detail::thin_region(mesh, detail::MeshTables(mesh), H, region, scratch);
}

}  // namespace meshseg
