// Kinematic skeleton (thesis 4.5) and segment merging on procedural animations whose joints are
// known: a bending tube, a two-joint arm and a small articulated figure; plus the per-frame
// boundary functions and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "meshseg/animation.h"
#include "meshseg/errors.h"
#include "meshseg/skeleton.h"
#include "procedural_animations.h"

namespace {

using namespace meshseg;

Eigen::Vector3d frame_point(const KinematicSkeleton& s, int k, int p) {
  return Eigen::Vector3d(s.C_frames(k, 3 * p), s.C_frames(k, 3 * p + 1), s.C_frames(k, 3 * p + 2));
}

TEST(KinematicSkeleton, BendingTubeHasOneJointAtTheBendInEveryFrame) {
  const auto a = test::bending_tube({0.0, 0.3, 0.6, 0.9, 1.2});
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  ASSERT_EQ(a.loops.size(), 1u);
  const KinematicSkeleton s = kinematic_skeleton(mesh, a.frames, a.face_labels, a.loops);
  EXPECT_EQ(s.num_segments, 2);
  ASSERT_EQ(s.num_joints, 1);
  EXPECT_TRUE(s.unjointed_loops.empty());
  // The joint ring does not move: its centroid stays at the origin.
  for (int k = 0; k < a.frames.rows(); ++k) EXPECT_LT(frame_point(s, k, 0).norm(), 1e-9);
  // Nodes: the centroid of each half, on the axis; the moving half's node turns with it.
  ASSERT_EQ(s.C.rows(), 3);
  const int moving = s.joint_segments(0, 1) == 1 || s.joint_segments(0, 0) == 1 ? 1 : -1;
  ASSERT_EQ(moving, 1);
  // Which node is the moving half: the one with z > 0 in the reference frame.
  const int up = s.C(1, 2) > 0 ? 1 : 2;
  EXPECT_NEAR(s.C(up, 2), -s.C(3 - up, 2), 1e-9);
  EXPECT_NEAR(s.C(up, 0), 0.0, 1e-9);
  const double angle = 1.2;
  const Eigen::Vector3d expected =
      Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX()) * s.C.row(up).transpose();
  EXPECT_LT((frame_point(s, 4, up) - expected).norm(), 1e-9);
  // libigl arrays: node -> joint -> node, parents before children.
  ASSERT_EQ(s.BE.rows(), 2);
  EXPECT_EQ(s.P(0), -1);
  EXPECT_EQ(s.P(1), 0);
  EXPECT_EQ(s.BE(0, 1), 0);
  EXPECT_EQ(s.BE(1, 0), 0);
  EXPECT_EQ(s.roots.size(), 1u);
}

TEST(KinematicSkeleton, TwoJointArmIsAChainWithJointsOnTheAxis) {
  const auto a = test::two_joint_arm({0, 0.4, 0.8, 0.4}, {0, 0.3, -0.5, 0.9});
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  const KinematicSkeleton s = kinematic_skeleton(mesh, a.frames, a.face_labels, a.loops);
  ASSERT_EQ(s.num_joints, 2);
  EXPECT_EQ(s.num_segments, 3);
  ASSERT_EQ(s.roots.size(), 1u);
  // Each true joint has an extracted joint at it (exactly: the rings move rigidly).
  for (const auto& joint : a.joints) {
    double best = 1e9;
    for (int j = 0; j < s.num_joints; ++j) best = std::min(best, (s.C.row(j).transpose() - joint).norm());
    EXPECT_LT(best, 1e-9);
  }
  // A chain: exactly one segment has two neighbours in the tree.
  std::vector<int> degree(3, 0);
  for (int j = 0; j < s.num_joints; ++j) ++degree[s.joint_segments(j, 0)], ++degree[s.joint_segments(j, 1)];
  EXPECT_EQ(std::count(degree.begin(), degree.end(), 2), 1);
  // The second joint follows the first rotation: frame 2 rotates it by 0.8 about x at joint 1.
  const int j2 = std::abs(s.C(0, 2) - 0.5) < 1e-9 ? 0 : 1;
  const Eigen::Vector3d expected =
      a.joints[0] + Eigen::AngleAxisd(0.8, Eigen::Vector3d::UnitX()) * (a.joints[1] - a.joints[0]);
  EXPECT_LT((frame_point(s, 2, j2) - expected).norm(), 1e-9);
}

