#include "meshseg/rig.h"

#include "edge_path_distance.h"

#include "kabsch.h"
#include "meshseg/errors.h"

#include <Eigen/Eigenvalues>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <queue>
#include <utility>
#include <vector>

namespace meshseg {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Geodesic (edge-path) distance of each vertex to the border of its own segment, and the
/// segment across that border, by one multi-source Dijkstra that never leaves a segment. A
/// border vertex starts at half the length of its shortest edge to another segment, so the
/// distance is measured from the middle of the border edges. Distances stop at `limit`.
void distance_to_border(const Mesh& mesh, const VectorXi& vlabel, double limit,
                        std::vector<double>& dist, std::vector<int>& across) {
  const int nv = mesh.num_vertices();
  const auto& off = mesh.adjacency_offsets();
  const auto& tgt = mesh.adjacency_targets();
  const MatrixX3d& X = mesh.positions();
  dist.assign(nv, kInf);
  across.assign(nv, -1);
  for (int v = 0; v < nv; ++v)
    for (int i = off[v]; i < off[v + 1]; ++i) {
      const int w = tgt[i];
      if (vlabel(w) == vlabel(v)) continue;
      const double d = 0.5 * (X.row(v) - X.row(w)).norm();
      if (d < dist[v]) dist[v] = d, across[v] = vlabel(w);
    }
  edge_path_distances(
      mesh, dist, [&](int v, int w) { return vlabel(w) == vlabel(v); }, &across, limit);
}

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

Eigen::Vector3d apply(const FrameMatrix& T, int k, int s, const Eigen::Vector3d& x) {
  const double* m = T.row(k).data() + 12 * s;
  return Eigen::Vector3d(m[0] * x(0) + m[1] * x(1) + m[2] * x(2) + m[9],
                         m[3] * x(0) + m[4] * x(1) + m[5] * x(2) + m[10],
                         m[6] * x(0) + m[7] * x(1) + m[8] * x(2) + m[11]);
}

Eigen::Vector3d any_perpendicular(const Eigen::Vector3d& d) {
  const Eigen::Vector3d a = std::abs(d(0)) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return d.cross(a).normalized();
}

/// The cycles of each segment's border: the half-edges a -> b of its faces whose other side is in
/// another segment or is a hole, joined into closed vertex loops (every border vertex has as
/// many border half-edges in as out). Loops run the way the segment's faces do.
std::vector<std::vector<std::vector<int>>> border_cycles(const Mesh& mesh, const VectorXi& face_labels,
                                                         int num_segments) {
  const MatrixX3i& F = mesh.faces();
  const auto& om = mesh.om();
  std::vector<std::map<int, std::vector<int>>> border(num_segments);
  for (int f = 0; f < F.rows(); ++f) {
    const int s = face_labels(f);
    for (int c = 0; c < 3; ++c) {
      const int a = F(f, c), b = F(f, (c + 1) % 3);
      const auto h = om.find_halfedge(om.vertex_handle(a), om.vertex_handle(b));
      const auto g = h.is_valid() ? om.face_handle(om.opposite_halfedge_handle(h))
                                  : OpenMesh::FaceHandle();
      if (!g.is_valid() || face_labels(g.idx()) != s) border[s][a].push_back(b);
    }
  }
  std::vector<std::vector<std::vector<int>>> cycles(num_segments);
  for (int s = 0; s < num_segments; ++s) {
    auto& out = border[s];
    for (auto it = out.begin(); it != out.end(); ++it)
      while (!it->second.empty()) {
        std::vector<int> cycle{it->first};
        int v = it->first;
        for (;;) {
          auto& next = out[v];
          if (next.empty()) break;
          const int w = next.back();
          next.pop_back();
          if (w == it->first) break;
          cycle.push_back(w);
          v = w;
        }
        cycles[s].push_back(std::move(cycle));
      }
  }
  return cycles;
}

/// Enclosed volume of each frame: the divergence theorem over the faces, each hole of the mesh
/// capped by a fan from its boundary's centroid (cap triangles follow the boundary half-edges,
/// which run opposite to the faces', so the capped surface is consistently oriented).
VectorXd enclosed_volumes(const Mesh& mesh, const Eigen::Ref<const FrameMatrix>& frames) {
  const auto holes = border_cycles(mesh, VectorXi::Zero(mesh.num_faces()), 1)[0];
  const MatrixX3i& F = mesh.faces();
  const int K = static_cast<int>(frames.rows()), nv = mesh.num_vertices();
  VectorXd volume(K);
  tbb::parallel_for(0, K, [&](int k) {
    const auto x = [&](int v) {
      return Eigen::Vector3d(frames(k, 3 * v), frames(k, 3 * v + 1), frames(k, 3 * v + 2));
    };
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (int v = 0; v < nv; ++v) centre += x(v);
    centre /= std::max(1, nv);
    double sum = 0.0;
    for (int f = 0; f < F.rows(); ++f)
      sum += (x(F(f, 0)) - centre).dot((x(F(f, 1)) - centre).cross(x(F(f, 2)) - centre));
    for (const auto& loop : holes) {
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (const int v : loop) c += x(v);
      c = c / static_cast<double>(loop.size()) - centre;
      for (std::size_t i = 0; i < loop.size(); ++i)  // against the faces' direction
        sum += c.dot((x(loop[(i + 1) % loop.size()]) - centre).cross(x(loop[i]) - centre));
    }
    volume(k) = sum / 6.0;
  });
  return volume;
}


/// Principal axis of the solid each segment encloses: the segment's faces and, over each cycle
/// of its border, a fan to the cycle's centroid (the cap where the neighbour was), integrated as
/// tetrahedra from the segment's node. A zero vector for a segment that encloses (almost) no
/// volume (a sheet, a patch), whose caller falls back to the surface's axis.
std::vector<Eigen::Vector3d> solid_principal_axes(const Mesh& mesh, const VectorXi& face_labels,
                                                  const MatrixX3d& nodes, double diag) {
  const int S = static_cast<int>(nodes.rows());
  const MatrixX3i& F = mesh.faces();
  const MatrixX3d& X = mesh.positions();
  std::vector<double> volume(S, 0.0);
  std::vector<Eigen::Vector3d> first(S, Eigen::Vector3d::Zero());
  std::vector<Eigen::Matrix3d> second(S, Eigen::Matrix3d::Zero());
  const auto add_tet = [&](int s, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                           const Eigen::Vector3d& c) {
    const Eigen::Vector3d o = nodes.row(s).transpose();
    const Eigen::Vector3d p = a - o, q = b - o, r = c - o, sum = p + q + r;
    const double v = p.dot(q.cross(r)) / 6.0;
    volume[s] += v;
    first[s] += v * sum / 4.0;
    second[s] += v / 20.0 *
                 (p * p.transpose() + q * q.transpose() + r * r.transpose() + sum * sum.transpose());
  };
  for (int f = 0; f < F.rows(); ++f)
    add_tet(face_labels(f), X.row(F(f, 0)).transpose(), X.row(F(f, 1)).transpose(),
            X.row(F(f, 2)).transpose());
  const auto borders = border_cycles(mesh, face_labels, S);
  std::vector<Eigen::Vector3d> axes(S, Eigen::Vector3d::Zero());
  for (int s = 0; s < S; ++s) {
    for (const auto& cycle : borders[s]) {  // capped by a fan, against the faces' direction
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (const int u : cycle) c += X.row(u).transpose();
      c /= static_cast<double>(cycle.size());
      for (std::size_t i = 0; i < cycle.size(); ++i) {
        const int a = cycle[i], b = cycle[(i + 1) % cycle.size()];
        add_tet(s, X.row(b).transpose(), X.row(a).transpose(), c);
      }
    }
    if (!(volume[s] > 1e-6 * diag * diag * diag)) continue;
    const Eigen::Vector3d mean = first[s] / volume[s];
    const Eigen::Matrix3d cov = second[s] / volume[s] - mean * mean.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    if (eig.info() == Eigen::Success && eig.eigenvalues()(0) > 0.0)
      axes[s] = eig.eigenvectors().col(2);
  }
  return axes;
}
}  // namespace

