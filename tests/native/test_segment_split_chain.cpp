// Motion cuts at the joint of a two-bone chain (segment_split.cpp, chain_fit.cpp): a limb's end
// whose motion is a smooth blend of two bones, so that no cut leaves two rigid parts, gets its
// second joint; one that bends in more places, a longer chain.
#include <gtest/gtest.h>

#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <vector>

#include "../../native/src/chain_fit.h"  // private: the chain fit stage itself
#include "meshseg/errors.h"
#include "meshseg/skeleton.h"
#include "meshseg/skeleton_pipeline.h"
#include "procedural_animations.h"

namespace {

using namespace meshseg;

constexpr double kDegree = 3.14159265358979 / 180.0;

/// Per frame, the turns (radians) at the limb's top and at its knee: each alone, then both.
std::vector<std::vector<double>> knee_and_top_turns() {
  const double deg = kDegree;
  return {{0, 0}, {40 * deg, 0}, {0, 45 * deg}, {-30 * deg, 35 * deg}, {25 * deg, -40 * deg},
          {20 * deg, 20 * deg}};
}

/// Eight frames whose top turns by up to 60 degrees and whose knee by 20-25 degrees in three.
std::vector<std::vector<double>> top_turns_and_small_knee_turns() {
  const double deg = kDegree;
  return {{0, 0},          {40 * deg, 0},          {-50 * deg, 0}, {30 * deg, 5 * deg},
          {25 * deg, -25 * deg}, {-20 * deg, 25 * deg}, {60 * deg, 0}, {0, 0}};
}

Eigen::Vector3d loop_centroid(const Mesh& mesh, const VertexPath& loop) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const int v : loop) c += mesh.positions().row(v).transpose();
  return c / static_cast<double>(loop.size());
}

/// Splits `a` with the default options and expects one cut, at the joint a.joints[1] (its
/// loop's centroid within 1.5% of the diagonal).
void expect_one_cut_at_the_knee(const Mesh& mesh, const test::Animation& a) {
  const SegmentSplit split = split_nonrigid_segments(mesh, a.frames, a.face_labels);
  ASSERT_EQ(split.num_splits, 1);
  ASSERT_EQ(split.loops.size(), 1u);
  EXPECT_LT((loop_centroid(mesh, split.loops[0]) - a.joints[1]).norm(), 0.015 * mesh.bbox_diagonal());
}

/// The chain input of a smooth_chain's limb: the vertices above z = -1.6 (the base's end),
/// their distance from that border, and a parent that stays at rest in every frame.
detail::ChainInput limb_below_the_base(const Mesh& mesh, std::size_t num_frames) {
  detail::ChainInput in;
  in.dist.assign(mesh.num_vertices(), INFINITY);
  for (int v = 0; v < mesh.num_vertices(); ++v)
    if (mesh.positions()(v, 2) > -1.6)
      in.members.push_back(v), in.dist[v] = mesh.positions()(v, 2) + 1.6;
  in.parent.assign(num_frames, Eigen::Matrix<double, 12, 1>::Zero());
  for (auto& p : in.parent) p(0) = p(4) = p(8) = 1.0;
  in.border_blend = 0.03 * mesh.bbox_diagonal();
  return in;
}

/// w^T G w - 2 c^T w + prior |w - w0|^2, what simplex_least_squares minimises.
double simplex_objective(const detail::InfluenceMatrix& G, const detail::InfluenceVector& c,
                         const detail::InfluenceVector& w0, double prior,
                         const detail::InfluenceVector& w) {
  return w.dot(G * w) - 2.0 * c.dot(w) + prior * (w - w0).squaredNorm();
}

