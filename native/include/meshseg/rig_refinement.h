#pragma once
/// \file rig_refinement.h
/// \brief A fitted rig (rig.h) refined against the frames with its hierarchy kept: weight and
/// transform updates alternate as in SSDR (Le and Deng 2012, "Smooth skinning decomposition
/// with rigid bones"; 2014, "Robust and accurate skeletal rigging from mesh sequences"), with
/// joint constraints, seeded by the segmentation's rig (fit_rig's weights and transforms):
///
///   - first free_iterations rounds with free transforms: per frame and bone, the rigid motion
///     that best fits what the other bones leave of the frame at the bone's vertices (weighted
///     Kabsch); then each child's head (its joint) moves to the point its motion and its
///     parent's agree on best over the frames, held near the boundary centroid and
///     inside the rest mesh;
///   - then `iterations` rounds (more for few frames, where rounds are cheap and converge
///     slowly) with the joints kept: per frame and bone, parents first, the
///     same fit with the head as one more point pulled to where the parent's transform takes
///     it (and each child's head in the parent's fit, pulled to where the child's takes it),
///     stiffened until it is within 0.5% of the diagonal of it in every frame: bones rotate
///     about their joints and the armature stays a kinematic chain. A root moves freely.
///     After each round the joints move again to where the two bones now turn about. Of the
///     states these rounds pass through, the one of least error is kept (a transform update
///     can raise it: each bone follows its parent's new motion). When the first rounds leave
///     a large error (chain_error: parts that are not rigid, whose rigid motion drags the
///     chains hanging from them), the rounds start again from the free rounds' state with
///     each joint pulling its parent with a share of the chain below it, the joints moved
///     on every round, still held; with at most 30 frames the held rounds run once more
///     from the free rounds' state with stiffer joint springs, the better state kept;
///   - weights, per vertex: non-negative least squares over the frames with the weights summing
///     to 1, on at most 4 bones chosen among 16 candidates (its segment's bone and the bones
///     whose motion alone follows the vertex best, anywhere in the skeleton), pulled towards
///     the mean of the neighbouring vertices' weights (smooth weights).
///
/// The parents do not change; heads move to the joints found (a connected parent's tail with
/// them) and the rest matrices follow (same roll axis, made orthogonal to the bone); measure_rig
/// (rig.h) recomputes the errors afterwards.

#include "meshseg/animation.h"
#include "meshseg/mesh.h"
#include "meshseg/rig.h"
#include "meshseg/segmentation.h"

namespace meshseg {

struct RigRefinementOptions {
  /// Alternations of a free transform update (every bone its best rigid motion) and a weight
  /// update, after which each joint moves to the point its two bones turn about (default 2).
  int free_iterations = 2;
  /// Then alternations of a joint-constrained transform update and a weight update (default 8;
  /// times 60 / frames, rounded down, at most 5 times, for fewer than 60 frames: 40 for 10
  /// poses; 0 = no refinement at all).
  int iterations = 8;
  /// Most bones that deform one vertex (default 4, what game engines take; 1 to 4).
  int max_influences = 4;
  /// Release a joint whose two bones' free motions agree on no point within this mean distance
  /// over the frames (fraction of the diagonal; default 0 = hold every joint): its bone then
  /// moves freely, as a root does, and the chain is broken there. For a segmentation whose
  /// boundaries are not where the parts turn (fit_pipeline_rig's second try).
  double release_gap = 0.0;
  /// When the first 2 joint-held rounds leave an RMS error above this (fraction of the
  /// diagonal; default 0.008, 0 = never), the joint-held rounds start again from the free
  /// rounds' state with each joint pulling its parent with a share of the weight of the whole
  /// chain below it, and the joints moved every round: for parts that are not rigid, whose own
  /// rigid motion would drag the limbs hanging from them (cat-poses' torso); joints stay held.
  double chain_error = 0.008;
  /// For at most 30 frames (where the joint-held rounds run several times over and cost
  /// little), they run a second time from the free rounds' state with the joint springs at
  /// this weight (fraction of the bone's vertices; the first run's is 0.1), and the state of
  /// least error of both runs is kept (default 0.2; 0 = one run).
  double second_joint_weight = 0.2;
};

/// \brief Refine the rig's weights and transforms in place (rig.weights, rig.transforms).
/// \param reference the reference frame's mesh (the rig's rest pose).
/// \param frames K by 3#V positions, the motion the rig reproduces.
/// \param labels the segmentation the rig was fitted to (vertex labels = bones).
/// \param rig a rig from fit_rig on the same mesh, frames and labels.
/// \throw InvalidInput for frames, labels or a rig that do not match the mesh, options out of
///   range.
void refine_rig(const Mesh& reference, const Eigen::Ref<const FrameMatrix>& frames,
                const Labels& labels, Rig& rig, const RigRefinementOptions& options = {});

}  // namespace meshseg