Rig fit_rig(const Mesh& reference, const Eigen::Ref<const FrameMatrix>& frames,
            const KinematicSkeleton& skeleton, const Labels& labels, const RigOptions& options) {
  validate_frames(frames, reference.num_vertices());
  const int nv = reference.num_vertices(), S = skeleton.num_segments, J = skeleton.num_joints;
  const int K = static_cast<int>(frames.rows());
  if (labels.vertex_labels.size() != nv || labels.face_labels.size() != reference.num_faces())
    throw InvalidInput("labels do not match the mesh (one vertex label per vertex and one face "
                       "label per face)");
  if (labels.num_segments != S || (nv && (labels.vertex_labels.minCoeff() < 0 ||
                                          labels.vertex_labels.maxCoeff() >= S)))
    throw InvalidInput("labels do not match the skeleton's " + std::to_string(S) + " segments");
  if (skeleton.C.rows() != J + S || skeleton.segment_parent.size() != S)
    throw InvalidInput("malformed skeleton (C must have #joints + #segments rows)");
  if (!(options.blend_width > 0.0) || !(options.refine_width >= 0.0) ||
      !(options.min_bone_length > 0.0) || !(options.articulated_max_error_percent > 0.0) ||
      !(options.articulated_min_volume_ratio >= 0.0 && options.articulated_min_volume_ratio <= 1.0))
    throw InvalidInput("rig options: blend_width, min_bone_length and "
                       "articulated_max_error_percent must be > 0, refine_width >= 0, "
                       "articulated_min_volume_ratio in [0, 1]");
  const double diag = reference.bbox_diagonal();
  const double blend = options.blend_width * diag;
  const double refine = options.refine_weights ? options.refine_width * diag : 0.0;
  const MatrixX3d& X = reference.positions();
  const VectorXi& vl = labels.vertex_labels;

  std::vector<double> dist;
  std::vector<int> across;
  distance_to_border(reference, vl, std::max(blend, refine), dist, across);

  // Rigid transforms: vertices near a border bend with both sides, so they count less.
  Rig rig;
  rig.num_bones = S;
  rig.transforms.resize(K, 12 * S);
  const VectorXd& area = reference.vertex_areas();
  tbb::parallel_for(0, K, [&](int k) {
    std::vector<detail::RigidStats> stats(S);
    for (int v = 0; v < nv; ++v) {
      const double core = std::isinf(dist[v]) ? 1.0 : std::clamp(dist[v] / blend, 0.05, 1.0);
      stats[vl(v)].add(area(v) * core + 1e-300, X.row(v).transpose(),
                       Eigen::Vector3d(frames(k, 3 * v), frames(k, 3 * v + 1),
                                       frames(k, 3 * v + 2)));
    }
    for (int s = 0; s < S; ++s) {
      const detail::RigidFit fit = detail::fit_rigid(stats[s]);
      double* m = rig.transforms.row(k).data() + 12 * s;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) m[3 * r + c] = fit.R(r, c);
      for (int r = 0; r < 3; ++r) m[9 + r] = fit.t(r);
    }
  });

  // Weights: own segment, blended with the segment across the nearest border, then refined.
  rig.weights.setZero(nv, S);
  std::vector<double> w_across(nv, 0.0);
  tbb::parallel_for(0, nv, [&](int v) {
    if (across[v] < 0 || std::isinf(dist[v])) return;
    double w0 = dist[v] < blend ? 0.5 * (1.0 - smoothstep(dist[v] / blend)) : 0.0;
    if (dist[v] < refine && K > 1) {
      const int a = vl(v), b = across[v];
      const Eigen::Vector3d x = X.row(v).transpose();
      double num = 0.0, den = 0.0;
      for (int k = 0; k < K; ++k) {
        const Eigen::Vector3d pa = apply(rig.transforms, k, a, x), pb = apply(rig.transforms, k, b, x);
        const Eigen::Vector3d y(frames(k, 3 * v), frames(k, 3 * v + 1), frames(k, 3 * v + 2));
        num += (pb - pa).dot(y - pa);
        den += (pb - pa).squaredNorm();
      }
      // Pull towards the geometric blend with the weight of a motion of 0.1% of the diagonal
      // in every frame: where the two segments barely move apart, the data cannot decide.
      const double lambda = K * 1e-6 * diag * diag;
      w0 = std::clamp((num + lambda * w0) / (den + lambda), 0.0, 1.0);
    }
    w_across[v] = w0;
  });
  for (int v = 0; v < nv; ++v) {
    rig.weights(v, vl(v)) = 1.0 - w_across[v];
    if (w_across[v] > 0.0) rig.weights(v, across[v]) += w_across[v];
  }

  // Reconstruction error.
  rig.frame_error_percent.setZero(K);
  std::vector<double> frame_sq(K, 0.0), frame_rigid_sq(K, 0.0), frame_max(K, 0.0),
      frame_core_sq(K, 0.0);
  int num_core = 0;
  for (int v = 0; v < nv; ++v) num_core += dist[v] >= blend;
  tbb::parallel_for(0, K, [&](int k) {
    for (int v = 0; v < nv; ++v) {
      const Eigen::Vector3d x = X.row(v).transpose();
      const Eigen::Vector3d y(frames(k, 3 * v), frames(k, 3 * v + 1), frames(k, 3 * v + 2));
      const Eigen::Vector3d own = apply(rig.transforms, k, vl(v), x);
      Eigen::Vector3d p = (1.0 - w_across[v]) * own;
      if (w_across[v] > 0.0) p += w_across[v] * apply(rig.transforms, k, across[v], x);
      const double e2 = (p - y).squaredNorm();
      frame_sq[k] += e2;
      frame_rigid_sq[k] += (own - y).squaredNorm();
      if (dist[v] >= blend) frame_core_sq[k] += (own - y).squaredNorm();
      frame_max[k] = std::max(frame_max[k], e2);
    }
  });
  double total = 0.0, total_rigid = 0.0, total_core = 0.0, worst = 0.0;
  for (int k = 0; k < K; ++k) {
    rig.frame_error_percent(k) = 100.0 * std::sqrt(frame_sq[k] / nv) / diag;
    total += frame_sq[k];
    total_rigid += frame_rigid_sq[k];
    total_core += frame_core_sq[k];
    worst = std::max(worst, frame_max[k]);
  }
  rig.error_percent = 100.0 * std::sqrt(total / (static_cast<double>(nv) * K)) / diag;
  rig.rigid_error_percent = 100.0 * std::sqrt(total_rigid / (static_cast<double>(nv) * K)) / diag;
  rig.max_error_percent = 100.0 * std::sqrt(worst) / diag;
  rig.core_error_percent =
      num_core ? 100.0 * std::sqrt(total_core / (static_cast<double>(num_core) * K)) / diag : 0.0;
  rig.articulated = rig.error_percent <= options.articulated_max_error_percent;
  if (K > 1) {
    // The reference frame is the mesh's own positions: its volume from X, the others' from the
    // frames (a frame equal to the reference gives exactly 1).
    FrameMatrix reference_row(1, 3 * nv);
    for (int v = 0; v < nv; ++v)
      for (int d = 0; d < 3; ++d) reference_row(0, 3 * v + d) = X(v, d);
    const double v0 = enclosed_volumes(reference, reference_row)(0);
    // A surface enclosing less than a 1e-6 fraction of its bounding box's cube is a sheet.
    if (std::abs(v0) > 1e-6 * diag * diag * diag) {
      const VectorXd ratio = enclosed_volumes(reference, frames) / v0;
      rig.min_volume_ratio = ratio.minCoeff();
      rig.max_volume_ratio = ratio.maxCoeff();
      if (options.articulated_min_volume_ratio > 0.0 &&
          !(rig.min_volume_ratio >= options.articulated_min_volume_ratio &&
            rig.max_volume_ratio * options.articulated_min_volume_ratio <= 1.0))
        rig.articulated = false;
    }
  }

  // Bones.
  std::vector<std::vector<int>> child_joints(S);
  for (int j = 0; j < J; ++j) child_joints[skeleton.joint_segments(j, 0)].push_back(j);
  std::vector<std::vector<int>> members(S);
  for (int v = 0; v < nv; ++v) members[vl(v)].push_back(v);
  rig.bone_heads.resize(S, 3);
  rig.bone_tails.resize(S, 3);
  rig.bone_z_axes.resize(S, 3);
  rig.bone_parents = skeleton.segment_parent;
  rig.bone_connected.setZero(S);
  const double min_length = options.min_bone_length * diag;
  const std::vector<Eigen::Vector3d> solid_axes =
      solid_principal_axes(reference, labels.face_labels, skeleton.C.bottomRows(S), diag);
  for (int s = 0; s < S; ++s) {
    const Eigen::Vector3d node = skeleton.C.row(J + s).transpose();
    // Principal axes of the segment's vertices (area-weighted).
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    double wsum = 0.0;
    for (const int v : members[s]) {
      const Eigen::Vector3d d = X.row(v).transpose() - node;
      cov += (area(v) + 1e-300) * d * d.transpose();
      wsum += area(v) + 1e-300;
    }
    if (wsum > 0.0) cov /= wsum;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    // The long axis of the solid the segment encloses where it has one: a stout part's surface
    // (a torso with the holes of its limbs) has nearly equal surface moments.
    const Eigen::Vector3d axis1 =
        solid_axes[s].squaredNorm() > 0.0 ? solid_axes[s] : Eigen::Vector3d(eig.eigenvectors().col(2));
    // Extent of the segment along a direction from a point: 95th percentile of projections.
    const auto extent = [&](const Eigen::Vector3d& from, const Eigen::Vector3d& dir) {
      std::vector<double> proj;
      for (const int v : members[s]) proj.push_back((X.row(v).transpose() - from).dot(dir));
      if (proj.empty()) return 0.0;
      const std::size_t i = static_cast<std::size_t>(0.95 * (proj.size() - 1));
      std::nth_element(proj.begin(), proj.begin() + i, proj.end());
      return proj[i];
    };
    const int j = skeleton.segment_joint(s);
    Eigen::Vector3d head, tail;
    if (j >= 0) {
      head = skeleton.C.row(j).transpose();
      if (child_joints[s].size() == 1) {
        tail = skeleton.C.row(child_joints[s][0]).transpose();
      } else if (child_joints[s].empty()) {
        Eigen::Vector3d dir = node - head;
        if (dir.norm() < 1e-9 * diag) dir = axis1;
        dir.normalize();
        if (extent(head, dir) < extent(head, -dir)) dir = -dir;
        tail = head + std::max(extent(head, dir), min_length) * dir;
      } else {
        tail = node;
      }
    } else {
      head = node;
      if (child_joints[s].size() == 1) {
        tail = skeleton.C.row(child_joints[s][0]).transpose();
      } else {
        Eigen::Vector3d dir = axis1;
        // Point "up" the principal axis deterministically: towards its larger extent.
        if (extent(head, dir) < extent(head, -dir)) dir = -dir;
        tail = head + std::max(extent(head, dir), min_length) * dir;
      }
    }
    if ((tail - head).norm() < min_length) {
      Eigen::Vector3d dir = tail - head;
      dir = dir.norm() > 1e-12 * diag ? Eigen::Vector3d(dir.normalized()) : axis1;
      tail = head + min_length * dir;
    }
    rig.bone_heads.row(s) = head.transpose();
    rig.bone_tails.row(s) = tail.transpose();
  }
  // No two bones alike: a later duplicate is lengthened until it differs.
  for (int s = 0; s < S; ++s)
    for (int t = 0; t < s; ++t)
      while ((rig.bone_heads.row(s) - rig.bone_heads.row(t)).norm() < 1e-9 * diag &&
             (rig.bone_tails.row(s) - rig.bone_tails.row(t)).norm() < 1e-9 * diag)
        rig.bone_tails.row(s) =
            rig.bone_heads.row(s) + 1.5 * (rig.bone_tails.row(s) - rig.bone_heads.row(s));
  for (int s = 0; s < S; ++s) {
    const Eigen::Vector3d y = (rig.bone_tails.row(s) - rig.bone_heads.row(s)).normalized();
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    const Eigen::Vector3d node = skeleton.C.row(J + s).transpose();
    for (const int v : members[s]) {
      Eigen::Vector3d d = X.row(v).transpose() - node;
      d -= d.dot(y) * y;
      cov += (area(v) + 1e-300) * d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    Eigen::Vector3d z = eig.eigenvectors().col(2);
    z -= z.dot(y) * y;
    z = z.norm() > 1e-6 ? Eigen::Vector3d(z.normalized()) : any_perpendicular(y);
    rig.bone_z_axes.row(s) = z.transpose();
    const int p = rig.bone_parents(s);
    if (p >= 0 && (rig.bone_heads.row(s) - rig.bone_tails.row(p)).norm() < 1e-9 * diag)
      rig.bone_connected(s) = 1;
  }
  return rig;
}

}  // namespace meshseg
