/// \file curvature.cpp
/// \brief Principal curvatures after Rusinkiewicz, "Estimating Curvatures and Their Derivatives
/// on Triangle Meshes", 3DPVT 2004 (the method of trimesh2's TriMesh_curvature.cc):
///
///  0. vertex normals with Max's weights (as trimesh2), which are exact on spheres; the fit
///     below differentiates normals, so the area-weighted Mesh::vertex_normals() would put
///     their tessellation error straight into the curvature;
///  1. per face, the second fundamental form II in a face frame (t, b) is the least-squares
///     solution of II * e = dn for the three edges e and the differences dn of the vertex
///     normals at their ends (paper section 3, eq. 6);
///  2. per vertex, the face tensors of its faces are re-expressed in a vertex tangent frame
///     (paper section 4.1: rotate the face frame into the vertex tangent plane, then change
///     basis) and averaged with the "mixed Voronoi" corner areas of Meyer et al. 2003 as
///     weights (paper section 4.2);
///  3. (our addition, SPEC 2 "averaged over a small neighbourhood") each vertex tensor is
///     averaged with those of its neighbours within `smoothing_rings` rings, weighted by their
///     Voronoi areas, after re-expressing them in the vertex's frame the same way; with
///     `smoothing_radius`, also over the vertices within that surface distance (surface_ball.h),
///     so that the neighbourhood does not shrink when the mesh is refined;
///  4. the 2 by 2 tensor is diagonalised: k1 >= k2 with their tangent directions.
///
/// Sign: dn = II * e with outward normals makes a sphere's curvature +1/r, and a reflex
/// (concave) crease, where the normals turn towards each other, negative.

#include "meshseg/curvature.h"

#include "meshseg/errors.h"
#include "ldlt3.h"
#include "surface_ball.h"

