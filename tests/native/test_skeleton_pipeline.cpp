// The skeleton pipeline (skeleton_pipeline.h: merge, cut by motion, merge, skeleton, rig) on
// procedural animations whose joints are known: what it finds, that it is the stages called in
// order, and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "meshseg/errors.h"
#include "meshseg/skeleton_pipeline.h"
#include "procedural_animations.h"

namespace {

using namespace meshseg;

TEST(SkeletonPipeline, BendingTubeHasOneJointAtTheBendAndARigWithinHalfAPercent) {
  const auto a = test::bending_tube({0.0, 0.3, 0.6, 0.9, 1.2});
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  const SkeletonPipelineResult r = skeleton_pipeline(mesh, a.frames, a.face_labels, a.loops);
  EXPECT_EQ(r.labels.num_segments, 2);
  EXPECT_EQ(r.num_motion_cuts, 0);  // each half is rigid
  EXPECT_TRUE(r.motion_loops.empty());
  ASSERT_EQ(r.skeleton.num_joints, 1);
  EXPECT_LT(r.skeleton.C.row(0).norm(), 1e-9);  // the joint ring's centroid: the origin
  EXPECT_EQ(r.rig.num_bones, 2);
  EXPECT_LT(r.rig.error_percent, 0.5);
  EXPECT_TRUE(r.rig.articulated);
  ASSERT_EQ(r.seconds.size(), 4u);
  const char* stages[] = {"merge", "split", "skeleton", "rig"};
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(r.seconds[i].first, stages[i]);
    EXPECT_GE(r.seconds[i].second, 0.0);
  }
}

TEST(SkeletonPipeline, OverSegmentedFigureIsMergedToItsParts) {
  // The figure's torso in a lower and an upper half that move as one, and a one-face sliver on
  // top of the head: the pipeline merges both away and keeps the five true joints, exactly
  // (their rings are rigid).
  const auto a = test::articulated_figure(6);
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  VectorXi labels = a.face_labels;
  int top = 0;
  for (int f = 0; f < labels.size(); ++f) {
    const double z = (a.mesh.V(a.mesh.F(f, 0), 2) + a.mesh.V(a.mesh.F(f, 1), 2) +
                      a.mesh.V(a.mesh.F(f, 2), 2)) / 3;
    if (labels(f) == 0 && z < 3.5) labels(f) = 6;
    if (labels(f) == 5 && a.mesh.V.row(a.mesh.F(f, 0)).z() + 1e-9 > a.mesh.V.row(a.mesh.F(top, 0)).z())
      top = f;
  }
  labels(top) = 7;
  const std::vector<VertexPath> loops = test::label_boundary_loops(a.mesh, labels);
  const SkeletonPipelineResult r = skeleton_pipeline(mesh, a.frames, labels, loops);
  EXPECT_EQ(r.labels.num_segments, 6);
  ASSERT_EQ(r.skeleton.num_joints, 5);
  for (const auto& joint : a.joints) EXPECT_LT(test::nearest_joint(r.skeleton, joint), 1e-9);
  ASSERT_EQ(r.skeleton.roots.size(), 1u);
  EXPECT_EQ(r.skeleton.roots[0], 0);  // the torso, the largest segment
  for (int s = 1; s < 6; ++s) EXPECT_EQ(r.skeleton.segment_parent(s), 0);
  EXPECT_LT(r.rig.error_percent, 1.0);
  EXPECT_TRUE(r.rig.articulated);
  // The loops that no longer separate two segments are reported, not turned into joints.
  int dropped = 0;
  for (const auto& w : r.skeleton.unjointed_loops) dropped += w.find("separates no two") != std::string::npos;
  EXPECT_EQ(dropped, static_cast<int>(loops.size()) - 5);
  // Without the rigid merge the torso stays in two (the sliver still goes).
  SkeletonPipelineOptions keep;
  keep.merge.rigid_tolerance = 0;
  EXPECT_EQ(skeleton_pipeline(mesh, a.frames, labels, loops, keep).labels.num_segments, 7);
}

