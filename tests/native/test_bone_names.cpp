// Where the bones are and what they are called (issue 17 items 4 and 5): the winding number,
// bones kept inside the rest mesh, and Blender-convention names on symmetric figures.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <string>

#include "meshseg/bone_names.h"
#include "meshseg/bone_placement.h"
#include "meshseg/errors.h"
#include "meshseg/rig.h"
#include "meshseg/skeleton_from_labels.h"
#include "meshseg/skeleton_pipeline.h"
#include "meshseg/winding_number.h"
#include "procedural_animations.h"
#include "procedural_meshes.h"

namespace {

using namespace meshseg;

TEST(WindingNumber, OneInsideZeroOutsideEitherOrientation) {
  const auto tube = test::cylinder(0.5, 4.0, 24, 8, true, 2);
  const Mesh mesh = Mesh::from_arrays(tube.V, tube.F);
  MatrixX3d points(4, 3);
  points << 0, 0, 0, 0.3, 0, 1.5, 0, 0, 2.5, 0.7, 0, 0;
  const VectorXd w = winding_numbers(mesh, points);
  EXPECT_NEAR(w(0), 1.0, 1e-6);
  EXPECT_NEAR(w(1), 1.0, 1e-6);
  EXPECT_NEAR(w(2), 0.0, 1e-6);
  EXPECT_NEAR(w(3), 0.0, 1e-6);
  // Faces turned inwards: -1 inside, still inside for inside_mesh.
  MatrixX3i flipped = tube.F;
  flipped.col(1).swap(flipped.col(2));
  const Mesh inverted = Mesh::from_arrays(tube.V, flipped);
  EXPECT_NEAR(winding_numbers(inverted, points)(0), -1.0, 1e-6);
  EXPECT_TRUE(inside_mesh(inverted, points.row(0).transpose()));
  EXPECT_FALSE(inside_mesh(inverted, points.row(2).transpose()));
  // An open tube: about one half at the middle of an open end, near 1 deep inside.
  const auto open = test::cylinder(0.5, 4.0, 24, 8, false);
  const Mesh open_mesh = Mesh::from_arrays(open.V, open.F);
  MatrixX3d ends(2, 3);
  ends << 0, 0, 2.0, 0, 0, 0;
  const VectorXd wo = winding_numbers(open_mesh, ends);
  EXPECT_NEAR(std::abs(wo(0)), 0.5, 0.05);
  EXPECT_GT(std::abs(wo(1)), 0.8);
}

TEST(BonePlacement, EveryBoneOfAFigureIsInsideAndPointsOutsideAreMovedIn) {
  const auto a = test::articulated_figure(6);
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  const SkeletonPipelineResult r = skeleton_pipeline(mesh, a.frames, a.face_labels, a.loops);
  ASSERT_EQ(r.rig.num_bones, 6);
  EXPECT_EQ(r.bone_placement.samples, 6 * 9);
  EXPECT_EQ(r.bone_placement.outside_after, 0);
  EXPECT_EQ(bone_samples_outside(mesh, r.rig), 0);
  // The root bone (the torso, x 1..4, z 2..5) starts inside near the body's centre.
  const int root = static_cast<int>(std::find(r.rig.bone_parents.data(),
                                              r.rig.bone_parents.data() + 6, -1) -
                                    r.rig.bone_parents.data());
  EXPECT_LT((r.rig.bone_heads.row(root) - Eigen::RowVector3d(2.5, 0.5, 3.5)).norm(), 0.6);
  // Push a leaf's tail out below its foot and a root's head out in front of the torso: both
  // are moved back inside, the rest frames follow (y along the bone), nothing else changes.
  Rig rig = r.rig;
  int leaf = -1;
  for (int s = 0; s < 6 && leaf < 0; ++s)
    if (rig.bone_heads(s, 2) < 2.5 && rig.bone_parents(s) >= 0) leaf = s;
  ASSERT_GE(leaf, 0);
  rig.bone_tails.row(leaf) = Eigen::RowVector3d(rig.bone_heads(leaf, 0), 0.5, -0.3);
  rig.bone_heads.row(root) = Eigen::RowVector3d(2.5, -0.4, 3.5);
  const MatrixX3d heads_before = rig.bone_heads;
  EXPECT_GT(bone_samples_outside(mesh, rig), 0);
  const BonePlacement placed = place_bones_inside(mesh, rig);
  EXPECT_GT(placed.outside_before, 0);
  EXPECT_EQ(placed.outside_after, 0);
  EXPECT_EQ(placed.moved_points, 2);
  EXPECT_TRUE(inside_mesh(mesh, rig.bone_tails.row(leaf).transpose()));
  EXPECT_TRUE(inside_mesh(mesh, rig.bone_heads.row(root).transpose()));
  // The foot's tail stays near the foot (within the 2% depth of the sole or the pull back).
  EXPECT_LT(rig.bone_tails(leaf, 2), 0.3);
  EXPECT_GT(rig.bone_tails(leaf, 2), 0.0);
  for (int s = 0; s < 6; ++s) {
    if (s != root) {
      EXPECT_EQ(rig.bone_heads.row(s), heads_before.row(s));
    }
    const Eigen::RowVector3d y = (rig.bone_tails.row(s) - rig.bone_heads.row(s)).normalized();
    EXPECT_NEAR(rig.rest_matrices(s, 1) * y(0) + rig.rest_matrices(s, 5) * y(1) +
                    rig.rest_matrices(s, 9) * y(2), 1.0, 1e-9);
    EXPECT_NEAR(rig.rest_matrices(s, 3), rig.bone_heads(s, 0), 1e-12);
  }
  EXPECT_EQ(rig.weights, r.rig.weights);
}

/// A rig of `heads`/`tails` (rows), parents and connections, rest frames set, no frames.
Rig bare_rig(const MatrixX3d& heads, const MatrixX3d& tails, const std::vector<int>& parents) {
  Rig rig;
  rig.num_bones = static_cast<int>(heads.rows());
  rig.bone_heads = heads;
  rig.bone_tails = tails;
  rig.bone_z_axes = MatrixX3d::Zero(rig.num_bones, 3);
  rig.rest_matrices = MatrixXdRow::Zero(rig.num_bones, 16);
  rig.bone_parents = VectorXi::Map(parents.data(), rig.num_bones);
  rig.bone_connected = (rig.bone_parents.array() >= 0).cast<int>();
  for (int s = 0; s < rig.num_bones; ++s) {
    const Eigen::Vector3d y = (tails.row(s) - heads.row(s)).normalized().transpose();
    set_bone_rest_frame(rig, s, y, y.unitOrthogonal());
  }
  return rig;
}

TEST(BonePlacement, AJointNearTheBendOfAnLMovesSoThatBothBonesAreInside) {
  // An L-shaped tube of unit cubes: 5 along x (z 0..1) and 5 up z (x 0..1), its bend the cube
  // at the origin. Both bones' ends are inside, but the joint sits past the bend's inner corner
  // (x 1.2, z 0.8), so the upper bone crosses the empty cube (1, 0, 1) just above it.
  const auto L = test::cell_solid(
      5, 1, 5, [](int i, int, int k) { return i == 0 || k == 0; }, {1, 1, 1}, 2);
  const Mesh mesh = Mesh::from_arrays(L.V, L.F);
  const Eigen::RowVector3d joint(1.2, 0.5, 0.8);
  MatrixX3d heads(2, 3), tails(2, 3);
  heads << 4.5, 0.5, 0.5, joint;
  tails << joint, 0.5, 0.5, 4.5;
  Rig rig = bare_rig(heads, tails, {-1, 0});
  for (int s = 0; s < 2; ++s) {
    ASSERT_TRUE(inside_mesh(mesh, rig.bone_heads.row(s).transpose()));
    ASSERT_TRUE(inside_mesh(mesh, rig.bone_tails.row(s).transpose()));
  }
  ASSERT_GT(bone_samples_outside(mesh, rig), 0);
  // Without joint moves (points outside only) nothing is outside to move: the bone stays out.
  Rig unmoved = rig;
  BonePlacementOptions points_only;
  points_only.move_joints = false;
  EXPECT_GT(place_bones_inside(mesh, unmoved, points_only).outside_after, 0);
  EXPECT_EQ(unmoved.bone_heads, rig.bone_heads);
  const BonePlacement placed = place_bones_inside(mesh, rig);
  EXPECT_GT(placed.outside_before, 0);
  EXPECT_EQ(placed.outside_after, 0);
  EXPECT_EQ(bone_samples_outside(mesh, rig), 0);
  // The joint moved (its two ends together), little, and is still at the bend: inside the
  // corner cube's reach, not slid along either arm. The far ends did not move.
  EXPECT_EQ(rig.bone_tails.row(0), rig.bone_heads.row(1));
  EXPECT_GT((rig.bone_heads.row(1) - joint).norm(), 0.1);
  EXPECT_LT((rig.bone_heads.row(1) - joint).norm(), 0.5);
  const Eigen::RowVector3d bend(0.5, 0.5, 0.5);
  EXPECT_LT((rig.bone_heads.row(1) - bend).norm(), (joint - bend).norm());
  EXPECT_LT(rig.bone_heads(1, 2), 1.0) << rig.bone_heads.row(1);
  EXPECT_EQ(rig.bone_heads.row(0), heads.row(0));
  EXPECT_EQ(rig.bone_tails.row(1), tails.row(1));
  // Rest frames follow: y along the bone, the head the translation.
  for (int s = 0; s < 2; ++s) {
    const Eigen::RowVector3d y = (rig.bone_tails.row(s) - rig.bone_heads.row(s)).normalized();
    EXPECT_NEAR(rig.rest_matrices(s, 1) * y(0) + rig.rest_matrices(s, 5) * y(1) +
                    rig.rest_matrices(s, 9) * y(2), 1.0, 1e-9);
    EXPECT_NEAR(rig.rest_matrices(s, 3), rig.bone_heads(s, 0), 1e-12);
  }
  // One straight bone from arm end to arm end (its ends inside, its middle across the empty
  // corner): its free tail is pulled in (a root with no joint but its ends).
  MatrixX3d h1(1, 3), t1(1, 3);
  h1 << 4.5, 0.5, 0.5;
  t1 << 0.5, 0.5, 4.5;
  Rig single = bare_rig(h1, t1, {-1});
  ASSERT_GT(bone_samples_outside(mesh, single), 0);
  EXPECT_EQ(place_bones_inside(mesh, single).outside_after, 0);
  EXPECT_EQ(bone_samples_outside(mesh, single), 0);
  // A rig whose arrays do not match its bone count is refused.
  Rig broken = rig;
  broken.bone_parents.resize(1);
  EXPECT_THROW(place_bones_inside(mesh, broken), InvalidInput);
}

/// Centroid of the solid a closed triangle mesh encloses (signed tetrahedra from the origin).
Eigen::Vector3d solid_centroid(const MatrixX3d& V, const MatrixX3i& F) {
  double volume = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const double v = a.dot(b.cross(c)) / 6.0;
    volume += v;
    first += v * (a + b + c) / 4.0;
  }
  return first / volume;
}

