// The per-frame boundary function (animation.h): FrameBoundaryEvaluator against the plain
// per-frame features and evaluate().
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "meshseg/adaboost.h"
#include "meshseg/animation.h"
#include "meshseg/edge_features.h"
#include "meshseg/errors.h"
#include "meshseg/skeleton.h"
#include "procedural_animations.h"

namespace meshseg {
namespace {

/// A model with stumps on every feature (pose-dependent and pose-invariant, side, ring and the
/// dihedral angle), thresholds at the medians of the reference's features so that they split.
BoostedStumps every_feature_model(const MatrixXdRow& X) {
  BoostedStumps model;
  model.num_features = kNumEdgeFeatures;
  for (int j = 0; j < kNumEdgeFeatures; ++j) {
    std::vector<double> column(X.col(j).data(), X.col(j).data() + X.rows());
    std::nth_element(column.begin(), column.begin() + column.size() / 2, column.end());
    // 66 stumps: more than one 64-bit word of pose-invariant votes per edge.
    model.stumps.push_back({j, column[column.size() / 2], j % 2 ? 1 : -1, 0.1 + 0.01 * j});
    model.stumps.push_back({j, column[column.size() / 3], 1, 0.05});
  }
  return model;
}

TEST(FrameBoundaryEvaluator, EqualsEvaluateOfThePosedFeaturesWithShuffledVertices) {
  // The evaluator poses the frames on the reference renumbered by spatial rank: with the
  // vertices numbered at random (far from that order), H must still be the plain features'
  // evaluate() bit for bit, edge by edge in the input's edge numbering.
  const auto a = test::bending_tube({0.0, 0.7, 1.3});
  const int nv = static_cast<int>(a.mesh.V.rows());
  std::vector<int> old_of(nv), new_of(nv);
  for (int i = 0; i < nv; ++i) old_of[i] = i;
  std::mt19937 rng(11);
  std::shuffle(old_of.begin(), old_of.end(), rng);
  for (int i = 0; i < nv; ++i) new_of[old_of[i]] = i;
  MatrixX3d V(nv, 3);
  for (int i = 0; i < nv; ++i) V.row(i) = a.mesh.V.row(old_of[i]);
  MatrixX3i F = a.mesh.F;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) F(f, k) = new_of[a.mesh.F(f, k)];
  FrameMatrix frames(a.frames.rows(), a.frames.cols());
  for (Eigen::Index k = 0; k < frames.rows(); ++k)
    for (int i = 0; i < nv; ++i)
      frames.row(k).segment<3>(3 * i) = a.frames.row(k).segment<3>(3 * old_of[i]);
  const Mesh mesh = Mesh::from_arrays(V, F);
  const EdgeFeatures reference = edge_features(mesh);
  const BoostedStumps model = every_feature_model(reference.features);
  const auto all = FrameBoundaryEvaluator(mesh, reference.vertex_criteria, model).evaluate(frames);
  ASSERT_EQ(all.H.cols(), mesh.num_edges());
  for (int k = 0; k < frames.rows(); ++k) {
    const Mesh frame = Mesh::from_arrays(frame_positions(frames, k), F);
    const VectorXd expected =
        evaluate(model, edge_features_posed(frame, reference.vertex_criteria).features);
    EXPECT_EQ((expected.transpose() - all.H.row(k)).cwiseAbs().maxCoeff(), 0.0) << "frame " << k;
  }
}

TEST(FrameBoundaryEvaluator, EqualsEvaluateOfThePosedFeatures) {
  const auto a = test::bending_tube({0.0, 0.4, 0.9, 1.3});
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  const EdgeFeatures reference = edge_features(mesh);
  const BoostedStumps model = every_feature_model(reference.features);
  ASSERT_GT(model.stumps.size(), 64u);
  const FrameBoundaryEvaluator evaluator(mesh, reference.vertex_criteria, model);
  // Two batches through one evaluator, as meshseg.animation calls it.
  const auto first = evaluator.evaluate(a.frames.topRows(2));
  const auto second = evaluator.evaluate(a.frames.bottomRows(2));
  const auto all = frame_boundary_functions(mesh, reference.vertex_criteria, a.frames, model);
  for (int k = 0; k < a.frames.rows(); ++k) {
    const Mesh frame = Mesh::from_arrays(frame_positions(a.frames, k), a.mesh.F);
    const VectorXd expected =
        evaluate(model, edge_features_posed(frame, reference.vertex_criteria).features);
    const auto& batch = k < 2 ? first : second;
    EXPECT_EQ((expected.transpose() - batch.H.row(k % 2)).cwiseAbs().maxCoeff(), 0.0)
        << "frame " << k;
    EXPECT_EQ((expected.transpose() - all.H.row(k)).cwiseAbs().maxCoeff(), 0.0) << "frame " << k;
  }
  // Only the maximum (keep_frames false): the same H_max, no per-frame rows.
  const auto max_only = evaluator.evaluate(a.frames, false);
  EXPECT_EQ(max_only.H.rows(), 0);
  ASSERT_EQ(max_only.H_max.size(), all.H_max.size());
  EXPECT_EQ((max_only.H_max - all.H_max).cwiseAbs().maxCoeff(), 0.0);
  // Bad input.
  EXPECT_THROW(evaluator.evaluate(a.frames.leftCols(a.frames.cols() - 3)), InvalidInput);
  EXPECT_THROW(evaluator.evaluate(a.frames.leftCols(a.frames.cols() - 3), false), InvalidInput);
  EXPECT_THROW(FrameBoundaryEvaluator(mesh, reference.vertex_criteria.leftCols(7), model),
               InvalidInput);
  BoostedStumps bad = model;
  bad.stumps[3].feature = kNumEdgeFeatures;
  EXPECT_THROW(FrameBoundaryEvaluator(mesh, reference.vertex_criteria, bad), InvalidInput);
  MatrixXdRow nan_criteria = reference.vertex_criteria;
  nan_criteria(5, 7) = std::nan("");
  EXPECT_THROW(FrameBoundaryEvaluator(mesh, nan_criteria, model), InvalidInput);
}

}  // namespace
}  // namespace meshseg