#include <Eigen/Dense>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace meshseg {
namespace {

using Vec3 = Eigen::Vector3d;
/// #V by 3 row-major: the faces' and vertices' loops read whole rows of points and normals
/// (one cache line, not three as in a column-major #V by 3).
using Points = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

/// Symmetric 2 by 2 tensor [[ku, kuv], [kuv, kv]] in an orthonormal tangent frame (u, v).
struct Tensor2 {
  double ku = 0.0, kuv = 0.0, kv = 0.0;
};

struct TangentFrame {
  Vec3 u = Vec3::Zero(), v = Vec3::Zero();
};

/// Rusinkiewicz's face estimate with what the vertices need to use it.
struct FaceCurvature {
  TangentFrame frame;                  // t along edge 0, b in the face plane
  Vec3 normal = Vec3::Zero();          // frame_normal(frame)
  Tensor2 tensor;                      // II in `frame`
  std::array<double, 3> corner_area{};  // mixed Voronoi area of each corner
  bool valid = false;                  // false for zero-area faces and singular fits
};

/// Rigidly rotates the frame (u, v) about the axis u x v and new_normal so that its normal
/// becomes new_normal (trimesh2 rot_coord_sys; Rusinkiewicz 2004 section 4.1).
TangentFrame rotate_frame_to_normal(const TangentFrame& frame, const Vec3& old_normal,
                                    const Vec3& new_normal) {
  const double ndot = old_normal.dot(new_normal);
  if (ndot <= -1.0) return {-frame.u, -frame.v};  // opposite normals: flip the frame
  const Vec3 perp_old = new_normal - ndot * old_normal;
  const Vec3 dperp = (old_normal + new_normal) / (1.0 + ndot);
  return {frame.u - dperp * frame.u.dot(perp_old), frame.v - dperp * frame.v.dot(perp_old)};
}

TangentFrame rotate_frame_to_normal(const TangentFrame& frame, const Vec3& new_normal) {
  return rotate_frame_to_normal(frame, frame.u.cross(frame.v), new_normal);
}

/// The normal u x v of a frame (computed once per frame and passed to reexpress, which would
/// otherwise recompute it for every neighbour).
Vec3 frame_normal(const TangentFrame& frame) { return frame.u.cross(frame.v); }

/// The tensor `t` given in frame `from`, expressed in frame `to` (trimesh2 proj_curv): `to` is
/// first rotated into the plane of `from` so that tilt between the planes does not shrink it.
Tensor2 reexpress(const TangentFrame& from, const Vec3& from_normal, const Tensor2& t,
                  const TangentFrame& to, const Vec3& to_normal) {
  const TangentFrame r = rotate_frame_to_normal(to, to_normal, from_normal);
  const double u1 = r.u.dot(from.u), v1 = r.u.dot(from.v);
  const double u2 = r.v.dot(from.u), v2 = r.v.dot(from.v);
  Tensor2 out;
  out.ku = t.ku * u1 * u1 + t.kuv * (2.0 * u1 * v1) + t.kv * v1 * v1;
  out.kuv = t.ku * u1 * u2 + t.kuv * (u1 * v2 + u2 * v1) + t.kv * v1 * v2;
  out.kv = t.ku * u2 * u2 + t.kuv * (2.0 * u2 * v2) + t.kv * v2 * v2;
  return out;
}

/// Corner areas of a triangle with edges e[j] opposite corner j: the mixed Voronoi areas of
/// Meyer et al. 2003 in trimesh2's form (compute_pointareas): the Voronoi split for acute
/// triangles, and for an obtuse one the Voronoi areas clipped to the triangle.
std::array<double, 3> corner_areas(const std::array<Vec3, 3>& e, double area) {
  const std::array<double, 3> l2 = {e[0].squaredNorm(), e[1].squaredNorm(), e[2].squaredNorm()};
  // Barycentric weights of the circumcentre; one is <= 0 when that corner is obtuse.
  const std::array<double, 3> bcw = {l2[0] * (l2[1] + l2[2] - l2[0]),
                                     l2[1] * (l2[2] + l2[0] - l2[1]),
                                     l2[2] * (l2[0] + l2[1] - l2[2])};
  std::array<double, 3> a{};
  if (bcw[0] <= 0.0) {
    a[1] = -0.25 * l2[2] * area / e[0].dot(e[2]);
    a[2] = -0.25 * l2[1] * area / e[0].dot(e[1]);
    a[0] = area - a[1] - a[2];
  } else if (bcw[1] <= 0.0) {
    a[2] = -0.25 * l2[0] * area / e[1].dot(e[0]);
    a[0] = -0.25 * l2[2] * area / e[1].dot(e[2]);
    a[1] = area - a[2] - a[0];
  } else if (bcw[2] <= 0.0) {
    a[0] = -0.25 * l2[1] * area / e[2].dot(e[1]);
    a[1] = -0.25 * l2[0] * area / e[2].dot(e[0]);
    a[2] = area - a[0] - a[1];
  } else {
    const double scale = 0.5 * area / (bcw[0] + bcw[1] + bcw[2]);
    for (int j = 0; j < 3; ++j) a[j] = scale * (bcw[(j + 1) % 3] + bcw[(j + 2) % 3]);
  }
  return a;
}

/// Least-squares II of one face (Rusinkiewicz 2004 eq. 6, unknowns (ku, kuv, kv)).
FaceCurvature face_curvature(const Points& P, const Points& N, const MatrixX3i& F, int f) {
  FaceCurvature out;
  const std::array<int, 3> c = {F(f, 0), F(f, 1), F(f, 2)};
  const std::array<Vec3, 3> p = {P.row(c[0]).transpose(), P.row(c[1]).transpose(),
                                 P.row(c[2]).transpose()};
  // e[j] is the edge opposite corner j, e[j] = p[j-1] - p[j+1] (indices mod 3, as trimesh2),
  // paired below with the normal difference dn = n[j-1] - n[j+1] along the same edge.
  const std::array<Vec3, 3> e = {p[2] - p[1], p[0] - p[2], p[1] - p[0]};
  const Vec3 face_normal_scaled = e[0].cross(e[1]);
  const double twice_area = face_normal_scaled.norm();
  const double longest2 = std::max({e[0].squaredNorm(), e[1].squaredNorm(), e[2].squaredNorm()});
  // Zero-area (or numerically flat sliver) faces have no plane to fit in: they contribute
  // nothing, neither tensor nor area.
  if (!(twice_area > 1e-12 * longest2)) return out;

  const Vec3 t = e[0].normalized();
  const Vec3 b = face_normal_scaled.cross(t).normalized();
  Eigen::Matrix3d w = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (int j = 0; j < 3; ++j) {
    const double u = e[j].dot(t), v = e[j].dot(b);
    w(0, 0) += u * u;
    w(0, 1) += u * v;
    w(2, 2) += v * v;
    const Vec3 dn = N.row(c[(j + 2) % 3]).transpose() - N.row(c[(j + 1) % 3]).transpose();
    const double dnu = dn.dot(t), dnv = dn.dot(b);
    rhs(0) += dnu * u;
    rhs(1) += dnu * v + dnv * u;
    rhs(2) += dnv * v;
  }
  w(1, 1) = w(0, 0) + w(2, 2);
  w(1, 2) = w(0, 1);
  w(1, 0) = w(0, 1);
  w(2, 1) = w(1, 2);
  // Eigen::LDLT<Matrix3d>, bit for bit (ldlt3.h); the smallest D is min(min(d0, d1), d2) as
  // Eigen's minCoeff() reduces it.
  const detail::Ldlt3 ldlt(w);
  if (!ldlt.ok() ||
      !(std::min(std::min(ldlt.d(0), ldlt.d(1)), ldlt.d(2)) > 1e-14 * w.trace()))
    return out;
  const Eigen::Vector3d m = ldlt.solve(rhs);
  if (!m.allFinite()) return out;

  out.frame = {t, b};
  out.normal = frame_normal(out.frame);
  out.tensor = {m(0), m(1), m(2)};
  out.corner_area = corner_areas(e, 0.5 * twice_area);
  out.valid = true;
  return out;
}

/// Vertex normals with Max's weights (N. Max, "Weights for computing vertex normals from facet
/// normals", JGT 1999): each face contributes (a x b) / (|a|^2 |b|^2) for its two edges a, b
/// at the vertex. They are exact for vertices on a sphere whatever the tessellation, which
/// the normal differences of Rusinkiewicz's fit are very sensitive to (area weights leave ~6%
/// error on an icosphere, Max's none), and trimesh2 uses them for the same reason. Where the
/// weighted sum vanishes (isolated vertices, degenerate faces only) the mesh's area-weighted
/// normal is kept.
void max_vertex_normals(const Points& P, const MatrixX3i& F, const MatrixX3d& fallback,
                        Points& N) {
  N.setZero(P.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int j = 0; j < 3; ++j) {
      const Vec3 p = P.row(F(f, j)).transpose();
      const Vec3 a = P.row(F(f, (j + 1) % 3)).transpose() - p;
      const Vec3 b = P.row(F(f, (j + 2) % 3)).transpose() - p;
      const double denominator = a.squaredNorm() * b.squaredNorm();
      if (denominator > 0.0) N.row(F(f, j)) += a.cross(b).transpose() / denominator;
    }
  for (Eigen::Index v = 0; v < N.rows(); ++v) {
    const double length = Vec3(N.row(v).transpose()).norm();
    if (length > 0.0 && std::isfinite(length))
      N.row(v) /= length;
    else
      N.row(v) = fallback.row(v);
  }
}

/// Per-thread breadth-first search state: a stamp per vertex instead of clearing a visited
/// array for every vertex.
struct RingScratch {
  std::vector<int> stamp;
  std::vector<int> queue;
  int current = 0;
};

/// k1 >= k2 of the tensor and the unit direction of k1 in its frame's plane.
void diagonalize(const Tensor2& t, const TangentFrame& frame, const Vec3& normal, double& k1,
                 double& k2, Vec3& dir1, Vec3& dir2) {
  const double mean = 0.5 * (t.ku + t.kv);
  const double half_gap = std::hypot(0.5 * (t.ku - t.kv), t.kuv);
  k1 = mean + half_gap;
  k2 = mean - half_gap;
  // The quadratic form at angle theta is mean + half_gap * cos(2 theta - atan2(2 kuv, ku - kv)),
  // maximal at theta = atan2(2 kuv, ku - kv) / 2.
  const double theta = 0.5 * std::atan2(2.0 * t.kuv, t.ku - t.kv);
  dir1 = (std::cos(theta) * frame.u + std::sin(theta) * frame.v).normalized();
  dir2 = normal.cross(dir1).normalized();
}

}  // namespace