/// Distance from p to the segment head-tail.
double distance_to_bone(const Eigen::Vector3d& p, const Eigen::Vector3d& head,
                        const Eigen::Vector3d& tail) {
  const Eigen::Vector3d d = tail - head;
  const double t = std::clamp((p - head).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (head + t * d - p).norm();
}

int root_bone(const Rig& rig) {
  for (int s = 0; s < rig.num_bones; ++s)
    if (rig.bone_parents(s) < 0) return s;
  return -1;
}

TEST(RootBone, ABodyOutweighedByAFlatHeadIsTheRootAndItsBoneStartsAtItsCentre) {
  // Cells of 1 by 1 by 0.25: a torso 3 by 3 by 3 (z 2..5) on two legs (1 by 1 by 2), a neck
  // (z 5..5.5) and a flat head, a 7 by 7 plate 0.25 thick (z 5.5..5.75). The plate has more
  // area (about 104) than the rest together (about 71): the tree's area centre (the thesis'
  // root) is the head; the volume (torso 27, head 12.25) centres in the torso.
  const auto figure = test::cell_solid(
      7, 7, 23,
      [](int i, int j, int k) {
        if (k < 8) return (i == 2 || i == 4) && j == 3;             // legs
        if (k < 20) return i >= 2 && i <= 4 && j >= 2 && j <= 4;    // torso
        if (k < 22) return i == 3 && j == 3;                        // neck
        return true;                                                // head plate
      },
      {1, 1, 0.25}, 1);
  const Mesh mesh = Mesh::from_arrays(figure.V, figure.F);
  const VectorXi parts = test::labels_by_centroid(figure, [](const Eigen::Vector3d& c) {
    return c.z() > 5.49 ? 0 : c.z() > 1.99 ? 1 : c.x() < 3.5 ? 2 : 3;
  });
  FrameMatrix frames(2, 3 * mesh.num_vertices());
  for (int k = 0; k < 2; ++k)
    for (int v = 0; v < mesh.num_vertices(); ++v)
      for (int d = 0; d < 3; ++d) frames(k, 3 * v + d) = figure.V(v, d);
  const Eigen::Vector3d centre = solid_centroid(figure.V, figure.F);
  ASSERT_GT(centre.z(), 2.0);  // in the torso
  ASSERT_LT(centre.z(), 5.0);
  const double diag = mesh.bbox_diagonal();
  int torso_face = -1, head_face = -1;
  for (int f = 0; f < parts.size(); ++f) {
    if (parts(f) == 1) torso_face = f;
    if (parts(f) == 0) head_face = f;
  }

  SkeletonPipelineOptions at_centre;
  at_centre.skeleton.root_at_volume_centre = true;
  const LabelSkeletonResult r = skeleton_from_labels(mesh, frames, parts, at_centre);
  ASSERT_EQ(r.skeleton.roots.size(), 1u);
  EXPECT_EQ(r.skeleton.roots[0], r.labels.face_labels(torso_face));
  ASSERT_EQ(r.skeleton.root_heads.rows(), 1);
  EXPECT_LT((r.skeleton.root_heads.row(0).transpose() - centre).norm(), 1e-9);
  const int root = root_bone(r.rig);
  ASSERT_GE(root, 0);
  EXPECT_EQ(root, r.skeleton.roots[0]);  // bone s deforms segment s
  EXPECT_LT(distance_to_bone(centre, r.rig.bone_heads.row(root).transpose(),
                             r.rig.bone_tails.row(root).transpose()),
            0.02 * diag);
  EXPECT_EQ(bone_samples_outside(mesh, r.rig), 0);
  // The root bone starts at the centre; the head is the torso's child.
  EXPECT_LT((r.rig.bone_heads.row(root).transpose() - centre).norm(), 0.02 * diag);
  EXPECT_EQ(r.rig.bone_parents(r.labels.face_labels(head_face)), root);

  // The default, the thesis' rule: the head is the root, and its bone is far from the centre.
  const LabelSkeletonResult t = skeleton_from_labels(mesh, frames, parts);
  EXPECT_EQ(t.skeleton.roots[0], t.labels.face_labels(head_face));
  EXPECT_EQ(t.skeleton.root_heads.rows(), 0);
  const int old_root = root_bone(t.rig);
  EXPECT_GT(distance_to_bone(centre, t.rig.bone_heads.row(old_root).transpose(),
                             t.rig.bone_tails.row(old_root).transpose()),
            0.1 * diag);

  // A skeleton whose root_heads do not match its roots is refused by fit_rig.
  KinematicSkeleton broken = r.skeleton;
  broken.root_heads.resize(2, 3);
  broken.root_heads.setZero();
  EXPECT_THROW(fit_rig(mesh, frames, broken, r.labels), InvalidInput);
  broken.root_heads.resize(1, 3);
  broken.root_heads << NAN, 0, 0;
  EXPECT_THROW(fit_rig(mesh, frames, broken, r.labels), InvalidInput);
}

TEST(RootBone, ACentreOutsideABentBodyGoesToTheSurfacePointNearestIt) {
  // A U of unit cubes: a bar (x 0..5, z 0..1) and two arms (x 0..1 and 4..5, z 1..5). The volume
  // centre (2.5, 0.5, 2.04) is between the arms, outside; the surface point nearest it is on the
  // bar's top, (2.5, 0.5, 1): the bar is the root and its bone passes by there.
  const auto u = test::cell_solid(
      5, 1, 5, [](int i, int, int k) { return k == 0 || i == 0 || i == 4; }, {1, 1, 1}, 2);
  const Mesh mesh = Mesh::from_arrays(u.V, u.F);
  const VectorXi parts = test::labels_by_centroid(u, [](const Eigen::Vector3d& c) {
    return c.z() < 1.01 ? 0 : c.x() < 2.5 ? 1 : 2;
  });
  FrameMatrix frames(1, 3 * mesh.num_vertices());
  for (int v = 0; v < mesh.num_vertices(); ++v)
    for (int d = 0; d < 3; ++d) frames(0, 3 * v + d) = u.V(v, d);
  const Eigen::Vector3d centre = solid_centroid(u.V, u.F);
  ASSERT_FALSE(inside_mesh(mesh, centre));
  SkeletonPipelineOptions at_centre;
  at_centre.skeleton.root_at_volume_centre = true;
  const LabelSkeletonResult r = skeleton_from_labels(mesh, frames, parts, at_centre);
  ASSERT_EQ(r.skeleton.root_heads.rows(), 1);
  const Eigen::Vector3d nearest(2.5, 0.5, 1.0);
  EXPECT_LT((r.skeleton.root_heads.row(0).transpose() - nearest).norm(), 1e-9);
  const int root = root_bone(r.rig);
  for (int f = 0; f < parts.size(); ++f)
    if (parts(f) == 0) {
      EXPECT_EQ(root, r.labels.face_labels(f));
      break;
    }
  EXPECT_LT(distance_to_bone(nearest, r.rig.bone_heads.row(root).transpose(),
                             r.rig.bone_tails.row(root).transpose()),
            0.05 * mesh.bbox_diagonal());
  EXPECT_EQ(bone_samples_outside(mesh, r.rig), 0);
}

TEST(BoneNames, SymmetricFigureGetsMirroredLimbsAndAHead) {
  const auto a = test::articulated_figure(6);
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  // Symmetric about x = 2.5 and, as a slab one cell deep, about y = 0.5 (which pairs no bone).
  Eigen::Vector3d n;
  double d = 0;
  ASSERT_TRUE(mirror_plane(mesh, n, d));
  EXPECT_TRUE(std::abs(n.x()) > 1 - 1e-9 || std::abs(n.y()) > 1 - 1e-9);
  const SkeletonPipelineResult r = skeleton_pipeline(mesh, a.frames, a.face_labels, a.loops);
  ASSERT_EQ(r.bone_names.size(), 6u);
  std::map<std::string, int> bone;
  for (int s = 0; s < 6; ++s) bone[r.bone_names[s]] = s;
  ASSERT_EQ(bone.size(), 6u) << "names must be unique";
  // The root segment's bone is "body", carried by the non-deforming "root" (the default).
  for (const char* name : {"body", "head", "leg.L", "leg.R", "arm.L", "arm.R"})
    ASSERT_TRUE(bone.count(name)) << name;
  EXPECT_EQ(r.root_bone_names, std::vector<std::string>{"root"});
  // .L is the +x side (Blender's left), each name's partner is its mirror image.
  const auto mid_x = [&](const std::string& name) {
    const int s = bone.at(name);
    return 0.5 * (r.rig.bone_heads(s, 0) + r.rig.bone_tails(s, 0));
  };
  EXPECT_GT(mid_x("leg.L"), 2.5);
  EXPECT_LT(mid_x("leg.R"), 2.5);
  EXPECT_GT(mid_x("arm.L"), 2.5);
  EXPECT_LT(mid_x("arm.R"), 2.5);
  EXPECT_LT(r.rig.bone_tails(bone.at("leg.L"), 2), 2.0);
  EXPECT_GT(r.rig.bone_tails(bone.at("head"), 2), 5.0);
  EXPECT_EQ(r.rig.bone_parents(bone.at("body")), -1);
  EXPECT_EQ(r.rig.root_bone_children(0), bone.at("body"));
}

TEST(BoneNames, UpAxisDecidesLegsFromArmsAndChainsAreNumbered) {
  const auto a = test::articulated_figure(6);
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  const SkeletonPipelineResult r = skeleton_pipeline(mesh, a.frames, a.face_labels, a.loops);
  // Upside down (up = -z is not an option; up = x turns the figure on its side): no legs
  // below, the figure's limbs on the +x side are "above" its torso's head.
  BoneNameOptions sideways;
  sideways.up_axis = 0;
  const auto names = bone_names(mesh, r.rig, sideways);
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), 6u);
  EXPECT_TRUE(std::count(names.begin(), names.end(), std::string("body")) == 1);
  BoneNameOptions bad;
  bad.up_axis = 3;
  EXPECT_THROW(bone_names(mesh, r.rig, bad), InvalidInput);
  SkeletonPipelineOptions bad_pipeline;
  bad_pipeline.names.up_axis = -1;
  EXPECT_THROW(skeleton_pipeline(mesh, a.frames, a.face_labels, a.loops, bad_pipeline),
               InvalidInput);
  // A chain of three parts (the smooth tube, cut at its two joints) from an end root: one
  // unpaired chain, numbered from the root; a straight tube along z with up z is a neck.
  const auto chain = test::smooth_chain({-0.7, 0.7}, {{0, 0}, {0.5, 0.3}, {-0.4, 0.8}, {0.7, -0.5}},
                                        {{0, 0}, {0, 0}, {0, 0}, {0, 0}});
  const Mesh tube = Mesh::from_arrays(chain.mesh.V, chain.mesh.F);
  const SkeletonPipelineResult t = skeleton_pipeline(tube, chain.frames, chain.face_labels, {});
  ASSERT_GE(t.rig.num_bones, 3);
  std::set<std::string> got(t.bone_names.begin(), t.bone_names.end());
  EXPECT_EQ(got.size(), t.bone_names.size());
  EXPECT_TRUE(got.count("body"));
  // No pair: the chain down to the tube's bottom (the ground) is a leg, the one going up a limb
  // (no spine below it to tell a neck from a tail).
  int legs = 0;
  for (const auto& name : t.bone_names) {
    EXPECT_TRUE(name == "body" || name.rfind("limb", 0) == 0 || name.rfind("leg", 0) == 0) << name;
    legs += name.rfind("leg", 0) == 0;
  }
  EXPECT_GE(legs, 1);
  EXPECT_LT(legs, t.rig.num_bones - 1);
  // The round tube is symmetric about planes through its axis, but its bones lie on them, and
  // about z = 0, whose normal is the up axis: nothing pairs, no suffix. The root is the middle
  // part (the tree's area centre), not an end.
  for (const auto& name : t.bone_names) EXPECT_EQ(name.find('.'), std::string::npos) << name;
  const int root = t.skeleton.roots.at(0);
  const double root_z = t.skeleton.C(t.skeleton.num_joints + root, 2);
  EXPECT_LT(std::abs(root_z), 0.6);
  // With up = x the plane z = 0 counts: the two ends pair, and the chains to them are one
  // mirrored limb (the upper chain starts with an unpaired bone, still .L): 3 suffixes, and the
  // ends' names differ only in theirs.
  BoneNameOptions along_x;
  along_x.up_axis = 0;
  const auto paired = bone_names(tube, t.rig, along_x);
  EXPECT_EQ(std::count_if(paired.begin(), paired.end(),
                          [](const std::string& n) { return n.size() > 2 && n[n.size() - 2] == '.'; }),
            3);
  std::set<std::string> stems;
  for (const auto& n : paired)
    if (n.size() > 2 && n[n.size() - 2] == '.') stems.insert(n.substr(0, n.size() - 2));
  EXPECT_EQ(stems.size(), 2u);
}

