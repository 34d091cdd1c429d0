#pragma once
/// \file segmentation_internal.h
/// \brief What the segmentation stage files share, internal to the library: flat connectivity
/// tables built once per segment() call, the checks of H and loops, ring distances, face
/// pieces, loop sums, and each stage's variant on prebuilt tables (the public stages build the
/// tables themselves and call these).

#include "meshseg/segmentation.h"
#include "stopwatch.h"

#include <array>
#include <chrono>
#include <limits>
#include <utility>
#include <vector>

namespace meshseg::detail {

/// Throws InvalidInput unless H has one finite value per edge.
void check_edge_function(const Mesh& mesh, const VectorXd& H);
/// One label in 0 .. num_segments - 1 per face, else InvalidInput.
void check_labels(const Mesh& mesh, const Labels& labels);

/// Connectivity that the stages look up in their inner loops, as flat arrays: OpenMesh's
/// find_halfedge and circulators cost more than the work around them. Built once per segment()
/// call and only read afterwards, so the levels that run in parallel share it.
struct MeshTables {
  std::vector<std::array<int, 3>> face_edges;       ///< in OpenMesh's halfedge order
  std::vector<std::array<int, 3>> face_neighbours;  ///< the face across each of face_edges, or -1
  std::vector<std::pair<int, int>> edge_faces;      ///< as Mesh::edge_faces
  /// Edge to each neighbour, parallel to Mesh::adjacency_targets().
  std::vector<int> adjacency_edges;
  /// Faces around each vertex (rows by vertex_face_offsets), in OpenMesh's vf_range order.
  std::vector<int> vertex_face_offsets, vertex_faces;
  double mean_edge_length = 1.0;  ///< on the normalised mesh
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

/// A static kd-tree of points with each node's bounding box, for the exact minimum and maximum
/// of a function over all points with bounds per box (contour_completion.cpp): the search
/// visits the few boxes that can hold an extreme instead of every point.
struct PointTree {
  struct Node {
    Eigen::Array3d lo, hi;
    int begin, end;         ///< range of `order`
    int left = -1, right = -1;  ///< children, -1 for a leaf
  };
  std::vector<Node> nodes;  ///< nodes[0] is the root
  std::vector<int> order;   ///< point indices, each node's contiguous

  explicit PointTree(const MatrixX3d& points);
};

/// What completion and the snake derive from the mesh and H alone: computed once per
/// segment() call, not once per contour, and only read afterwards (the levels share it).
struct EdgeFunctionTables {
  /// 1 - the vertex mean of H normalised to [0, 1]: eta_e of completion, E_ext of the snake.
  VectorXd low_h;
  /// Per edge, the eta_e factor of the completion cost: (mean low_h of its ends)^w_e.
  std::vector<double> feature_factor;
  /// feature_factor of the edge to each neighbour, parallel to Mesh::adjacency_targets() (read
  /// in the order the search scans a vertex's neighbours).
  std::vector<double> slot_feature_factor;
  /// Trees of the normalised positions and of the vertex normals: the exact range of eta_d and
  /// eta_n over the mesh without evaluating them at every vertex.
  PointTree position_tree, normal_tree;

  EdgeFunctionTables(const Mesh& mesh, const VectorXd& H);  // in contour_completion.cpp
};

/// Per-element work space of a level's contours (completion, the snake, the patch filter),
/// reused by the contours of one level (one thread): each use resets only the entries it
/// touched, so a short contour costs what its neighbourhood costs, not the mesh's size.
struct CompletionScratch {
  /// What a search reads and writes at a vertex, side by side: one cache line per vertex
  /// reached instead of one per array (the search is bound by memory on large meshes).
  struct Vertex {
    double distance = std::numeric_limits<double>::infinity();  ///< infinity where untouched
    double eta_d = 0.0, eta_n = 0.0;  ///< the current contour's, where stamp == contour
    int previous = -1;                ///< -1 where untouched
    int stamp = 0;
    char settled = 0, blocked = 0;
    char on_contour = 0;              ///< a vertex of the contour being completed
  };
  std::vector<Vertex> vertex;
  std::vector<char> contour_edge;        ///< per edge, 0
  std::vector<int> depth;                ///< -1 where untouched (ring searches, the snake)
  int contour = 0;                       ///< stamp of the contour being completed
  std::vector<int> touched, blocked_list, depth_list;
  std::vector<std::pair<double, int>> heap;
  std::vector<char> on_loop;             ///< per vertex, 0 (the snake)
  std::vector<char> cut;                 ///< per edge, 0 (the patch filter)
  std::vector<int> side, piece;          ///< per face, -1 (the patch filter)

  explicit CompletionScratch(const Mesh& mesh);
};

/// Per-element work tables of thinning and branch pruning, reused by the regions of one level
/// (one thread): each region resets what it touched, so a region costs its own size, not the
/// mesh's. Owned by the call that segments, so nothing stays allocated (or half reset by an
/// exception) after it returns.
struct RegionScratch {
  std::vector<char> in_region, is_vertex;            ///< per edge / per vertex, 0
  std::vector<int> near_depth, depth, border_depth;  ///< per vertex, -1
  std::vector<int> component;                        ///< per face, -1
  std::vector<std::vector<std::pair<int, int>>> adjacency;  ///< per vertex (neighbour, edge), empty
  // Branch pruning's. Those marked "set before read" hold stale values; each use writes every
  // entry it reads first (at the graph's vertices or edges), so none needs a reset.
  std::vector<char> cut;                 ///< per edge, 0
  std::vector<int> growth, piece;        ///< per face, -1
  std::vector<int> face_value;           ///< per face, set before read
  std::vector<int> vertex_index;         ///< per vertex, -1
  std::vector<int> vertex_a, vertex_b;   ///< per vertex, set before read
  std::vector<double> vertex_weight;     ///< per vertex, set before read
  std::vector<char> vertex_flag;         ///< per vertex, set before read
  std::vector<char> edge_flag;           ///< per edge, set before read

