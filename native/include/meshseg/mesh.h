#pragma once
/// \file mesh.h
/// \brief The one mesh type of the native pipeline (SPEC section 1): a validated triangle mesh
/// held in OpenMesh, scaled to unit bounding-box diagonal for every scale-dependent stage.
///
/// Vertex i and face j of the input arrays are vertex i and face j of the OpenMesh mesh (they
/// are added in order and a face that cannot be added is an error, not a silent skip).
/// Edges are numbered as OpenMesh creates them; `edges()` gives them as (a, b) with a < b.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <cstdint>
#include <vector>

namespace meshseg {

/// Row-major so that numpy arrays map onto them without copies (libigl-python convention).
using MatrixX3d = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using MatrixX3i = Eigen::Matrix<std::int32_t, Eigen::Dynamic, 3, Eigen::RowMajor>;
using MatrixX2i = Eigen::Matrix<std::int32_t, Eigen::Dynamic, 2, Eigen::RowMajor>;
using MatrixXdRow = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using VectorXd = Eigen::VectorXd;
using VectorXi = Eigen::Matrix<std::int32_t, Eigen::Dynamic, 1>;

struct MeshTraits : public OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
  VertexAttributes(OpenMesh::Attributes::Normal | OpenMesh::Attributes::Status);
  FaceAttributes(OpenMesh::Attributes::Normal | OpenMesh::Attributes::Status);
  EdgeAttributes(OpenMesh::Attributes::Status);
  HalfedgeAttributes(OpenMesh::Attributes::PrevHalfedge);
};
using OpenMeshTriMesh = OpenMesh::TriMesh_ArrayKernelT<MeshTraits>;

/// A validated triangle mesh. Build it with `Mesh::from_arrays`; it is immutable afterwards.
class Mesh {
 public:
  /// \brief Validate V and F and build the mesh.
  /// \param V #V by 3 vertex positions.
  /// \param F #F by 3 vertex indices per triangle (0-based).
  /// \throw InvalidInput for an empty mesh, a non-finite coordinate, an index out of range, a
  ///   repeated index in a face, or a face OpenMesh cannot add (non-manifold edge or vertex, or
  ///   a face whose orientation contradicts its neighbours'). Holes and several connected
  ///   components are valid.
  static Mesh from_arrays(const MatrixX3d& V, const MatrixX3i& F);

  /// \brief The same connectivity with other positions (another frame of an animation): equal
  /// to from_arrays(V, faces()) but reuses the topology (OpenMesh connectivity, edges, adjacency,
  /// vertex-face table) and the spatial orders instead of rebuilding them.
  /// \throw InvalidInput for a row count other than num_vertices(), a non-finite coordinate or
  ///   a degenerate (zero-size) mesh.
  Mesh with_positions(const MatrixX3d& V) const;
  /// \brief with_positions() in place: this mesh takes the positions V (same checks and
  /// throws; on a throw the mesh is left unusable). Reuses every buffer, so a caller that
  /// poses one mesh frame after frame allocates nothing per frame.
  void update_positions(const MatrixX3d& V);
  /// \brief update_positions() for a caller that reads only the arrays (positions, normals,
  /// areas, scale): om()'s points and normals are not written and keep the previous positions'.
  void update_array_positions(const MatrixX3d& V);

  const OpenMeshTriMesh& om() const { return mesh_; }
  int num_vertices() const { return static_cast<int>(mesh_.n_vertices()); }
  int num_faces() const { return static_cast<int>(mesh_.n_faces()); }
  int num_edges() const { return static_cast<int>(mesh_.n_edges()); }

  /// Positions as given (not normalised).
  const MatrixX3d& positions() const { return V_; }
  const MatrixX3i& faces() const { return F_; }
  /// Positions minus the surface's area centroid, divided by scale(), so curvature-like
  /// quantities do not depend on the input's scale or placement (SPEC 1).
  const MatrixX3d& normalized_positions() const { return Vn_; }
  /// The mesh's size, the unit of every normalised quantity: 2 sqrt(3) times the RMS distance of
  /// the surface from its area centroid. SPEC 1 says "bounding-box diagonal"; this equals the
  /// bounding-box diagonal of a sphere or a thin rod (about 1.3 times it on a cube) but, unlike
  /// the axis-aligned box, it does not change when the mesh is rotated, so the features are
  /// invariant to rigid motion as well as to uniform scale.
  double scale() const { return scale_; }
  /// Diagonal of the axis-aligned bounding box of the input positions (for reporting errors as
  /// a percentage of it).
  double bbox_diagonal() const { return diagonal_; }