TEST(RootBone, ANonDeformingBoneAtTheVolumeCentreCarriesTheTreeAndChangesNoOtherBone) {
  // The flat-headed figure above, moving: its legs swing about the hips (frames 1, 2). The
  // thesis' rule roots the tree at the plate head (area 104 against 71), more than 10 % of the
  // diagonal from the volume centre in the torso; the root bone starts at that centre.
  const auto figure = test::cell_solid(
      7, 7, 23,
      [](int i, int j, int k) {
        if (k < 8) return (i == 2 || i == 4) && j == 3;
        if (k < 20) return i >= 2 && i <= 4 && j >= 2 && j <= 4;
        if (k < 22) return i == 3 && j == 3;
        return true;
      },
      {1, 1, 0.25}, 1);
  const Mesh mesh = Mesh::from_arrays(figure.V, figure.F);
  const VectorXi parts = test::labels_by_centroid(figure, [](const Eigen::Vector3d& c) {
    return c.z() > 5.49 ? 0 : c.z() > 1.99 ? 1 : c.x() < 3.5 ? 2 : 3;
  });
  const int nv = mesh.num_vertices();
  FrameMatrix frames(3, 3 * nv);
  for (int k = 0; k < 3; ++k)
    for (int v = 0; v < nv; ++v) {
      Eigen::Vector3d x = figure.V.row(v).transpose();
      if (x.z() < 2.0 - 1e-9) {  // a leg vertex: turn about its hip (y axis at z = 2)
        const double a = (x.x() < 3.5 ? 1.0 : -1.0) * 0.3 * k;
        const Eigen::Vector3d hip(x.x(), x.y(), 2.0);
        x = hip + Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()) * (x - hip);
      }
      for (int d = 0; d < 3; ++d) frames(k, 3 * v + d) = x(d);
    }
  const Eigen::Vector3d centre = solid_centroid(figure.V, figure.F);
  const double diag = mesh.bbox_diagonal();

  const LabelSkeletonResult on = skeleton_from_labels(mesh, frames, parts);  // the default
  SkeletonPipelineOptions thesis;
  thesis.rig.root_bone = false;
  const LabelSkeletonResult off = skeleton_from_labels(mesh, frames, parts, thesis);
  ASSERT_EQ(off.rig.root_bone_children.size(), 0);
  ASSERT_EQ(on.rig.root_bone_children.size(), 1);
  const int child = on.rig.root_bone_children(0);
  EXPECT_EQ(child, on.skeleton.roots[0]);
  EXPECT_EQ(on.rig.bone_parents(child), -1);
  int head_face = 0;
  while (parts(head_face) != 0) ++head_face;
  EXPECT_EQ(child, on.labels.face_labels(head_face));  // the area rule's root, the head
  EXPECT_GT(distance_to_bone(centre, on.rig.bone_heads.row(child).transpose(),
                             on.rig.bone_tails.row(child).transpose()),
            0.1 * diag);
  // The root bone: at the centre, inside, 1-5 % of the diagonal long, named "root"; the bone
  // it carries is "body".
  const Eigen::Vector3d head = on.rig.root_bone_heads.row(0).transpose();
  const Eigen::Vector3d tail = on.rig.root_bone_tails.row(0).transpose();
  EXPECT_LT((head - centre).norm(), 1e-9 * diag);
  EXPECT_GE((tail - head).norm(), 0.01 * diag - 1e-12);
  EXPECT_LE((tail - head).norm(), 0.05 * diag + 1e-12);
  MatrixX3d samples(9, 3);
  for (int i = 0; i < 9; ++i) samples.row(i) = (head + i / 8.0 * (tail - head)).transpose();
  EXPECT_TRUE((winding_numbers(mesh, samples).array().abs() >= 0.5).all());
  EXPECT_EQ(on.root_bone_samples_outside, 0);
  ASSERT_EQ(on.root_bone_names, std::vector<std::string>{"root"});
  EXPECT_EQ(on.bone_names[child], "body");
  EXPECT_EQ(off.bone_names[child], "root");
  // Its rest matrix is [y cross z, y, z, head] with y along it.
  const Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>> M(
      on.rig.root_rest_matrices.row(0).data());
  EXPECT_LT((M.block<3, 1>(0, 1) - (tail - head).normalized()).norm(), 1e-9);
  EXPECT_LT((M.block<3, 1>(0, 3) - head).norm(), 1e-12);
  const Eigen::Vector3d y = M.block<3, 1>(0, 1), z = M.block<3, 1>(0, 2);
  EXPECT_NEAR(z.dot(y), 0.0, 1e-9);
  // Every other bone, weight, transform and name exactly as without it.
  EXPECT_EQ(on.rig.num_bones, off.rig.num_bones);
  EXPECT_EQ(on.rig.weights, off.rig.weights);
  EXPECT_EQ(on.rig.transforms, off.rig.transforms);
  EXPECT_EQ(on.rig.bone_heads, off.rig.bone_heads);
  EXPECT_EQ(on.rig.bone_tails, off.rig.bone_tails);
  EXPECT_EQ(on.rig.rest_matrices, off.rig.rest_matrices);
  EXPECT_EQ(on.rig.bone_parents, off.rig.bone_parents);
  EXPECT_EQ(on.rig.error_percent, off.rig.error_percent);
  for (int s = 0; s < on.rig.num_bones; ++s)
    EXPECT_EQ(on.bone_names[s], s == child ? std::string("body") : off.bone_names[s]);
  // A skeleton without one finite volume centre per root is refused.
  KinematicSkeleton broken = on.skeleton;
  Rig rig = on.rig;
  broken.volume_centres.resize(0, 3);
  EXPECT_THROW(add_root_bones(mesh, broken, rig), InvalidInput);
  broken.volume_centres = on.skeleton.volume_centres;
  broken.volume_centres(0, 1) = NAN;
  EXPECT_THROW(add_root_bones(mesh, broken, rig), InvalidInput);
  rig.bone_parents(child) = (child + 1) % rig.num_bones;  // its root is not a root bone
  EXPECT_THROW(add_root_bones(mesh, on.skeleton, rig), InvalidInput);
}