namespace detail {
/// Everything compute_curvatures() writes, kept by a CurvatureWorkspace between calls.
struct CurvatureBuffers {
  Points P;  // Mesh::normalized_positions()
  Points N;  // Max's vertex normals
  std::vector<FaceCurvature> face;
  std::vector<TangentFrame> frame;
  std::vector<Vec3> normal_of_frame;
  std::vector<Tensor2> tensor;
  std::vector<double> voronoi_area;
  PrincipalCurvatures out;
};
}  // namespace detail

namespace {

/// principal_curvatures() into `buffers.out`; the directions only when `directions` (k1, k2
/// are the same). Every value read is written first, so buffers of an earlier call (of any
/// mesh) give the same result as fresh ones.
void compute_curvatures(const Mesh& mesh, const CurvatureOptions& options, bool directions,
                        detail::CurvatureBuffers& buffers) {
  if (options.smoothing_rings < 0)
    throw InvalidInput("principal_curvatures: smoothing_rings must be >= 0, got " +
                       std::to_string(options.smoothing_rings));
  if (!(options.smoothing_radius >= 0.0) || !std::isfinite(options.smoothing_radius))
    throw InvalidInput("principal_curvatures: smoothing_radius must be finite and >= 0, got " +
                       std::to_string(options.smoothing_radius));
  Points& P = buffers.P;
  P = mesh.normalized_positions();
  const MatrixX3i& F = mesh.faces();
  const int nv = mesh.num_vertices(), nf = mesh.num_faces();
  Points& N = buffers.N;
  max_vertex_normals(P, F, mesh.vertex_normals(), N);

  // 1. Face tensors, faces in spatial order.
  const std::vector<int>& face_order = mesh.spatial_face_order();
  std::vector<FaceCurvature>& face = buffers.face;
  face.resize(nf);
  tbb::parallel_for(tbb::blocked_range<int>(0, nf, 1024), [&](const tbb::blocked_range<int>& r) {
    for (int i = r.begin(); i != r.end(); ++i) {
      const int f = face_order[i];
      face[f] = face_curvature(P, N, F, f);
    }
  });

  // 2. Vertex tensors: corner-area-weighted mean of the face tensors in the vertex frame.
  const std::vector<int>& vf_offsets = mesh.vertex_face_offsets();
  const std::vector<int>& vf_faces = mesh.vertex_faces();
  const std::vector<signed char>& vf_corners = mesh.vertex_face_corners();
  std::vector<TangentFrame>& frame = buffers.frame;
  std::vector<Vec3>& normal_of_frame = buffers.normal_of_frame;
  std::vector<Tensor2>& tensor = buffers.tensor;
  std::vector<double>& voronoi_area = buffers.voronoi_area;
  frame.resize(nv);
  normal_of_frame.resize(nv);
  tensor.resize(nv);
  voronoi_area.resize(nv);
  // Vertices in spatial order (Mesh::spatial_vertex_order): neighbours' data stay in cache.
  const std::vector<int>& vertex_order = mesh.spatial_vertex_order();
  tbb::parallel_for(tbb::blocked_range<int>(0, nv, 1024), [&](const tbb::blocked_range<int>& r) {
    for (int i = r.begin(); i != r.end(); ++i) {
      const int v = vertex_order[i];
      const Vec3 normal = N.row(v).transpose();
      double area = 0.0;
      for (int s = vf_offsets[v]; s < vf_offsets[v + 1]; ++s)
        if (face[vf_faces[s]].valid) area += face[vf_faces[s]].corner_area[vf_corners[s]];
      // Isolated vertices and vertices whose faces are all degenerate keep zero area, which
      // marks them as having no estimate (curvature 0, zero directions).
      if (!(area > 0.0) || !(normal.squaredNorm() > 0.5)) {
        frame[v] = TangentFrame{};
        normal_of_frame[v] = Vec3::Zero();
        tensor[v] = Tensor2{};
        voronoi_area[v] = 0.0;
        continue;
      }
      const Vec3 u = normal.unitOrthogonal();
      frame[v] = {u, normal.cross(u)};
      normal_of_frame[v] = frame_normal(frame[v]);
      voronoi_area[v] = area;
      Tensor2 sum;
      for (int s = vf_offsets[v]; s < vf_offsets[v + 1]; ++s) {
        const FaceCurvature& fc = face[vf_faces[s]];
        if (!fc.valid) continue;
        const double weight = fc.corner_area[vf_corners[s]] / area;
        const Tensor2 t =
            reexpress(fc.frame, fc.normal, fc.tensor, frame[v], normal_of_frame[v]);
        sum.ku += weight * t.ku;
        sum.kuv += weight * t.kuv;
        sum.kv += weight * t.kv;
      }
      tensor[v] = sum;
    }
  });

  // 3. Neighbourhood averaging and 4. diagonalisation.
  const std::vector<int>& adj_offsets = mesh.adjacency_offsets();
  const std::vector<int>& adj_targets = mesh.adjacency_targets();
  const int rings = options.smoothing_rings;
  PrincipalCurvatures& out = buffers.out;
  out.k1.setZero(nv);
  out.k2.setZero(nv);
  if (directions) {
    out.dir1.setZero(nv, 3);
    out.dir2.setZero(nv, 3);
  } else {
    out.dir1.resize(0, 3);
    out.dir2.resize(0, 3);
  }
  // The per-thread search state is made (#V stamps) only when a thread first needs it: one
  // ring is v's adjacency list itself.
  tbb::enumerable_thread_specific<RingScratch> scratch_per_thread([nv] {
    RingScratch s;
    s.stamp.assign(nv, -1);
    return s;
  });
  const double radius = options.smoothing_radius;
  tbb::enumerable_thread_specific<detail::BallScratch> ball_per_thread(
      [nv] { return detail::BallScratch(nv); });
  tbb::parallel_for(tbb::blocked_range<int>(0, nv, 512), [&](const tbb::blocked_range<int>& r) {
    for (int i = r.begin(); i != r.end(); ++i) {
      const int v = vertex_order[i];
      if (!(voronoi_area[v] > 0.0)) continue;
      Tensor2 averaged = tensor[v];
      const auto add = [&](int w, Tensor2& sum, double& weight_sum) {
        const double weight = voronoi_area[w];
        if (!(weight > 0.0)) return;
        const Tensor2 t = w == v ? tensor[v]
                                 : reexpress(frame[w], normal_of_frame[w], tensor[w], frame[v],
                                             normal_of_frame[v]);
        sum.ku += weight * t.ku;
        sum.kuv += weight * t.kuv;
        sum.kv += weight * t.kv;
        weight_sum += weight;
      };
      if (radius > 0.0) {
        detail::BallScratch& ball = ball_per_thread.local();
        detail::collect_ball(mesh, P, {v}, P.row(v).transpose(), radius, rings, ball);
        Tensor2 sum;
        double weight_sum = 0.0;
        for (const int w : ball.queue) add(w, sum, weight_sum);
        averaged = {sum.ku / weight_sum, sum.kuv / weight_sum, sum.kv / weight_sum};
      } else if (rings == 1) {
        // The breadth-first order below for one ring: v, then its neighbours in adjacency
        // order (each once), so the sums are the same.
        Tensor2 sum;
        double weight_sum = 0.0;
        add(v, sum, weight_sum);
        for (int a = adj_offsets[v]; a < adj_offsets[v + 1]; ++a)
          add(adj_targets[a], sum, weight_sum);
        averaged = {sum.ku / weight_sum, sum.kuv / weight_sum, sum.kv / weight_sum};
      } else if (rings > 1) {
        RingScratch& scratch = scratch_per_thread.local();
        // Breadth-first over `rings` rings; stamps mark visited vertices for this v.
        const int stamp = ++scratch.current;
        scratch.queue.clear();
        scratch.queue.push_back(v);
        scratch.stamp[v] = stamp;
        std::size_t ring_begin = 0;
        for (int ring = 0; ring < rings; ++ring) {
          const std::size_t ring_end = scratch.queue.size();
          for (std::size_t q = ring_begin; q < ring_end; ++q) {
            const int w = scratch.queue[q];
            for (int a = adj_offsets[w]; a < adj_offsets[w + 1]; ++a) {
              const int x = adj_targets[a];
              if (scratch.stamp[x] == stamp) continue;
              scratch.stamp[x] = stamp;
              scratch.queue.push_back(x);
            }
          }
          ring_begin = ring_end;
        }
        Tensor2 sum;
        double weight_sum = 0.0;
        for (const int w : scratch.queue) add(w, sum, weight_sum);
        averaged = {sum.ku / weight_sum, sum.kuv / weight_sum, sum.kv / weight_sum};
      }
      if (!directions) {
        // diagonalize()'s eigenvalues, the same expressions.
        const double mean = 0.5 * (averaged.ku + averaged.kv);
        const double half_gap = std::hypot(0.5 * (averaged.ku - averaged.kv), averaged.kuv);
        out.k1(v) = mean + half_gap;
        out.k2(v) = mean - half_gap;
        continue;
      }
      double k1, k2;
      Vec3 dir1, dir2;
      diagonalize(averaged, frame[v], N.row(v).transpose(), k1, k2, dir1, dir2);
      // Report the directions in the tangent plane of the mesh's own vertex normal, which the
      // other stages use; the rigid rotation keeps them orthonormal.
      const Vec3 mesh_normal = mesh.vertex_normals().row(v).transpose();
      if (mesh_normal.squaredNorm() > 0.5) {
        const TangentFrame directions = rotate_frame_to_normal({dir1, dir2}, mesh_normal);
        dir1 = directions.u.normalized();
        dir2 = directions.v.normalized();
      }
      out.k1(v) = k1;
      out.k2(v) = k2;
      out.dir1.row(v) = dir1.transpose();
      out.dir2.row(v) = dir2.transpose();
    }
  });
}

}  // namespace

