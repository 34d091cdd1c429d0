// Joints at the centre the two parts turn about, not at their boundary's centroid (issue 17): a
// tube whose far part turns about a point off its boundary (a knee whose centre lies in front of
// and above the crease), about a hinge (the point on the axis level with the boundary), about a
// point outside the mesh (kept inside), and a joint that never bends (left at the centroid); the
// rig refinement keeping a joint inside the mesh and the chain unbroken.
#include <gtest/gtest.h>

#include <cmath>

#include "meshseg/skeleton.h"
#include "meshseg/skeleton_from_labels.h"
#include "meshseg/winding_number.h"
#include "procedural_animations.h"

namespace {

using namespace meshseg;

/// A capped tube along z (length 4, radius 0.5) cut by its face labels at z = 0.25; the far
/// part (z > 0.25) turns in frame k by angles[k] about axes[k] through `centre`; the near part
/// stays.
test::Animation tube_turning_about(const Eigen::Vector3d& centre,
                                   const std::vector<Eigen::Vector3d>& axes,
                                   const std::vector<double>& angles, double radius = 0.5) {
  test::Animation a;
  a.mesh = test::cylinder(radius, 4.0, 24, 32, true, 3);
  a.face_labels =
      test::labels_by_centroid(a.mesh, [](const Eigen::Vector3d& c) { return c.z() > 0.25; });
  a.loops = test::label_boundary_loops(a.mesh, a.face_labels);
  a.joints = {centre};
  const int nv = static_cast<int>(a.mesh.V.rows());
  a.frames.resize(static_cast<Eigen::Index>(angles.size()), 3 * nv);
  for (std::size_t k = 0; k < angles.size(); ++k) {
    const auto R = test::rotation_about(centre, axes[k], angles[k]);
    for (int v = 0; v < nv; ++v) {
      Eigen::Vector3d x = a.mesh.V.row(v).transpose();
      if (x.z() > 0.25 + 1e-9) x = R(x);
      a.frames.block(static_cast<Eigen::Index>(k), 3 * v, 1, 3) = x.transpose();
    }
  }
  return a;
}

Eigen::Vector3d loop_centroid(const Mesh& mesh, const VertexPath& loop) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const int v : loop) c += mesh.positions().row(v).transpose();
  return c / static_cast<double>(loop.size());
}

Eigen::Vector3d frame_point(const KinematicSkeleton& s, int k, int p) {
  return Eigen::Vector3d(s.C_frames(k, 3 * p), s.C_frames(k, 3 * p + 1), s.C_frames(k, 3 * p + 2));
}

TEST(JointPlacement, JointAtThePointBothPartsTurnAboutNotTheBoundaryCentroid) {
  // Two hinge axes through one point: the motion pins the point in all three directions.
  const Eigen::Vector3d centre(0.1, 0.2, 0.0);
  const auto a = tube_turning_about(centre, {{1, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}},
                                    {0.0, 0.5, 0.4, -0.6});
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  ASSERT_EQ(a.loops.size(), 1u);
  const KinematicSkeleton s = kinematic_skeleton(mesh, a.frames, a.face_labels, a.loops);
  ASSERT_EQ(s.num_joints, 1);
  // The boundary's centroid is far from the true joint: a centroid joint fails here.
  ASSERT_GT((loop_centroid(mesh, a.loops[0]) - centre).norm(), 0.3);
  EXPECT_LT((s.C.row(0).transpose() - centre).norm(), 0.01);
  // The joint is where both parts take it, in every frame: it does not move.
  for (int k = 0; k < a.frames.rows(); ++k) EXPECT_LT((frame_point(s, k, 0) - centre).norm(), 0.01);
  // The bones meet there: node -> joint -> node.
  EXPECT_EQ(s.BE(0, 1), 0);
  EXPECT_EQ(s.BE(1, 0), 0);
}

TEST(JointPlacement, HingeJointIsOnTheAxisLevelWithTheBoundary) {
  // One hinge axis (x) through (0, 0.2, 0): every point of the line x -> (x, 0.2, 0) is a
  // centre; the joint is the one nearest the boundary's centroid (0, 0, 0.25): (0, 0.2, 0).
  const auto a = tube_turning_about({0.3, 0.2, 0.0}, {{1, 0, 0}, {1, 0, 0}, {1, 0, 0}},
                                    {0.0, 0.35, 0.8});
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  const KinematicSkeleton s = kinematic_skeleton(mesh, a.frames, a.face_labels, a.loops);
  ASSERT_EQ(s.num_joints, 1);
  const Eigen::Vector3d b = loop_centroid(mesh, a.loops[0]);
  EXPECT_NEAR(s.C(0, 0), b.x(), 0.01);
  EXPECT_NEAR(s.C(0, 1), 0.2, 0.01);
  EXPECT_NEAR(s.C(0, 2), 0.0, 0.01);
}

