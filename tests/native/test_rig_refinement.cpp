// The rig refinement (rig_refinement.h) on procedural animations skinned to known joints:
// weights a game engine takes, bones that rotate about their joints, a smaller error than the
// segmentation's rig, and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "meshseg/errors.h"
#include "meshseg/rig_refinement.h"
#include "meshseg/skeleton_from_labels.h"
#include "meshseg/skeleton_pipeline.h"
#include "procedural_animations.h"

namespace {

using namespace meshseg;

/// Mean over frames and child bones of |T_parent(head) - T_child(head)|.
double mean_joint_gap(const Rig& rig) {
  double sum = 0.0;
  int count = 0;
  for (int k = 0; k < rig.transforms.rows(); ++k)
    for (int b = 0; b < rig.num_bones; ++b) {
      const int p = rig.bone_parents(b);
      if (p < 0) continue;
      const Eigen::Vector3d h = rig.bone_heads.row(b).transpose();
      const auto moved = [&](int s) {
        const double* m = rig.transforms.row(k).data() + 12 * s;
        const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(m);
        return Eigen::Vector3d(R * h + Eigen::Vector3d(m[9], m[10], m[11]));
      };
      sum += (moved(p) - moved(b)).norm();
      ++count;
    }
  return count ? sum / count : 0.0;
}

/// A two-joint smooth chain cut at its joints (z = -0.7 and 0.7): the true parts, blended by
/// linear blend skinning over 0.3 on each side of a joint, bending and twisting.
test::Animation cut_chain() {
  test::Animation a = test::smooth_chain(
      {-0.7, 0.7}, {{0, 0}, {0.5, 0.3}, {-0.4, 0.8}, {0.7, -0.5}, {0.2, 0.6}, {0.9, 0.9}},
      {{0, 0}, {0.3, -0.4}, {0.6, 0.2}, {-0.2, 0.7}, {0, 0}, {0.4, 0.4}}, 0.3);
  a.face_labels = test::labels_by_centroid(
      a.mesh, [](const Eigen::Vector3d& c) { return c.z() < -0.7 ? 0 : c.z() < 0.7 ? 1 : 2; });
  a.loops = test::label_boundary_loops(a.mesh, a.face_labels);
  return a;
}

TEST(RigRefinement, KeepsTheJointsAndUsesAtMostFourWeightsWhileLoweringTheError) {
  const test::Animation a = cut_chain();
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  const double diagonal = mesh.bbox_diagonal();
  SkeletonPipelineOptions plain;
  plain.refine_rig = false;
  const SkeletonPipelineResult before = skeleton_pipeline(mesh, a.frames, a.face_labels, a.loops, plain);
  const SkeletonPipelineResult after = skeleton_pipeline(mesh, a.frames, a.face_labels, a.loops);
  ASSERT_EQ(after.rig.num_bones, 3);
  ASSERT_EQ(before.rig.num_bones, 3);
  EXPECT_TRUE(after.rig_refined);
  EXPECT_FALSE(before.rig_refined);
  // Refined: the heads stay where the parents take them (within 0.5% of the diagonal), and the
  // blend is reproduced better.
  EXPECT_LT(mean_joint_gap(after.rig), 0.005 * diagonal);
  EXPECT_LT(after.rig.error_percent, 0.5 * before.rig.error_percent);
  EXPECT_LT(after.rig.max_error_percent, before.rig.max_error_percent);
  EXPECT_LT(after.rig.error_percent, 0.3);
  EXPECT_TRUE(after.rig.articulated);
  const MatrixXdRow& W = after.rig.weights;
  int blended = 0;
  for (int v = 0; v < W.rows(); ++v) {
    EXPECT_GE(W.row(v).minCoeff(), 0.0) << "vertex " << v;
    EXPECT_NEAR(W.row(v).sum(), 1.0, 1e-12) << "vertex " << v;
    EXPECT_LE((W.row(v).array() > 0).count(), 4) << "vertex " << v;
    blended += (W.row(v).array() > 0).count() > 1;
  }
  EXPECT_GT(blended, 0);
  // The hierarchy is fit_rig's; the heads moved to the true joints (z = -0.7, 0.7 on the
  // axis), at least as close as the boundary centroids were, and the rest matrices with them.
  EXPECT_EQ(after.rig.bone_parents, before.rig.bone_parents);
  for (int b = 0; b < 3; ++b) {
    if (after.rig.bone_parents(b) < 0) continue;
    const Eigen::Vector3d head = after.rig.bone_heads.row(b).transpose();
    const double truth = head.z() < 0 ? -0.7 : 0.7;
    EXPECT_LT((head - Eigen::Vector3d(0, 0, truth)).norm(), 0.02 * diagonal) << "bone " << b;
    const Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>> M(
        after.rig.rest_matrices.row(b).data());
    EXPECT_LT((M.block<3, 1>(0, 3) - head).norm(), 1e-12);
    const Eigen::Vector3d y = (after.rig.bone_tails.row(b) - after.rig.bone_heads.row(b)).transpose();
    EXPECT_LT((M.block<3, 1>(0, 1) - y.normalized()).norm(), 1e-12);
    EXPECT_NEAR((M.topLeftCorner<3, 3>().determinant()), 1.0, 1e-9);
  }
}

TEST(RigRefinement, WeightsAreSmoothAlongTheTube) {
  // Neighbouring vertices' weights differ little: no vertex jumps to another bone.
  const test::Animation a = cut_chain();
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  const MatrixXdRow& W = skeleton_pipeline(mesh, a.frames, a.face_labels, a.loops).rig.weights;
  const auto& off = mesh.adjacency_offsets();
  const auto& tgt = mesh.adjacency_targets();
  double worst = 0.0;
  for (int v = 0; v < W.rows(); ++v)
    for (int e = off[v]; e < off[v + 1]; ++e)
      worst = std::max(worst, (W.row(v) - W.row(tgt[e])).cwiseAbs().maxCoeff());
  EXPECT_LT(worst, 0.5);
}

TEST(RigRefinement, OneInfluenceGivesRigidParts) {
  const test::Animation a = cut_chain();
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  SkeletonPipelineOptions plain;
  plain.refine_rig = false;
  const SkeletonPipelineResult r = skeleton_pipeline(mesh, a.frames, a.face_labels, a.loops, plain);
  Rig rig = r.rig;
  RigRefinementOptions one;
  one.max_influences = 1;
  refine_rig(mesh, a.frames, r.labels, rig, one);
  for (int v = 0; v < rig.weights.rows(); ++v)
    EXPECT_EQ((rig.weights.row(v).array() > 0).count(), 1) << "vertex " << v;
  EXPECT_LT(mean_joint_gap(rig), 0.005 * mesh.bbox_diagonal());
}

TEST(RigRefinement, RejectsBadOptionsAndAMismatchedRig) {
  const test::Animation a = cut_chain();
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  SkeletonPipelineOptions plain;
  plain.refine_rig = false;
  const SkeletonPipelineResult r = skeleton_pipeline(mesh, a.frames, a.face_labels, a.loops, plain);
  Rig rig = r.rig;
  RigRefinementOptions bad;
  bad.max_influences = 5;
  EXPECT_THROW(refine_rig(mesh, a.frames, r.labels, rig, bad), InvalidInput);
  bad.max_influences = 0;
  EXPECT_THROW(refine_rig(mesh, a.frames, r.labels, rig, bad), InvalidInput);
  bad = {};
  bad.iterations = -1;
  EXPECT_THROW(refine_rig(mesh, a.frames, r.labels, rig, bad), InvalidInput);
  EXPECT_THROW(refine_rig(mesh, a.frames.topRows(2), r.labels, rig), InvalidInput);
  Rig cyclic = r.rig;
  for (int b = 0; b < 3; ++b) cyclic.bone_parents(b) = (b + 1) % 3;
  EXPECT_THROW(refine_rig(mesh, a.frames, r.labels, cyclic), InvalidInput);
  // No iteration: the rig as it was.
  bad = {};
  bad.iterations = 0;
  refine_rig(mesh, a.frames, r.labels, rig, bad);
  EXPECT_EQ(rig.weights, r.rig.weights);
  EXPECT_EQ(rig.transforms, r.rig.transforms);
}

TEST(RigRefinement, ReleasesAJointTheMotionDoesNotSupport) {
  // The chain cut once, at z = 0 between its joints: each segment bends inside, and the two
  // segments' motions agree on no point. Held, the joint costs accuracy; released it does not.
  const test::Animation a = cut_chain();
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  const VectorXi halves = test::labels_by_centroid(
      a.mesh, [](const Eigen::Vector3d& c) { return c.z() < 0 ? 0 : 1; });
  SkeletonPipelineOptions plain;
  plain.refine_rig = false;
  const LabelSkeletonResult r = skeleton_from_labels(mesh, a.frames, halves, plain);
  ASSERT_EQ(r.rig.num_bones, 2);
  RigRefinementOptions hold, release;
  release.release_gap = 0.015;
  Rig held = r.rig, released = r.rig;
  refine_rig(mesh, a.frames, r.labels, held, hold);
  refine_rig(mesh, a.frames, r.labels, released, release);
  measure_rig(mesh, a.frames, r.labels, plain.rig, held);
  measure_rig(mesh, a.frames, r.labels, plain.rig, released);
  EXPECT_LT(mean_joint_gap(held), 0.006 * mesh.bbox_diagonal());
  EXPECT_GT(mean_joint_gap(released), 0.015 * mesh.bbox_diagonal());
  EXPECT_LT(released.error_percent, held.error_percent);
  // The pipeline's rig stage keeps the better of the two.
  const LabelSkeletonResult piped = skeleton_from_labels(mesh, a.frames, halves);
  EXPECT_LE(piped.rig.error_percent, released.error_percent + 1e-9);
  // On the true parts every joint holds: release_gap changes nothing there.
  const LabelSkeletonResult parts = skeleton_from_labels(mesh, a.frames, a.face_labels, plain);
  Rig true_held = parts.rig, true_released = parts.rig;
  refine_rig(mesh, a.frames, parts.labels, true_held, hold);
  refine_rig(mesh, a.frames, parts.labels, true_released, release);
  EXPECT_EQ(true_held.transforms, true_released.transforms);
  release.release_gap = -1;
  EXPECT_THROW(refine_rig(mesh, a.frames, parts.labels, true_released, release), InvalidInput);
}

/// A smooth_chain animation cut at z = 0: fit_rig's rig of the two halves, and that rig
/// refined (refine_rig) and measured.
struct TwoHalves {
  Mesh mesh;
  LabelSkeletonResult unrefined;
  Rig refined;
};

TwoHalves refined_halves(const test::Animation& a) {
  TwoHalves out{Mesh::from_arrays(a.mesh.V, a.mesh.F), {}, {}};
  const VectorXi halves = test::labels_by_centroid(
      a.mesh, [](const Eigen::Vector3d& c) { return c.z() < 0 ? 0 : 1; });
  SkeletonPipelineOptions plain;
  plain.refine_rig = false;
  out.unrefined = skeleton_from_labels(out.mesh, a.frames, halves, plain);
  out.refined = out.unrefined.rig;
  refine_rig(out.mesh, a.frames, out.unrefined.labels, out.refined);
  measure_rig(out.mesh, a.frames, out.unrefined.labels, plain.rig, out.refined);
  return out;
}

/// Two parts skinned with a smoothstep blend over `band` on each side of the joint (z = 0),
/// segmented at the joint: the refined weights must be the blend that made the frames.
void expect_the_known_blend(int rings) {
  const double band = 0.4;
  const test::Animation a = test::smooth_chain(
      {0.0}, {{0}, {0.6}, {-0.5}, {0.9}, {0.3}, {-0.8}}, {{0}, {0.4}, {-0.3}, {0.2}, {0.7}, {0}},
      band, rings);
  const TwoHalves fit = refined_halves(a);
  const Mesh& mesh = fit.mesh;
  const LabelSkeletonResult& r = fit.unrefined;
  const Rig& rig = fit.refined;
  ASSERT_EQ(r.rig.num_bones, 2);
  int upper = -1;  // the bone of the part above the joint
  for (int v = 0; v < mesh.num_vertices() && upper < 0; ++v)
    if (a.mesh.V(v, 2) > 1.5) upper = r.labels.vertex_labels(v);
  ASSERT_GE(upper, 0);
  const auto smooth = [](double x) {
    x = std::clamp(x, 0.0, 1.0);
    return x * x * (3.0 - 2.0 * x);
  };
  double sum = 0.0, worst = 0.0;
  int in_band = 0;
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const double z = a.mesh.V(v, 2);
    const double truth = smooth((z + band) / (2 * band));
    const double d = std::abs(rig.weights(v, upper) - truth);
    worst = std::max(worst, d);
    if (std::abs(z) < band) sum += d, ++in_band;
  }
  ASSERT_GT(in_band, 0);
  EXPECT_LT(sum / in_band, 0.01) << "mean |w - blend| in the band";
  EXPECT_LT(worst, 0.03);
  EXPECT_LT(rig.error_percent, 0.02);
  EXPECT_LT(mean_joint_gap(rig), 0.005 * mesh.bbox_diagonal());
  const int child = rig.bone_parents(0) >= 0 ? 0 : 1;  // its head is the joint
  const Eigen::Vector3d head = rig.bone_heads.row(child).transpose();
  EXPECT_LT(head.norm(), 0.005 * mesh.bbox_diagonal()) << "joint at the true one (origin)";
}