TEST(KinematicSkeleton, ArticulatedFigureIsAStarRootedAtTheTorso) {
  const auto a = test::articulated_figure(5);
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  ASSERT_EQ(a.loops.size(), 5u);
  const Labels labels = merge_segments(mesh, a.frames, a.face_labels);
  EXPECT_EQ(labels.num_segments, 6);
  const KinematicSkeleton s = kinematic_skeleton(mesh, a.frames, labels.face_labels, a.loops);
  ASSERT_EQ(s.num_joints, 5);
  ASSERT_EQ(s.roots.size(), 1u);
  const int root = s.roots[0];
  EXPECT_EQ(root, 0);  // the torso is the largest segment
  for (int j = 0; j < 5; ++j) EXPECT_EQ(s.joint_segments(j, 0), root);
  for (const auto& joint : a.joints) {
    double best = 1e9;
    for (int j = 0; j < s.num_joints; ++j) best = std::min(best, (s.C.row(j).transpose() - joint).norm());
    EXPECT_LT(best, 1e-9);
  }
  EXPECT_EQ(s.BE.rows(), 10);
}

TEST(KinematicSkeleton, ACycleOfBoundariesIsBroken) {
  // Two loops between the same two segments (a segment that is a band, cut twice) would give a
  // cycle: the shorter one is dropped with a warning.
  const auto a = test::two_joint_arm({0, 0.5}, {0, 0.5});
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  VectorXi two = a.face_labels;
  for (int f = 0; f < two.size(); ++f) two(f) = two(f) == 1 ? 1 : 0;  // ends share label 0
  const KinematicSkeleton s = kinematic_skeleton(mesh, a.frames, two, a.loops);
  EXPECT_EQ(s.num_joints, 1);
  ASSERT_EQ(s.unjointed_loops.size(), 1u);
  EXPECT_NE(s.unjointed_loops[0].find("cycle"), std::string::npos);
}