/// The least objective over the simplex's faces of at most three allowed influences, each
/// face's optimum from its bordered (Lagrange) system: the reference simplex_least_squares
/// must reach.
double best_simplex_objective(const detail::InfluenceMatrix& G, const detail::InfluenceVector& c,
                              const detail::InfluenceVector& w0, unsigned allowed, double prior) {
  const int B = static_cast<int>(c.size());
  double best = std::numeric_limits<double>::infinity();
  for (unsigned mask = 1; mask < (1u << B); ++mask) {
    std::vector<int> idx;
    for (int b = 0; b < B; ++b)
      if ((mask >> b) & 1u) idx.push_back(b);
    const int m = static_cast<int>(idx.size());
    if ((mask & ~allowed) != 0 || m > 3) continue;
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(m + 1, m + 1);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(m + 1);
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < m; ++j) A(i, j) = 2.0 * G(idx[i], idx[j]);
      A(i, i) += 2.0 * prior;
      A(i, m) = A(m, i) = 1.0;
      rhs(i) = 2.0 * (c(idx[i]) + prior * w0(idx[i]));
    }
    rhs(m) = 1.0;
    const Eigen::VectorXd sol = A.fullPivLu().solve(rhs);
    detail::InfluenceVector w = detail::InfluenceVector::Zero(B);
    for (int i = 0; i < m; ++i) w(idx[i]) = sol(i);
    if (w.minCoeff() >= -1e-12) best = std::min(best, simplex_objective(G, c, w0, prior, w));
  }
  return best;
}