TEST(RigRefinement, RecoversTheKnownBlendOfATwoBoneBend) { expect_the_known_blend(48); }

TEST(RigRefinement, RecoversTheBlendOnAMeshWhoseTransformFitsSeeASubset) {
  // 24 x 601 rings: more vertices than the transform fits take (about 12,000), so they see a
  // spread subset; the weights (every vertex) and the error (every vertex) must not suffer.
  expect_the_known_blend(600);
}

TEST(RigRefinement, LongSequencesFitEveryFrameNotOnlyTheUpdatedOnes) {
  // 150 frames, more than the rounds update (a spread subset): a smooth bend, and every 7th
  // frame a sharp other pose (bent back, twisted), most of them outside the subset. Every
  // frame's transforms must follow its pose: each frame's error stays small, the joint holds.
  const int K = 150;
  std::vector<std::vector<double>> bend(K), twist(K);
  for (int k = 0; k < K; ++k) {
    const bool odd_pose = k % 7 == 3;
    bend[k] = {odd_pose ? -1.1 : 0.8 * std::sin(0.05 * k)};
    twist[k] = {odd_pose ? 0.9 : 0.2 * std::cos(0.03 * k)};
  }
  const test::Animation a = test::smooth_chain({0.0}, bend, twist, 0.4);
  const TwoHalves fit = refined_halves(a);
  const Mesh& mesh = fit.mesh;
  const LabelSkeletonResult& r = fit.unrefined;
  const Rig& rig = fit.refined;
  ASSERT_EQ(r.rig.num_bones, 2);
  ASSERT_EQ(rig.transforms.rows(), K);
  ASSERT_EQ(rig.frame_error_percent.size(), K);
  EXPECT_LT(rig.error_percent, 0.5 * r.rig.error_percent);
  for (int k = 0; k < K; ++k)
    EXPECT_LT(rig.frame_error_percent(k), 0.05) << "frame " << k;
  EXPECT_LT(mean_joint_gap(rig), 0.005 * mesh.bbox_diagonal());
}

}  // namespace