TEST(KinematicSkeleton, ALoopAroundThreeSegmentsJoinsWhatItsLongestPairLeavesApart) {
  // The arm's two rings, and a second loop that runs twice round the lower ring, up the middle
  // part and most of the way round the upper ring (pdance: a loop around three segments): its
  // longest pair (0, 1) closes a cycle with the lower ring, and the top part, which borders the
  // rest only there, would be a tree of its own; its other pair (1, 2) joins it.
  const auto a = test::two_joint_arm({0, 0.4, 0.8}, {0, 0.3, -0.5});
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  ASSERT_EQ(a.loops.size(), 2u);
  const auto mean_z = [&](const VertexPath& loop) {
    double z = 0;
    for (const int v : loop) z += a.mesh.V(v, 2);
    return z / static_cast<double>(loop.size());
  };
  const bool lower_first = mean_z(a.loops[0]) < mean_z(a.loops[1]);
  const VertexPath& lower = a.loops[lower_first ? 0 : 1];
  const VertexPath& upper = a.loops[lower_first ? 1 : 0];
  const double z0 = mean_z(lower), z1 = mean_z(upper);
  // Breadth first through the middle part's inner vertices, from lower[0] to upper's nearest.
  const int nv = static_cast<int>(a.mesh.V.rows());
  std::vector<std::set<int>> adjacent(nv);
  for (int f = 0; f < a.mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      adjacent[a.mesh.F(f, k)].insert(a.mesh.F(f, (k + 1) % 3)),
          adjacent[a.mesh.F(f, (k + 1) % 3)].insert(a.mesh.F(f, k));
  const std::set<int> on_upper(upper.begin(), upper.end());
  std::vector<int> from(nv, -1);
  std::vector<int> queue{lower[0]};
  from[lower[0]] = lower[0];
  int reached = -1;
  for (std::size_t i = 0; i < queue.size() && reached < 0; ++i)
    for (const int w : adjacent[queue[i]]) {
      if (from[w] >= 0) continue;
      if (on_upper.count(w)) {
        from[w] = queue[i], reached = w;
        break;
      }
      if (a.mesh.V(w, 2) > z0 + 1e-6 && a.mesh.V(w, 2) < z1 - 1e-6)
        from[w] = queue[i], queue.push_back(w);
    }
  ASSERT_GE(reached, 0);
  VertexPath up;
  for (int v = from[reached]; v != lower[0]; v = from[v]) up.insert(up.begin(), v);
  VertexPath loop;
  for (int round = 0; round < 2; ++round) loop.insert(loop.end(), lower.begin(), lower.end());
  loop.push_back(lower[0]);
  loop.insert(loop.end(), up.begin(), up.end());
  const int start = static_cast<int>(std::find(upper.begin(), upper.end(), reached) - upper.begin());
  const int n = static_cast<int>(upper.size());
  for (int i = 0; i < n - 2; ++i) loop.push_back(upper[(start + i) % n]);
  const KinematicSkeleton s = kinematic_skeleton(mesh, a.frames, a.face_labels, {lower, loop});
  ASSERT_EQ(s.roots.size(), 1u);
  ASSERT_EQ(s.num_joints, 2);
  // The longer loop's (0, 1) comes first: the lower ring closes the cycle and is noted.
  ASSERT_EQ(s.unjointed_loops.size(), 1u);
  EXPECT_NE(s.unjointed_loops[0].find("boundary loop 0 between segments 0 and 1 closes a cycle"),
            std::string::npos) << s.unjointed_loops[0];
  // The second joint is the upper ring's centroid (of the n - 3 edges walked), near the axis.
  const int j = s.joint_segments(0, 1) == 2 || s.joint_segments(0, 0) == 2 ? 0 : 1;
  EXPECT_NEAR(s.C(j, 2), 0.5, 0.06);
}

TEST(MergeSegments, SplitOfARigidPartAndSliversAreMerged) {
  const auto a = test::bending_tube({0.0, 0.4, 0.8});
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  VectorXi labels = a.face_labels;
  // Split the static half in two at z = -1 (it moves as one), and add a one-face sliver.
  for (int f = 0; f < labels.size(); ++f) {
    const double z = (a.mesh.V(a.mesh.F(f, 0), 2) + a.mesh.V(a.mesh.F(f, 1), 2) +
                      a.mesh.V(a.mesh.F(f, 2), 2)) / 3;
    if (z < -1) labels(f) = 2;
  }
  labels(0) = 3;
  const Labels merged = merge_segments(mesh, a.frames, labels);
  EXPECT_EQ(merged.num_segments, 2);
  // The true split survives: faces on either side of z = 0 differ.
  std::set<std::pair<int, int>> pairs;
  for (int f = 0; f < labels.size(); ++f) pairs.insert({a.face_labels(f), merged.face_labels(f)});
  EXPECT_EQ(pairs.size(), 2u);
  // Without motion (one frame) only the sliver goes.
  const Labels still = merge_segments(mesh, a.frames.topRows(1), labels);
  EXPECT_EQ(still.num_segments, 3);
  // Without the rigid merge too: the static half stays in two.
  SegmentMergeOptions off;
  off.rigid_tolerance = 0;
  EXPECT_EQ(merge_segments(mesh, a.frames, labels, off).num_segments, 3);
  off.rigid_tolerance = -1;
  EXPECT_THROW(merge_segments(mesh, a.frames, labels, off), InvalidInput);
}

TEST(KinematicSkeleton, BadInputIsRefused) {
  const auto a = test::bending_tube({0.0, 0.3});
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  EXPECT_THROW(kinematic_skeleton(mesh, a.frames, a.face_labels.head(10), a.loops), InvalidInput);
  VectorXi gap = a.face_labels;
  for (int f = 0; f < gap.size(); ++f) gap(f) *= 2;  // labels 0 and 2: 1 unused
  EXPECT_THROW(kinematic_skeleton(mesh, a.frames, gap, a.loops), InvalidInput);
  EXPECT_THROW(kinematic_skeleton(mesh, a.frames.leftCols(30), a.face_labels, a.loops),
               InvalidInput);
  FrameMatrix nan = a.frames;
  nan(1, 7) = std::nan("");
  EXPECT_THROW(kinematic_skeleton(mesh, nan, a.face_labels, a.loops), InvalidInput);
  std::vector<VertexPath> bad = {{0, 1, 300}};
  EXPECT_THROW(kinematic_skeleton(mesh, a.frames, a.face_labels, bad), InvalidInput);
  EXPECT_THROW(kinematic_skeleton(mesh, FrameMatrix(0, a.frames.cols()), a.face_labels, a.loops),
               InvalidInput);
  EXPECT_THROW(merge_segments(mesh, a.frames, a.face_labels.head(3)), InvalidInput);
}

TEST(FrameBoundaryFunctions, MaximumOverFramesAndReuseOfInvariantCriteria) {
  const auto a = test::bending_tube({0.0, 0.6, 1.2});
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  const EdgeFeatures reference = edge_features(mesh);
  // A one-stump model on the dihedral angle: boundary where the surface folds (concave).
  BoostedStumps model;
  model.num_features = kNumEdgeFeatures;
  model.stumps.push_back({kNumEdgeFeatures - 1, -0.05, -1, 1.0});
  const auto H = frame_boundary_functions(mesh, reference.vertex_criteria, a.frames, model);
  ASSERT_EQ(H.H.rows(), 3);
  ASSERT_EQ(H.H.cols(), mesh.num_edges());
  for (int e = 0; e < mesh.num_edges(); ++e)
    EXPECT_EQ(H.H_max(e), H.H.col(e).maxCoeff());
  // The straight tube has no concave edge; the bent one has, on the inside of the bend.
  EXPECT_EQ((H.H.row(0).array() > 0).count(), 0);
  EXPECT_GT((H.H.row(2).array() > 0).count(), 0);
  // The full per-frame features (the thesis' way) give the same H with the dihedral-angle stump:
  // only the pose-invariant criteria are reused.
  for (int k = 0; k < a.frames.rows(); ++k) {
    const Mesh frame = Mesh::from_arrays(frame_positions(a.frames, k), a.mesh.F);
    const VectorXd full = evaluate(model, edge_features(frame).features);
    EXPECT_EQ((full.transpose() - H.H.row(k)).cwiseAbs().maxCoeff(), 0.0) << "frame " << k;
  }
  // Threshold of the merged function: its top quarter of edges, never below 0.
  VectorXd h(100);
  for (int i = 0; i < 100; ++i) h(i) = i / 100.0;
  EXPECT_NEAR(merged_interest_threshold(h), 0.74, 1e-12);
  EXPECT_EQ(merged_interest_threshold(h.array() - 2.0), 0.0);
  EXPECT_THROW(merged_interest_threshold(VectorXd()), InvalidInput);
  h(3) = std::nan("");
  EXPECT_THROW(merged_interest_threshold(h), InvalidInput);
  // Bad input.
  EXPECT_THROW(frame_boundary_functions(mesh, reference.vertex_criteria,
                                        a.frames.leftCols(a.frames.cols() - 3), model),
               InvalidInput);
  EXPECT_THROW(frame_boundary_functions(mesh, reference.vertex_criteria.topRows(5), a.frames,
                                        model),
               InvalidInput);
  FrameMatrix flipped = a.frames;
  flipped.row(1).setConstant(0.0);  // every vertex at one point: a degenerate frame
  EXPECT_THROW(frame_boundary_functions(mesh, reference.vertex_criteria, flipped, model),
               InvalidInput);
}

// --- motion cuts (split_nonrigid_segments) ------------------------------------------------------

/// Every consecutive pair of the loop (and the closing pair, when the loop is closed) is an edge.
bool is_edge_path(const Mesh& mesh, const VertexPath& loop, bool closed) {
  const auto& om = mesh.om();
  const std::size_t n = loop.size();
  for (std::size_t i = 0; i + (closed ? 0 : 1) < n; ++i)
    if (!om.find_halfedge(om.vertex_handle(loop[i]), om.vertex_handle(loop[(i + 1) % n])).is_valid())
      return false;
  return true;
}

Eigen::Vector3d centroid(const Mesh& mesh, const VertexPath& loop) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const int v : loop) c += mesh.positions().row(v).transpose();
  return c / static_cast<double>(loop.size());
}