TEST(ChainFit, AVertexsWeightsAreTheBestPointOfTheSimplexOnAtMostThreeInfluences) {
  std::mt19937 random(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (const int B : {3, 5}) {
    for (int trial = 0; trial < 40; ++trial) {
      SCOPED_TRACE(std::to_string(B) + " influences, trial " + std::to_string(trial));
      // Predictions of B influences in 6 frames (3 rows each) and a target that is a blend of
      // them plus noise: G and c as the weight step forms them.
      Eigen::MatrixXd P(18, B);
      for (int i = 0; i < P.size(); ++i) P(i) = normal(random);
      Eigen::VectorXd blend(B);
      for (int b = 0; b < B; ++b) blend(b) = uniform(random) - 0.2;
      Eigen::VectorXd y = P * blend;
      for (int i = 0; i < y.size(); ++i) y(i) += 0.3 * normal(random);
      const detail::InfluenceMatrix G = P.transpose() * P;
      const detail::InfluenceVector c = P.transpose() * y;
      detail::InfluenceVector w0 = detail::InfluenceVector::Constant(B, 1.0 / B);
      const double prior = 1e-3;
      const unsigned allowed = trial % 2 ? (1u << B) - 1u : ((1u << B) - 1u) & ~1u;
      const detail::InfluenceVector w =
          detail::simplex_least_squares(G, c, w0, allowed, prior);
      ASSERT_EQ(w.size(), B);
      EXPECT_NEAR(w.sum(), 1.0, 1e-12);
      EXPECT_GE(w.minCoeff(), 0.0);
      EXPECT_LE((w.array() > 0.0).count(), 3);
      if (!(allowed & 1u)) {
        EXPECT_EQ(w(0), 0.0);
      }
      const double best = best_simplex_objective(G, c, w0, allowed, prior);
      EXPECT_NEAR(simplex_objective(G, c, w0, prior, w), best, 1e-9 * std::max(1.0, std::abs(best)));
    }
  }
  // A target that is exactly an inner blend of three influences gives that blend back.
  Eigen::MatrixXd P(18, 3);
  for (int i = 0; i < P.size(); ++i) P(i) = normal(random);
  const Eigen::Vector3d truth(0.2, 0.5, 0.3);
  const detail::InfluenceMatrix G = P.transpose() * P;
  const detail::InfluenceVector c = P.transpose() * (P * truth);
  const detail::InfluenceVector w = detail::simplex_least_squares(
      G, c, detail::InfluenceVector::Constant(3, 1.0 / 3.0), 7u, 1e-9);
  EXPECT_LT((w - detail::InfluenceVector(truth)).norm(), 1e-6);
}

TEST(ChainFit, FindsTheKneeInsideASmoothlyBlendedLimb) {
  // A tube turning at z = -1 and at a knee at z = 0.5, both blended by linear blend skinning
  // over `band` on either side; the limb is every vertex above z = -1.6 (the top's blend inside
  // it), measured along z from there, its parent static. For every blend, the best of the
  // joint levels 0.1 apart is the knee's, the joint (the cross-section's centroid) at the knee,
  // and the chain leaves a small fraction of one bone's residual.
  const std::vector<std::vector<double>> bend = knee_and_top_turns();
  const std::vector<std::vector<double>> twist(bend.size(), {0.0, 0.0});
  for (const double band : {0.3, 0.6, 1.0}) {
    SCOPED_TRACE(band);
    const auto a = test::smooth_chain({-1.0, 0.5}, bend, twist, band);
    const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
    detail::ChainInput in = limb_below_the_base(mesh, bend.size());
    std::vector<double> levels;
    for (int i = 2; i <= 34; ++i) levels.push_back(0.1 * i);
    detail::ChainFit best;
    detail::fit_two_bone_chains(mesh, a.frames, in, levels, best);
    const detail::ChainFit one = detail::fit_one_bone(mesh, a.frames, in);
    ASSERT_EQ(best.frame_angle.size(), bend.size());
    EXPECT_NEAR(best.t, 2.1, 0.05);
    EXPECT_LT((best.joint - a.joints[1]).norm(), 0.01 * mesh.bbox_diagonal());
    EXPECT_LT(best.cost, 0.1 * 0.1 * one.cost);  // RMS: a tenth of one bone's
    // The bones turn against each other by the knee's angle in frame 2 (45 degrees).
    EXPECT_NEAR(best.frame_angle[2], 45 * kDegree, 5 * kDegree);
  }
}

TEST(SplitNonrigidSegments, ASmoothlyBlendedLimbGetsTheJointInsideIt) {
  // A limb (z > -1.6, one segment) on a static base (z < -1.6), turning at z = -1, its far part turning
  // about a knee at z = 0.5 inside it: both joints blended by linear blend skinning over 0.6 on
  // either side (the limb's motion is a smooth blend of two bones over most of its length, as
  // cheburashka's feet are, bench/RESULTS.md), no crease. The whole limb turns at its top in
  // some frames, the lower part at the knee in others, and both together. No rigid cut of the
  // limb removes 60% of its residual; a two-bone chain does, with its joint at the knee.
  const double top = -1.0, knee = 0.5, band = 0.6;
  const std::vector<std::vector<double>> bend = knee_and_top_turns();
  const std::vector<std::vector<double>> twist(bend.size(), {0.0, 0.0});
  auto a = test::smooth_chain({top, knee}, bend, twist, band);
  a.face_labels = test::labels_by_centroid(
      a.mesh, [&](const Eigen::Vector3d& c) { return c.z() > top - band ? 1 : 0; });
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  const double diagonal = mesh.bbox_diagonal();
  const SegmentSplit split = split_nonrigid_segments(mesh, a.frames, a.face_labels);
  // Closed rings across the limb, each at a true joint (the limb is 3.6 long, 87% of the
  // diagonal), one at the knee.
  ASSERT_GE(split.num_splits, 1);
  double at_knee = INFINITY;
  for (const auto& loop : split.loops) {
    EXPECT_GE(loop.size(), 3u);
    const Eigen::Vector3d c = loop_centroid(mesh, loop);
    EXPECT_LT(std::min((c - a.joints[0]).norm(), (c - a.joints[1]).norm()), 0.03 * diagonal);
    at_knee = std::min(at_knee, (c - a.joints[1]).norm());
  }
  EXPECT_LT(at_knee, 0.01 * diagonal);
  // The pipeline's skeleton has its joint at the knee, and the rig a bone from it.
  const SkeletonPipelineResult r = skeleton_pipeline(mesh, a.frames, a.face_labels, {});
  EXPECT_LT(test::nearest_joint(r.skeleton, a.joints[1]), 0.02 * diagonal);
  double nearest_head = INFINITY;
  for (int b = 0; b < r.rig.num_bones; ++b)
    nearest_head = std::min(nearest_head, (r.rig.bone_heads.row(b).transpose() - a.joints[1]).norm());
  EXPECT_LT(nearest_head, 0.02 * diagonal);
  EXPECT_LT(r.rig.error_percent, 0.5);
}

TEST(SplitNonrigidSegments, AChainCutGivesAKneeThatNoRigidCutFinds) {
  // A limb (z > 0.2, one segment, smaller than the base it hangs from) whose top turns at its
  // border with the base and whose knee at z = 0.8 turns by 20-25 degrees in three frames of
  // eight, both blended by linear blend skinning over `band` on either side: the limb's motion
  // is a smooth blend of two bones over its length, so no rigid cut removes 60% of its residual
  // (as on cheburashka's feet). The chain cut gives the knee; with chain_cuts off the limb stays
  // one segment and the skeleton has no joint near the knee.
  const double top = 0.2, knee = 0.8;
  const std::vector<std::vector<double>> bend = top_turns_and_small_knee_turns();
  const std::vector<std::vector<double>> twist(bend.size(), {0.0, 0.0});
  for (const double band : {0.5, 0.8}) {
    SCOPED_TRACE(band);
    auto a = test::smooth_chain({top, knee}, bend, twist, band);
    a.face_labels =
        test::labels_by_centroid(a.mesh, [&](const Eigen::Vector3d& c) { return c.z() > top ? 1 : 0; });
    const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
    const double diagonal = mesh.bbox_diagonal();
    ASSERT_NO_FATAL_FAILURE(expect_one_cut_at_the_knee(mesh, a));
    SegmentSplitOptions rigid_only;
    rigid_only.chain_cuts = false;
    EXPECT_EQ(split_nonrigid_segments(mesh, a.frames, a.face_labels, {}, rigid_only).num_splits, 0);
    // Through the pipeline: a joint and a bone head at the knee, none without chain cuts.
    const SkeletonPipelineResult r = skeleton_pipeline(mesh, a.frames, a.face_labels, {});
    EXPECT_LT(test::nearest_joint(r.skeleton, a.joints[1]), 0.02 * diagonal);
    SkeletonPipelineOptions off;
    off.split.chain_cuts = false;
    const SkeletonPipelineResult o = skeleton_pipeline(mesh, a.frames, a.face_labels, {}, off);
    EXPECT_GT(test::nearest_joint(o.skeleton, a.joints[1]), 0.05 * diagonal);
    EXPECT_LT(r.rig.error_percent, o.rig.error_percent);
  }
}

/// The knee tube of the test above (blend `band`) labelled limb 2 (z > 0.2, 1.8 long), thigh 1
/// (z > -1, 1.2 long) and base 0, except where `strip` gives a face its own label (>= 0).
test::Animation limb_thigh_and_base(double band,
                                    const std::function<int(const Eigen::Vector3d&)>& strip = {}) {
  const double top = 0.2, knee = 0.8, hip = -1.0;
  const std::vector<std::vector<double>> bend = top_turns_and_small_knee_turns();
  const std::vector<std::vector<double>> twist(bend.size(), {0.0, 0.0});
  auto a = test::smooth_chain({top, knee}, bend, twist, band);
  a.face_labels = test::labels_by_centroid(a.mesh, [&](const Eigen::Vector3d& c) {
    const int own = strip ? strip(c) : -1;
    return own >= 0 ? own : c.z() > top ? 2 : c.z() > hip ? 1 : 0;
  });
  return a;
}

TEST(SplitNonrigidSegments, AChainCutGoesIntoALimbEndLargerThanTheSegmentItHangsFrom) {
  // The knee of the test above, but the limb (z > 0.2, 1.8 long) hangs from a shorter segment
  // (-1 < z < 0.2, 1.2 long: a thigh) that hangs from a still shorter base (z < -1, 1.0): the
  // limb is larger than its neighbour, smaller than the rest of the body on the neighbour's
  // side of its border (as lion-poses' paws), so it gets the chain; the base, on the larger
  // side of nothing, does not.
  for (const double band : {0.5, 0.8}) {
    SCOPED_TRACE(band);
    const auto a = limb_thigh_and_base(band);
    const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
    const SegmentSplit split = split_nonrigid_segments(mesh, a.frames, a.face_labels);
    ASSERT_EQ(split.num_splits, 1);
    ASSERT_EQ(split.loops.size(), 1u);
    EXPECT_LT((loop_centroid(mesh, split.loops[0]) - a.joints[1]).norm(), 0.015 * mesh.bbox_diagonal());
  }
}

/// Adds to every frame's position of the vertices with bottom < z < top (rest frame) a swelling
/// away from the tube's axis, amount[k] times a bump falling to 0 at both ends: a part that
/// deforms besides bending (a muscle), which no rigid part and no chain explains.
void swell(test::Animation& a, double bottom, double top, const std::vector<double>& amount) {
  for (int v = 0; v < a.mesh.V.rows(); ++v) {
    const Eigen::Vector3d x = a.mesh.V.row(v).transpose();
    const double r = std::hypot(x.x(), x.y());
    if (x.z() <= bottom || x.z() >= top || !(r > 0.0)) continue;
    const double bump = std::sin(3.14159265358979 * (x.z() - bottom) / (top - bottom));
    for (int k = 0; k < a.frames.rows(); ++k) {
      a.frames(k, 3 * v) += amount[k] * bump * x.x() / r;
      a.frames(k, 3 * v + 1) += amount[k] * bump * x.y() / r;
    }
  }
}

TEST(SplitNonrigidSegments, ALimbsMiddleThatAlsoSwellsGetsTheKneeInsideIt) {
  // A tube labelled base (z < 0.2), middle (0.2 < z < 1.4) and tip (z > 1.4), bending smoothly
  // at a knee inside the middle (z = 0.8, by 30-60 degrees, blended over `band` on either side;
  // the tip moves with the bone below the knee) and swelling in every bent frame: the middle is
  // far from rigid (the residual test), no rigid cut removes 40% of its residual, and no chain
  // brings it under kChainMaxResidual. It borders two segments by rings of the same size, so it
  // is no limb's end (its main border holds half of it), and the old rule (nonrigid_chains =
  // false) leaves it whole. As a limb's middle well off rigid its chain hangs from the base (the
  // larger side), and its knee is kept although the swelling is left.
  const double top = 0.2, knee = 0.8, ankle = 1.4;
  const double deg = kDegree;
  const std::vector<std::vector<double>> bend = {{0, 0},        {0, 50 * deg}, {0, -45 * deg},
                                                 {0, 60 * deg}, {0, 30 * deg}, {0, -60 * deg},
                                                 {0, 0},        {0, 0}};
  const std::vector<std::vector<double>> twist(bend.size(), {0.0, 0.0});
  for (const double band : {0.5, 0.6}) {
    SCOPED_TRACE(band);
    auto a = test::smooth_chain({top, knee}, bend, twist, band);
    swell(a, top, ankle, {0, 0, 0, 0, 0, 0, 0.25, -0.25});
    a.face_labels = test::labels_by_centroid(
        a.mesh, [&](const Eigen::Vector3d& c) { return c.z() > ankle ? 2 : c.z() > top ? 1 : 0; });
    const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
    ASSERT_NO_FATAL_FAILURE(expect_one_cut_at_the_knee(mesh, a));
    SegmentSplitOptions old;
    old.nonrigid_chains = false;
    EXPECT_EQ(split_nonrigid_segments(mesh, a.frames, a.face_labels, {}, old).num_splits, 0);
  }
}

TEST(SplitNonrigidSegments, ALimbEndTouchingAnotherSegmentBesideItsBorderStillGetsItsChain) {
  // The limb, thigh and base of the test above, and a narrow strip down the tube's side (within
  // 20 degrees of +x, -1.5 < z < 0.26: a hand resting on the body beside a head's neck) that
  // borders all three. The limb's main border is still the thigh's; from the limb, without
  // entering the thigh, the strip leads round to the base, but that is the thigh's side of the
  // border (reached from it too), so the limb's own side is itself, smaller than the rest, and
  // it gets its knee. Counting what the strip leads to on the limb's side makes the sides
  // compare the limb with the thigh, and the chain is refused.
  for (const double band : {0.5, 0.8}) {
    SCOPED_TRACE(band);
    const auto a = limb_thigh_and_base(band, [](const Eigen::Vector3d& c) {
      return std::abs(std::atan2(c.y(), c.x())) < 20 * kDegree && c.z() > -1.5 && c.z() < 0.26 ? 3 : -1;
    });
    const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
    const SegmentSplit split = split_nonrigid_segments(mesh, a.frames, a.face_labels);
    double at_knee = INFINITY;
    for (const auto& loop : split.loops)
      at_knee = std::min(at_knee, (loop_centroid(mesh, loop) - a.joints[1]).norm());
    EXPECT_LT(at_knee, 0.015 * mesh.bbox_diagonal());
  }
}

TEST(SplitNonrigidSegments, AChainCutIsFoundInALongSequenceFittedOnSpreadFrames) {
  // The knee of the test above in a sequence of 64 frames (its eight poses, eight times): more
  // frames than a chain is fitted on, so the cut is decided on frames spread over the sequence.
  const double top = 0.2, knee = 0.8;
  const std::vector<std::vector<double>> poses = top_turns_and_small_knee_turns();
  std::vector<std::vector<double>> bend;
  for (int repeat = 0; repeat < 8; ++repeat)
    bend.insert(bend.end(), poses.begin(), poses.end());
  const std::vector<std::vector<double>> twist(bend.size(), {0.0, 0.0});
  auto a = test::smooth_chain({top, knee}, bend, twist, 0.5);
  a.face_labels =
      test::labels_by_centroid(a.mesh, [&](const Eigen::Vector3d& c) { return c.z() > top ? 1 : 0; });
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  ASSERT_EQ(a.frames.rows(), 64);
  const SegmentSplit split = split_nonrigid_segments(mesh, a.frames, a.face_labels);
  ASSERT_EQ(split.num_splits, 1);
  ASSERT_EQ(split.loops.size(), 1u);
  EXPECT_LT((loop_centroid(mesh, split.loops[0]) - a.joints[1]).norm(), 0.015 * mesh.bbox_diagonal());
}

/// Per frame, the turns (radians) at a limb's top and at its two knees: the knees bend by up to
/// 50 degrees, alone, together and against each other.
std::vector<std::vector<double>> two_knee_turns() {
  const double deg = kDegree;
  return {{0, 0, 0},           {30 * deg, 0, 0},          {0, 45 * deg, 0},
          {0, 0, 50 * deg},    {-20 * deg, 40 * deg, 45 * deg}, {10 * deg, -35 * deg, 40 * deg},
          {0, 30 * deg, -30 * deg}, {25 * deg, 50 * deg, 50 * deg}};
}

TEST(ChainFit, ALongerChainFindsBothKneesOfALimbBendingInTwoPlaces) {
  // A tube turning at z = -1 and at two knees, z = 0.2 and z = 1.0, every joint blended over
  // `band` on either side; the limb is every vertex above z = -1.6, measured along z from
  // there, its parent static. The best two-bone chain has one knee; a third bone added at the
  // best level, with the first joint chosen again with it held, has both knees, leaves a small
  // fraction of the two-bone chain's residual and turns by each knee's angle where that knee
  // turns alone.
  const std::vector<std::vector<double>> bend = two_knee_turns();
  const std::vector<std::vector<double>> twist(bend.size(), {0.0, 0.0, 0.0});
  {
    const double band = 0.25;
    const auto a = test::smooth_chain({-1.0, 0.2, 1.0}, bend, twist, band);
    const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
    detail::ChainInput in = limb_below_the_base(mesh, bend.size());
    std::vector<double> levels;  // 0.2 apart: the knees at 1.8 and 2.6 among them
    for (int i = 1; i <= 17; ++i) levels.push_back(0.2 * i);
    detail::ChainFit two;
    detail::fit_two_bone_chains(mesh, a.frames, in, levels, two);
    ASSERT_FALSE(two.frame_angle.empty());
    detail::ChainFit three;
    detail::fit_longer_chains(mesh, a.frames, in, {two.t}, levels, three);
    ASSERT_EQ(three.levels.size(), 2u);
    // The two-bone chain's joint chosen again with the added one held (as segment_split does).
    detail::fit_longer_chains(mesh, a.frames, in, {three.added}, levels, three);
    ASSERT_EQ(three.levels.size(), 2u);
    ASSERT_EQ(three.joint_frame_angle.size(), 2u);
    EXPECT_NEAR(three.levels[0], 1.8, 0.05);
    EXPECT_NEAR(three.levels[1], 2.6, 0.05);
    EXPECT_LT(three.cost, 0.3 * 0.3 * two.cost);
    // Frame 2: the first knee alone turns by 45 degrees; frame 3: the second alone by 50.
    EXPECT_NEAR(three.joint_frame_angle[0][2], 45 * kDegree, 5 * kDegree);
    EXPECT_LT(three.joint_frame_angle[1][2], 5 * kDegree);
    EXPECT_NEAR(three.joint_frame_angle[1][3], 50 * kDegree, 5 * kDegree);
    EXPECT_LT(three.joint_frame_angle[0][3], 5 * kDegree);
  }
}

/// Nine frames whose limb top turns by up to 60 degrees and whose two knees by 16-20 degrees,
/// alone and together.
std::vector<std::vector<double>> top_turns_and_two_small_knee_turns() {
  const double deg = kDegree;
  return {{0, 0, 0},           {40 * deg, 0, 0},          {-50 * deg, 0, 0},
          {0, 20 * deg, 0},    {0, 0, 20 * deg},          {30 * deg, -17.6 * deg, 16 * deg},
          {-20 * deg, 16 * deg, -20 * deg}, {60 * deg, 0, 0}, {0, 0, 0}};
}

TEST(SplitNonrigidSegments, ALimbBendingAtTwoKneesGetsAThreeBoneChain) {
  // The limb of AChainCutGivesAKneeThatNoRigidCutFinds (z > 0.2, one segment, its top turning
  // at its border with the base) with two knees, at z = 0.8 and z = 1.4, each turning by 16-20
  // degrees in a few frames, every joint blended over `band` on either side: no rigid cut
  // takes a knee (the bends are small and blended), one two-bone chain leaves more than its
  // residual limit, and a three-bone chain has both knees. With max_chain_bones = 2 the
  // two-bone chain is refused on its residual and the limb is not cut.
  const double top = 0.2, knee1 = 0.8, knee2 = 1.4;
  const std::vector<std::vector<double>> bend = top_turns_and_two_small_knee_turns();
  const std::vector<std::vector<double>> twist(bend.size(), {0.0, 0.0, 0.0});
  for (const double band : {0.25, 0.35, 0.5}) {
    SCOPED_TRACE(band);
    auto a = test::smooth_chain({top, knee1, knee2}, bend, twist, band);
    a.face_labels =
        test::labels_by_centroid(a.mesh, [&](const Eigen::Vector3d& c) { return c.z() > top ? 1 : 0; });
    const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
    const double diagonal = mesh.bbox_diagonal();
    const SegmentSplit split = split_nonrigid_segments(mesh, a.frames, a.face_labels);
    EXPECT_GE(split.num_splits, 2);  // 3-4 bones in the limb
    EXPECT_LE(split.num_splits, 3);
    for (const int j : {1, 2}) {
      double nearest = INFINITY;
      for (const auto& loop : split.loops)
        nearest = std::min(nearest, (loop_centroid(mesh, loop) - a.joints[j]).norm());
      EXPECT_LT(nearest, 0.015 * diagonal) << "knee " << j;
    }
    SegmentSplitOptions two_bones;
    two_bones.max_chain_bones = 2;
    EXPECT_EQ(split_nonrigid_segments(mesh, a.frames, a.face_labels, {}, two_bones).num_splits, 0);
  }
}

}  // namespace

