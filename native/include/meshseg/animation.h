#pragma once
/// \file animation.h
/// \brief Animated meshes (thesis 4.5, SPEC 6), first stage: the boundary-edge function H on
/// every frame of a sequence with one connectivity, and its per-edge maximum over the frames,
/// the edge function the segmentation pipeline then runs on once (segmentation.h).
///
/// A sequence is `F` (#F by 3) and K frames of positions, passed as a K by 3#V row-major matrix
/// (row k holds x0 y0 z0 x1 y1 z1 ... of frame k: a numpy (K, #V, 3) array reshaped without a
/// copy). The thesis computes the features of every frame from scratch (204 s for a 49-frame
/// horse); here each frame reuses the reference frame's pose-invariant criteria
/// (edge_features_posed) and frames are processed in parallel.

#include "meshseg/adaboost.h"
#include "meshseg/edge_features.h"
#include "meshseg/mesh.h"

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
  /// Feature options, the same for every frame (thesis 4.3.1 values).
  FeatureOptions features;
  /// Take the global curvature and the SDF of every frame from the reference frame instead of
  /// recomputing them (not in the thesis, which recomputes everything: both are intrinsic, so an
  /// articulated motion changes them little, and they are over 80% of the feature time: 6-8
  /// times faster per frame). Measured with the provisional model on 6 frames each of crane,
  /// pdance, horse-collapse and cat-poses: the sign of H differs from the full computation on
  /// 1-15% of the edges (many edges have H near 0), the top 15% of edges on 1-10%; the
  /// skeleton table of bench/run_skeleton_quality.py with and without it is in the branch's
  /// report. false = the thesis' full per-frame features.
  bool reuse_pose_invariant_criteria = true;
  /// Interest edges of the merged function are its top `interest_fraction` of edges (never
  /// below H = 0), unless the caller gives a threshold. Not in the thesis (which thresholds at
  /// 0): the maximum over K frames grows with K, so at a fixed threshold the union of the
  /// per-frame regions swallows more of the mesh the longer the sequence (65% of crane's edges
  /// at 0 with the provisional model, 39% on one frame), the regions merge and thinning keeps
  /// a few contours of them. A fixed fraction makes the result independent of K. 0.25 was
  /// chosen on the shared animations with the 50-round model (bench/run_skeleton_quality.py):
  /// at 0.25 the rig error is 0.42% on cow, 0.96% crane, 0.43% pdance, 1.9% cat, 1.2% lion and
  /// only cloth (horse-collapse) and the twisting cylinder were flagged not articulated (before
  /// motion cuts, skeleton.h, which now find the cylinder's missing joint); at 0.15
  /// cat, lion and cow were flagged too (errors 5.8%, 5.4%, 2.2%: the hind legs got no
  /// boundary), though cheburashka's joints sat closer (mean 3.4% vs 5.5% of the diagonal).
  /// 0 = the literal union at threshold 0 (SPEC 6).
  double interest_fraction = 0.25;
};

struct FrameBoundaryFunctions {
  /// n by #E: H of each given frame (rows in the order of the input frames), Mesh::edges() order.
  MatrixXdRow H;
  /// #E per-edge maximum of H over the given frames (SPEC 6).
  VectorXd H_max;
  /// Wall-clock seconds: features (all frames), boundary_function (all frames).
  std::vector<std::pair<std::string, double>> seconds;
};

/// \brief H of every frame of `frames`, frames in parallel (TBB), each frame's features
/// multi-threaded as well.
/// \param reference the mesh of the reference frame (connectivity and, with
///   reuse_pose_invariant_criteria, the source of its criteria).
/// \param reference_criteria #V by 8 vertex criteria of the reference frame
///   (EdgeFeatures::vertex_criteria); only read with reuse_pose_invariant_criteria.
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

/// \brief The threshold of the merged edge function: the (1 - interest_fraction) quantile of
/// H_max, at least 0; 0 when interest_fraction is 0.
/// \throw InvalidInput for an empty H_max, a NaN, or interest_fraction outside [0, 1].
double merged_interest_threshold(const VectorXd& H_max, const FrameBoundaryOptions& options = {});

}  // namespace meshseg