TEST(SplitNonrigidSegments, SmoothlyBendingAndTwistingTubeIsCutAtItsJoint) {
  // One segment, no crease: the top half bends and twists about the origin, skinned smoothly.
  const auto a = test::smooth_chain({0.0}, {{0.0}, {0.4}, {0.8}, {0.2}, {-0.6}},
                                    {{0.0}, {0.5}, {-0.3}, {0.9}, {0.4}});
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  const double diagonal = mesh.bbox_diagonal();
  const SegmentSplit split = split_nonrigid_segments(mesh, a.frames, a.face_labels);
  EXPECT_EQ(split.num_splits, 1);
  ASSERT_EQ(split.labels.num_segments, 2);
  ASSERT_EQ(split.loops.size(), 1u);
  // The cut is a closed ring across the tube, at the joint (rings are 1.8% of the diagonal
  // apart).
  EXPECT_TRUE(is_edge_path(mesh, split.loops[0], true));
  EXPECT_GE(split.loops[0].size(), 24u);
  EXPECT_LT((centroid(mesh, split.loops[0]) - a.joints[0]).norm(), 0.03 * diagonal);
  // The parts are the two halves: every face below z = -0.4 on one side, above 0.4 on the other.
  std::set<int> below, above;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const double z = (a.mesh.V(a.mesh.F(f, 0), 2) + a.mesh.V(a.mesh.F(f, 1), 2) +
                      a.mesh.V(a.mesh.F(f, 2), 2)) / 3;
    if (z < -0.4) below.insert(split.labels.face_labels(f));
    if (z > 0.4) above.insert(split.labels.face_labels(f));
  }
  ASSERT_EQ(below.size(), 1u);
  ASSERT_EQ(above.size(), 1u);
  EXPECT_NE(*below.begin(), *above.begin());
  // The skeleton of the cut segmentation has its joint there.
  const KinematicSkeleton s = kinematic_skeleton(mesh, a.frames, split.labels.face_labels, split.loops);
  ASSERT_EQ(s.num_joints, 1);
  EXPECT_LT((s.C.row(0).transpose() - a.joints[0]).norm(), 0.03 * diagonal);
  // One frame: no motion to judge.
  EXPECT_EQ(split_nonrigid_segments(mesh, a.frames.topRows(1), a.face_labels).num_splits, 0);
}

