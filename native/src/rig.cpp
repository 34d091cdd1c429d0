#include "meshseg/rig.h"

#include "border_cycles.h"
#include "edge_path_distance.h"

#include "kabsch.h"
#include "meshseg/bone_placement.h"
#include "meshseg/errors.h"
#include "meshseg/winding_number.h"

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

namespace detail {

std::vector<std::vector<std::vector<int>>> border_cycles(const Mesh& mesh, const VectorXi& face_labels,
                                                         int num_segments) {
  const MatrixX3i& F = mesh.faces();
  const auto& om = mesh.om();
  std::vector<std::map<int, std::vector<int>>> border(num_segments);
  for (int f = 0; f < F.rows(); ++f) {
    const int s = face_labels(f);
    // Face f's own half-edges a -> b (its corners' order; each pushes to its own a, so the order
    // within the face does not matter), the face across each from its opposite.
    for (const auto h : om.fh_range(om.face_handle(f))) {
      const auto g = om.opposite_face_handle(h);
      if (!g.is_valid() || face_labels(g.idx()) != s)
        border[s][om.from_vertex_handle(h).idx()].push_back(om.to_vertex_handle(h).idx());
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

}  // namespace detail

namespace {

using detail::border_cycles;

/// Weights are refined within this geodesic distance of a boundary (fraction of the diagonal):
/// wider than the blend, so that a boundary placed a little off the true joint is corrected.
constexpr double kRefineWidth = 0.08;
/// Articulated only when the rig's RMS error is at most this % of the diagonal (default options:
/// crane 1.1, pdance 1.0, gt-rig models 0.4-0.8, cat and lion poses 2.0, horse-collapse 2.3).
constexpr double kArticulatedMaxErrorPercent = 2.2;
/// ... and the enclosed volume stays within this ratio of the reference frame's and its inverse
/// (lowest ratio: twisting cylinder 0.70, cheburashka 0.81, others 0.87-0.96, horse-collapse 0.27).
constexpr double kArticulatedMinVolumeRatio = 0.5;
/// Shortest bone, fraction of the diagonal (Blender drops zero-length bones).
constexpr double kMinBoneLength = 0.01;
/// A leaf bone's tail is the area-weighted centroid of its segment's far end: the vertices whose
/// projection on the direction from the head through the node lies between these quantiles of
/// the segment's projections (the last 5% left out, as by extent()). That point is inside the
/// part, on its axis, at the centre of what ends it (a hand, a hoof, a snout), where the 95th
/// percentile along that direction lands on the surface of a part that bends or widens at its
/// end (bench/RESULTS.md: the cow's head, the gt-rig models' leaf joints).
constexpr double kLeafSectionFrom = 0.6;
constexpr double kLeafSectionTo = 0.95;
/// Refined weights are pulled towards the geometric blend with the weight of a motion of 0.1% of
/// the diagonal (this squared) in every frame: where two segments barely move apart, the data
/// cannot decide.
constexpr double kRefinePriorSquared = 1e-6;

/// A root bone's length before it is shortened to stay inside (fraction of the diagonal): a
/// handle to see and grab in Blender, shorter than the shared bodies' half thickness.
constexpr double kRootBoneLength = 0.05;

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


/// Enclosed volume of each frame: the divergence theorem over the faces, each hole of the mesh
/// capped by a fan from its boundary's centroid (cap triangles follow the boundary half-edges,
/// which run opposite to the faces', so the capped surface is consistently oriented).
/// `holes`: the mesh's hole cycles (border_cycles of one segment).
VectorXd enclosed_volumes(const Mesh& mesh, const Eigen::Ref<const FrameMatrix>& frames,
                          const std::vector<std::vector<int>>& holes) {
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
  detail::for_each_solid_triangle(mesh, face_labels, border_cycles(mesh, face_labels, S), add_tet);
  std::vector<Eigen::Vector3d> axes(S, Eigen::Vector3d::Zero());
  for (int s = 0; s < S; ++s) {
    if (!(volume[s] > 1e-6 * diag * diag * diag)) continue;
    const Eigen::Vector3d mean = first[s] / volume[s];
    const Eigen::Matrix3d cov = second[s] / volume[s] - mean * mean.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    if (eig.info() == Eigen::Success && eig.eigenvalues()(0) > 0.0)
      axes[s] = eig.eigenvectors().col(2);
  }
  return axes;
}

void check_rig_input(const Mesh& reference, const Eigen::Ref<const FrameMatrix>& frames,
                     const KinematicSkeleton& skeleton, const Labels& labels,
                     const RigOptions& options) {
  validate_frames(frames, reference.num_vertices());
  const int nv = reference.num_vertices(), S = skeleton.num_segments, J = skeleton.num_joints;
  if (labels.vertex_labels.size() != nv || labels.face_labels.size() != reference.num_faces())
    throw InvalidInput("labels do not match the mesh (one vertex label per vertex and one face "
                       "label per face)");
  if (labels.num_segments != S || (nv && (labels.vertex_labels.minCoeff() < 0 ||
                                          labels.vertex_labels.maxCoeff() >= S)))
    throw InvalidInput("labels do not match the skeleton's " + std::to_string(S) + " segments");
  if (skeleton.C.rows() != J + S || skeleton.segment_parent.size() != S)
    throw InvalidInput("malformed skeleton (C must have #joints + #segments rows)");
  if (skeleton.segment_area.size() != S)
    throw InvalidInput("malformed skeleton (segment_area must have #segments entries)");
  for (int s = 0; s < S; ++s)
    if (skeleton.segment_parent(s) < -1 || skeleton.segment_parent(s) >= S)
      throw InvalidInput("malformed skeleton (a segment parent out of range)");
  for (const int r : skeleton.roots)
    if (r < 0 || r >= S) throw InvalidInput("malformed skeleton (a root out of range)");
  if (skeleton.root_heads.rows() != 0 &&
      (skeleton.root_heads.rows() != static_cast<Eigen::Index>(skeleton.roots.size()) ||
       !skeleton.root_heads.allFinite()))
    throw InvalidInput("malformed skeleton (root_heads must be empty or one finite row per root)");
  if (!(options.blend_width > 0.0) || !std::isfinite(options.blend_width))
    throw InvalidInput("rig option blend_width must be > 0");
}

/// Geodesic distance of each vertex to its segment's border and the segment across it.
struct BorderDistance {
  std::vector<double> dist;
  std::vector<int> across;
};

/// The weighted Kabsch motion of every segment in every frame: vertices near a border bend with
/// both sides, so they count less (down to 5% at the border).
FrameMatrix segment_transforms(const Mesh& reference, const Eigen::Ref<const FrameMatrix>& frames,
                               const VectorXi& vl, int S, const BorderDistance& border,
                               double blend) {
  const int K = static_cast<int>(frames.rows()), nv = reference.num_vertices();
  const MatrixX3d& X = reference.positions();
  const VectorXd& area = reference.vertex_areas();
  FrameMatrix transforms(K, 12 * S);
  tbb::parallel_for(0, K, [&](int k) {
    std::vector<detail::RigidStats> stats(S);
    for (int v = 0; v < nv; ++v) {
      const double d = border.dist[v];
      const double core = std::isinf(d) ? 1.0 : std::clamp(d / blend, 0.05, 1.0);
      stats[vl(v)].add(area(v) * core + 1e-300, X.row(v).transpose(),
                       Eigen::Vector3d(frames(k, 3 * v), frames(k, 3 * v + 1),
                                       frames(k, 3 * v + 2)));
    }
    for (int s = 0; s < S; ++s) {
      const detail::RigidFit fit = detail::fit_rigid(stats[s]);
      double* m = transforms.row(k).data() + 12 * s;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) m[3 * r + c] = fit.R(r, c);
      for (int r = 0; r < 3; ++r) m[9 + r] = fit.t(r);
    }
  });
  return transforms;
}

/// Per vertex, the weight of the segment across the nearest border: the geometric blend (0.5 at
/// the border to 0 at `blend`), refined within `refine` by least squares against the frames.
std::vector<double> across_weights(const Mesh& reference, const Eigen::Ref<const FrameMatrix>& frames,
                                   const VectorXi& vl, const FrameMatrix& transforms,
                                   const BorderDistance& border, double blend, double refine) {
  const int K = static_cast<int>(frames.rows()), nv = reference.num_vertices();
  const MatrixX3d& X = reference.positions();
  const double diag = reference.bbox_diagonal();
  std::vector<double> w_across(nv, 0.0);
  tbb::parallel_for(0, nv, [&](int v) {
    const double d = border.dist[v];
    if (border.across[v] < 0 || std::isinf(d)) return;
    double w0 = d < blend ? 0.5 * (1.0 - smoothstep(d / blend)) : 0.0;
    if (d < refine && K > 1) {
      const int a = vl(v), b = border.across[v];
      const Eigen::Vector3d x = X.row(v).transpose();
      double num = 0.0, den = 0.0;
      for (int k = 0; k < K; ++k) {
        const Eigen::Vector3d pa = apply(transforms, k, a, x), pb = apply(transforms, k, b, x);
        const Eigen::Vector3d y(frames(k, 3 * v), frames(k, 3 * v + 1), frames(k, 3 * v + 2));
        num += (pb - pa).dot(y - pa);
        den += (pb - pa).squaredNorm();
      }
      const double lambda = K * kRefinePriorSquared * diag * diag;
      w0 = std::clamp((num + lambda * w0) / (den + lambda), 0.0, 1.0);
    }
    w_across[v] = w0;
  });
  return w_across;
}

/// The reconstruction errors of linear blend skinning with the rig's weights (frame, total,
/// maximum, rigid and core errors, % of the diagonal).
void reconstruction_errors(const Mesh& reference, const Eigen::Ref<const FrameMatrix>& frames,
                           const VectorXi& vl, const std::vector<double>& dist, double blend,
                           Rig& rig) {
  const int K = static_cast<int>(frames.rows()), nv = reference.num_vertices();
  const MatrixX3d& X = reference.positions();
  const double diag = reference.bbox_diagonal();
  // The non-zero weights of each vertex (any number of them).
  std::vector<int> first(nv + 1, 0);
  std::vector<std::pair<int, double>> influences;
  for (int v = 0; v < nv; ++v) {
    for (int s = 0; s < rig.weights.cols(); ++s)
      if (rig.weights(v, s) != 0.0) influences.emplace_back(s, rig.weights(v, s));
    first[v + 1] = static_cast<int>(influences.size());
  }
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
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      for (int i = first[v]; i < first[v + 1]; ++i)
        p += influences[i].second * apply(rig.transforms, k, influences[i].first, x);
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
}

/// The volume ratios over the frames and the articulated flag (error and volume tests).
void articulation_test(const Mesh& reference, const Eigen::Ref<const FrameMatrix>& frames,
                       Rig& rig) {
  rig.articulated = rig.error_percent <= kArticulatedMaxErrorPercent;
  const int K = static_cast<int>(frames.rows()), nv = reference.num_vertices();
  if (K < 2) return;
  const MatrixX3d& X = reference.positions();
  const double diag = reference.bbox_diagonal();
  // The reference frame is the mesh's own positions: its volume from X, the others' from the
  // frames (a frame equal to the reference gives exactly 1).
  FrameMatrix reference_row(1, 3 * nv);
  for (int v = 0; v < nv; ++v)
    for (int d = 0; d < 3; ++d) reference_row(0, 3 * v + d) = X(v, d);
  const auto holes = border_cycles(reference, VectorXi::Zero(reference.num_faces()), 1)[0];
  const double v0 = enclosed_volumes(reference, reference_row, holes)(0);
  // A surface enclosing less than a 1e-6 fraction of its bounding box's cube is a sheet.
  if (!(std::abs(v0) > 1e-6 * diag * diag * diag)) return;
  const VectorXd ratio = enclosed_volumes(reference, frames, holes) / v0;
  rig.min_volume_ratio = ratio.minCoeff();
  rig.max_volume_ratio = ratio.maxCoeff();
  if (!(rig.min_volume_ratio >= kArticulatedMinVolumeRatio &&
        rig.max_volume_ratio * kArticulatedMinVolumeRatio <= 1.0))
    rig.articulated = false;
}

/// Extent of a vertex set along a direction from a point: the 95th percentile of projections.
double extent(const MatrixX3d& X, const std::vector<int>& members, const Eigen::Vector3d& from,
              const Eigen::Vector3d& dir) {
  std::vector<double> proj;
  for (const int v : members) proj.push_back((X.row(v).transpose() - from).dot(dir));
  if (proj.empty()) return 0.0;
  const std::size_t i = static_cast<std::size_t>(0.95 * (proj.size() - 1));
  std::nth_element(proj.begin(), proj.begin() + i, proj.end());
  return proj[i];
}

/// The area-weighted centroid of the members whose projection on dir (from `from`) lies between
/// the kLeafSectionFrom and kLeafSectionTo quantiles of the members' projections.
Eigen::Vector3d end_section_centroid(const MatrixX3d& X, const VectorXd& area,
                                     const std::vector<int>& members, const Eigen::Vector3d& from,
                                     const Eigen::Vector3d& dir) {
  std::vector<double> proj;
  for (const int v : members) proj.push_back((X.row(v).transpose() - from).dot(dir));
  std::vector<double> sorted = proj;
  std::sort(sorted.begin(), sorted.end());
  const auto quantile = [&](double q) {
    return sorted[static_cast<std::size_t>(q * (sorted.size() - 1))];
  };
  const double lo = quantile(kLeafSectionFrom), hi = quantile(kLeafSectionTo);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double wsum = 0.0;
  for (std::size_t i = 0; i < members.size(); ++i)
    if (proj[i] >= lo && proj[i] <= hi) {
      const double w = area(members[i]) + 1e-300;
      sum += w * X.row(members[i]).transpose();
      wsum += w;
    }
  return sum / wsum;  // never empty: both quantiles are members' projections
}

/// The principal axis of segment s's vertices (area-weighted) about its node.
Eigen::Vector3d surface_principal_axis(const Mesh& reference, const std::vector<int>& members,
                                       const Eigen::Vector3d& node) {
  const MatrixX3d& X = reference.positions();
  const VectorXd& area = reference.vertex_areas();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  double wsum = 0.0;
  for (const int v : members) {
    const Eigen::Vector3d d = X.row(v).transpose() - node;
    cov += (area(v) + 1e-300) * d * d.transpose();
    wsum += area(v) + 1e-300;
  }
  if (wsum > 0.0) cov /= wsum;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  return eig.eigenvectors().col(2);
}

/// Bone heads and tails (rig.h), every bone at least min_length long.
void place_bones(const Mesh& reference, const KinematicSkeleton& skeleton,
                 const std::vector<std::vector<int>>& members,
                 const std::vector<Eigen::Vector3d>& solid_axes, Rig& rig) {
  const int S = skeleton.num_segments, J = skeleton.num_joints;
  const MatrixX3d& X = reference.positions();
  const double diag = reference.bbox_diagonal(), min_length = kMinBoneLength * diag;
  std::vector<std::vector<int>> child_joints(S);
  for (int j = 0; j < J; ++j) child_joints[skeleton.joint_segments(j, 0)].push_back(j);
  // Root bones from the tree's volume centre (skeleton.root_heads) where it is given.
  std::vector<int> root_index(S, -1);
  if (skeleton.root_heads.rows() > 0)
    for (std::size_t r = 0; r < skeleton.roots.size(); ++r)
      root_index[skeleton.roots[r]] = static_cast<int>(r);
  rig.bone_heads.resize(S, 3);
  rig.bone_tails.resize(S, 3);
  for (int s = 0; s < S; ++s) {
    const Eigen::Vector3d node = skeleton.C.row(J + s).transpose();
    // The long axis of the solid the segment encloses where it has one.
    const Eigen::Vector3d axis1 = solid_axes[s].squaredNorm() > 0.0
                                      ? solid_axes[s]
                                      : surface_principal_axis(reference, members[s], node);
    // From `head` along dir (or -dir, towards the larger extent), at least min_length.
    const auto far_end = [&](const Eigen::Vector3d& head, Eigen::Vector3d dir) {
      if (extent(X, members[s], head, dir) < extent(X, members[s], head, -dir)) dir = -dir;
      return Eigen::Vector3d(head + std::max(extent(X, members[s], head, dir), min_length) * dir);
    };
    const int j = skeleton.segment_joint(s);
    const Eigen::Vector3d head =
        j >= 0                ? Eigen::Vector3d(skeleton.C.row(j).transpose())
        : root_index[s] >= 0 ? Eigen::Vector3d(skeleton.root_heads.row(root_index[s]).transpose())
                             : node;
    Eigen::Vector3d tail;
    if (child_joints[s].size() == 1) {
      tail = skeleton.C.row(child_joints[s][0]).transpose();
    } else if (j >= 0 && child_joints[s].empty()) {
      Eigen::Vector3d dir = node - head;
      if (dir.norm() < 1e-9 * diag) dir = axis1;
      dir.normalize();
      if (extent(X, members[s], head, dir) < extent(X, members[s], head, -dir)) dir = -dir;
      tail = members[s].empty() ? far_end(head, dir)
                                : end_section_centroid(X, reference.vertex_areas(), members[s], head, dir);
    } else if (j >= 0) {
      tail = node;
    } else {
      // A root: from its node "up" its principal axis (towards the larger extent,
      // deterministically), to the centroid of the far end of that half, as a leaf's.
      tail = far_end(head, axis1);
      if ((tail - head).norm() > 1e-9 * diag) {  // a root of no extent keeps the far end
        const Eigen::Vector3d dir = (tail - head).normalized();
        std::vector<int> half;
        for (const int v : members[s])
          if ((X.row(v).transpose() - head).dot(dir) > 0.0) half.push_back(v);
        if (!half.empty()) tail = end_section_centroid(X, reference.vertex_areas(), half, head, dir);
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
}

/// Each bone's roll (the segment's second principal axis orthogonal to the bone), rest matrix
/// and connection to its parent.
void orient_bones(const Mesh& reference, const KinematicSkeleton& skeleton,
                  const std::vector<std::vector<int>>& members, Rig& rig) {
  const int S = skeleton.num_segments, J = skeleton.num_joints;
  const MatrixX3d& X = reference.positions();
  const VectorXd& area = reference.vertex_areas();
  const double diag = reference.bbox_diagonal();
  rig.bone_z_axes.resize(S, 3);
  rig.rest_matrices.setZero(S, 16);
  rig.bone_connected.setZero(S);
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
    set_bone_rest_frame(rig, s, y, z);
    const int p = rig.bone_parents(s);
    if (p >= 0 && (rig.bone_heads.row(s) - rig.bone_tails.row(p)).norm() < 1e-9 * diag)
      rig.bone_connected(s) = 1;
  }
}

}  // namespace

Rig fit_rig(const Mesh& reference, const Eigen::Ref<const FrameMatrix>& frames,
            const KinematicSkeleton& skeleton, const Labels& labels, const RigOptions& options) {
  check_rig_input(reference, frames, skeleton, labels, options);
  const int nv = reference.num_vertices(), S = skeleton.num_segments;
  const double diag = reference.bbox_diagonal();
  const double blend = options.blend_width * diag;
  const double refine = options.refine_weights ? kRefineWidth * diag : 0.0;
  const VectorXi& vl = labels.vertex_labels;
  BorderDistance border;
  distance_to_border(reference, vl, std::max(blend, refine), border.dist, border.across);

  Rig rig;
  rig.num_bones = S;
  rig.transforms = segment_transforms(reference, frames, vl, S, border, blend);
  // Weights: own segment, blended with the segment across the nearest border, then refined.
  const std::vector<double> w_across =
      across_weights(reference, frames, vl, rig.transforms, border, blend, refine);
  rig.weights.setZero(nv, S);
  for (int v = 0; v < nv; ++v) {
    rig.weights(v, vl(v)) = 1.0 - w_across[v];
    if (w_across[v] > 0.0) rig.weights(v, border.across[v]) += w_across[v];
  }
  reconstruction_errors(reference, frames, vl, border.dist, blend, rig);
  articulation_test(reference, frames, rig);

  std::vector<std::vector<int>> members(S);
  for (int v = 0; v < nv; ++v) members[vl(v)].push_back(v);
  rig.bone_parents = skeleton.segment_parent;
  place_bones(reference, skeleton, members,
              solid_principal_axes(reference, labels.face_labels, skeleton.C.bottomRows(S), diag),
              rig);
  orient_bones(reference, skeleton, members, rig);
  return rig;
}

void measure_rig(const Mesh& reference, const Eigen::Ref<const FrameMatrix>& frames,
                 const Labels& labels, const RigOptions& options, Rig& rig) {
  validate_frames(frames, reference.num_vertices());
  const int nv = reference.num_vertices(), S = rig.num_bones;
  if (labels.vertex_labels.size() != nv || labels.num_segments != S ||
      (nv && (labels.vertex_labels.minCoeff() < 0 || labels.vertex_labels.maxCoeff() >= S)))
    throw InvalidInput("labels do not match the mesh and the rig's " + std::to_string(S) +
                       " bones");
  if (rig.weights.rows() != nv || rig.weights.cols() != S ||
      rig.transforms.rows() != frames.rows() || rig.transforms.cols() != 12 * S)
    throw InvalidInput("the rig does not match the mesh, the frames or its bone count");
  if (!(options.blend_width > 0.0) || !std::isfinite(options.blend_width))
    throw InvalidInput("rig option blend_width must be > 0");
  const double blend = options.blend_width * reference.bbox_diagonal();
  std::vector<double> dist;
  std::vector<int> across;
  distance_to_border(reference, labels.vertex_labels, blend, dist, across);
  reconstruction_errors(reference, frames, labels.vertex_labels, dist, blend, rig);
  articulation_test(reference, frames, rig);
}

namespace {

/// Row `row` of a bone's rest frame: z_axes = z and matrices = [y cross z, y, z, head]
/// (Blender's Bone.matrix_local), for the deforming bones and the root bones alike.
void write_rest_frame(MatrixX3d& z_axes, MatrixXdRow& matrices, int row, const Eigen::Vector3d& y,
                      const Eigen::Vector3d& z, const Eigen::Vector3d& head) {
  z_axes.row(row) = z.transpose();
  Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>> M(matrices.row(row).data());
  M.setZero();
  M.block<3, 1>(0, 0) = y.cross(z);
  M.block<3, 1>(0, 1) = y;
  M.block<3, 1>(0, 2) = z;
  M.block<3, 1>(0, 3) = head;
  M(3, 3) = 1.0;
}

}  // namespace

int add_root_bones(const Mesh& reference, const KinematicSkeleton& skeleton, Rig& rig) {
  const int S = rig.num_bones;
  const int R = static_cast<int>(skeleton.roots.size());
  if (skeleton.num_segments != S || rig.bone_heads.rows() != S || rig.bone_tails.rows() != S ||
      rig.bone_z_axes.rows() != S || rig.bone_parents.size() != S)
    throw InvalidInput("add_root_bones: the rig's bone arrays must have one row per segment of "
                       "the skeleton");
  if (skeleton.volume_centres.rows() != R || !skeleton.volume_centres.allFinite())
    throw InvalidInput("add_root_bones: the skeleton needs one finite volume centre per root");
  for (const int r : skeleton.roots)
    if (r < 0 || r >= S || rig.bone_parents(r) >= 0)
      throw InvalidInput("add_root_bones: a root of the skeleton is not a root bone of the rig");
  const double diag = reference.bbox_diagonal(), min_length = kMinBoneLength * diag;
  rig.root_bone_children.resize(R);
  rig.root_bone_heads.resize(R, 3);
  rig.root_bone_tails.resize(R, 3);
  rig.root_bone_z_axes.resize(R, 3);
  rig.root_rest_matrices.setZero(R, 16);
  int outside = 0;
  for (int r = 0; r < R; ++r) {
    const int child = skeleton.roots[r];
    const Eigen::Vector3d head = skeleton.volume_centres.row(r).transpose();
    const Eigen::Vector3d child_head = rig.bone_heads.row(child).transpose();
    Eigen::Vector3d y = child_head - head;
    if (y.norm() < min_length) y = rig.bone_tails.row(child) - rig.bone_heads.row(child);
    y = y.norm() > 0.0 ? Eigen::Vector3d(y.normalized()) : Eigen::Vector3d::UnitZ();
    double length = std::max(kRootBoneLength * diag, min_length);
    int out_of_mesh = 0;
    for (;;) {
      out_of_mesh =
          static_cast<int>(outside_mesh(reference, bone_samples(head, head + length * y)).count());
      if (out_of_mesh == 0 || length <= min_length) break;
      length = std::max(0.5 * length, min_length);
    }
    outside += out_of_mesh;
    Eigen::Vector3d z = rig.bone_z_axes.row(child).transpose();
    z -= z.dot(y) * y;
    z = z.norm() > 1e-6 ? Eigen::Vector3d(z.normalized()) : any_perpendicular(y);
    rig.root_bone_children(r) = child;
    rig.root_bone_heads.row(r) = head.transpose();
    rig.root_bone_tails.row(r) = (head + length * y).transpose();
    write_rest_frame(rig.root_bone_z_axes, rig.root_rest_matrices, r, y, z, head);
  }
  return outside;
}

void set_bone_rest_frame(Rig& rig, int s, const Eigen::Vector3d& y, const Eigen::Vector3d& z) {
  write_rest_frame(rig.bone_z_axes, rig.rest_matrices, s, y, z, rig.bone_heads.row(s).transpose());
}

}  // namespace meshseg