TEST(SkeletonPipeline, SmoothChainWithoutBoundariesGetsBothJointsByMotion) {
  // One segment, no crease, two joints that bend and twist: both are found by motion cuts, and
  // the rig of the cut segmentation reproduces the motion where one rigid part cannot.
  const auto a = test::smooth_chain({-0.7, 0.7}, {{0, 0}, {0.5, 0.3}, {-0.4, 0.8}, {0.7, -0.5}, {0.2, 0.6}},
                                    {{0, 0}, {0.3, -0.4}, {0.6, 0.2}, {-0.2, 0.7}, {0, 0}});
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  const double diagonal = mesh.bbox_diagonal();
  const SkeletonPipelineResult r = skeleton_pipeline(mesh, a.frames, a.face_labels, {});
  EXPECT_EQ(r.num_motion_cuts, 2);
  EXPECT_EQ(r.motion_loops.size(), 2u);
  EXPECT_EQ(r.labels.num_segments, 3);
  ASSERT_EQ(r.skeleton.num_joints, 2);
  for (const auto& joint : a.joints)
    EXPECT_LT(test::nearest_joint(r.skeleton, joint), 0.05 * diagonal);
  EXPECT_LT(r.rig.error_percent, 1.0);
  EXPECT_TRUE(r.rig.articulated);
  // One segment, one rigid motion: several times the error, and not articulated.
  const Labels one = merge_segments(mesh, a.frames, a.face_labels);
  const KinematicSkeleton s1 = kinematic_skeleton(mesh, a.frames, one.face_labels, {});
  const Rig rigid = fit_rig(mesh, a.frames, s1, one);
  EXPECT_GT(rigid.error_percent, 3 * r.rig.error_percent);
  EXPECT_FALSE(rigid.articulated);
}

TEST(SkeletonPipeline, IsTheStagesCalledInOrder) {
  const auto a = test::smooth_chain({0.0}, {{0.0}, {0.4}, {0.8}, {0.2}, {-0.6}},
                                    {{0.0}, {0.5}, {-0.3}, {0.9}, {0.4}});
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  SkeletonPipelineOptions options;
  options.rig.blend_width = 0.05;
  options.rig.refine_weights = false;
  const SkeletonPipelineResult r = skeleton_pipeline(mesh, a.frames, a.face_labels, {}, options);
  Labels labels = merge_segments(mesh, a.frames, a.face_labels, options.merge);
  const SegmentSplit split = split_nonrigid_segments(mesh, a.frames, labels.face_labels, options.merge);
  ASSERT_EQ(split.num_splits, 1);
  labels = merge_segments(mesh, a.frames, split.labels.face_labels, options.merge);
  const KinematicSkeleton s = kinematic_skeleton(mesh, a.frames, labels.face_labels, split.loops);
  Rig rig = fit_rig(mesh, a.frames, s, labels, options.rig);
  refine_rig(mesh, a.frames, labels, rig, options.refinement);
  measure_rig(mesh, a.frames, labels, options.rig, rig);
  const BonePlacement placed = place_bones_inside(mesh, rig);
  EXPECT_EQ(r.bone_placement.outside_after, placed.outside_after);
  EXPECT_EQ(r.root_bone_samples_outside, add_root_bones(mesh, s, rig));
  EXPECT_EQ(r.bone_names, bone_names(mesh, rig, options.names));
  EXPECT_EQ(r.root_bone_names, root_bone_names(rig));
  EXPECT_EQ(r.rig.root_bone_heads, rig.root_bone_heads);
  EXPECT_EQ(r.rig.root_bone_tails, rig.root_bone_tails);
  EXPECT_EQ(r.rig.root_rest_matrices, rig.root_rest_matrices);
  EXPECT_EQ(r.labels.face_labels, labels.face_labels);
  EXPECT_EQ(r.motion_loops, split.loops);
  EXPECT_EQ(r.skeleton.C, s.C);
  EXPECT_EQ(r.rig.weights, rig.weights);
  EXPECT_EQ(r.rig.transforms, rig.transforms);
  EXPECT_EQ(r.rig.rest_matrices, rig.rest_matrices);
  EXPECT_EQ(r.rig.error_percent, rig.error_percent);
  EXPECT_LT(r.rig.error_percent, 1.0);
  // Without the refinement, fit_rig's rig as it is.
  options.refine_rig = false;
  const Rig plain = fit_rig(mesh, a.frames, s, labels, options.rig);
  const SkeletonPipelineResult unrefined = skeleton_pipeline(mesh, a.frames, a.face_labels, {}, options);
  EXPECT_EQ(unrefined.rig.weights, plain.weights);
  EXPECT_EQ(unrefined.rig.transforms, plain.transforms);
  EXPECT_EQ(unrefined.rig.error_percent, plain.error_percent);
}

TEST(SkeletonPipeline, BadInputIsRefused) {
  const auto a = test::bending_tube({0.0, 0.5});
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  SkeletonPipelineOptions bad;
  bad.merge.rigid_tolerance = -0.1;
  EXPECT_THROW(skeleton_pipeline(mesh, a.frames, a.face_labels, a.loops, bad), InvalidInput);
  bad = {};
  bad.rig.blend_width = 0;
  EXPECT_THROW(skeleton_pipeline(mesh, a.frames, a.face_labels, a.loops, bad), InvalidInput);
  EXPECT_THROW(skeleton_pipeline(mesh, a.frames, a.face_labels.head(7), a.loops), InvalidInput);
  EXPECT_THROW(skeleton_pipeline(mesh, a.frames.leftCols(12), a.face_labels, a.loops), InvalidInput);
  EXPECT_THROW(skeleton_pipeline(mesh, a.frames, a.face_labels, {{0, 1, 100000}}), InvalidInput);
}

}  // namespace