TEST(JointPlacement, ACentreOutsideTheMeshIsBroughtBackInside) {
  // The far part of a thin tube (radius 0.3) swings about a point 0.1 outside its side: the
  // joint goes from the centroid towards it, and stops inside the tube.
  const Eigen::Vector3d centre(0.0, 0.4, 0.25);
  const auto a =
      tube_turning_about(centre, {{1, 0, 0}, {1, 0, 0}, {0, 0, 1}}, {0.0, 0.4, 0.3}, 0.3);
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  const KinematicSkeleton s = kinematic_skeleton(mesh, a.frames, a.face_labels, a.loops);
  ASSERT_EQ(s.num_joints, 1);
  const Eigen::Vector3d j = s.C.row(0).transpose();
  EXPECT_TRUE(inside_mesh(mesh, j));
  EXPECT_GT(j.y(), 0.2);  // moved most of the way to the side facing the centre
  EXPECT_LT(j.y(), 0.3);
  EXPECT_NEAR(j.x(), 0.0, 0.02);
}

TEST(JointPlacement, AJointThatNeverTurnsStaysAtTheCentroid) {
  // A pure translation of the far part (no turn): the motion says nothing about the centre.
  auto a = tube_turning_about({0, 0, 0}, {{1, 0, 0}, {1, 0, 0}}, {0.0, 0.0});
  const int nv = static_cast<int>(a.mesh.V.rows());
  for (int v = 0; v < nv; ++v)
    if (a.mesh.V(v, 2) > 0.25 + 1e-9) a.frames(1, 3 * v + 1) += 0.05;
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  const KinematicSkeleton s = kinematic_skeleton(mesh, a.frames, a.face_labels, a.loops);
  ASSERT_EQ(s.num_joints, 1);
  EXPECT_LT((s.C.row(0).transpose() - loop_centroid(mesh, a.loops[0])).norm(), 1e-6);
}

TEST(JointPlacement, TheRigsBonesMeetAtTheTrueJoint) {
  // The whole rig stage on the off-centre knee: the child bone's head and the parent bone's end
  // meet at the centre, not at the boundary's centroid 0.32 away.
  const Eigen::Vector3d centre(0.0, 0.2, 0.0);
  const auto a = tube_turning_about(centre, {{1, 0, 0}, {1, 0, 0}, {1, 0, 0}, {1, 0, 0}},
                                    {0.0, 0.3, 0.6, 0.9});
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  const LabelSkeletonResult r = skeleton_from_labels(mesh, a.frames, a.face_labels);
  ASSERT_EQ(r.rig.num_bones, 2);
  const int child = r.rig.bone_parents(0) < 0 ? 1 : 0;
  EXPECT_LT((r.rig.bone_heads.row(child).transpose() - centre).norm(), 0.02);
  const int parent = r.rig.bone_parents(child);
  EXPECT_LT((r.rig.bone_tails.row(parent).transpose() - centre).norm(), 0.02);
}

TEST(JointPlacement, TheRefinedRigKeepsAJointInsideAndTheChainUnbroken) {
  // The far part of a thin tube swings rigidly about a point outside its side: the rig
  // refinement's joint step must not take the head there (where the bones would be put back
  // inside afterwards, off the point both bones turn about): the head stays inside and the
  // child's head, moved by either bone, stays within 0.5% of the diagonal.
  const Eigen::Vector3d centre(0.0, 0.33, 0.25);
  const auto a = tube_turning_about(centre, {{1, 0, 0}, {1, 0, 0}, {1, 0, 0}, {0, 0, 1}},
                                    {0.0, 0.3, -0.3, 0.3}, 0.3);
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  const LabelSkeletonResult r = skeleton_from_labels(mesh, a.frames, a.face_labels);
  ASSERT_EQ(r.rig.num_bones, 2);
  ASSERT_TRUE(r.rig_refined);
  const int child = r.rig.bone_parents(0) < 0 ? 1 : 0, parent = r.rig.bone_parents(child);
  const Eigen::Vector3d h = r.rig.bone_heads.row(child).transpose();
  EXPECT_TRUE(inside_mesh(mesh, h));
  double gap = 0.0;
  for (int k = 0; k < r.rig.transforms.rows(); ++k) {
    const auto moved = [&](int s) {
      const double* m = r.rig.transforms.row(k).data() + 12 * s;
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(m);
      return Eigen::Vector3d(R * h + Eigen::Vector3d(m[9], m[10], m[11]));
    };
    gap += (moved(parent) - moved(child)).norm() / static_cast<double>(r.rig.transforms.rows());
  }
  EXPECT_LE(gap, 0.005 * mesh.bbox_diagonal());
}

}  // namespace