TEST(SplitNonrigidSegments, SmoothTwoJointChainGetsBothJoints) {
  const auto a = test::smooth_chain({-0.7, 0.7}, {{0, 0}, {0.5, 0.3}, {-0.4, 0.8}, {0.7, -0.5}, {0.2, 0.6}},
                                    {{0, 0}, {0.3, -0.4}, {0.6, 0.2}, {-0.2, 0.7}, {0, 0}});
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  const double diagonal = mesh.bbox_diagonal();
  const SegmentSplit split = split_nonrigid_segments(mesh, a.frames, a.face_labels);
  EXPECT_EQ(split.num_splits, 2);
  EXPECT_EQ(split.labels.num_segments, 3);
  const KinematicSkeleton s = kinematic_skeleton(mesh, a.frames, split.labels.face_labels, split.loops);
  ASSERT_EQ(s.num_joints, 2);
  // Cuts are greedy: the first one splits the whole chain in two, between the joints' bands,
  // and is not moved afterwards, so the tolerance is wider than for one joint (measured 3.8%).
  for (const auto& joint : a.joints) {
    double best = 1e9;
    for (int j = 0; j < s.num_joints; ++j) best = std::min(best, (s.C.row(j).transpose() - joint).norm());
    EXPECT_LT(best, 0.05 * diagonal);
  }
}

TEST(SplitNonrigidSegments, AJointThatBendsInOneFrameOfManyIsCut) {
  // The smooth tube bends at its joint in one frame of 16: over all frames the RMS residual is
  // a quarter of that frame's, below the RMS tolerance; the worst frame is above the per-frame
  // tolerance (a gt-rig pose set moves each joint in a few poses only).
  std::vector<std::vector<double>> bend(16, {0.0}), twist(16, {0.0});
  bend[9] = {0.6};
  const auto a = test::smooth_chain({0.0}, bend, twist);
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  const SegmentSplit split = split_nonrigid_segments(mesh, a.frames, a.face_labels);
  ASSERT_EQ(split.num_splits, 1);
  ASSERT_EQ(split.loops.size(), 1u);
  EXPECT_LT((centroid(mesh, split.loops[0]) - a.joints[0]).norm(), 0.03 * mesh.bbox_diagonal());
}

