// Bones inside the rest mesh (bone_placement.h).
#include "meshseg/bone_placement.h"

#include "meshseg/errors.h"
#include "meshseg/winding_number.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <vector>

namespace meshseg {
namespace {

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
/// The joint search tests twice as many points per bone as bone_samples_outside (its 9 among
/// them), so that a bone found inside is not outside just between the counted samples.
constexpr int kSearchSamples = 2 * kSamplesPerBone - 1;
/// Distances (fractions of the diagonal) a joint is tried at, nearest first, in each of the
/// 26 directions of a cube's neighbours and the gap's axes: from half the inward step to
/// beyond the largest move the shared sequences need (6%, horse-collapse's tail_1 and leg_1.R
/// heads); 11 radii instead of 7 cost twice as much for cow's bone ends 1.92 -> 1.87%.
constexpr double kJointRadii[] = {0.0025, 0.005, 0.01, 0.02, 0.035, 0.06, 0.10};
/// Rounds over the bones still outside (a joint moved can free the next one's search).
constexpr int kJointRounds = 4;
/// A joint's gap growth counts this many times its distance moved (the gap is what the
/// transforms were fitted to; a joint off its bones' common point shows in every frame; 3
/// gave the same rigs on cow, cat-poses and horse-collapse).
constexpr double kGapWeight = 1.0;
/// A free tail is also tried this many points back along its bone (shortened).
constexpr int kTailCuts = 16;

Eigen::Vector3d row(const MatrixX3d& M, int i) { return M.row(i).transpose(); }

int nearest_vertex(const Mesh& mesh, const Eigen::Vector3d& p) {
  Eigen::Index best = 0;
  (mesh.positions().rowwise() - p.transpose()).rowwise().squaredNorm().minCoeff(&best);
  return static_cast<int>(best);
}

/// Every bone's samples, bone by bone.
MatrixX3d bone_samples(const Rig& rig) {
  MatrixX3d P(rig.num_bones * kSamplesPerBone, 3);
  for (int s = 0; s < rig.num_bones; ++s)
    P.middleRows(s * kSamplesPerBone, kSamplesPerBone) =
        meshseg::bone_samples(row(rig.bone_heads, s), row(rig.bone_tails, s));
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

/// The bones' end points joined into joints: a connected child's head is its parent's tail.
struct Joints {
  std::vector<int> of;                  // endpoint (2 s head, 2 s + 1 tail) -> joint
  std::vector<std::vector<int>> ends;   // joint -> its endpoints
  std::vector<std::vector<int>> bones;  // joint -> the bones with an end in it
};

Joints joints_of(const Rig& rig) {
  const int S = rig.num_bones;
  Joints J;
  J.of.assign(2 * S, -1);
  // A head's joint is that of the tail it is connected to (the walk is bounded: no cycles).
  const auto find = [&](int e) {
    int steps = 0;
    while (e % 2 == 0 && steps++ <= S) {
      const int s = e / 2, p = rig.bone_parents(s);
      if (p < 0 || p >= S || p == s || !rig.bone_connected(s)) break;
      e = 2 * p + 1;
    }
    return e;
  };
  std::vector<int> joint_of_root(2 * S, -1);
  for (int e = 0; e < 2 * S; ++e) {
    const int r = find(e);
    if (joint_of_root[r] < 0) {
      joint_of_root[r] = static_cast<int>(J.ends.size());
      J.ends.emplace_back();
      J.bones.emplace_back();
    }
    const int j = joint_of_root[r];
    J.of[e] = j;
    J.ends[j].push_back(e);
    if (J.bones[j].empty() || J.bones[j].back() != e / 2) J.bones[j].push_back(e / 2);
  }
  return J;
}

Eigen::Vector3d end_point(const Rig& rig, int e) {
  return e % 2 ? row(rig.bone_tails, e / 2) : row(rig.bone_heads, e / 2);
}

/// The search points of a bone in the order they are tested: its middle first, then halving
/// (a stretch outside is found in a few tests), its ends last.
constexpr int kSampleOrder[kSearchSamples] = {8, 4, 12, 2, 6, 10, 14, 1, 3,
                                              5, 7, 9,  11, 13, 15, 0, 16};

/// Search points of bone s outside (0 when it has none), with joint j at x; stops counting
/// past `limit`.
int outside_with(const Rig& rig, const Joints& J, const WindingNumberTree& solid, int s, int j,
                 const Eigen::Vector3d& x, int limit) {
  const auto at = [&](int e) { return J.of[e] == j ? x : end_point(rig, e); };
  const Eigen::Vector3d head = at(2 * s), tail = at(2 * s + 1);
  int out = 0;
  for (int i = 0; i < kSearchSamples && out <= limit; ++i) {
    const double t = static_cast<double>(kSampleOrder[i]) / (kSearchSamples - 1);
    if (!solid.inside((1 - t) * head + t * tail)) ++out;
  }
  return out;
}

/// Mean over the frames of |T_child x - T_parent x| summed over the children whose head is at
/// joint j (run_rig_quality.py's joint gap at x).
double gap_at(const Rig& rig, const Joints& J, int j, const Eigen::Vector3d& x) {
  const Eigen::Index K = rig.transforms.rows();
  if (K == 0) return 0.0;
  double gap = 0.0;
  for (const int e : J.ends[j]) {
    const int c = e / 2, p = rig.bone_parents(c);
    if (e % 2 || p < 0) continue;
    for (Eigen::Index k = 0; k < K; ++k) {
      Eigen::Vector3d d;
      for (int r = 0; r < 3; ++r) {
        d(r) = rig.transforms(k, 12 * c + 9 + r) - rig.transforms(k, 12 * p + 9 + r);
        for (int q = 0; q < 3; ++q)
          d(r) += (rig.transforms(k, 12 * c + 3 * r + q) - rig.transforms(k, 12 * p + 3 * r + q)) * x(q);
      }
      gap += d.norm() / K;
    }
  }
  return gap;
}

struct JointMove {
  int outside_now = 0;  // search points of the joint's bones outside where it is
  int outside = 0;      // ... and at `to`
  double cost = 0.0;
  Eigen::Vector3d to;
};

/// The position of joint j nearest its current one (the distance plus any growth of the joint
/// gap) at which all search points of its bones are inside, else fewest of them outside.
JointMove best_joint_move(const Rig& rig, const Joints& J, const WindingNumberTree& solid,
                          int j, double diag, bool partial) {
  const Eigen::Vector3d at = end_point(rig, J.ends[j].front());
  JointMove best;
  best.to = at;
  for (const int s : J.bones[j]) best.outside += outside_with(rig, J, solid, s, j, at, 1 << 20);
  best.outside_now = best.outside;
  if (best.outside == 0) return best;
  // Candidates: a free tail shortened along its bone; the cube's 26 directions and, where
  // children's heads are at the joint, the axes of the gap's quadratic form (its smallest one
  // the relative rotation's axis, along which the gap does not grow); nearest first.
  std::vector<Eigen::Vector3d> directions;
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dz = -1; dz <= 1; ++dz)
        if (dx != 0 || dy != 0 || dz != 0) directions.push_back(Eigen::Vector3d(dx, dy, dz).normalized());
  Eigen::Matrix3d form = Eigen::Matrix3d::Zero();
  for (const int e : J.ends[j]) {
    const int c = e / 2, p = rig.bone_parents(c);
    if (e % 2 || p < 0) continue;
    for (Eigen::Index k = 0; k < rig.transforms.rows(); ++k) {
      Eigen::Matrix3d D;
      for (int r = 0; r < 3; ++r)
        for (int q = 0; q < 3; ++q)
          D(r, q) = rig.transforms(k, 12 * c + 3 * r + q) - rig.transforms(k, 12 * p + 3 * r + q);
      form += D.transpose() * D;
    }
  }
  if (form.allFinite() && form.norm() > 0.0) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(form);
    for (int a = 0; a < 3; ++a)
      for (const double sign : {-1.0, 1.0}) directions.push_back(sign * eig.eigenvectors().col(a));
  }
  std::vector<Eigen::Vector3d> candidates;
  if (J.ends[j].size() == 1 && J.ends[j].front() % 2 == 1) {
    const Eigen::Vector3d head = row(rig.bone_heads, J.ends[j].front() / 2);
    for (int i = 1; i < kTailCuts; ++i)
      candidates.push_back(head + (1.0 - static_cast<double>(i) / kTailCuts) * (at - head));
  }
  for (const double r : kJointRadii)
    for (const Eigen::Vector3d& d : directions) candidates.push_back(at + r * diag * d);
  std::sort(candidates.begin(), candidates.end(),
            [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
              return (a - at).squaredNorm() < (b - at).squaredNorm();
            });
  const double gap0 = gap_at(rig, J, j, at);
  const auto usable = [&](const Eigen::Vector3d& x) {
    for (const int s : J.bones[j]) {
      const int other = J.of[2 * s] == j ? 2 * s + 1 : 2 * s;
      if (J.of[other] == j) continue;
      const double length = (end_point(rig, other) - x).norm();
      const double now = (row(rig.bone_tails, s) - row(rig.bone_heads, s)).norm();
      if (length < std::min(kMinBoneLength * diag, now)) return false;
    }
    return solid.inside(x);
  };
  const auto cost_at = [&](const Eigen::Vector3d& x) {
    return (x - at).norm() + kGapWeight * std::max(0.0, gap_at(rig, J, j, x) - gap0);
  };
  // Every bone inside: the cheapest such position (a candidate further than the best cost
  // cannot cost less). Most candidates fail at their first search point.
  bool found = false;
  for (const Eigen::Vector3d& x : candidates) {
    if (found && (x - at).norm() >= best.cost) break;
    if (!usable(x)) continue;
    bool inside = true;
    for (const int s : J.bones[j])
      if (outside_with(rig, J, solid, s, j, x, 0) > 0) {
        inside = false;
        break;
      }
    if (!inside) continue;
    const double cost = cost_at(x);
    if (!found || cost < best.cost) best = JointMove{best.outside_now, 0, cost, x};
    found = true;
  }
  if (found || !partial) return best;
  // None: the position with fewest outside (a bone whose both joints must move).
  for (const Eigen::Vector3d& x : candidates) {
    if (!usable(x)) continue;
    int outside = 0;
    for (const int s : J.bones[j]) {
      outside += outside_with(rig, J, solid, s, j, x, best.outside - outside);
      if (outside > best.outside) break;
    }
    if (outside > best.outside) continue;
    const double cost = cost_at(x);
    if (outside < best.outside || cost < best.cost)
      best = JointMove{best.outside_now, outside, cost, x};
  }
  return best;
}

/// Moves joints so that bones outside in their middle (both ends inside, a curved part, a
/// joint near the surface) come inside: per joint of a bone still outside, its nearest
/// position at which fewer of its bones' points are outside.
int move_joints_inside(const Mesh& reference, const WindingNumberTree& solid, Rig& rig,
                       std::vector<char>& changed) {
  const int S = rig.num_bones;
  const double diag = reference.bbox_diagonal();
  const Joints J = joints_of(rig);
  int moved = 0;
  for (int round = 0; round < kJointRounds; ++round) {
    const auto outside = outside_mesh(reference, bone_samples(rig));
    std::vector<int> bad;
    for (int s = 0; s < S; ++s)
      if (outside.segment(s * kSamplesPerBone, kSamplesPerBone).any())
        bad.push_back(s);
    if (bad.empty()) break;
    bool any = false;
    for (const int s : bad) {
      // The cheaper of moving the head's joint or the tail's to where all their bones are
      // inside, else the one that brings most points in.
      JointMove pick;
      int pick_joint = -1, gain = 0;
      for (const bool partial : {false, true}) {
        for (const int j : {J.of[2 * s], J.of[2 * s + 1]}) {
          const JointMove m = best_joint_move(rig, J, solid, j, diag, partial);
          const int g = m.outside_now - m.outside;
          if (g <= 0) continue;
          if (!partial ? (pick_joint < 0 || m.cost < pick.cost)
                       : (g > gain || (g == gain && m.cost < pick.cost))) {
            gain = g;
            pick = m;
            pick_joint = j;
          }
        }
        if (pick_joint >= 0) break;
      }
      if (pick_joint < 0) continue;
      for (const int e : J.ends[pick_joint]) {
        (e % 2 ? rig.bone_tails : rig.bone_heads).row(e / 2) = pick.to.transpose();
        changed[e / 2] = 1;
      }
      ++moved;
      any = true;
    }
    if (!any) break;
  }
  return moved;
}

/// The bone arrays this file reads and writes match the bone count, parents are bones or -1.
void check_rig(const Rig& rig) {
  const Eigen::Index S = rig.num_bones;
  if (S < 0 || rig.bone_heads.rows() != S || rig.bone_tails.rows() != S ||
      rig.bone_z_axes.rows() != S || rig.rest_matrices.rows() != S ||
      (S > 0 && rig.rest_matrices.cols() != 16) || rig.bone_parents.size() != S ||
      rig.bone_connected.size() != S)
    throw InvalidInput("place_bones_inside: the rig's bone arrays must have num_bones rows");
  for (Eigen::Index s = 0; s < S; ++s)
    if (rig.bone_parents(s) < -1 || rig.bone_parents(s) >= S || rig.bone_parents(s) == s)
      throw InvalidInput("place_bones_inside: a bone's parent must be another bone or -1");
  if (rig.transforms.rows() > 0 && rig.transforms.cols() != 12 * S)
    throw InvalidInput("place_bones_inside: the rig's transforms must have 12 columns per bone");
}

}  // namespace

MatrixX3d bone_samples(const Eigen::Vector3d& head, const Eigen::Vector3d& tail) {
  MatrixX3d P(kSamplesPerBone, 3);
  for (int i = 0; i < kSamplesPerBone; ++i) {
    const double t = static_cast<double>(i) / (kSamplesPerBone - 1);
    P.row(i) = ((1 - t) * head + t * tail).transpose();
  }
  return P;
}

int bone_samples_outside(const Mesh& reference, const Rig& rig) {
  check_rig(rig);
  if (rig.num_bones == 0 || reference.num_faces() == 0) return 0;
  return static_cast<int>(outside_mesh(reference, bone_samples(rig)).count());
}

BonePlacement place_bones_inside(const Mesh& reference, Rig& rig,
                                 const BonePlacementOptions& options) {
  check_rig(rig);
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
  if (options.move_joints) out.moved_points += move_joints_inside(reference, solid, rig, changed);
  for (int s = 0; s < S; ++s)
    if (changed[s]) update_rest_frame(rig, s);
  out.outside_after = bone_samples_outside(reference, rig);
  return out;
}

}  // namespace meshseg
