// Bones inside the rest mesh (bone_placement.h).
#include "meshseg/bone_placement.h"

#include "meshseg/winding_number.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace meshseg {
namespace {

constexpr int kSamplesPerBone = 9;
/// The inward search from the nearest vertex: steps (fraction of the diagonal) and how many.
constexpr double kInwardStep = 0.005;
constexpr int kInwardSteps = 40;
/// A free tail outside goes at most this deep inside (fraction of the diagonal): a leaf's end
/// is the part's end (a hoof, a finger tip), a little inside its surface.
constexpr double kTailDepth = 0.02;
/// A tail past a straight part's end stops this fraction of the part's radius inside it.
constexpr double kTailInset = 0.4;
constexpr int kBisections = 20;
/// As rig.cpp's: no bone shorter (fraction of the diagonal).
constexpr double kMinBoneLength = 0.01;

Eigen::Vector3d row(const MatrixX3d& M, int i) { return M.row(i).transpose(); }

int nearest_vertex(const Mesh& mesh, const Eigen::Vector3d& p) {
  Eigen::Index best = 0;
  (mesh.positions().rowwise() - p.transpose()).rowwise().squaredNorm().minCoeff(&best);
  return static_cast<int>(best);
}

MatrixX3d bone_samples(const Rig& rig) {
  MatrixX3d P(rig.num_bones * kSamplesPerBone, 3);
  for (int s = 0; s < rig.num_bones; ++s)
    for (int i = 0; i < kSamplesPerBone; ++i) {
      const double t = static_cast<double>(i) / (kSamplesPerBone - 1);
      P.row(s * kSamplesPerBone + i) = (1 - t) * rig.bone_heads.row(s) + t * rig.bone_tails.row(s);
    }
  return P;
}

/// The middle of the first inside stretch along the inward normal of the vertex nearest p, at
/// most `max_depth` from that vertex (but inside); p itself when there is none.
Eigen::Vector3d inward_point(const Mesh& mesh, const WindingNumberTree& solid,
                             const Eigen::Vector3d& p, double max_depth) {
  const int v = nearest_vertex(mesh, p);
  const Eigen::Vector3d q = row(mesh.positions(), v);
  Eigen::Vector3d n = mesh.vertex_normals().row(v).transpose();
  if (!(n.norm() > 0.0)) return p;
  n.normalize();
  const double step = kInwardStep * mesh.bbox_diagonal();
  // Against the normal first; along it too, for a mesh whose faces are turned inwards.
  for (const double sign : {-1.0, 1.0}) {
    int first = -1, last = -1;
    for (int i = 0; i < kInwardSteps; ++i) {
      if (solid.inside(q + sign * (i + 1) * step * n)) {
        if (first < 0) first = i;
        last = i;
      } else if (first >= 0) {
        break;
      }
    }
    if (first < 0) continue;
    const double depth = std::max((first + 1) * step, std::min(0.5 * (first + last + 2) * step, max_depth));
    return q + sign * depth * n;
  }
  return p;
}

/// Sets bone s's rest frame after its head or tail moved: the roll axis kept, made orthogonal.
void update_rest_frame(Rig& rig, int s) {
  const Eigen::Vector3d d = row(rig.bone_tails, s) - row(rig.bone_heads, s);
  if (!(d.norm() > 0.0)) return;
  const Eigen::Vector3d y = d.normalized();
  Eigen::Vector3d z = row(rig.bone_z_axes, s);
  z -= z.dot(y) * y;
  if (!(z.norm() > 1e-9)) z = y.unitOrthogonal();
  set_bone_rest_frame(rig, s, y, z.normalized());
}

}  // namespace

int bone_samples_outside(const Mesh& reference, const Rig& rig) {
  if (rig.num_bones == 0 || reference.num_faces() == 0) return 0;
  const VectorXd w = winding_numbers(reference, bone_samples(rig));
  return static_cast<int>((w.array().abs() < 0.5).count());
}

BonePlacement place_bones_inside(const Mesh& reference, Rig& rig) {
  BonePlacement out;
  const int S = rig.num_bones;
  out.samples = S * kSamplesPerBone;
  if (S == 0 || reference.num_faces() == 0) return out;
  out.outside_before = bone_samples_outside(reference, rig);
  if (out.outside_before == 0) return out;
  const double diag = reference.bbox_diagonal();
  // A tail is free when no child's head is it (connected children move with their parent's).
  std::vector<char> joined_tail(S, 0);
  for (int s = 0; s < S; ++s)
    if (rig.bone_parents(s) >= 0 && rig.bone_connected(s)) joined_tail[rig.bone_parents(s)] = 1;
  std::vector<char> changed(S, 0);
  const auto shared_solid = shared_winding_number_tree(reference);  // every inside test below
  const WindingNumberTree& solid = *shared_solid;
  for (int s = 0; s < S; ++s) {
    const Eigen::Vector3d head = row(rig.bone_heads, s);
    if (solid.inside(head)) continue;
    const Eigen::Vector3d moved =
        inward_point(reference, solid, head, kInwardSteps * kInwardStep * diag);
    if (moved == head) continue;
    rig.bone_heads.row(s) = moved.transpose();
    changed[s] = 1;
    ++out.moved_points;
    const int p = rig.bone_parents(s);
    if (p >= 0 && rig.bone_connected(s)) {
      rig.bone_tails.row(p) = moved.transpose();
      changed[p] = 1;
    }
  }
  for (int s = 0; s < S; ++s) {
    if (joined_tail[s]) continue;
    const Eigen::Vector3d head = row(rig.bone_heads, s), tail = row(rig.bone_tails, s);
    if (solid.inside(tail)) continue;
    Eigen::Vector3d moved = inward_point(reference, solid, tail, kTailDepth * diag);
    const double near_end = static_cast<double>(kSamplesPerBone - 2) / (kSamplesPerBone - 1);
    if (solid.inside(head + near_end * (tail - head))) {
      // Only the end is out (a straight part's far end past its cap): back along the bone to
      // where it leaves the mesh, then 0.4 of the part's radius in (its radius: from the
      // bone's middle to the nearest vertex).
      double lo = near_end, hi = 1.0;
      for (int i = 0; i < kBisections; ++i) {
        const double mid = 0.5 * (lo + hi);
        (solid.inside(head + mid * (tail - head)) ? lo : hi) = mid;
      }
      const double length = (tail - head).norm();
      const Eigen::Vector3d middle = head + 0.5 * lo * (tail - head);
      const double radius =
          (row(reference.positions(), nearest_vertex(reference, middle)) - middle).norm();
      const double kept = std::max(lo * length - kTailInset * radius, kMinBoneLength * diag);
      moved = head + (std::min(kept, length) / length) * (tail - head);
    }
    if (moved == tail || (moved - head).norm() < kMinBoneLength * diag) continue;
    rig.bone_tails.row(s) = moved.transpose();
    changed[s] = 1;
    ++out.moved_points;
  }
  for (int s = 0; s < S; ++s)
    if (changed[s]) update_rest_frame(rig, s);
  out.outside_after = bone_samples_outside(reference, rig);
  return out;
}

}  // namespace meshseg