/// A bone of a figure for the naming tests: head, tail, parent (-1: a root).
struct FigureBone {
  Eigen::Vector3d head, tail;
  int parent;
};

/// A rig of the given bones (heads, tails and parents only: what bone_names reads).
Rig figure_rig(const std::vector<FigureBone>& bones) {
  Rig rig;
  rig.num_bones = static_cast<int>(bones.size());
  rig.bone_heads.resize(rig.num_bones, 3);
  rig.bone_tails.resize(rig.num_bones, 3);
  rig.bone_parents.resize(rig.num_bones);
  for (int b = 0; b < rig.num_bones; ++b) {
    rig.bone_heads.row(b) = bones[b].head.transpose();
    rig.bone_tails.row(b) = bones[b].tail.transpose();
    rig.bone_parents(b) = bones[b].parent;
  }
  return rig;
}

/// A figure symmetric about x = 0 but for its right leg: a torso bone (0), two one-bone arms up
/// (1 left, 2 right), a two-bone left leg (3, 4: hip at z = 0, knee -0.6, end -1.8) and a
/// two-bone right leg (5, 6) with its hip, knee and end at the heights given.
Rig two_legged_figure(double right_hip, double right_knee, double right_end) {
  return figure_rig({{{0, 0, 0}, {0, 0, 1}, -1},
                     {{0.3, 0, 1}, {0.35, 0, 1.8}, 0},
                     {{-0.3, 0, 1}, {-0.35, 0, 1.8}, 0},
                     {{0.3, 0, 0}, {0.3, 0, -0.6}, 0},
                     {{0.3, 0, -0.6}, {0.3, 0, -1.8}, 3},
                     {{-0.3, 0, right_hip}, {-0.3, 0, right_knee}, 0},
                     {{-0.3, 0, right_knee}, {-0.3, 0, right_end}, 5}});
}

