#pragma once
/// \file rig.h
/// \brief A rig that reproduces the motion of a segmented animated mesh (SPEC 6, beyond the
/// thesis): one bone per segment, a rigid transform per segment and frame (weighted Kabsch
/// from the reference frame), skin weights blended across the boundaries and refined by least
/// squares against the frames, and the reconstruction error of linear blend skinning with
/// them.
///
/// Bones, as a Blender armature needs them (all in the reference frame's coordinates):
///   - bone s deforms segment s (weights column s); its parent is the bone of the parent
///     segment (KinematicSkeleton::segment_parent), -1 for a root;
///   - head: the joint to the parent (the point the two parts turn about, skeleton.h), or for a
///     root the tree's volume centre (KinematicSkeleton::root_heads, when given), else the
///     segment's centroid; tail: the joint to the only child when there is one, the
///     far end of the segment for a leaf (along head -> centroid, the 95th percentile of the
///     vertices' extent), the centroid when there are several children; a root with several or
///     no children points along the segment's principal axis, towards its larger extent (95th
///     percentile). The principal axis is that of the solid the segment encloses (its faces
///     plus a fan over each cycle of its border, where the neighbours attach), or of its surface
///     when it encloses no volume (a sheet): a stout part's surface, open where its limbs
///     attach, has nearly equal moments. Every bone is at least 1% of the diagonal long and no
///     two bones have the same head and tail.
///   - refine_rig (rig_refinement.h, on in the pipeline by default) then moves each child's
///     head to the point its motion and its parent's agree on (near the joint above);
///   - z_axis: the bone's roll, the segment's second principal axis made orthogonal to the bone;
///   - rest matrix: Blender's Bone.matrix_local, columns x = y cross z, y along the bone, z the
///     roll axis, and the head.
/// Per frame, bone s moves rigidly: x_k = R_ks x + t_ks for a point x of the reference frame.
/// In Blender (armature object at the identity), pose_bone.matrix = T_ks @ bone.matrix_local.
/// The motion counts as articulated when the rig reproduces it within 2.2% of the diagonal (RMS)
/// and the enclosed volume stays within a factor 2 of the reference frame's in every frame
/// (rig.cpp): rigid parts turning about joints keep both, cloth or a collapse does not.

#include "meshseg/animation.h"
#include "meshseg/mesh.h"
#include "meshseg/segmentation.h"
#include "meshseg/skeleton.h"