  explicit RegionScratch(const Mesh& mesh);
};

/// Throws InvalidInput unless every loop's vertices are in range and consecutive ones (the last
/// and the first too) are joined by a mesh edge.
void check_loops(const Mesh& mesh, const MeshTables& tables, const std::vector<VertexPath>& loops);

/// Faces joined across edges that are not cut: the piece of every face and each piece's area.
struct FacePieces {
  std::vector<int> piece;
  std::vector<double> area;
};

/// Labels the piece of `start` (faces joined across edges not cut, and not labelled yet) `c`
/// and returns its area. A piece's area is summed in this order from its lowest face, so a
/// piece measured on its own from there has the very same area as in face_pieces.
double grow_piece(const Mesh& mesh, const MeshTables& tables, const std::vector<char>& cut,
                  int start, int c, std::vector<int>& piece);

/// Every piece, numbered by lowest face.
FacePieces face_pieces(const Mesh& mesh, const MeshTables& tables, const std::vector<char>& cut);

/// Min-max normalisation into [0, 1] (a constant field becomes 0).
VectorXd normalized01(const VectorXd& x);

/// 1 - the vertex mean of H normalised to [0, 1]: low where the learned function is high.
VectorXd low_edge_function(const Mesh& mesh, const VectorXd& H);

/// Length of a vertex path on the normalised mesh (closed: with the last-to-first step).
double path_length(const Mesh& mesh, const VertexPath& path, bool closed);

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
                   const VertexPath& loop);


// ---- the stages on prebuilt tables (inputs checked by the caller) --------------------------

void check_interest_region_input(const Mesh& mesh, const VectorXd& H, double threshold,
                                 const std::vector<EdgeSet>& user_regions);
EdgeSet thin_region(const Mesh& mesh, const MeshTables& tables, const VectorXd& H,
                    const EdgeSet& region, RegionScratch& scratch);
std::vector<Contour> prune_branches(const Mesh& mesh, const MeshTables& tables, const VectorXd& H,
                                    const EdgeSet& thinned, RegionScratch& scratch);
/// Completion of an open contour, as the public complete_contour. With a finite
/// `max_invented_length` (normalised units), a closing path longer than that is not looked for
/// beyond the ellipse it could lie in: when the cheapest path may lie outside, and the path found
/// inside is one that completion_invents_most drops, `*too_long` is set and no loop is returned
/// (the caller drops the contour, as the filter would have); otherwise the result is exactly the
/// unbounded one. `max_invented_length` must be such that every longer completion is dropped.
VertexPath complete_contour(const Mesh& mesh, const MeshTables& tables,
                            const EdgeFunctionTables& h_tables, const VertexPath& open_contour,
                            CompletionScratch& scratch,
                            double max_invented_length = std::numeric_limits<double>::infinity(),
                            bool* too_long = nullptr);
/// The longest closing path completion_invents_most keeps for an open contour of this length
/// (normalised units): every longer one is dropped (in loop_filters.cpp, next to the rule).
double max_kept_completion_length(double contour_length);
/// `external`: E_ext of each vertex, EdgeFunctionTables::low_h.
VertexPath snake(const Mesh& mesh, const MeshTables& tables, const VectorXd& external,
                 const VertexPath& loop, const SnakeOptions& options, CompletionScratch& scratch);
bool is_convex_loop(const Mesh& mesh, const MeshTables& tables, const VertexPath& loop);
bool is_patch_loop(const Mesh& mesh, const MeshTables& tables, const VertexPath& loop,
                   CompletionScratch& scratch);
std::vector<VertexPath> sort_by_mean_h(const Mesh& mesh, const MeshTables& tables,
                                       const VectorXd& H, std::vector<VertexPath> loops);
/// Loops in decreasing priority; needs no tables.
std::vector<VertexPath> drop_parallel_loops_unchecked(const Mesh& mesh,
                                                     std::vector<VertexPath> loops);
Labels label_faces(const Mesh& mesh, const MeshTables& tables,
                   const std::vector<VertexPath>& boundary_loops);
/// vertex_labels_of_faces on the tables' vertex faces (face_labels of the mesh's size).
VectorXi vertex_labels_of_faces(const Mesh& mesh, const MeshTables& tables,
                                const VectorXi& face_labels);
std::vector<VertexPath> separating_loops(const Mesh& mesh, const MeshTables& tables,
                                         const Labels& labels, std::vector<VertexPath> loops);
double boundary_evidence(const Mesh& mesh, const MeshTables& tables, const VectorXd& H,
                         const std::vector<VertexPath>& loops);
/// Drops the weakest loop of each band (SegmentationOptions max_band_height; 0 or less: off)
/// and labels again, up to a few passes.
/// `loops` separate the segments of `labels` (separating_loops); both are updated.
void drop_band_loops(const Mesh& mesh, const MeshTables& tables, const VectorXd& H,
                     double max_band_height, Labels& labels, std::vector<VertexPath>& loops);
std::vector<VertexPath> add_strong_loops(const Mesh& mesh, const MeshTables& tables,
                                         const VectorXd& H, std::vector<VertexPath> kept,
                                         const std::vector<VertexPath>& other_levels);

}  // namespace meshseg::detail
