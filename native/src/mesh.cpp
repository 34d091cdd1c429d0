// OpenMesh's PropertyT::push_back appends a default-constructed (deliberately uninitialised)
// VectorT; GCC 12 reports that as maybe-uninitialized once add_vertex is inlined here. The
// values are all written below before use.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include "meshseg/mesh.h"

#include "meshseg/errors.h"

#include <OpenMesh/Core/System/omstream.hh>
#include <tbb/parallel_sort.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <cstdint>
#include <mutex>
#include <utility>

#include <cmath>
#include <sstream>
#include <string>

namespace meshseg {
namespace {

std::string face_text(int f, const MatrixX3i& F) {
  std::ostringstream s;
  s << "face " << f << " (" << F(f, 0) << ", " << F(f, 1) << ", " << F(f, 2) << ")";
  return s.str();
}

void validate_arrays(const MatrixX3d& V, const MatrixX3i& F) {
  if (V.rows() == 0) throw InvalidInput("empty mesh: V has no vertices");
  if (F.rows() == 0) throw InvalidInput("empty mesh: F has no faces");
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(V(i, k))) {
        std::ostringstream s;
        s << "vertex " << i << " has a non-finite coordinate (" << V(i, 0) << ", " << V(i, 1)
          << ", " << V(i, 2) << ")";
        throw InvalidInput(s.str());
      }
  const auto n = static_cast<std::int64_t>(V.rows());
  for (int f = 0; f < static_cast<int>(F.rows()); ++f) {
    for (int k = 0; k < 3; ++k)
      if (F(f, k) < 0 || F(f, k) >= n) {
        std::ostringstream s;
        s << face_text(f, F) << " has vertex index " << F(f, k) << " out of range [0, " << n
          << ")";
        throw InvalidInput(s.str());
      }
    if (F(f, 0) == F(f, 1) || F(f, 1) == F(f, 2) || F(f, 0) == F(f, 2))
      throw InvalidInput(face_text(f, F) + " repeats a vertex index");
  }
}

/// Area centroid of the surface (the vertex mean when every face is degenerate).
Eigen::RowVector3d area_centroid(const MatrixX3d& V, const MatrixX3i& F) {
  Eigen::RowVector3d sum = Eigen::RowVector3d::Zero();
  double area = 0.0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::RowVector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const double A = 0.5 * (b - a).cross(c - a).norm();
    sum += A * (a + b + c) / 3.0;
    area += A;
  }
  return area > 0.0 ? Eigen::RowVector3d(sum / area) : Eigen::RowVector3d(V.colwise().mean());
}

/// 2 sqrt(3) x the RMS distance of the surface from its area centroid `centre` (Mesh::scale()).
/// The integral of |p|^2 over a triangle with corners a, b, c is A (|a|^2 + |b|^2 + |c|^2 + a.b +
/// b.c + c.a) / 6, exactly. Falls back to the vertices' RMS distance when the area is 0.
double rotation_invariant_scale(const MatrixX3d& V, const MatrixX3i& F,
                                const Eigen::RowVector3d& centre) {
  double second_moment = 0.0, area = 0.0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::RowVector3d a = V.row(F(f, 0)) - centre, b = V.row(F(f, 1)) - centre,
                             c = V.row(F(f, 2)) - centre;
    const double A = 0.5 * (b - a).cross(c - a).norm();
    second_moment += A * (a.squaredNorm() + b.squaredNorm() + c.squaredNorm() + a.dot(b) +
                          b.dot(c) + c.dot(a)) / 6.0;
    area += A;
  }
  const double mean_square =
      area > 0.0 ? second_moment / area : (V.rowwise() - centre).rowwise().squaredNorm().mean();
  return 2.0 * std::sqrt(3.0) * std::sqrt(mean_square);
}

/// The 21 low bits of x spread to every third bit (Morton code interleaving).
std::uint64_t spread_bits(std::uint64_t x) {
  x &= 0x1fffff;
  x = (x | x << 32) & 0x1f00000000ffffULL;
  x = (x | x << 16) & 0x1f0000ff0000ffULL;
  x = (x | x << 8) & 0x100f00f00f00f00fULL;
  x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
  x = (x | x << 2) & 0x1249249249249249ULL;
  return x;
}

/// OpenMesh reports refused faces on its error stream; we report them as exceptions instead.
/// The stream is one for the process: meshes built on several threads at once share one
/// silence, counted (ThreadSanitizer found the unguarded disable/enable racing, and a thread
/// re-enabling the stream while another was still adding faces).
struct SilenceOpenMeshErrors {
  SilenceOpenMeshErrors() {
    const std::lock_guard<std::mutex> lock(mutex());
    if (users()++ == 0) omerr().disable();
  }
  ~SilenceOpenMeshErrors() {
    const std::lock_guard<std::mutex> lock(mutex());
    if (--users() == 0) omerr().enable();
  }
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  static int& users() {
    static int n = 0;
    return n;
  }
};

}  // namespace