namespace {

/// Six true parts (joints z = -1.4, -0.7, 0, 0.7, 1.4) in six poses, bent and twisted at every
/// joint, blended over `blend` about each joint.
test::Animation five_part_chain(double blend) {
  return test::smooth_chain(
      {-1.4, -0.7, 0.0, 0.7, 1.4},
      {{0, 0, 0, 0, 0}, {0.5, 0.4, 0.6, 0.4, -0.5}, {-0.4, 0.6, -0.7, 0.6, 0.5},
       {0.7, -0.5, 0.5, -0.6, 0.3}, {0.2, 0.7, -0.6, 0.5, -0.6}, {-0.6, -0.4, 0.7, 0.8, 0.4}},
      {{0, 0, 0, 0, 0}, {0.3, 0.2, 0.5, -0.4, 0.2}, {0.6, -0.3, -0.4, 0.2, 0.3},
       {-0.2, 0.4, 0.6, 0.7, -0.3}, {0.4, 0.2, -0.5, 0, 0.5}, {0, 0.3, 0.3, 0.4, 0.2}},
      blend);
}

/// five_part_chain's faces in five segments: the middle one (0) spans the joint at z = 0.
VectorXi five_segments(const test::TriangleMesh& mesh) {
  return test::labels_by_centroid(mesh, [](const Eigen::Vector3d& c) {
    return c.z() < -1.4 ? 1 : c.z() < -0.7 ? 2 : c.z() < 0.7 ? 0 : c.z() < 1.4 ? 3 : 4;
  });
}

TEST(RigRefinement, APartThatIsNotRigidDoesNotDragTheChainHangingFromIt) {
  // Six true parts (joints z = -1.4, -0.7, 0, 0.7, 1.4), segmented in five: the middle segment
  // bends at z = 0 inside (not rigid), two-bone chains hang from it at true joints. Held
  // with each bone fitted to its own vertices first, the ends follow wherever the middle's
  // compromise motion takes their joints; pulled by the chains below it (chain_error), the
  // middle carries them, the joints still held.
  const test::Animation a = five_part_chain(0.15);
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  const double diagonal = mesh.bbox_diagonal();
  const VectorXi segments = five_segments(a.mesh);
  SkeletonPipelineOptions plain;
  plain.refine_rig = false;
  const LabelSkeletonResult r = skeleton_from_labels(mesh, a.frames, segments, plain);
  ASSERT_EQ(r.rig.num_bones, 5);
  RigRefinementOptions unpulled;
  unpulled.chain_error = 0.0;
  Rig dragged = r.rig, pulled = r.rig;
  refine_rig(mesh, a.frames, r.labels, dragged, unpulled);
  refine_rig(mesh, a.frames, r.labels, pulled);
  measure_rig(mesh, a.frames, r.labels, plain.rig, dragged);
  measure_rig(mesh, a.frames, r.labels, plain.rig, pulled);
  ASSERT_GT(dragged.error_percent, 100 * RigRefinementOptions{}.chain_error);
  EXPECT_LT(pulled.error_percent, 0.9 * dragged.error_percent);
  EXPECT_LT(pulled.max_error_percent, 0.9 * dragged.max_error_percent);
  EXPECT_LT(mean_joint_gap(pulled), 0.005 * diagonal);
  // The pipeline's rig stage keeps the chain, every joint held (it used to refine again with
  // the joints released: RMS 1.16% of the diagonal, gap 1.67%; held alone 1.35%, pulled 1.11).
  const LabelSkeletonResult piped = skeleton_from_labels(mesh, a.frames, segments);
  EXPECT_TRUE(piped.rig_refined);
  EXPECT_LT(mean_joint_gap(piped.rig), 0.005 * diagonal);
  EXPECT_LE(piped.rig.error_percent, pulled.error_percent + 1e-9);
  EXPECT_LT(piped.rig.error_percent, 1.15);
  RigRefinementOptions bad;
  bad.chain_error = -1;
  EXPECT_THROW(refine_rig(mesh, a.frames, r.labels, pulled, bad), InvalidInput);
}

TEST(RigRefinement, FewFramesRunTheHeldRoundsAgainWithStifferJointsAndKeepTheBetter) {
  // Six poses (the rounds run 5 times over) of the five-segment chain above, blended over 0.5:
  // the held rounds run once with the joint springs at 0.1, then again from the free rounds'
  // state at second_joint_weight, and the state of least error is kept: here the second run's
  // (RMS 0.895% of the diagonal against 0.926). With 36 frames (more than 30) there is no
  // second run.
  const test::Animation a = five_part_chain(0.5);
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  const VectorXi segments = five_segments(a.mesh);
  SkeletonPipelineOptions plain;
  plain.refine_rig = false;
  const auto refined = [&](const Eigen::Ref<const FrameMatrix>& frames, double second) {
    const LabelSkeletonResult r = skeleton_from_labels(mesh, frames, segments, plain);
    Rig rig = r.rig;
    RigRefinementOptions options;
    options.second_joint_weight = second;
    refine_rig(mesh, frames, r.labels, rig, options);
    measure_rig(mesh, frames, r.labels, plain.rig, rig);
    return rig;
  };
  const Rig one = refined(a.frames, 0.0), two = refined(a.frames, 0.2);
  const Rig same = refined(a.frames, 0.1);  // the same run twice: nothing better to keep
  EXPECT_LT(two.error_percent, one.error_percent);
  EXPECT_EQ(same.transforms, one.transforms);
  EXPECT_LT(mean_joint_gap(two), 0.005 * mesh.bbox_diagonal());
  FrameMatrix many(6 * a.frames.rows(), a.frames.cols());
  for (int r = 0; r < 6; ++r) many.middleRows(r * a.frames.rows(), a.frames.rows()) = a.frames;
  EXPECT_EQ(refined(many, 0.0).transforms, refined(many, 0.2).transforms);
  RigRefinementOptions bad;
  bad.second_joint_weight = -1;
  Rig rig = one;
  EXPECT_THROW(
      refine_rig(mesh, a.frames, skeleton_from_labels(mesh, a.frames, segments, plain).labels, rig, bad),
      InvalidInput);
}

}  // namespace
