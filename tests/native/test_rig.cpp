// The rig (rig.h) on procedural animations with known rigid parts: per-segment transforms,
// weights, reconstruction error, bones fit for a Blender armature, and bad input.
#include <gtest/gtest.h>

#include <cmath>

#include "meshseg/errors.h"
#include "meshseg/rig.h"
#include "meshseg/skeleton.h"
#include "procedural_animations.h"
#include "procedural_meshes.h"

#include "../../native/src/border_cycles.h"  // private: the border walk of the rig's solids

#include <map>
#include <vector>

namespace {

using namespace meshseg;

struct Fitted {
  Labels labels;
  KinematicSkeleton skeleton;
  Rig rig;
};

Fitted fit(const test::Animation& a, const RigOptions& options = {}) {
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  Fitted out;
  out.labels = merge_segments(mesh, a.frames, a.face_labels);
  out.skeleton = kinematic_skeleton(mesh, a.frames, out.labels.face_labels, a.loops);
  out.rig = fit_rig(mesh, a.frames, out.skeleton, out.labels, options);
  return out;
}

void expect_valid_bones(const Rig& rig, double diagonal) {
  for (int s = 0; s < rig.num_bones; ++s) {
    const Eigen::Vector3d d = (rig.bone_tails.row(s) - rig.bone_heads.row(s)).transpose();
    EXPECT_GT(d.norm(), 0.005 * diagonal) << "bone " << s;
    EXPECT_NEAR(rig.bone_z_axes.row(s).norm(), 1.0, 1e-9);
    EXPECT_NEAR(rig.bone_z_axes.row(s).dot(d.normalized()), 0.0, 1e-9);
    for (int t = 0; t < s; ++t)
      EXPECT_FALSE((rig.bone_heads.row(s) - rig.bone_heads.row(t)).norm() < 1e-9 &&
                   (rig.bone_tails.row(s) - rig.bone_tails.row(t)).norm() < 1e-9)
          << "bones " << s << " and " << t << " coincide";
    EXPECT_LT(rig.bone_parents(s), rig.num_bones);
    // Rest matrix (Blender's Bone.matrix_local): a rotation with y along the bone, z the roll
    // axis, x = y cross z, and the head as translation.
    const Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>> M(
        rig.rest_matrices.row(s).data());
    const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
    EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-9);
    EXPECT_LT((R.col(1) - d.normalized()).norm(), 1e-12);
    EXPECT_LT((R.col(2) - rig.bone_z_axes.row(s).transpose()).norm(), 1e-12);
    EXPECT_LT((M.block<3, 1>(0, 3) - rig.bone_heads.row(s).transpose()).norm(), 1e-12);
    EXPECT_EQ(M.row(3), Eigen::RowVector4d(0, 0, 0, 1));
  }
  for (int v = 0; v < rig.weights.rows(); ++v) {
    EXPECT_NEAR(rig.weights.row(v).sum(), 1.0, 1e-12);
    EXPECT_GE(rig.weights.row(v).minCoeff(), 0.0);
    EXPECT_LE((rig.weights.row(v).array() > 0).count(), 2);
  }
}