void Mesh::set_positions_and_scale(const MatrixX3d& V) {
  const MatrixX3i& F = F_;
  V_ = V;
  const Eigen::RowVector3d lo = V.colwise().minCoeff(), hi = V.colwise().maxCoeff();
  diagonal_ = (hi - lo).norm();
  if (!(diagonal_ > 0.0) || !std::isfinite(diagonal_))
    throw InvalidInput("degenerate mesh: all vertices coincide (bounding-box diagonal is 0)");
  const Eigen::RowVector3d centre = area_centroid(V, F);  // once: the scale and Vn_ share it
  scale_ = rotation_invariant_scale(V, F, centre);
  if (!(scale_ > 0.0) || !std::isfinite(scale_)) {
    std::ostringstream s;
    s << "degenerate mesh: its size (RMS distance from the centroid) is " << scale_
      << (std::isfinite(scale_) ? ", it has no extent" : ": coordinates too large for double precision");
    throw InvalidInput(s.str());
  }
  Vn_ = (V.rowwise() - centre) / scale_;
}

Mesh Mesh::from_arrays(const MatrixX3d& V, const MatrixX3i& F) {
  validate_arrays(V, F);
  Mesh m;
  m.F_ = F;

  m.set_positions_and_scale(V);
  const int nf = static_cast<int>(F.rows()), nv = static_cast<int>(V.rows());

  // The vertex-face table and the spatial orders need only V and F: they are built alongside
  // the OpenMesh connectivity, which is serial (and half of the build on a large mesh).
  tbb::task_group group;
  group.run([&m, &F, nf, nv] {
    // Faces around each vertex (compressed rows) with the vertex's corner in each.
    m.vf_offsets_.assign(nv + 1, 0);
    for (int f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k) ++m.vf_offsets_[F(f, k) + 1];
    for (int v = 0; v < nv; ++v) m.vf_offsets_[v + 1] += m.vf_offsets_[v];
    m.vf_faces_.resize(m.vf_offsets_[nv]);
    m.vf_corners_.resize(m.vf_offsets_[nv]);
    std::vector<int> fill(m.vf_offsets_.begin(), m.vf_offsets_.end() - 1);
    for (int f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k) {
        const int slot = fill[F(f, k)]++;
        m.vf_faces_[slot] = f;
        m.vf_corners_[slot] = static_cast<signed char>(k);
      }

    m.vertex_order_ = spatial_order(m.Vn_);
    MatrixX3d centroids(nf, 3);
    for (int f = 0; f < nf; ++f)
      centroids.row(f) = (m.Vn_.row(F(f, 0)) + m.Vn_.row(F(f, 1)) + m.Vn_.row(F(f, 2))) / 3.0;
    m.face_order_ = spatial_order(centroids);
  });
  try {
    OpenMeshTriMesh& om = m.mesh_;
    om.reserve(V.rows(), 3 * F.rows() / 2 + 3, F.rows());
    for (Eigen::Index i = 0; i < V.rows(); ++i)
      om.add_vertex(OpenMesh::Vec3d(m.Vn_(i, 0), m.Vn_(i, 1), m.Vn_(i, 2)));
    {
      SilenceOpenMeshErrors silence;
      for (int f = 0; f < nf; ++f) {
        const auto fh = om.add_face(om.vertex_handle(F(f, 0)), om.vertex_handle(F(f, 1)),
                                    om.vertex_handle(F(f, 2)));
        if (!fh.is_valid())
          throw InvalidInput(face_text(f, F) +
                             " cannot be added: it makes a non-manifold edge or vertex, or its "
                             "orientation contradicts a neighbouring face (or it duplicates one)");
      }
    }

    // Canonical edges.
    m.E_.resize(om.n_edges(), 2);
    for (const auto eh : om.edges()) {
      const int a = eh.v0().idx(), b = eh.v1().idx();
      m.E_(eh.idx(), 0) = std::min(a, b);
      m.E_(eh.idx(), 1) = std::max(a, b);
    }

    m.compute_normals_and_areas();
    m.write_openmesh_geometry();

    // Vertex adjacency (compressed rows) for graph algorithms that should not walk halfedges.
    m.adj_offsets_.assign(nv + 1, 0);
    for (int e = 0; e < m.num_edges(); ++e) {
      ++m.adj_offsets_[m.E_(e, 0) + 1];
      ++m.adj_offsets_[m.E_(e, 1) + 1];
    }
    for (int v = 0; v < nv; ++v) m.adj_offsets_[v + 1] += m.adj_offsets_[v];
    m.adj_targets_.resize(m.adj_offsets_[nv]);
    std::vector<int> fill(m.adj_offsets_.begin(), m.adj_offsets_.end() - 1);
    for (int e = 0; e < m.num_edges(); ++e) {
      m.adj_targets_[fill[m.E_(e, 0)]++] = m.E_(e, 1);
      m.adj_targets_[fill[m.E_(e, 1)]++] = m.E_(e, 0);
    }
  } catch (...) {
    group.cancel();
    group.wait();
    throw;
  }
  group.wait();
  return m;
}