  /// #E by 2 edge end points, a < b, in OpenMesh edge order.
  const MatrixX2i& edges() const { return E_; }
  /// Unit face normals of the normalised mesh (outward for a consistently oriented closed
  /// mesh with counter-clockwise faces), #F by 3.
  const MatrixX3d& face_normals() const { return face_normals_; }
  /// Face areas of the normalised mesh.
  const VectorXd& face_areas() const { return face_areas_; }
  /// Area-weighted unit vertex normals of the normalised mesh, #V by 3.
  const MatrixX3d& vertex_normals() const { return vertex_normals_; }
  /// One third of the area of each vertex's faces (barycentric vertex area), normalised mesh.
  const VectorXd& vertex_areas() const { return vertex_areas_; }
  /// Total area of the normalised mesh.
  double total_area() const { return total_area_; }

  bool is_boundary_edge(int e) const { return mesh_.is_boundary(mesh_.edge_handle(e)); }

  /// The two faces of edge e (the second is -1 on a boundary edge).
  std::pair<int, int> edge_faces(int e) const;

  /// Vertex adjacency as compressed rows: neighbours of v are
  /// adjacency_targets()[adjacency_offsets()[v] .. adjacency_offsets()[v+1]).
  const std::vector<int>& adjacency_offsets() const { return adj_offsets_; }
  const std::vector<int>& adjacency_targets() const { return adj_targets_; }

  /// Faces around each vertex as compressed rows: vertex v is corner
  /// vertex_face_corners()[i] (0, 1 or 2) of face vertex_faces()[i] for i in
  /// [vertex_face_offsets()[v], vertex_face_offsets()[v+1]), faces in increasing order.
  const std::vector<int>& vertex_face_offsets() const { return vf_offsets_; }
  const std::vector<int>& vertex_faces() const { return vf_faces_; }
  const std::vector<signed char>& vertex_face_corners() const { return vf_corners_; }

  /// Vertex indices in a spatially coherent order (along a Morton curve of the normalised
  /// positions), and face indices by their centroids. Stages that loop over every vertex or
  /// face visit them in this order, so that consecutive items touch neighbouring data whatever
  /// the input's order (a subdivided or concatenated mesh numbers neighbours far apart, and on
  /// 100k+ vertices the cache misses cost more than the arithmetic). Iteration order only:
  /// results are indexed as the input.
  const std::vector<int>& spatial_vertex_order() const { return vertex_order_; }
  const std::vector<int>& spatial_face_order() const { return face_order_; }

 private:
  Mesh() = default;
  /// V_ = V, diagonal, scale and normalised positions (F_ must be set). Throws for a
  /// degenerate mesh.
  void set_positions_and_scale(const MatrixX3d& V);
  /// Face and vertex normals and areas of the normalised positions.
  void compute_normals_and_areas();
  /// OpenMesh's points (the normalised positions) and normals from the arrays.
  void write_openmesh_geometry();
  OpenMeshTriMesh mesh_;
  MatrixX3d V_, Vn_;
  MatrixX3i F_;
  MatrixX2i E_;
  MatrixX3d face_normals_, vertex_normals_;
  VectorXd face_areas_, vertex_areas_;
  double diagonal_ = 0.0;
  double scale_ = 0.0;
  double total_area_ = 0.0;
  std::vector<int> adj_offsets_, adj_targets_;
  std::vector<int> vf_offsets_, vf_faces_;
  std::vector<signed char> vf_corners_;
  std::vector<int> vertex_order_, face_order_;
};

/// Indices of the rows of `points` sorted along a Morton (Z-order) curve of their bounding box
/// (21 bits per axis; ties keep index order): neighbours in space are mostly neighbours in the
/// order.
std::vector<int> spatial_order(const MatrixX3d& points);

}  // namespace meshseg