TEST(SplitNonrigidSegments, TwentyDegreeBendsWithSmallResidualsGetJoints) {
  // No crease, small residuals: the smooth tube (length 4) bends by 25 degrees at z = -0.6 in
  // frame 3 and at z = 1.3 (a short tip, like a tail's) in frame 6 of 12, nothing else. Both
  // residuals are below the residual tests' tolerances (RMS 1.5%, worst frame 3% of the
  // diagonal); the parts turning against each other by 20 degrees or more are the joints (the
  // parts' fits take in some of the smooth blend, which turns part of the way: 25 degrees at
  // the joint measure 21-23 between the parts).
  const double a = 25.0 * 3.14159265358979 / 180.0;
  std::vector<std::vector<double>> bend(12, {0.0, 0.0}), twist(12, {0.0, 0.0});
  bend[3] = {a, 0.0};
  bend[6] = {0.0, -a};
  const auto anim = test::smooth_chain({-0.6, 1.3}, bend, twist, 0.1);
  const Mesh mesh = Mesh::from_arrays(anim.mesh.V, anim.mesh.F);
  const double diagonal = mesh.bbox_diagonal();
  const SegmentSplit split = split_nonrigid_segments(mesh, anim.frames, anim.face_labels);
  ASSERT_EQ(split.num_splits, 2);
  ASSERT_EQ(split.loops.size(), 2u);
  for (const auto& joint : anim.joints) {
    double best = 1e9;
    for (const auto& loop : split.loops) best = std::min(best, (centroid(mesh, loop) - joint).norm());
    // The cut minimises the residual over all frames: the other bend's frame pulls the first
    // cut towards it (measured 3.3% for the joint at -0.6, 0.6% for the tip's).
    EXPECT_LT(best, 0.04 * diagonal);
  }
  // The merge that follows keeps both joints (each bends in one frame only, so the union of
  // two neighbours fits one rigid motion within rigid_tolerance over all frames).
  const Labels merged = merge_segments(mesh, anim.frames, split.labels.face_labels);
  EXPECT_EQ(merged.num_segments, 3);
  // Bends under 20 degrees (12 here) are not joints.
  const double small = 12.0 * 3.14159265358979 / 180.0;
  bend[3] = {small, 0.0};
  bend[6] = {0.0, -small};
  const auto slight = test::smooth_chain({-0.6, 1.3}, bend, twist, 0.1);
  EXPECT_EQ(split_nonrigid_segments(mesh, slight.frames, slight.face_labels).num_splits, 0);
}

TEST(SplitNonrigidSegments, ABendsCutAcrossANeighboursBorderGoesRoundIt) {
  // The smooth tube bends by 25 degrees at z = 0 in frame 3 of 12 (a bend-test segment, as the
  // test above). Its top end (z > 1.5) is another segment, and a small patch on its side
  // straddling the joint (|z| < 0.2, x > 0.3: a leg's top on a bending torso) a third. The
  // bend's level set from the top end's border crosses the patch, so its cut ends on the
  // patch's border at both ends. It goes round the patch instead: a cut near the joint (within
  // 4% of the diagonal: its way round the patch pulls its centroid along the tube, 3.4%), and
  // the patch borders one part. With bend_cuts_round_neighbours = false it is refused.
  std::vector<std::vector<double>> bend(12, {0.0}), twist(12, {0.0});
  bend[3] = {25.0 * 3.14159265358979 / 180.0};
  auto anim = test::smooth_chain({0.0}, bend, twist, 0.1);
  anim.face_labels = test::labels_by_centroid(anim.mesh, [](const Eigen::Vector3d& c) {
    if (c.z() > 1.5) return 2;
    return std::abs(c.z()) < 0.2 && c.x() > 0.3 ? 1 : 0;
  });
  const Mesh mesh = Mesh::from_arrays(anim.mesh.V, anim.mesh.F);
  const double diagonal = mesh.bbox_diagonal();
  const SegmentSplit split = split_nonrigid_segments(mesh, anim.frames, anim.face_labels);
  ASSERT_GE(split.num_splits, 1);
  double best = 1e9;
  for (const auto& loop : split.loops)
    best = std::min(best, (centroid(mesh, loop) - anim.joints[0]).norm());
  EXPECT_LT(best, 0.04 * diagonal);
  // The faces of the tube (label 0) sharing a vertex with the patch all have one label.
  std::vector<char> on_patch(mesh.num_vertices(), 0);
  for (int f = 0; f < mesh.num_faces(); ++f)
    if (anim.face_labels(f) == 1)
      for (int c = 0; c < 3; ++c) on_patch[mesh.faces()(f, c)] = 1;
  std::set<int> around;
  for (int f = 0; f < mesh.num_faces(); ++f)
    if (anim.face_labels(f) == 0)
      for (int c = 0; c < 3; ++c)
        if (on_patch[mesh.faces()(f, c)]) around.insert(split.labels.face_labels(f));
  EXPECT_EQ(around.size(), 1u);
  // The old rule: the cut ends on the patch's border, so the tube is not cut at its bend.
  SegmentSplitOptions old;
  old.bend_cuts_round_neighbours = false;
  const SegmentSplit refused = split_nonrigid_segments(mesh, anim.frames, anim.face_labels, {}, old);
  for (const auto& loop : refused.loops)
    EXPECT_GT((centroid(mesh, loop) - anim.joints[0]).norm(), 0.1 * diagonal);
}

