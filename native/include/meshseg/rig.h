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
///   - head: the joint to the parent (the boundary centroid), or the segment's centroid for a
///     root; tail: the joint to the only child when there is one, the far end of the segment
///     for a leaf (along head -> centroid, the 95th percentile of the vertices' extent), the
///     centroid when there are several children; a root with several or no children points
///     along the segment's principal axis, towards its larger extent (95th percentile). The
///     principal axis is that of the solid the segment encloses (its faces plus a fan over each
///     cycle of its border, where the neighbours attach), or of its surface when it encloses no
///     volume (a sheet). Not in the thesis: a stout part's surface, open where its limbs attach,
///     has nearly equal moments (the cow's torso: surface axes 25.8, 24.2, 21.2, the largest
///     pointing down into the belly, the torso bone's tail 11.6% of the diagonal from the true
///     hip; solid axes 21.1, 17.9, 16.4, the largest along the spine, tail 6.9% from the hip).
///     Every bone is at least min_bone_length long and no
///     two bones have the same head and tail.
///   - z_axis: the bone's roll, the segment's second principal axis made orthogonal to the bone.
/// Per frame, bone s moves rigidly: x_k = R_ks x + t_ks for a point x of the reference frame.
/// In Blender (armature object at the identity), pose_bone.matrix = T_ks @ bone.matrix_local.

#include "meshseg/animation.h"
#include "meshseg/mesh.h"
#include "meshseg/segmentation.h"
#include "meshseg/skeleton.h"

namespace meshseg {

struct RigOptions {
  /// Geodesic width, on each side of a boundary, over which the weights blend from 0.5 to the
  /// segment's own 1, as a fraction of the bounding-box diagonal (not in the thesis; SPEC 6 asks
  /// for weights "blended across boundaries": a few percent is a typical skinning falloff).
  double blend_width = 0.03;
  /// Refine the weights by least squares against the frames (SPEC 6, optional): each vertex
  /// within refine_width of a boundary gets the weight w in [0, 1] between its segment and the
  /// one across that best reproduces its positions over all frames, pulled slightly towards the
  /// geometric blend (not in the thesis).
  bool refine_weights = true;
  /// Geodesic distance from a boundary within which weights are refined (fraction of the
  /// diagonal); wider than blend_width so that a boundary placed a little off the true joint
  /// is corrected (not in the thesis).
  double refine_width = 0.08;
  /// The motion counts as articulated when the rig's RMS error (error_percent) is at most this
  /// percentage of the bounding-box diagonal (not in the thesis; SPEC 6 asks that cloth be told
  /// apart by "a high error or a flag"). Measured with the default options
  /// (bench/run_skeleton_quality.py): crane 1.1, pdance 1.0, gt-rig models 0.4-0.8, cat and
  /// lion poses about 2.0, horse-collapse (cloth) 2.3. The margin to the pose sets is small:
  /// their under-segmentation, not their motion, puts them near the line.
  double articulated_max_error_percent = 2.2;
  /// The motion counts as articulated only when the volume the surface encloses (holes capped by
  /// a fan to each hole's centroid) stays, in every frame, between this fraction of the
  /// reference frame's and its inverse (not in the thesis). Rigid parts turning about joints
  /// keep the volume, up to the skinning losses at the joints; a collapse or cloth does not.
  /// With motion-based cuts (SegmentSplitOptions) enough bones reproduce even cloth within
  /// articulated_max_error_percent, so the error alone no longer tells it apart. Measured on the
  /// shared animations: lowest ratio 0.70 on the twisting cylinder, 0.81 cheburashka, 0.87-0.96
  /// on crane, pdance, cow, cat and lion poses, 0.27 on horse-collapse (cloth). A surface that
  /// encloses no volume (a flat sheet) is not tested. 0 = off.
  double articulated_min_volume_ratio = 0.5;
  /// Shortest bone, fraction of the bounding-box diagonal (Blender drops zero-length bones).
  double min_bone_length = 0.01;
};

struct Rig {
  int num_bones = 0;  ///< = number of segments
  /// #V by #bones skin weights, rows summing to 1, at most two non-zero per row.
  MatrixXdRow weights;
  /// K by 12 #bones: for frame k and bone s, columns 12 s .. 12 s + 11 hold R_ks (3 by 3,
  /// row-major) then t_ks, the rigid motion from the reference frame to frame k.
  FrameMatrix transforms;
  MatrixX3d bone_heads;   ///< #bones by 3, reference frame
  MatrixX3d bone_tails;   ///< #bones by 3, reference frame
  MatrixX3d bone_z_axes;  ///< #bones by 3 unit roll axis, orthogonal to tail - head
  VectorXi bone_parents;  ///< #bones parent bone, -1 for a root
  /// #bones 1 where the head is the parent's tail (Blender's use_connect).
  VectorXi bone_connected;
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
  /// error_percent <= articulated_max_error_percent and the volume kept within
  /// articulated_min_volume_ratio: the rig reproduces a skeletal motion. When false the rig is
  /// still returned, but it is not a faithful skeleton (e.g. cloth).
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

}  // namespace meshseg