TEST(SplitNonrigidSegments, ANearlyRigidLimbsChainCutIsNotMergedBack) {
  // The knee tube (a limb z > 0.2 on a static base, both joints blended over 0.5 on either
  // side) turning at its top by 35 degrees in two frames and at its knee (z = 0.8) by 21 in two
  // others, at rest in 25: the limb is nearly rigid over the sequence (under the merge's
  // rigid_tolerance), its knee bends only as a smooth blend (the parts' rigid fits turn under
  // 20 degrees, as crane's leg does), so the chain cut finds it and the rigid merge that follows
  // would merge its parts back. The pipeline keeps the cut: a joint at the knee; with
  // keep_chain_cuts off (the old rule) the limb is one segment again.
  const double top = 0.2, knee = 0.8, band = 0.5, deg = kDegree;
  std::vector<std::vector<double>> bend = {
      {0, 0}, {35 * deg, 0}, {-35 * deg, 0}, {0, 21 * deg}, {0, -21 * deg}};
  bend.resize(bend.size() + 24, {0.0, 0.0});
  const std::vector<std::vector<double>> twist(bend.size(), {0.0, 0.0});
  auto a = test::smooth_chain({top, knee}, bend, twist, band);
  a.face_labels =
      test::labels_by_centroid(a.mesh, [&](const Eigen::Vector3d& c) { return c.z() > top ? 1 : 0; });
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  const double diagonal = mesh.bbox_diagonal();
  const SegmentSplit split = split_nonrigid_segments(mesh, a.frames, a.face_labels);
  ASSERT_EQ(split.num_splits, 1);
  ASSERT_FALSE(split.chain_cut_edges.empty());
  // The premise: without the kept edges the merge undoes the cut; with them it does not.
  EXPECT_EQ(merge_segments(mesh, a.frames, split.labels.face_labels).num_segments, 2);
  EXPECT_EQ(merge_segments(mesh, a.frames, split.labels.face_labels, {}, split.chain_cut_edges)
                .num_segments,
            3);
  const SkeletonPipelineResult r = skeleton_pipeline(mesh, a.frames, a.face_labels, {});
  EXPECT_EQ(r.labels.num_segments, 3);
  EXPECT_LT(test::nearest_joint(r.skeleton, a.joints[1]), 0.01 * diagonal);
  SkeletonPipelineOptions old;
  old.split.keep_chain_cuts = false;
  const SkeletonPipelineResult o = skeleton_pipeline(mesh, a.frames, a.face_labels, {}, old);
  EXPECT_EQ(o.labels.num_segments, 2);
  EXPECT_GT(test::nearest_joint(o.skeleton, a.joints[1]), 0.05 * diagonal);
  EXPECT_LT(r.rig.error_percent, 0.5 * o.rig.error_percent);
  // A kept edge out of range is refused.
  EXPECT_THROW(merge_segments(mesh, a.frames, split.labels.face_labels, {}, {mesh.num_edges()}),
               InvalidInput);
  EXPECT_THROW(merge_segments(mesh, a.frames, split.labels.face_labels, {}, {-1}), InvalidInput);
}