TEST(Rig, BendingTubeIsReproducedAndRefinementHelps) {
  const auto a = test::bending_tube({0.0, 0.3, 0.6, 0.9, 1.2});
  const Fitted f = fit(a);
  const double diagonal = Mesh::from_arrays(a.mesh.V, a.mesh.F).bbox_diagonal();
  EXPECT_EQ(f.rig.num_bones, 2);
  EXPECT_TRUE(f.rig.articulated);
  // Each half is rigid, so the only error is in the one row of faces that stretches at the
  // bend; least squares puts every other vertex on its own part.
  EXPECT_LT(f.rig.error_percent, 0.5);
  // Away from the bend the parts are rigid; the fit is not exact only because the joint
  // ring's vertices (static) count, with a small weight, for the part whose label they carry.
  EXPECT_LT(f.rig.core_error_percent, 0.1);
  RigOptions geometric;
  geometric.refine_weights = false;
  const Fitted g = fit(a, geometric);
  EXPECT_GT(g.rig.error_percent, f.rig.error_percent);
  // The transform of the moving half in the last frame is the 1.2 rad turn about x (up to the
  // same small bias).
  const int moving = f.skeleton.C(f.skeleton.num_joints + 0, 2) > 0 ? 0 : 1;
  const double* m = f.rig.transforms.row(4).data() + 12 * moving;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(1.2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(m[3 * r + c], R(r, c), 5e-3);
  for (int r = 0; r < 3; ++r) EXPECT_NEAR(m[9 + r], 0.0, 5e-3);
  // The moving bone's head is the joint, and its parent the static half's bone.
  EXPECT_LT(f.rig.bone_heads.row(moving).norm(), 1e-9);
  EXPECT_EQ(f.rig.bone_parents(moving), 1 - moving);
  EXPECT_EQ(f.rig.bone_parents(1 - moving), -1);
  expect_valid_bones(f.rig, diagonal);
  // The leaf bone reaches towards the end of the tube (z = 2), along the axis.
  EXPECT_GT(f.rig.bone_tails(moving, 2), 1.5);
}

TEST(Rig, TwoJointArmAndFigureAreReproducedWithin1Percent) {
  const auto arm = test::two_joint_arm({0, 0.4, 0.8, 0.4, -0.3}, {0, 0.3, -0.5, 0.9, 0.2});
  const Fitted f = fit(arm);
  EXPECT_EQ(f.rig.num_bones, 3);
  EXPECT_LT(f.rig.error_percent, 1.0);
  EXPECT_TRUE(f.rig.articulated);
  expect_valid_bones(f.rig, Mesh::from_arrays(arm.mesh.V, arm.mesh.F).bbox_diagonal());
  // The middle bone runs from one joint to the other (connected to its parent's tail or head).
  const auto figure = test::articulated_figure(6);
  const Fitted g = fit(figure);
  EXPECT_EQ(g.rig.num_bones, 6);
  EXPECT_LT(g.rig.error_percent, 1.0);
  expect_valid_bones(g.rig, Mesh::from_arrays(figure.mesh.V, figure.mesh.F).bbox_diagonal());
  // Every limb bone starts at its true joint and hangs from the torso's bone.
  for (int s = 1; s < 6; ++s) {
    EXPECT_EQ(g.rig.bone_parents(s), 0);
    double best = 1e9;
    for (const auto& joint : figure.joints)
      best = std::min(best, (g.rig.bone_heads.row(s).transpose() - joint).norm());
    EXPECT_LT(best, 1e-9);
  }
}

TEST(Rig, NonRigidMotionIsNotArticulated) {
  // Every vertex moves on its own (a wave along the tube): no rigid parts explain it.
  auto a = test::bending_tube({0.0, 0.0, 0.0, 0.0});
  for (int k = 1; k < a.frames.rows(); ++k)
    for (int v = 0; v < a.mesh.V.rows(); ++v) {
      const double z = a.mesh.V(v, 2);
      a.frames(k, 3 * v) += 0.3 * std::sin(3.0 * z + k);
    }
  const Fitted f = fit(a);
  EXPECT_GT(f.rig.error_percent, 2.2);
  EXPECT_FALSE(f.rig.articulated);
}

TEST(Rig, VolumeLossIsNotArticulated) {
  // The figure's limbs turn, and in addition the whole figure flattens in y (its depth) to 40%:
  // the volume drops to 40%, whatever the rig error.
  auto a = test::articulated_figure(5);
  for (int k = 0; k < a.frames.rows(); ++k) {
    const double scale = 1.0 - 0.6 * k / (a.frames.rows() - 1.0);
    for (int v = 0; v < a.mesh.V.rows(); ++v) a.frames(k, 3 * v + 1) = 0.5 + scale * (a.frames(k, 3 * v + 1) - 0.5);
  }
  const Fitted f = fit(a);
  // (The limbs' turns alone change the volume by under 1%: the faces at the joints stretch.)
  EXPECT_NEAR(f.rig.min_volume_ratio, 0.4, 0.01);
  EXPECT_NEAR(f.rig.max_volume_ratio, 1.0, 0.01);
  EXPECT_FALSE(f.rig.articulated);
  // The error alone (under 2.2% of the diagonal) would call it articulated: the volume does not.
  EXPECT_LT(f.rig.error_percent, 2.2);
  // Rigid parts keep the volume up to the joints' small stretch.
  const Fitted g = fit(test::articulated_figure(5));
  EXPECT_GT(g.rig.min_volume_ratio, 0.9);
  EXPECT_TRUE(g.rig.articulated);
}

TEST(Rig, OpenSurfaceVolumeHasItsHolesCapped) {
  // An open tube (no caps) squashed in x to half: the capped volume halves exactly.
  test::Animation a;
  a.mesh = test::cylinder(0.5, 4.0, 24, 8, false, 1);
  a.face_labels = VectorXi::Zero(a.mesh.F.rows());
  const int nv = static_cast<int>(a.mesh.V.rows());
  a.frames.resize(2, 3 * nv);
  for (int v = 0; v < nv; ++v) {
    a.frames.block(0, 3 * v, 1, 3) = a.mesh.V.row(v);
    a.frames.block(1, 3 * v, 1, 3) = a.mesh.V.row(v);
    a.frames(1, 3 * v) *= 0.5;
  }
  const Fitted f = fit(a);
  EXPECT_NEAR(f.rig.min_volume_ratio, 0.5, 1e-9);
  EXPECT_FALSE(f.rig.articulated);
}

TEST(Rig, StoutRootBoneFollowsTheLongAxisOfItsSolid) {
  // A fat tube (radius 1) along z, cut into a middle segment of length 2 (the root, open where
  // its two children attach) and two ends. The middle's surface moments are larger across the
  // tube (r^2 / 2 = 0.5) than along it (L^2 / 12 = 0.33), its solid's are not (r^2 / 4 = 0.25):
  // the root bone runs along the tube, as a torso's along its spine.
  test::Animation a;
  a.mesh = test::cylinder(1.0, 4.0, 32, 40, true, 3);
  a.face_labels = test::labels_by_centroid(
      a.mesh, [](const Eigen::Vector3d& c) { return c.z() < -1 ? 1 : c.z() > 1 ? 2 : 0; });
  a.loops = test::label_boundary_loops(a.mesh, a.face_labels);
  const int nv = static_cast<int>(a.mesh.V.rows());
  a.frames.resize(1, 3 * nv);
  for (int v = 0; v < nv; ++v) a.frames.block(0, 3 * v, 1, 3) = a.mesh.V.row(v);
  const Fitted f = fit(a);
  ASSERT_EQ(f.skeleton.num_segments, 3);
  ASSERT_EQ(f.skeleton.roots.size(), 1u);
  const int root = f.skeleton.roots[0];
  const Eigen::Vector3d d = (f.rig.bone_tails.row(root) - f.rig.bone_heads.row(root)).transpose();
  EXPECT_GT(std::abs(d.normalized().z()), 0.99) << d.transpose();
  // From the centre to the centroid of the far end of its half (its vertices between the 60th
  // and 95th percentiles along the axis, z 0.6 to 0.95).
  EXPECT_NEAR(d.norm(), 0.775, 0.05);
  expect_valid_bones(f.rig, Mesh::from_arrays(a.mesh.V, a.mesh.F).bbox_diagonal());
}

TEST(Rig, ALeafThatEndsWideGetsItsTailAtTheEndsCentre) {
  // A static base (z < -1, radius 0.8, the root) and a limb turning about x at z = -1: a thin
  // arm (radius 0.25) ending in a ball (radius 0.7 at z = 2.5, back to 0.25 at the flat end
  // z = 3), as a hand, a hoof or a snout ends a limb. The limb's end joint is the ball's centre;
  // the 95th percentile along the bone lands on the end's surface (z = 3, 8% of the diagonal).
  test::Animation a;
  a.mesh = test::cylinder(1.0, 6.0, 24, 72, true, 3);
  const double pi = 3.14159265358979;
  for (int v = 0; v < a.mesh.V.rows(); ++v) {
    const double z = a.mesh.V(v, 2);
    const double r = z < -1.0 ? 0.8 : z < 2.0 ? 0.25 : 0.25 + 0.45 * std::sin(pi * (z - 2.0));
    a.mesh.V(v, 0) *= r;
    a.mesh.V(v, 1) *= r;
  }
  a.face_labels = test::labels_by_centroid(a.mesh, [](const Eigen::Vector3d& c) { return c.z() > -1.0; });
  a.loops = test::label_boundary_loops(a.mesh, a.face_labels);
  const Eigen::Vector3d joint(0, 0, -1), end(0, 0, 2.5);
  const std::vector<double> angles = {0.0, 0.5, -0.4, 0.8};
  const int nv = static_cast<int>(a.mesh.V.rows());
  a.frames.resize(static_cast<Eigen::Index>(angles.size()), 3 * nv);
  for (std::size_t k = 0; k < angles.size(); ++k) {
    const auto R = test::rotation_about(joint, {1, 0, 0}, angles[k]);
    for (int v = 0; v < nv; ++v) {
      Eigen::Vector3d x = a.mesh.V.row(v).transpose();
      if (x.z() > -1.0 + 1e-9) x = R(x);
      a.frames.block(static_cast<Eigen::Index>(k), 3 * v, 1, 3) = x.transpose();
    }
  }
  const Fitted f = fit(a);
  const double diagonal = Mesh::from_arrays(a.mesh.V, a.mesh.F).bbox_diagonal();
  ASSERT_EQ(f.rig.num_bones, 2);
  const int limb = f.skeleton.C(f.skeleton.num_joints + 0, 2) > -1.0 ? 0 : 1;
  ASSERT_EQ(f.rig.bone_parents(limb), 1 - limb);
  EXPECT_LT((f.rig.bone_heads.row(limb).transpose() - joint).norm(), 0.01 * diagonal);
  EXPECT_LT((f.rig.bone_tails.row(limb).transpose() - end).norm(), 0.03 * diagonal)
      << f.rig.bone_tails.row(limb);
  expect_valid_bones(f.rig, diagonal);
}

TEST(Rig, OneFrameIsTheIdentity) {
  const auto a = test::bending_tube({0.0});
  const Fitted f = fit(a);
  EXPECT_LT(f.rig.error_percent, 1e-9);
  EXPECT_EQ(f.rig.transforms.rows(), 1);
}

TEST(Rig, BadInputIsRefused) {
  const auto a = test::bending_tube({0.0, 0.5});
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  const Labels labels = merge_segments(mesh, a.frames, a.face_labels);
  const KinematicSkeleton s = kinematic_skeleton(mesh, a.frames, labels.face_labels, a.loops);
  RigOptions bad;
  bad.blend_width = 0;
  EXPECT_THROW(fit_rig(mesh, a.frames, s, labels, bad), InvalidInput);
  Labels wrong = labels;
  wrong.num_segments = 5;
  EXPECT_THROW(fit_rig(mesh, a.frames, s, wrong, {}), InvalidInput);
  EXPECT_THROW(fit_rig(mesh, a.frames.leftCols(9), s, labels, {}), InvalidInput);
}

// The border cycles from the faces' own half-edges are the walk over the half-edges found by
// vertex pairs (find_halfedge) that they replaced, cycle for cycle: an open tube (two holes)
// cut into bands and a patch of another label.
TEST(BorderCycles, EqualTheWalkOverHalfedgesFoundByTheirEnds) {
  const test::TriangleMesh tube = test::cylinder(1.0, 3.0, 12, 9, false);
  const Mesh mesh = Mesh::from_arrays(tube.V, tube.F);
  const int nf = mesh.num_faces(), S = 4;
  VectorXi labels(nf);
  for (int f = 0; f < nf; ++f) {
    const double z = (tube.V(tube.F(f, 0), 2) + tube.V(tube.F(f, 1), 2) + tube.V(tube.F(f, 2), 2)) / 3.0;
    labels(f) = z < 1.0 ? 0 : z < 2.0 ? 1 : 2;
    if (f % 37 == 5) labels(f) = 3;  // lone faces of another segment
  }
  const auto& om = mesh.om();
  std::vector<std::map<int, std::vector<int>>> border(S);
  for (int f = 0; f < nf; ++f)
    for (int c = 0; c < 3; ++c) {
      const int a = tube.F(f, c), b = tube.F(f, (c + 1) % 3);
      const auto h = om.find_halfedge(om.vertex_handle(a), om.vertex_handle(b));
      ASSERT_TRUE(h.is_valid());
      const auto g = om.face_handle(om.opposite_halfedge_handle(h));
      if (!g.is_valid() || labels(g.idx()) != labels(f)) border[labels(f)][a].push_back(b);
    }
  std::vector<std::vector<std::vector<int>>> expected(S);
  for (int s = 0; s < S; ++s)
    for (auto it = border[s].begin(); it != border[s].end(); ++it)
      while (!it->second.empty()) {
        std::vector<int> cycle{it->first};
        for (int v = it->first;;) {
          auto& next = border[s][v];
          if (next.empty()) break;
          const int w = next.back();
          next.pop_back();
          if (w == it->first) break;
          cycle.push_back(w);
          v = w;
        }
        expected[s].push_back(std::move(cycle));
      }
  const auto cycles = meshseg::detail::border_cycles(mesh, labels, S);
  EXPECT_EQ(cycles, expected);
  EXPECT_GE(cycles[0].size(), 2u);  // the bottom hole, the band's top (and lone faces)
  EXPECT_GE(cycles[3].size(), 3u);  // one per lone face
  const auto holes = meshseg::detail::border_cycles(mesh, VectorXi::Zero(nf), 1)[0];
  ASSERT_EQ(holes.size(), 2u);
  EXPECT_EQ(holes[0].size(), 12u);
}

}  // namespace