TEST(BoneNames, APairRisingFromTheSpinesLastBoneIsOnTheHeadNotArms) {
  // A quadruped (body along y, up z): legs hang from the root, a neck goes forward and up
  // (the spine's last bone) and a pair rises from it above its top (cat-poses' ears). The same
  // pair leaving the neck across (more across than up) stays arms, and so does the pair
  // rising from the root (not a spine's end).
  const auto body = test::cylinder(0.6, 4.0, 24, 24, true);
  const Mesh mesh = Mesh::from_arrays(body.V, body.F);
  const auto quadruped = [](const Eigen::Vector3d& ear_tail, int ear_parent) {
    const Eigen::Vector3d mirrored(-ear_tail.x(), ear_tail.y(), ear_tail.z());
    return figure_rig({{{0, -1, 0}, {0, 1, 0}, -1},                // root, the body
                       {{0, 1, 0}, {0, 1.5, 0.4}, 0},              // neck, forward and up
                       {{0.15, 1.5, 0.5}, ear_tail, ear_parent},   // ears
                       {{-0.15, 1.5, 0.5}, mirrored, ear_parent},
                       {{0.3, 0.9, 0}, {0.3, 0.9, -1.8}, 0},       // front legs
                       {{-0.3, 0.9, 0}, {-0.3, 0.9, -1.8}, 0}});
  };
  const auto names = bone_names(mesh, quadruped({0.25, 1.55, 1.0}, 1), {});
  EXPECT_EQ(names[1], "spine");
  EXPECT_EQ(names[2], "head.L");
  EXPECT_EQ(names[3], "head.R");
  EXPECT_EQ(names[4], "leg.L");
  EXPECT_EQ(names[5], "leg.R");
  EXPECT_EQ(bone_names(mesh, quadruped({1.2, 1.55, 0.6}, 1), {})[2], "arm.L");  // across
  EXPECT_EQ(bone_names(mesh, quadruped({0.25, 1.55, 0.35}, 1), {})[2], "arm.L");  // below the top
  EXPECT_EQ(bone_names(mesh, quadruped({0.25, 1.55, 1.0}, 0), {})[2], "arm.L");  // from the root
  Rig hanging = quadruped({0.25, 1.55, 1.0}, 1);  // a spine going down: its end is no head
  hanging.bone_tails.row(1) = Eigen::RowVector3d(0, 1.5, -0.4);
  EXPECT_EQ(bone_names(mesh, hanging, {})[2], "arm.L");
  // A tail on the mirror plane, raised a little at its end (cat-poses'): a tail, not a neck,
  // since the ears say where the head is; without ears its rise makes it a neck (one bone: "head").
  Rig tailed = quadruped({0.25, 1.55, 1.0}, 1);
  tailed.num_bones = 7;
  tailed.bone_heads.conservativeResize(7, 3);
  tailed.bone_tails.conservativeResize(7, 3);
  tailed.bone_parents.conservativeResize(7);
  tailed.bone_heads.row(6) = Eigen::RowVector3d(0, -1, 0);
  tailed.bone_tails.row(6) = Eigen::RowVector3d(0, -1.8, 0.1);
  tailed.bone_parents(6) = 0;
  EXPECT_EQ(bone_names(mesh, tailed, {})[6], "tail");
  tailed.bone_tails.row(2) = Eigen::RowVector3d(1.2, 1.55, 0.6);  // the pair across: arms
  tailed.bone_tails.row(3) = Eigen::RowVector3d(-1.2, 1.55, 0.6);
  EXPECT_EQ(bone_names(mesh, tailed, {})[2], "arm.L");
  EXPECT_EQ(bone_names(mesh, tailed, {})[6], "head");  // a one-bone neck: the head
}