namespace meshseg {

struct RigOptions {
  /// Geodesic width, on each side of a boundary, over which the weights blend from 0.5 to the
  /// segment's own 1 (fraction of the bounding-box diagonal; default 0.03; must be > 0).
  double blend_width = 0.03;
  /// Refine the weights near the boundaries by least squares against the frames (default true;
  /// false: the geometric blend only).
  bool refine_weights = true;
  /// Add one non-deforming bone "root" per tree at its volume centre, the parent of the tree's
  /// root bone, keyed with that bone's motion (add_root_bones; default true; false: the
  /// thesis' tree, the root segment's bone is the root).
  bool root_bone = true;
};

struct Rig {
  int num_bones = 0;  ///< = number of segments
  /// #V by #bones skin weights, rows non-negative and summing to 1: at most two non-zero per
  /// row from fit_rig, at most four after refine_rig (rig_refinement.h).
  MatrixXdRow weights;
  /// K by 12 #bones: for frame k and bone s, columns 12 s .. 12 s + 11 hold R_ks (3 by 3,
  /// row-major) then t_ks, the rigid motion from the reference frame to frame k.
  FrameMatrix transforms;
  MatrixX3d bone_heads;   ///< #bones by 3, reference frame
  MatrixX3d bone_tails;   ///< #bones by 3, reference frame
  MatrixX3d bone_z_axes;  ///< #bones by 3 unit roll axis, orthogonal to tail - head
  /// #bones by 16: row s is bone s's 4 by 4 rest matrix, row-major (Blender's
  /// Bone.matrix_local): columns x = y cross z, y = unit (tail - head), z = bone_z_axes, head.
  MatrixXdRow rest_matrices;
  VectorXi bone_parents;  ///< #bones parent bone, -1 for a root
  /// #bones 1 where the head is the parent's tail (Blender's use_connect).
  VectorXi bone_connected;
  /// The non-deforming root bones (add_root_bones), one per tree, empty without: root bone r
  /// is the parent of bone root_bone_children(r) (a bone whose bone_parents is -1) and moves
  /// with that bone's transform in every frame (so the child's motion relative to it is the
  /// identity). It has no weights column and is not counted in num_bones. Heads, tails, roll
  /// axes and rest matrices as the bones' (#R by 3, #R by 16).
  VectorXi root_bone_children;
  MatrixX3d root_bone_heads;
  MatrixX3d root_bone_tails;
  MatrixX3d root_bone_z_axes;
  MatrixXdRow root_rest_matrices;
  /// K RMS over the vertices of |LBS(weights, transforms) - frame| per frame, % of the
  /// reference frame's bounding-box diagonal.
  VectorXd frame_error_percent;
  double error_percent = 0.0;        ///< RMS over vertices and frames, % of the diagonal
  double max_error_percent = 0.0;    ///< largest vertex error over all frames, % of the diagonal
  double rigid_error_percent = 0.0;  ///< RMS with each vertex moved by its own segment only
  /// RMS rigid error of the segments' cores (vertices at least blend_width from any boundary,
  /// moved by their segment's transform): how far the parts themselves are from rigid, whatever
  /// happens at the joints. Small for articulated motion, large for cloth.
  double core_error_percent = 0.0;
  /// Smallest and largest ratio, over the frames, of the enclosed volume to the reference
  /// frame's (holes capped); both 1 when the surface encloses no volume.
  double min_volume_ratio = 1.0;
  double max_volume_ratio = 1.0;
  /// error_percent at most 2.2 and the volume ratios within [0.5, 2]: the rig reproduces a
  /// skeletal motion. When false the rig is still returned, but it is not a faithful skeleton
  /// (e.g. cloth).
  bool articulated = true;
};

/// \brief Fit the rig of a segmented animated mesh.
/// \param reference the reference frame's mesh.
/// \param frames K by 3#V positions, the motion to reproduce.
/// \param skeleton the kinematic skeleton of the same segmentation.
/// \param labels the segmentation (face and vertex labels, skeleton's segments).
/// \throw InvalidInput for frames of the wrong width or with a non-finite position, labels
///   that do not match the mesh or the skeleton, options out of range.
Rig fit_rig(const Mesh& reference, const Eigen::Ref<const FrameMatrix>& frames,
            const KinematicSkeleton& skeleton, const Labels& labels,
            const RigOptions& options = {});

/// \brief Add the non-deforming root bones (Rig::root_bone_children ..., replacing any): per
/// tree of the skeleton, a bone from its volume centre (KinematicSkeleton::volume_centres)
/// towards its root bone's head (along that bone when the head is within 1% of the diagonal of
/// the centre), 5% of the diagonal long, halved (down to 1%) until its 9 samples are inside the
/// rest mesh; its roll the root bone's. No other bone changes. Returns how many of the root
/// bones' samples are outside (0 unless the centre itself is on the surface).
/// \throw InvalidInput for a skeleton whose volume_centres do not have one finite row per root
///   or a rig whose bone arrays do not match the skeleton's segments.
int add_root_bones(const Mesh& reference, const KinematicSkeleton& skeleton, Rig& rig);

/// \brief Bone s's rest frame, the one place it is computed: bone_z_axes row s = z and
/// rest_matrices row s = [y cross z, y, z, head] (Blender's Bone.matrix_local).
/// \pre y is unit (tail - head), z unit and orthogonal to y.
void set_bone_rest_frame(Rig& rig, int s, const Eigen::Vector3d& y, const Eigen::Vector3d& z);

/// \brief Recompute a rig's errors and articulated flag (frame_error_percent to articulated)
/// from its weights (any number per vertex) and transforms, as fit_rig computes them: after
/// the weights or transforms changed (refine_rig).
/// \throw InvalidInput for frames, labels or a rig that do not match the mesh, a blend_width
///   out of range.
void measure_rig(const Mesh& reference, const Eigen::Ref<const FrameMatrix>& frames,
                 const Labels& labels, const RigOptions& options, Rig& rig);

}  // namespace meshseg