void Mesh::compute_normals_and_areas() {
  // Face normals and areas (of the normalised mesh). A zero-area face gets a zero normal and
  // zero area, so it carries no weight anywhere.
  const int nf = num_faces(), nv = num_vertices();
  const MatrixX3i& F = F_;
  face_normals_.setZero(nf, 3);
  face_areas_.setZero(nf);
  for (int f = 0; f < nf; ++f) {
    const Eigen::Vector3d p0 = Vn_.row(F(f, 0)), p1 = Vn_.row(F(f, 1)),
                          p2 = Vn_.row(F(f, 2));
    const Eigen::Vector3d c = (p1 - p0).cross(p2 - p0);
    const double len = c.norm();
    face_areas_(f) = 0.5 * len;
    if (len > 0.0) face_normals_.row(f) = c / len;
  }
  total_area_ = face_areas_.sum();

  vertex_normals_.setZero(nv, 3);
  vertex_areas_.setZero(nv);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      vertex_normals_.row(F(f, k)) += face_areas_(f) * face_normals_.row(f);
      vertex_areas_(F(f, k)) += face_areas_(f) / 3.0;
    }
  for (int v = 0; v < nv; ++v) {
    const double len = vertex_normals_.row(v).norm();
    if (len > 0.0) vertex_normals_.row(v) /= len;
  }
}

void Mesh::write_openmesh_geometry() {
  for (const auto vh : mesh_.vertices()) {
    const int v = vh.idx();
    mesh_.set_point(vh, OpenMesh::Vec3d(Vn_(v, 0), Vn_(v, 1), Vn_(v, 2)));
  }
  for (const auto fh : mesh_.faces()) {
    const int f = fh.idx();
    mesh_.set_normal(fh, OpenMesh::Vec3d(face_normals_(f, 0), face_normals_(f, 1),
                                           face_normals_(f, 2)));
  }
  for (const auto vh : mesh_.vertices()) {
    const int v = vh.idx();
    mesh_.set_normal(vh, OpenMesh::Vec3d(vertex_normals_(v, 0), vertex_normals_(v, 1),
                                           vertex_normals_(v, 2)));
  }
}

std::vector<int> spatial_order(const MatrixX3d& points) {
  const auto n = static_cast<int>(points.rows());
  std::vector<int> order(n);
  if (n == 0) return order;
  const Eigen::RowVector3d lo = points.colwise().minCoeff();
  const double extent = (points.colwise().maxCoeff() - lo).maxCoeff();
  const double to_grid = extent > 0.0 ? ((1 << 21) - 1) / extent : 0.0;
  std::vector<std::pair<std::uint64_t, int>> keyed(n);
  for (int i = 0; i < n; ++i) {
    std::uint64_t code = 0;
    for (int k = 0; k < 3; ++k) {
      const double q = std::clamp((points(i, k) - lo(k)) * to_grid, 0.0, double((1 << 21) - 1));
      code |= spread_bits(static_cast<std::uint64_t>(q)) << k;
    }
    keyed[i] = {code, i};
  }
  tbb::parallel_sort(keyed.begin(), keyed.end());
  for (int i = 0; i < n; ++i) order[i] = keyed[i].second;
  return order;
}

Mesh Mesh::with_positions(const MatrixX3d& V) const {
  if (V.rows() != V_.rows()) {
    std::ostringstream s;
    s << "with_positions: " << V.rows() << " positions for a mesh of " << V_.rows()
      << " vertices";
    throw InvalidInput(s.str());
  }
  Mesh m = *this;  // topology tables, OpenMesh connectivity, spatial orders
  m.update_positions(V);
  return m;
}

void Mesh::update_positions(const MatrixX3d& V) {
  update_array_positions(V);
  write_openmesh_geometry();
}

void Mesh::update_array_positions(const MatrixX3d& V) {
  if (V.rows() != V_.rows()) {
    std::ostringstream s;
    s << "update_positions: " << V.rows() << " positions for a mesh of " << V_.rows()
      << " vertices";
    throw InvalidInput(s.str());
  }
  if (!V.allFinite()) validate_arrays(V, F_);  // names the vertex at fault
  set_positions_and_scale(V);
  compute_normals_and_areas();
}

std::pair<int, int> Mesh::edge_faces(int e) const {
  const auto eh = mesh_.edge_handle(e);
  const auto f0 = mesh_.face_handle(mesh_.halfedge_handle(eh, 0));
  const auto f1 = mesh_.face_handle(mesh_.halfedge_handle(eh, 1));
  int a = f0.is_valid() ? f0.idx() : -1, b = f1.is_valid() ? f1.idx() : -1;
  if (a < 0) std::swap(a, b);
  return {a, b};
}

}  // namespace meshseg
