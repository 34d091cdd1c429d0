#pragma once
/// \file animation.h
/// \brief Animated meshes (thesis 4.5, SPEC 6), first stage: the boundary-edge function H on
/// every frame of a sequence with one connectivity, and its per-edge maximum over the frames,
/// the edge function the segmentation pipeline then runs on once (segmentation.h).
///
/// A sequence is `F` (#F by 3) and K frames of positions, passed as a K by 3#V row-major matrix
/// (row k holds x0 y0 z0 x1 y1 z1 ... of frame k: a numpy (K, #V, 3) array reshaped without a
/// copy). The thesis computes the features of every frame from scratch (204 s for a 49-frame
/// horse); here each frame reuses the reference frame's global curvature and SDF
/// (edge_features_posed: both are intrinsic, so an articulated motion changes them little, and
/// they are most of the feature time) and frames are processed in parallel.
///
/// The merged edge function's interest edges are its top quarter (merged_interest_threshold),
/// not H > 0 as in the thesis: the maximum over K frames grows with K, so at a fixed threshold
/// the union of the per-frame regions swallows more of the mesh the longer the sequence.

#include "meshseg/adaboost.h"
#include "meshseg/edge_features.h"
#include "meshseg/mesh.h"

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace meshseg {

/// K by 3#V: row k holds frame k's vertex positions, x y z per vertex in vertex order.
using FrameMatrix = MatrixXdRow;

/// Positions of frame k of `frames` as a #V by 3 matrix (a copy).
MatrixX3d frame_positions(const Eigen::Ref<const FrameMatrix>& frames, int k);

/// \brief Check a sequence: at least one frame, 3#V columns for the #V vertices of F's mesh,
/// every position finite.
/// \throw InvalidInput naming the frame and vertex at fault.
void validate_frames(const Eigen::Ref<const FrameMatrix>& frames, int num_vertices);

struct FrameBoundaryOptions {
  /// Feature options, the same for every frame (default: the thesis 4.3.1 values).
  FeatureOptions features;
};

struct FrameBoundaryFunctions {
  /// n by #E: H of each given frame (rows in the order of the input frames), Mesh::edges() order.
  MatrixXdRow H;
  /// #E per-edge maximum of H over the given frames (SPEC 6).
  VectorXd H_max;
  /// Wall-clock seconds: features (all frames), boundary_function (all frames).
  std::vector<std::pair<std::string, double>> seconds;
};

/// \brief H of the frames of one sequence, with everything that does not depend on the pose
/// prepared once (construct once, call evaluate() on any number of batches of frames):
/// the reference's topology, the edges' side vertices and faces in a spatial order, and the
/// votes of the stumps on pose-invariant features (global curvature and SDF, taken from the
/// reference frame). Per frame only the curvature, the features the model's stumps read and
/// the stumps are computed, edge by edge without a feature matrix. H equals
/// evaluate(model, edge_features_posed(frame, reference_criteria).features) exactly.
class FrameBoundaryEvaluator {
 public:
  /// \throw InvalidInput as frame_boundary_functions() for its arguments other than frames.
  FrameBoundaryEvaluator(const Mesh& reference, const MatrixXdRow& reference_criteria,
                         const BoostedStumps& model, const FrameBoundaryOptions& options = {});
  ~FrameBoundaryEvaluator();
  /// frame_boundary_functions() of these frames. Safe to call from several threads at once.
  /// keep_frames false: only H_max is formed (H left 0 by #E), no n by #E buffer.
  FrameBoundaryFunctions evaluate(const Eigen::Ref<const FrameMatrix>& frames,
                                  bool keep_frames = true) const;
  const Mesh& reference() const { return reference_; }

 private:
  /// Edge e = (a, b) with side vertices c, d (d = c and f1 = -1 on a boundary edge); a, b, c
  /// and d are vertices of ranked_ (spatial ranks), e, f0 and f1 the reference's ids.
  struct EdgeCorners {
    int e, a, b, c, d, f0, f1;
  };
  /// A posed copy of the reference with its curvature buffers and criteria: kept from one
  /// frame and one evaluate() call to the next, so a frame allocates nothing.
  struct FrameWorkspace;
  /// H of the frame posed in `work` (its criteria computed) into H (#E).
  void evaluate_frame(FrameWorkspace& work, double* H) const;

  Mesh reference_;
  MatrixXdRow reference_criteria_;
  BoostedStumps model_;
  FrameBoundaryOptions options_;
  double alpha_sum_ = 0.0;
  /// The reference with its vertices renumbered by spatial rank (vertex i is the reference's
  /// spatial_vertex_order()[i]; faces, corners and edges in the reference's order, so every
  /// sum over a vertex's faces or neighbours runs in the same order and gives the same value):
  /// the frames are posed on it, where a vertex's neighbours lie close in memory.
  Mesh ranked_;
  MatrixXdRow ranked_criteria_;  ///< reference_criteria_ by rank
  std::vector<EdgeCorners> edges_;            ///< in spatial order
  std::vector<char> invariant_stump_;         ///< per stump: reads a pose-invariant feature
  std::vector<char> needs_feature_;           ///< per feature: read by a pose-dependent stump
  std::vector<std::uint64_t> invariant_above_;  ///< per edge (edges_ order), bit per stump
  int words_per_edge_ = 0;
  std::vector<int> needed_;    ///< the pose-dependent features the stumps read
  std::vector<double> votes_;  ///< per stump its vote below and above its threshold
  /// Workspaces not in use (a pool rather than one per thread: a thread waiting in a frame's
  /// inner parallel loop may start another frame).
  mutable std::mutex pool_mutex_;
  mutable std::vector<std::unique_ptr<FrameWorkspace>> pool_;
};

/// \brief H of every frame of `frames`, frames in parallel (TBB), each frame's features
/// multi-threaded as well (FrameBoundaryEvaluator(...).evaluate(frames)).
/// \param reference the mesh of the reference frame (connectivity and the source of the
///   pose-invariant criteria).
/// \param reference_criteria #V by 8 vertex criteria of the reference frame
///   (EdgeFeatures::vertex_criteria).
/// \param frames n by 3#V positions of the frames to evaluate (e.g. every step-th frame).
/// \param model the boundary-edge function.
/// \throw InvalidInput for frames of the wrong width, a non-finite position, a frame whose
///   faces OpenMesh cannot add (a flipped face), reference_criteria of the wrong shape or a
///   malformed model.
FrameBoundaryFunctions frame_boundary_functions(const Mesh& reference,
                                                const MatrixXdRow& reference_criteria,
                                                const Eigen::Ref<const FrameMatrix>& frames,
                                                const BoostedStumps& model,
                                                const FrameBoundaryOptions& options = {});

/// \brief The threshold of the merged edge function: the 0.75 quantile of H_max (its top quarter
/// of edges are interest edges), at least 0.
/// \throw InvalidInput for an empty H_max or a non-finite value.
double merged_interest_threshold(const VectorXd& H_max);

}  // namespace meshseg
