#pragma once
/// \file bone_names.h
/// \brief Bone names in Blender's convention (issue 17 item 5), from the rig's tree and the rest
/// mesh's mirror symmetry:
///   - symmetry: planes through the area centroid, normal to a coordinate axis or to a
///     principal axis of the vertices, that map the rest mesh onto itself (a vertex sample
///     reflected, mean distance to the nearest vertex within 1.5% of the diagonal); of these,
///     the one across which the most bones pair (a slab is symmetric about its middle too),
///     never one whose normal is within 25 degrees of `up` (no body mirrors top to bottom). Two
///     bones other than roots (the body's middle) pair when each one's reflected head and tail
///     are nearest the other's (within 5% of the diagonal) and they lie on opposite sides; the pair gets ".L" (the side the plane's
///     normal points to, the normal's largest component positive: +x is Blender's left) and
///     ".R", and the same name otherwise, so Blender's pose mirroring (X-Axis Mirror, Paste
///     Flipped) finds them;
///   - mirrored limbs: two chains leaving the same bone, ending on opposite sides, whose bones
///     pair only with each other's and in order (or, none pairing, whose end tails mirror
///     within 5% of the diagonal, 10% when their first heads do) are one limb cut at its own
///     places on each side (crane's legs): each bone gets its chain's suffix, paired or not,
///     the limb is named as a pair, and its numbers are aligned so that partners share theirs
///     (between two pairs the side with more bones numbers them; each bone of the other side
///     takes the number of the one nearest its mirrored midpoint, in order; the rest are skipped);
///   - place, per chain leaving the root (a child of a root bone and its descendants): a chain
///     (not a mirrored limb's) whose descendants include a pair is the spine ("spine_1", ... for the bones up to the
///     first branch); a paired chain leaving a head (a bone a spine leaves downwards, more
///     down than across: the body hangs below it) and ending above that spine's start, or
///     leaving a spine's last bone and rising (more up than across) above that bone's top (a
///     quadruped's ears), is the head's ("head_1.L": ears, horns; the issue names no ear); another paired chain
///     ending below its root bone's head along `up` and within 15% of the mesh's height above
///     its lowest point is a leg, otherwise an arm; an unpaired chain ending on the mirror plane (within 5% of the
///     diagonal) of a body with pairs is the neck with its last bone the head when it ends
///     above, otherwise the tail. Any other (unpaired) chain is named by the tree and the rest
///     pose: a spine when its end branches; a leg when it ends below its root bone's head and
///     within those 15% of the ground; leaving a spine's last bone, the neck (last bone the
///     head) when its end is the highest of those unbranched chains and it rises (more up than
///     across) above that bone's end, the others arms; else a limb (nothing tells a tail from
///     an arm or a neck). No .L / .R outside mirror pairs and limbs. Bones after a branch inside a chain
///     are numbered ("bone_7"), the root bone is "root" (or "body" below a non-deforming root
///     bone, Rig::root_bone_children). Chains of the same place get a number from the second on
///     ("leg2_1.L").
/// Bone i of a chain is "<place>_<i>" counted from the root (a one-bone chain: "<place>"; in a
/// mirrored limb, i is the bone's number along the limb).
/// Names that would repeat get "-<bone index>" before the suffix (a pair: its lower index).

#include "meshseg/mesh.h"
#include "meshseg/rig.h"

#include <string>
#include <vector>

namespace meshseg {

struct BoneNameOptions {
  /// The up axis of the rest mesh's coordinates (0 x, 1 y, 2 z; default 2, Blender's).
  int up_axis = 2;
};

/// \brief One name per bone (rig.num_bones), unique.
/// \throw InvalidInput for an up_axis outside 0..2.
std::vector<std::string> bone_names(const Mesh& reference, const Rig& rig,
                                    const BoneNameOptions& options = {});

/// \brief One name per non-deforming root bone (Rig::root_bone_children): "root", then "root2",
/// ... (bone_names then calls the bones they carry "body", "body2", ...).
std::vector<std::string> root_bone_names(const Rig& rig);

/// \brief The rest mesh's best mirror plane (see bone_names; the one of least distance, not the
/// one pairing the most bones): returns false when none is found;
/// else the unit normal (largest component positive) and the offset d (plane: n . x = d).
bool mirror_plane(const Mesh& reference, Eigen::Vector3d& normal, double& offset);

}  // namespace meshseg
