#pragma once
// Two-bone (and longer) chain fits inside one segment (private to native/src; used by the motion cuts,
// segment_split.cpp): where no cut leaves two rigid parts because the part's motion is a smooth
// blend of two bones (a foot turning about the ankle, skinned over its whole length), a joint on
// the part's centreline with smoothly blended weights between the bone above and the bone below
// it explains the motion. Linear blend skinning with the parent segment's motion as a third,
// fixed, influence, fitted as SSDR does (Le and Deng 2012: each bone's weighted Kabsch fit to
// what the others leave, then each vertex's non-negative weights summing to 1 by least squares,
// here smoothed over the mesh), the two bones held together at the joint.

#include "meshseg/animation.h"
#include "meshseg/mesh.h"

#include <Eigen/Core>

#include <limits>
#include <vector>

namespace meshseg::detail {

/// Influences of a vertex in a chain fit: the parent's and up to 8 bones'.
constexpr int kMaxInfluences = 9;
/// A vertex takes at most this many of them.
constexpr int kMaxVertexInfluences = 3;
using InfluenceVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxInfluences, 1>;
using InfluenceMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxInfluences, kMaxInfluences>;

/// A vertex's weights in a chain fit's weight step: non-negative, summing to 1, on at most
/// kMaxVertexInfluences of the B influences whose bit is set in `allowed`, minimising
/// w^T G w - 2 c^T w + prior |w - w0|^2 (G B by B positive semi-definite, prior > 0; every such
/// subset is tried). w0 when no subset is feasible.
InfluenceVector simplex_least_squares(const InfluenceMatrix& G, const InfluenceVector& c,
                                      const InfluenceVector& w0, unsigned allowed, double prior);

/// A fit of a segment's motion: one bone or a two-bone chain, blended with the parent's.
struct ChainFit {
  double cost = std::numeric_limits<double>::infinity();  ///< sum over frames of frame_cost
  double t = 0.0;  ///< the joint's level of the distance (input units)
  Eigen::Vector3d joint = Eigen::Vector3d::Zero();  ///< the cross-section centroid at t
  std::vector<double> frame_cost;   ///< sum over the members of area |blend - y|^2, per frame
  std::vector<double> frame_angle;  ///< the two bones' relative rotation per frame (radians)
  // A longer chain (fit_longer_chains): its joints' levels, increasing, the one it added, and
  // per joint the relative rotation of the bones either side of it per frame.
  std::vector<double> levels;
  double added = 0.0;
  std::vector<std::vector<double>> joint_frame_angle;
};

/// The segment's members, their distance along the part from the border with the parent (per
/// mesh vertex, finite on the members) and the parent's rigid motion per frame (12 numbers: R
/// row-major, then t; empty rows = no parent).
struct ChainInput {
  std::vector<int> members;
  std::vector<double> dist;
  std::vector<Eigen::Matrix<double, 12, 1>> parent;  ///< one per frame, or none
  double border_blend = 0.0;  ///< the parent's starting weight falls from 0.5 to 0 over this
};

/// The segment's motion as one bone blended with the parent (no joint): the baseline a chain
/// must improve on.
ChainFit fit_one_bone(const Mesh& mesh, const Eigen::Ref<const FrameMatrix>& frames,
                      const ChainInput& in);

/// Tries a joint at every level in `levels` (increasing) along in.dist; keeps the chain of
/// least total residual in `best`.
void fit_two_bone_chains(const Mesh& mesh, const Eigen::Ref<const FrameMatrix>& frames,
                         const ChainInput& in, const std::vector<double>& levels, ChainFit& best);

/// Tries the chain of the joints at levels `joints` along in.dist and one more at every level
/// of `levels` (increasing; the joints among them) that is not one of them: a chain of
/// joints.size() + 2 bones, fitted as fit_two_bone_chains' chains (every vertex on at most 3
/// influences). Keeps the chain of least total residual in `best`.
void fit_longer_chains(const Mesh& mesh, const Eigen::Ref<const FrameMatrix>& frames,
                       const ChainInput& in, const std::vector<double>& joints,
                       const std::vector<double>& levels, ChainFit& best);

}  // namespace meshseg::detail