TEST(BoneNames, TwoBoneLimbsPairWhenOnlyTheirEndsMirror) {
  // Two two-bone legs whose knees are at different heights (a limb cut by motion at its own
  // place on each side, the knees 0.6 apart, beyond the bone pairing's tolerance): the legs'
  // ends mirror, so the legs pair bone by bone, leg_1 / leg_2 .L and .R, as the arms do.
  const auto body = test::cylinder(0.6, 4.0, 24, 24, true);
  const Mesh mesh = Mesh::from_arrays(body.V, body.F);
  const auto names = bone_names(mesh, two_legged_figure(0.0, -1.2, -1.8), {});
  EXPECT_EQ(names[1], "arm.L");
  EXPECT_EQ(names[2], "arm.R");
  EXPECT_EQ(names[3], "leg_1.L");
  EXPECT_EQ(names[4], "leg_2.L");
  EXPECT_EQ(names[5], "leg_1.R");
  EXPECT_EQ(names[6], "leg_2.R");
}

TEST(BoneNames, APairOnAHeadAboveTheBodyIsNamedAfterTheHeadNotLegs) {
  // Cheburashka's shape: the root is the head (its largest part) and the body hangs below it
  // (a spine going down, legs and arms leaving it); a pair of ears leaves the head, ending
  // below the head's start (so by the end-below rule a "leg") but above the body.
  const auto body = test::cylinder(0.6, 4.0, 24, 24, true);
  const Mesh mesh = Mesh::from_arrays(body.V, body.F);
  const auto figure = [](double ear_end, double arm_end) {
    return figure_rig({{{0, 0, 1.5}, {0, 0, 1.9}, -1},         // head (root)
                       {{0, 0, 1.0}, {0, 0, -0.2}, 0},         // body, down
                       {{0.3, 0, 1.4}, {0.5, 0, ear_end}, 0},  // ears
                       {{-0.3, 0, 1.4}, {-0.5, 0, ear_end}, 0},
                       {{0.3, 0, -0.2}, {0.3, 0, -1.8}, 1},    // legs
                       {{-0.3, 0, -0.2}, {-0.3, 0, -1.8}, 1},
                       {{0.3, 0, 0.8}, {0.5, 0, arm_end}, 1},  // arms
                       {{-0.3, 0, 0.8}, {-0.5, 0, arm_end}, 1}});
  };
  const auto names = bone_names(mesh, figure(1.2, 1.1), {});
  EXPECT_EQ(names[0], "root");
  EXPECT_EQ(names[1], "spine");
  EXPECT_EQ(names[2], "head.L");
  EXPECT_EQ(names[3], "head.R");
  EXPECT_EQ(names[4], "leg.L");
  EXPECT_EQ(names[5], "leg.R");
  EXPECT_EQ(names[6], "arm.L");
  EXPECT_EQ(names[7], "arm.R");
  // A pair from the root ending below where the body starts but far above the ground (a
  // chest's arms hanging down, the mesh's lowest point at z = -2) is an arm; one reaching the
  // ground is a leg, and so is every such pair when the body leaves the root sideways (a
  // quadruped's).
  Rig chest = figure(0.6, 1.1);
  EXPECT_EQ(bone_names(mesh, chest, {})[2].rfind("arm", 0), 0u) << bone_names(mesh, chest, {})[2];
  EXPECT_EQ(bone_names(mesh, figure(-1.7, 1.1), {})[2], "leg2.L");
  Rig sideways = figure(-1.7, 1.1);
  sideways.bone_tails.row(1) = Eigen::RowVector3d(0, 1.5, 0.8);
  EXPECT_EQ(bone_names(mesh, sideways, {})[2].rfind("leg", 0), 0u) << bone_names(mesh, sideways, {})[2];
}