TEST(SplitNonrigidSegments, AShortPartAtTheTopOfALimbOnTwoSegmentsGetsItsJoint) {
  // A limb (z > -1) on a base of two static segments (x < 0 and x >= 0, as a leg on the torso
  // and the neck) with a short part at its top (z -1 to -0.854, 3.5% of the diagonal, like the
  // cow's shoulder bone): the whole limb turns 40 degrees at its top in frame 2, the limb below
  // the short part turns 30 degrees against it in frame 5, smoothly skinned, no crease. The
  // second joint, inside the limb's segment, is found from the motion; a level set from one
  // base segment's border ends on the other's, so the cut is measured from the whole border.
  // On ring 24 of 96, and half-way between rings 27 and 28, so that with a blend narrower than
  // the rings' spacing every vertex moves with one part (a ring on the joint, turning half-way,
  // would be a part of its own).
  const double top = -1.0, knee = -1.0 + 3.5 * 4.0 / 96;
  std::vector<std::vector<double>> bend(8, {0.0, 0.0}), twist(8, {0.0, 0.0});
  bend[2] = {40.0 * 3.14159265358979 / 180.0, 0.0};
  bend[5] = {0.0, 30.0 * 3.14159265358979 / 180.0};
  auto a = test::smooth_chain({top, knee}, bend, twist, 0.01, 96);
  a.face_labels = test::labels_by_centroid(a.mesh, [&](const Eigen::Vector3d& c) {
    return c.z() > top ? 1 : (c.x() < 0 ? 0 : 2);
  });
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  const double diagonal = mesh.bbox_diagonal();
  const SegmentSplit split = split_nonrigid_segments(mesh, a.frames, a.face_labels);
  ASSERT_EQ(split.num_splits, 1);
  ASSERT_EQ(split.loops.size(), 1u);
  // A closed ring across the limb at the second joint, on one of the two rings beside it
  // (0.021 away; the short part is 0.146 long, a cut at its top or lower in the limb misses by
  // 0.06 or more).
  EXPECT_TRUE(is_edge_path(mesh, split.loops[0], true));
  EXPECT_LT((centroid(mesh, split.loops[0]) - a.joints[1]).norm(), 0.01 * diagonal);
}

TEST(SplitNonrigidSegments, RigidPartsAreNotCutAndBadInputIsRefused) {
  // The bending tube's true halves are rigid: nothing to cut, labels only renumbered.
  const auto a = test::bending_tube({0.0, 0.4, 0.8, 1.2});
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  const SegmentSplit split = split_nonrigid_segments(mesh, a.frames, a.face_labels);
  EXPECT_EQ(split.num_splits, 0);
  EXPECT_EQ(split.labels.num_segments, 2);
  EXPECT_TRUE(split.loops.empty());
  // As one segment it is cut, at the bend.
  const VectorXi one = VectorXi::Zero(a.face_labels.size());
  const SegmentSplit cut = split_nonrigid_segments(mesh, a.frames, one);
  ASSERT_EQ(cut.num_splits, 1);
  EXPECT_LT(centroid(mesh, cut.loops[0]).norm(), 0.03 * mesh.bbox_diagonal());
  SegmentMergeOptions bad;
  bad.rigid_tolerance = std::nan("");
  EXPECT_THROW(split_nonrigid_segments(mesh, a.frames, one, bad), InvalidInput);
  EXPECT_THROW(split_nonrigid_segments(mesh, a.frames, one.head(5)), InvalidInput);
  EXPECT_THROW(split_nonrigid_segments(mesh, a.frames.leftCols(9), one), InvalidInput);
  for (const int bones : {1, 9}) {
    SegmentSplitOptions chain;
    chain.max_chain_bones = bones;
    EXPECT_THROW(split_nonrigid_segments(mesh, a.frames, one, {}, chain), InvalidInput);
  }
}

}  // namespace
