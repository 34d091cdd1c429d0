// Shared tables and helpers of the segmentation stages (segmentation_internal.h).
#include "segmentation_internal.h"

#include <cmath>
#include <sstream>
#include <string>

#include "meshseg/errors.h"

namespace meshseg::detail {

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

void check_labels(const Mesh& mesh, const Labels& labels) {
  if (labels.face_labels.size() != mesh.num_faces())
    throw InvalidInput("face labels do not match the mesh");
  for (int f = 0; f < mesh.num_faces(); ++f)
    if (labels.face_labels(f) < 0 || labels.face_labels(f) >= labels.num_segments)
      throw InvalidInput("face label out of range 0 .. num_segments - 1");
}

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
  vertex_face_offsets.assign(1, 0);
  vertex_faces.reserve(3 * static_cast<size_t>(nf));
  for (const auto vh : om.vertices()) {
    for (const auto fh : om.vf_range(vh)) vertex_faces.push_back(fh.idx());
    vertex_face_offsets.push_back(static_cast<int>(vertex_faces.size()));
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
  FacePieces components = face_pieces(mesh, *this, std::vector<char>(ne, 0));
  face_component = std::move(components.piece);
  component_area = std::move(components.area);
  component_first_face.assign(component_area.size(), -1);
  for (int f = nf - 1; f >= 0; --f) component_first_face[face_component[f]] = f;
}

namespace {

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

}  // namespace

VectorXd normalized01(const VectorXd& x) {
  const double lo = x.minCoeff(), hi = x.maxCoeff();
  if (!(hi > lo)) return VectorXd::Zero(x.size());
  return (x.array() - lo) / (hi - lo);
}

VectorXd low_edge_function(const Mesh& mesh, const VectorXd& H) {
  return VectorXd::Ones(mesh.num_vertices()) - normalized01(vertex_mean_edge_function(mesh, H));
}

double path_length(const Mesh& mesh, const VertexPath& path, bool closed) {
  const auto& P = mesh.normalized_positions();
  double length = 0.0;
  for (size_t i = 0; i + 1 < path.size(); ++i) length += (P.row(path[i]) - P.row(path[i + 1])).norm();
  if (closed && path.size() > 2) length += (P.row(path.back()) - P.row(path.front())).norm();
  return length;
}

double mean_loop_h(const Mesh& mesh, const MeshTables& tables, const VectorXd& H,
                   const VertexPath& loop) {
  return loop_mean(mesh, tables, loop, [&](int e) { return H(e); });
}

}  // namespace meshseg::detail