TEST(BoneNames, TwoBoneLimbsFromMirroredHeadsPairWithEndsFurtherApart) {
  // The right leg ending 0.3 higher than the left (its far end's centroid moves with where the
  // motion cut it): beyond the pairing tolerance (5 % of the diagonal, 0.22) but within twice
  // it. The legs start at mirrored heads, so they still pair; started 0.4 apart as well, they
  // do not.
  const auto body = test::cylinder(0.6, 4.0, 24, 24, true);
  const Mesh mesh = Mesh::from_arrays(body.V, body.F);
  for (const double right_hip : {0.0, 0.4}) {
    SCOPED_TRACE(right_hip);
    const auto names = bone_names(mesh, two_legged_figure(right_hip, -1.0, -1.5), {});
    EXPECT_EQ(names[1], "arm.L");
    if (right_hip == 0.0) {
      EXPECT_EQ(names[3], "leg_1.L");
      EXPECT_EQ(names[6], "leg_2.R");
    } else {
      EXPECT_EQ(names[3].find(".L"), std::string::npos) << names[3];
      EXPECT_EQ(names[6].find(".R"), std::string::npos) << names[6];
    }
  }
}

/// The two_legged_figure's torso and arms with a left leg and a right leg given as chains of
/// joint heights (x = 0.3 and -0.3; the legs' first heads and last tails mirror), mirrored
/// left to right when `flip` (x -> -x).
Rig legs_cut_at(const std::vector<double>& left, const std::vector<double>& right, bool flip) {
  const double x = flip ? -1.0 : 1.0;
  std::vector<FigureBone> bones = {{{0, 0, 0}, {0, 0, 1}, -1},
                                   {{0.3 * x, 0, 1}, {0.35 * x, 0, 1.8}, 0},
                                   {{-0.3 * x, 0, 1}, {-0.35 * x, 0, 1.8}, 0}};
  for (const auto& [joints, at] : {std::pair{left, 0.3 * x}, std::pair{right, -0.3 * x}})
    for (std::size_t i = 0; i + 1 < joints.size(); ++i)
      bones.push_back({{at, 0, joints[i]}, {at, 0, joints[i + 1]},
                       i ? static_cast<int>(bones.size()) - 1 : 0});
  return figure_rig(bones);
}