CurvatureWorkspace::CurvatureWorkspace() : buffers_(std::make_unique<detail::CurvatureBuffers>()) {}
CurvatureWorkspace::~CurvatureWorkspace() = default;
CurvatureWorkspace::CurvatureWorkspace(CurvatureWorkspace&&) noexcept = default;
CurvatureWorkspace& CurvatureWorkspace::operator=(CurvatureWorkspace&&) noexcept = default;

PrincipalCurvatures principal_curvatures(const Mesh& mesh, const CurvatureOptions& options) {
  detail::CurvatureBuffers buffers;
  compute_curvatures(mesh, options, true, buffers);
  return std::move(buffers.out);
}

PrincipalCurvatures principal_curvature_values(const Mesh& mesh, const CurvatureOptions& options) {
  detail::CurvatureBuffers buffers;
  compute_curvatures(mesh, options, false, buffers);
  return std::move(buffers.out);
}

const PrincipalCurvatures& principal_curvature_values(const Mesh& mesh,
                                                      const CurvatureOptions& options,
                                                      CurvatureWorkspace& workspace) {
  if (!workspace.buffers_) workspace.buffers_ = std::make_unique<detail::CurvatureBuffers>();
  compute_curvatures(mesh, options, false, *workspace.buffers_);
  return workspace.buffers_->out;
}

}  // namespace meshseg
