#pragma once
/// \file bone_placement.h
/// \brief Keeping a rig's bones inside the rest mesh (issue 17 item 4), after fit_rig and
/// refine_rig: a bone point outside (generalised winding number below 0.5, winding_number.h)
/// is moved inside (|w| < 0.5 is outside, for either orientation of the faces). Bone points are the heads and the tails that are no child's head:
///   - a head outside (a root's centroid on a curved part, a cut's centroid on the surface)
///     moves to the middle of the first inside stretch along the inward normal of the nearest
///     vertex (up to 20% of the diagonal deep), and a connected parent's tail with it;
///   - a free tail outside (a leaf's far end, a root's axis end) moves the same way from its
///     nearest vertex, but at most 2% of the diagonal deep (a leaf's end is the part's end, a
///     hoof, a finger tip, just inside its surface), keeping the bone at least 1% long; when
///     only the tail's end is out (the last eighth of the bone), it moves back along the bone
///     to where it leaves the mesh, then 0.4 of the part's radius in (the radius: from the
///     bone's middle to the nearest vertex);
///   - then (move_joints) a bone still leaving the mesh between inside ends (a curved part, a
///     joint near the surface, a root's axis through a concave body; 17 points per bone
///     tested): one of its joints (a head with the parent's tail and the siblings' heads it is
///     connected to, or a free tail, also tried shortened along its bone) moves to the position
///     nearest it (the distance plus any growth of the joint gap |T_child x - T_parent x|, mean
///     over the frames), 0.25-10% of the diagonal away in 26 + 6 directions (the cube's and the
///     gap's principal axes), at which every bone at the joint is inside; where none is, the
///     one with fewest points outside; up to 4 rounds.
/// Only bone_heads, bone_tails, bone_z_axes and rest_matrices change (the transforms and weights
/// do not, so neither does the rig's error).

#include "meshseg/mesh.h"
#include "meshseg/rig.h"

namespace meshseg {

/// Points tested along a bone for being inside the rest mesh.
constexpr int kSamplesPerBone = 9;

/// \brief kSamplesPerBone points evenly from a bone's head to its tail.
MatrixX3d bone_samples(const Eigen::Vector3d& head, const Eigen::Vector3d& tail);

struct BonePlacementOptions {
  /// After the points outside are moved in, move joints (and shorten free tails) until no bone
  /// leaves the mesh between inside ends (default true; false: only points outside move).
  bool move_joints = true;
};

struct BonePlacement {
  int samples = 0;         ///< points sampled along the bones (9 per bone, head to tail)
  int outside_before = 0;  ///< of them outside the rest mesh before
  int outside_after = 0;   ///< ... and after
  int moved_points = 0;    ///< heads, tails and joints moved
};

/// \brief Bone samples outside the rest mesh: 9 per bone, evenly from head to tail.
int bone_samples_outside(const Mesh& reference, const Rig& rig);

/// \brief Move bone points that are outside the rest mesh inside (see the file comment).
/// \param reference the rest (reference frame's) mesh.
/// \param rig a rig of that mesh (fit_rig); changed in place.
/// \param options move_joints.
/// \throw InvalidInput for a rig whose bone arrays do not have num_bones rows (or transforms
///   12 columns per bone) or a parent that is not a bone.
BonePlacement place_bones_inside(const Mesh& reference, Rig& rig,
                                 const BonePlacementOptions& options = {});

}  // namespace meshseg