TEST(BoneNames, LegsCutAtDifferentPlacesOnEachSideAreOneMirroredLimb) {
  // Crane's legs: the motion cut each leg at its own places, so only some bones pair (here
  // the shins, 1.0 to 1.8 down; the left hip piece and thigh, 0 to 0.3 and 0.3 to 1.0, mirror
  // neither the right thigh, 0 to 1.0, within 5 % of the diagonal). Both legs are one mirrored
  // limb: every bone has its side (an unpaired one too), the limb reaches the ground (a leg),
  // and the numbers are aligned: the right thigh takes the number of the left bone its
  // mirrored midpoint is nearest (the thigh's, 2, not the hip piece's), so the shins share 3.
  const auto body = test::cylinder(0.6, 4.0, 24, 24, true);
  const Mesh mesh = Mesh::from_arrays(body.V, body.F);
  for (const bool flip : {false, true}) {
    SCOPED_TRACE(flip);
    const std::string l = flip ? ".R" : ".L", r = flip ? ".L" : ".R";
    const auto names = bone_names(mesh, legs_cut_at({0, -0.3, -1.0, -1.8}, {0, -1.0, -1.8}, flip), {});
    EXPECT_EQ(names[1], "arm" + l);
    EXPECT_EQ(names[3], "leg_1" + l);
    EXPECT_EQ(names[4], "leg_2" + l);
    EXPECT_EQ(names[5], "leg_3" + l);
    EXPECT_EQ(names[6], "leg_2" + r);
    EXPECT_EQ(names[7], "leg_3" + r);
  }
  // A short bone between two pairs (crane's wings: the first bones and the last pair): the
  // side with it numbers it, the other skips its number.
  const auto middle = bone_names(mesh, legs_cut_at({0, -0.6, -0.7, -1.8}, {0, -0.6, -1.8}, false), {});
  EXPECT_EQ(middle[3], "leg_1.L");
  EXPECT_EQ(middle[4], "leg_2.L");
  EXPECT_EQ(middle[5], "leg_3.L");
  EXPECT_EQ(middle[6], "leg_1.R");
  EXPECT_EQ(middle[7], "leg_3.R");
  // No bone pairs but the ends mirror: still one limb, the end bones share the last number.
  const auto ends = bone_names(mesh, legs_cut_at({0, -0.3, -1.8}, {0, -1.2, -1.5, -1.8}, false), {});
  EXPECT_EQ(ends[3], "leg_1.L");
  EXPECT_EQ(ends[4], "leg_3.L");
  EXPECT_EQ(ends[5], "leg_1.R");
  EXPECT_EQ(ends[6], "leg_2.R");
  EXPECT_EQ(ends[7], "leg_3.R");
  // The right leg's end 0.6 higher (more than twice the tolerance) and nothing paired: no limb.
  const auto apart = bone_names(mesh, legs_cut_at({0, -0.3, -1.8}, {0, -0.7, -1.2}, false), {});
  for (int s = 3; s < 7; ++s) EXPECT_EQ(apart[s].find('.'), std::string::npos) << apart[s];
}

TEST(BoneNames, NoMirrorPlaneNoSuffixes) {
  // A wall with a bar along one edge has no mirror plane: no .L / .R.
  const auto solid = test::cell_solid(
      3, 2, 3, [](int i, int j, int k) { return i == 0 || (j == 0 && k == 0); }, {1, 1, 1}, 2);
  const Mesh mesh = Mesh::from_arrays(solid.V, solid.F);
  Eigen::Vector3d n;
  double d;
  EXPECT_FALSE(mirror_plane(mesh, n, d));
}

TEST(BoneNames, WithoutSymmetryTheTreeAndRestPoseNameSpineLegsArmsAndHead) {
  // A dancer's shape with no mirror plane (a wall with a bar, z -2..2, up z) and an asymmetric
  // rig: a chest (1) whose end branches into a neck and head (2, 3), a bent two-bone arm (4, 5)
  // and a one-bone arm (6); two two-bone legs down to the ground (7, 8 and 9, 10). No pair, so
  // no .L / .R; the tree and the rest pose still say which chain is which.
  const auto solid = test::translated(
      test::cell_solid(3, 2, 3, [](int i, int j, int k) { return i == 0 || (j == 0 && k == 0); },
                       {0.5, 0.5, 4.0 / 3.0}, 2),
      {-0.75, -0.5, -2.0});
  const Mesh mesh = Mesh::from_arrays(solid.V, solid.F);
  Eigen::Vector3d n;
  double d;
  ASSERT_FALSE(mirror_plane(mesh, n, d));
  const auto dancer = [](const Eigen::Vector3d& head_tail) {
    return figure_rig({{{0, 0, 0}, {0, 0, 0.6}, -1},           // body (root)
                       {{0, 0, 0.6}, {0.05, 0, 1.0}, 0},       // chest
                       {{0.05, 0, 1.0}, {0.1, 0, 1.3}, 1},     // neck
                       {{0.1, 0, 1.3}, head_tail, 2},          // head
                       {{0.2, 0, 1.0}, {0.8, 0, 0.8}, 1},      // arm, bent down
                       {{0.8, 0, 0.8}, {1.0, 0, 0.3}, 4},
                       {{-0.2, 0, 1.0}, {-0.5, 0.3, 0.6}, 1},  // arm
                       {{0.2, 0, 0}, {0.3, 0, -1.0}, 0},       // legs
                       {{0.3, 0, -1.0}, {0.3, 0, -1.95}, 7},
                       {{-0.2, 0, 0}, {-0.6, 0, -0.9}, 0},
                       {{-0.6, 0, -0.9}, {-0.5, 0.2, -1.9}, 9}});
  };
  const std::vector<std::string> expected = {"root",  "spine", "neck_1", "head",  "arm_1", "arm_2",
                                             "arm2",  "leg_1", "leg_2", "leg2_1", "leg2_2"};
  EXPECT_EQ(bone_names(mesh, dancer({0.1, 0, 1.7}), {}), expected);
  // The head bent down below the chest's end: no chain rises above it, so no neck (all arms).
  const auto bent = bone_names(mesh, dancer({0.4, 0, 0.9}), {});
  EXPECT_EQ(bent[2].rfind("arm", 0), 0u) << bent[2];
  EXPECT_EQ(bent[3].rfind("arm", 0), 0u) << bent[3];
  // With up = x nothing reaches the ground below its start and the chest's end is no higher
  // than its chains': the root's chains are "limb" (nothing tells them apart), none a leg.
  BoneNameOptions sideways;
  sideways.up_axis = 0;
  for (const auto& name : bone_names(mesh, dancer({0.1, 0, 1.7}), sideways))
    EXPECT_EQ(name.rfind("leg", 0), std::string::npos) << name;
}

}  // namespace
