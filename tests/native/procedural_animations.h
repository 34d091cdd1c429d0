#pragma once
/// \file procedural_animations.h
/// \brief Procedural animated meshes with known joints for the skeleton and rig tests: a bending
/// tube (one joint), a two-joint arm and a small articulated figure (torso, head, two arms, two
/// legs). Each part moves rigidly about its joint; the vertices on a joint ring move with the
/// parent, as a skinned mesh's would. Segmentations and boundary loops are the true ones.

#include "meshseg/animation.h"
#include "meshseg/skeleton.h"
#include "procedural_meshes.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <vector>

namespace meshseg {
namespace test {

struct Animation {
  TriangleMesh mesh;               ///< reference frame (frame 0)
  FrameMatrix frames;              ///< K by 3#V
  VectorXi face_labels;            ///< true parts
  std::vector<VertexPath> loops;   ///< true boundary loops
  std::vector<Eigen::Vector3d> joints;  ///< true joint centres, reference frame
};

/// The closed loops formed by the edges between faces of different labels (each loop vertex
/// has two such edges).
inline std::vector<VertexPath> label_boundary_loops(const TriangleMesh& m, const VectorXi& labels) {
  std::map<std::pair<int, int>, std::vector<int>> edge_faces;
  for (int f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = m.F(f, k), b = m.F(f, (k + 1) % 3);
      edge_faces[{std::min(a, b), std::max(a, b)}].push_back(f);
    }
  std::map<int, std::vector<int>> adjacent;
  for (const auto& [e, faces] : edge_faces)
    if (faces.size() == 2 && labels(faces[0]) != labels(faces[1])) {
      adjacent[e.first].push_back(e.second);
      adjacent[e.second].push_back(e.first);
    }
  std::vector<VertexPath> loops;
  std::set<int> used;
  for (const auto& [start, next] : adjacent) {
    if (used.count(start)) continue;
    VertexPath loop{start};
    used.insert(start);
    int prev = start, cur = next[0];
    while (cur != start && !used.count(cur)) {
      loop.push_back(cur);
      used.insert(cur);
      const auto& n = adjacent[cur];
      const int step = n[0] != prev ? n[0] : n[1];
      prev = cur;
      cur = step;
    }
    loops.push_back(loop);
  }
  return loops;
}

/// A rotation by `angle` about `axis` through `centre`, as a function of a point.
inline std::function<Eigen::Vector3d(const Eigen::Vector3d&)> rotation_about(
    const Eigen::Vector3d& centre, const Eigen::Vector3d& axis, double angle) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  return [=](const Eigen::Vector3d& x) { return Eigen::Vector3d(centre + R * (x - centre)); };
}

/// Distance from `p` to the nearest joint of the skeleton (reference frame).
inline double nearest_joint(const KinematicSkeleton& s, const Eigen::Vector3d& p) {
  double best = INFINITY;
  for (int j = 0; j < s.num_joints; ++j) best = std::min(best, (s.C.row(j).transpose() - p).norm());
  return best;
}

/// Face labels from a function of the face centroid.
inline VectorXi labels_by_centroid(const TriangleMesh& m,
                                   const std::function<int(const Eigen::Vector3d&)>& part) {
  VectorXi labels(m.F.rows());
  for (int f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d c =
        (m.V.row(m.F(f, 0)) + m.V.row(m.F(f, 1)) + m.V.row(m.F(f, 2))).transpose() / 3.0;
    labels(f) = part(c);
  }
  return labels;
}

/// A tube along z (radius 0.5, length 4, capped) bending at z = 0 about the x axis by
/// angles[k] in frame k; part 1 (z > 0) moves. One joint at the origin.
inline Animation bending_tube(const std::vector<double>& angles) {
  Animation a;
  a.mesh = cylinder(0.5, 4.0, 24, 32, true, 3);
  a.face_labels = labels_by_centroid(a.mesh, [](const Eigen::Vector3d& c) { return c.z() > 0; });
  a.loops = label_boundary_loops(a.mesh, a.face_labels);
  a.joints = {Eigen::Vector3d::Zero()};
  const int nv = static_cast<int>(a.mesh.V.rows());
  a.frames.resize(static_cast<Eigen::Index>(angles.size()), 3 * nv);
  for (std::size_t k = 0; k < angles.size(); ++k) {
    const auto R = rotation_about({0, 0, 0}, {1, 0, 0}, angles[k]);
    for (int v = 0; v < nv; ++v) {
      Eigen::Vector3d x = a.mesh.V.row(v).transpose();
      if (x.z() > 1e-9) x = R(x);
      a.frames.block(static_cast<Eigen::Index>(k), 3 * v, 1, 3) = x.transpose();
    }
  }
  return a;
}

/// A tube along z (radius 0.4, length 3) with joints at z = -0.5 and z = 0.5: the middle part
/// rotates about x at the first joint by a[k], the top part in addition about y at the second
/// by b[k].
inline Animation two_joint_arm(const std::vector<double>& a1, const std::vector<double>& a2) {
  Animation a;
  a.mesh = cylinder(0.4, 3.0, 24, 30, true, 3);
  a.face_labels = labels_by_centroid(a.mesh, [](const Eigen::Vector3d& c) {
    return c.z() < -0.5 ? 0 : (c.z() < 0.5 ? 1 : 2);
  });
  a.loops = label_boundary_loops(a.mesh, a.face_labels);
  a.joints = {Eigen::Vector3d(0, 0, -0.5), Eigen::Vector3d(0, 0, 0.5)};
  const int nv = static_cast<int>(a.mesh.V.rows());
  a.frames.resize(static_cast<Eigen::Index>(a1.size()), 3 * nv);
  for (std::size_t k = 0; k < a1.size(); ++k) {
    const auto R1 = rotation_about(a.joints[0], {1, 0, 0}, a1[k]);
    const auto R2 = rotation_about(a.joints[1], {0, 1, 0}, a2[k]);
    for (int v = 0; v < nv; ++v) {
      Eigen::Vector3d x = a.mesh.V.row(v).transpose();
      const double z = x.z();
      if (z > 0.5 + 1e-9) x = R2(x);
      if (z > -0.5 + 1e-9) x = R1(x);
      a.frames.block(static_cast<Eigen::Index>(k), 3 * v, 1, 3) = x.transpose();
    }
  }
  return a;
}

/// A figure of unit cells in the xz plane (one cell deep in y): torso 3 by 3 cells
/// (x 1..4, z 2..5), legs under it (x 1..2 and 3..4, z 0..2), arms beside its top row
/// (x 0..1 and 4..5, z 4..5), a head above it (x 2..3, z 5..6). Parts: 0 torso, 1 left leg,
/// 2 right leg, 3 left arm, 4 right arm, 5 head. Frame k rotates each limb about its joint by
/// (k / K) * 40 degrees (legs and arms about y, the head about x), K = num_frames.
inline Animation articulated_figure(int num_frames) {
  Animation a;
  a.mesh = cell_solid(
      5, 1, 6,
      [](int i, int, int k) {
        if (k >= 2 && k <= 4 && i >= 1 && i <= 3) return true;  // torso
        if (k <= 1 && (i == 1 || i == 3)) return true;            // legs
        if (k == 4 && (i == 0 || i == 4)) return true;            // arms
        return k == 5 && i == 2;                                  // head
      },
      {1, 1, 1}, 3);
  const auto part = [](const Eigen::Vector3d& c) {
    if (c.z() < 2) return c.x() < 2.5 ? 1 : 2;
    if (c.x() < 1) return 3;
    if (c.x() > 4) return 4;
    if (c.z() > 5) return 5;
    return 0;
  };
  a.face_labels = labels_by_centroid(a.mesh, part);
  a.loops = label_boundary_loops(a.mesh, a.face_labels);
  a.joints = {{1.5, 0.5, 2.0}, {3.5, 0.5, 2.0}, {1.0, 0.5, 4.5}, {4.0, 0.5, 4.5}, {2.5, 0.5, 5.0}};
  const int nv = static_cast<int>(a.mesh.V.rows());
  a.frames.resize(num_frames, 3 * nv);
  for (int k = 0; k < num_frames; ++k) {
    const double t = (num_frames > 1 ? double(k) / (num_frames - 1) : 0.0) * 40.0 * detail::kPi / 180;
    const std::vector<std::function<Eigen::Vector3d(const Eigen::Vector3d&)>> motion = {
        rotation_about(a.joints[0], {0, 1, 0}, t), rotation_about(a.joints[1], {0, 1, 0}, -t),
        rotation_about(a.joints[2], {0, 1, 0}, -t), rotation_about(a.joints[3], {0, 1, 0}, t),
        rotation_about(a.joints[4], {1, 0, 0}, 0.5 * t)};
    for (int v = 0; v < nv; ++v) {
      const Eigen::Vector3d x = a.mesh.V.row(v).transpose();
      // Strictly inside a limb (not on its joint ring, which stays with the torso).
      int limb = -1;
      if (x.z() < 2 - 1e-9) limb = x.x() < 2.5 ? 0 : 1;
      else if (x.x() < 1 - 1e-9) limb = 2;
      else if (x.x() > 4 + 1e-9) limb = 3;
      else if (x.z() > 5 + 1e-9) limb = 4;
      const Eigen::Vector3d y = limb >= 0 ? motion[limb](x) : x;
      a.frames.block(k, 3 * v, 1, 3) = y.transpose();
    }
  }
  return a;
}

/// A smooth tube along z (radius 0.4, length 4, capped) skinned, as linear blend skinning does,
/// to a chain of rigid parts with joints at `joint_z` (increasing): part i turns about joint i
/// by bend[k][i] about x after a twist of twist[k][i] about z, on top of the parts below it.
/// Weights blend with a smoothstep over `band` on either side of each joint, so no geometric
/// crease marks a joint and the parts bend and twist smoothly near them (the shared cylinder's
/// motion). One segment: face labels all 0, no loops.
inline Animation smooth_chain(const std::vector<double>& joint_z,
                              const std::vector<std::vector<double>>& bend,
                              const std::vector<std::vector<double>>& twist, double band = 0.2,
                              int rings = 48) {
  Animation a;
  a.mesh = cylinder(0.4, 4.0, 24, rings, true, 3);
  a.face_labels = VectorXi::Zero(a.mesh.F.rows());
  for (const double z : joint_z) a.joints.emplace_back(0, 0, z);
  const int nv = static_cast<int>(a.mesh.V.rows()), J = static_cast<int>(joint_z.size());
  const int K = static_cast<int>(bend.size());
  a.frames.resize(K, 3 * nv);
  const auto smooth = [](double x) {
    x = std::clamp(x, 0.0, 1.0);
    return x * x * (3.0 - 2.0 * x);
  };
  for (int k = 0; k < K; ++k) {
    // Affine transforms of the parts: part 0 static, part i = part i-1 then joint i-1's turn.
    std::vector<Eigen::Affine3d> T(J + 1, Eigen::Affine3d::Identity());
    for (int j = 0; j < J; ++j) {
      const Eigen::Vector3d c = a.joints[j];
      const Eigen::Affine3d turn = Eigen::Translation3d(c) *
                                   Eigen::AngleAxisd(bend[k][j], Eigen::Vector3d::UnitX()) *
                                   Eigen::AngleAxisd(twist[k][j], Eigen::Vector3d::UnitZ()) *
                                   Eigen::Translation3d(-c);
      T[j + 1] = T[j] * turn;
    }
    for (int v = 0; v < nv; ++v) {
      const Eigen::Vector3d x = a.mesh.V.row(v).transpose();
      // s[j]: how much the vertex follows the parts above joint j.
      Eigen::Vector3d y = Eigen::Vector3d::Zero();
      double above = 1.0;
      for (int i = 0; i <= J; ++i) {
        const double next = i < J ? smooth((x.z() - joint_z[i] + band) / (2 * band)) : 0.0;
        y += (above - next) * (T[i] * x);
        above = next;
      }
      a.frames.block(k, 3 * v, 1, 3) = y.transpose();
    }
  }
  return a;
}

}  // namespace test
}  // namespace meshseg
