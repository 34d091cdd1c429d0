// Stage 6 of SPEC 4: labels, the faces connected without crossing a boundary; and the clean-up
// of labels and loops that follows it (not in the thesis).
#include <algorithm>
#include <numeric>
#include <string>

#include "meshseg/errors.h"
#include "segmentation_internal.h"
#include "union_find.h"

namespace meshseg {
namespace {

using detail::MeshTables;

/// Segments below this fraction of the surface area are merged into a neighbour: a noisy H
/// leaves a few tiny segments that no human would make.
constexpr double kMinSegmentArea = 0.003;

/// Per segment, the neighbours it shares boundary edges with and the length shared.
std::vector<std::vector<std::pair<int, double>>> shared_boundaries(const Mesh& mesh,
                                                                   const Labels& labels) {
  std::vector<std::vector<std::pair<int, double>>> shared(labels.num_segments);
  const auto& P = mesh.normalized_positions();
  for (int e = 0; e < mesh.num_edges(); ++e) {
    const auto [f0, f1] = mesh.edge_faces(e);
    if (f1 < 0) continue;
    const int a = labels.face_labels(f0), b = labels.face_labels(f1);
    if (a == b) continue;
    const double length = (P.row(mesh.edges()(e, 0)) - P.row(mesh.edges()(e, 1))).norm();
    for (const auto& [x, y] : {std::pair<int, int>{a, b}, std::pair<int, int>{b, a}}) {
      auto it = std::find_if(shared[x].begin(), shared[x].end(),
                             [&](const auto& s) { return s.first == y; });
      if (it == shared[x].end()) shared[x].emplace_back(y, length);
      else it->second += length;
    }
  }
  return shared;
}

/// Rank of each of `ids` (ascending) by decreasing area, ties in id order; -1 for other ids.
std::vector<int> ranks_by_decreasing_area(std::vector<int> ids, const std::vector<double>& area) {
  std::stable_sort(ids.begin(), ids.end(), [&](int a, int b) { return area[a] > area[b]; });
  std::vector<int> rank(area.size(), -1);
  for (size_t i = 0; i < ids.size(); ++i) rank[ids[i]] = static_cast<int>(i);
  return rank;
}

/// Labels after the merges of `merged`, renumbered by decreasing area (ties: the lower root).
Labels renumbered(const Labels& labels, const std::vector<double>& area, UnionFind& merged) {
  const int n = labels.num_segments;
  std::vector<double> final_area(n, 0.0);
  for (int s = 0; s < n; ++s) final_area[merged.find(s)] += area[s];
  std::vector<int> roots;
  for (int s = 0; s < n; ++s)
    if (merged.find(s) == s) roots.push_back(s);
  const std::vector<int> rank = ranks_by_decreasing_area(roots, final_area);
  Labels out;
  out.num_segments = static_cast<int>(roots.size());
  out.face_labels.resize(labels.face_labels.size());
  for (Eigen::Index f = 0; f < labels.face_labels.size(); ++f)
    out.face_labels(f) = rank[merged.find(labels.face_labels(f))];
  out.vertex_labels.resize(labels.vertex_labels.size());
  for (Eigen::Index v = 0; v < labels.vertex_labels.size(); ++v)
    out.vertex_labels(v) =
        labels.vertex_labels(v) < 0 ? -1 : rank[merged.find(labels.vertex_labels(v))];
  return out;
}

}  // namespace

namespace {

/// Vertex labels of face labels, as vertex_labels_of_faces defines them; faces_of(v, visit)
/// calls visit(f) for every face of v in OpenMesh's vf_range order (the order the areas are
/// summed in).
template <class FacesOf>
VectorXi vertex_labels_in_order(const Mesh& mesh, const VectorXi& face_labels,
                                const FacesOf& faces_of) {
  const int nv = mesh.num_vertices();
  VectorXi out = VectorXi::Constant(nv, -1);
  std::vector<std::pair<int, double>> share;  // (label, area of the vertex's faces with it)
  for (int v = 0; v < nv; ++v) {
    share.clear();
    faces_of(v, [&](int f) {
      const int label = face_labels(f);
      auto it =
          std::find_if(share.begin(), share.end(), [&](const auto& s) { return s.first == label; });
      if (it == share.end())
        share.emplace_back(label, mesh.face_areas()(f));
      else
        it->second += mesh.face_areas()(f);
    });
    double best_area = -1.0;
    for (const auto& [label, a] : share)
      if (a > best_area || (a == best_area && label < out(v))) {
        best_area = a;
        out(v) = label;
      }
  }
  return out;
}

/// labels_by_area, with the vertex labels from `vertex_labels(face_labels)`.
template <class VertexLabels>
Labels labels_by_area_with(const Mesh& mesh, const std::vector<int>& face_segment,
                           const VertexLabels& vertex_labels) {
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
  const std::vector<int> rank = ranks_by_decreasing_area(order, area);
  Labels labels;
  labels.num_segments = static_cast<int>(order.size());
  labels.face_labels.resize(nf);
  for (int f = 0; f < nf; ++f) labels.face_labels(f) = rank[face_segment[f]];
  labels.vertex_labels = vertex_labels(labels.face_labels);
  return labels;
}

}  // namespace

namespace detail {

Labels label_faces(const Mesh& mesh, const MeshTables& tables,
                   const std::vector<VertexPath>& boundary_loops) {
  check_loops(mesh, tables, boundary_loops);
  std::vector<char> cut(mesh.num_edges(), 0);
  for (const auto& loop : boundary_loops)
    for (size_t i = 0; i < loop.size(); ++i) cut[tables.loop_edge(mesh, loop, i)] = 1;
  return labels_by_area_with(mesh, face_pieces(mesh, tables, cut).piece,
                             [&](const VectorXi& face_labels) {
                               return vertex_labels_of_faces(mesh, tables, face_labels);
                             });
}

std::vector<VertexPath> separating_loops(const Mesh& mesh, const MeshTables& tables,
                                         const Labels& labels, std::vector<VertexPath> loops) {
  std::vector<VertexPath> out;
  for (auto& loop : loops) {
    int cuts = 0;
    for (size_t i = 0; i < loop.size(); ++i) {
      const auto [f0, f1] = tables.edge_faces[tables.loop_edge(mesh, loop, i)];
      cuts += f1 >= 0 && labels.face_labels(f0) != labels.face_labels(f1);
    }
    if (2 * cuts >= static_cast<int>(loop.size())) out.push_back(std::move(loop));
  }
  return out;
}

double boundary_evidence(const Mesh& mesh, const MeshTables& tables, const VectorXd& H,
                         const std::vector<VertexPath>& loops) {
  double evidence = 0.0, length = 0.0;
  for (const auto& loop : loops)
    add_loop_sum(mesh, tables, loop, [&](int e) { return H(e); }, evidence, length);
  return evidence;
}

}  // namespace detail

Labels label_faces(const Mesh& mesh, const std::vector<VertexPath>& boundary_loops) {
  return detail::label_faces(mesh, MeshTables(mesh), boundary_loops);
}

Labels merge_small_segments(const Mesh& mesh, const Labels& labels) {
  const int nf = mesh.num_faces();
  if (labels.face_labels.size() != nf) throw InvalidInput("face labels do not match the mesh");
  const int n = labels.num_segments;
  std::vector<double> area(n, 0.0);
  for (int f = 0; f < nf; ++f) area[labels.face_labels(f)] += mesh.face_areas()(f);
  const double min_area = kMinSegmentArea * mesh.total_area();
  const auto shared = shared_boundaries(mesh, labels);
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
  return renumbered(labels, area, merged);
}

std::vector<VertexPath> separating_loops(const Mesh& mesh, const Labels& labels,
                                         std::vector<VertexPath> loops) {
  if (labels.face_labels.size() != mesh.num_faces())
    throw InvalidInput("face labels do not match the mesh");
  const MeshTables tables(mesh);
  detail::check_loops(mesh, tables, loops);
  return detail::separating_loops(mesh, tables, labels, std::move(loops));
}

double boundary_evidence(const Mesh& mesh, const VectorXd& H, const std::vector<VertexPath>& loops) {
  detail::check_edge_function(mesh, H);
  const MeshTables tables(mesh);
  detail::check_loops(mesh, tables, loops);
  return detail::boundary_evidence(mesh, tables, H, loops);
}


namespace detail {

VectorXi vertex_labels_of_faces(const Mesh& mesh, const MeshTables& tables,
                                const VectorXi& face_labels) {
  const auto& off = tables.vertex_face_offsets;
  const auto& faces = tables.vertex_faces;
  return vertex_labels_in_order(mesh, face_labels, [&](int v, const auto& visit) {
    for (int i = off[v]; i < off[v + 1]; ++i) visit(faces[i]);
  });
}

}  // namespace detail

Labels labels_by_area(const Mesh& mesh, const std::vector<int>& face_segment) {
  return labels_by_area_with(mesh, face_segment, [&](const VectorXi& face_labels) {
    return vertex_labels_of_faces(mesh, face_labels);
  });
}

VectorXi vertex_labels_of_faces(const Mesh& mesh, const VectorXi& face_labels) {
  if (face_labels.size() != mesh.num_faces())
    throw InvalidInput("face labels do not match the mesh");
  const auto& om = mesh.om();
  return vertex_labels_in_order(mesh, face_labels, [&](int v, const auto& visit) {
    for (const auto fh : om.vf_range(om.vertex_handle(v))) visit(fh.idx());
  });
}

}  // namespace meshseg
