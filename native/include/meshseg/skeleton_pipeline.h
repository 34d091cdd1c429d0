#pragma once
/// \file skeleton_pipeline.h
/// \brief The skeleton and rig of a segmented animated mesh in one call (thesis 4.5, SPEC 6):
///
///   merge_segments -> split_nonrigid_segments -> merge_segments (only after a cut)
///     -> kinematic_skeleton (the segmentation's loops and the cuts') -> fit_rig
///     -> refine_rig (weights and transforms with joint constraints, rig_refinement.h)
///     -> measure_rig -> place_bones_inside (bone_placement.h) -> add_root_bones (rig.h)
///     -> bone_names (bone_names.h)
///
/// The segmentation comes first (segmentation.h, on the merged edge function of animation.h);
/// Python's meshseg.animation.extract_skeleton runs all of it.

#include "meshseg/animation.h"
#include "meshseg/bone_names.h"
#include "meshseg/bone_placement.h"
#include "meshseg/mesh.h"
#include "meshseg/rig.h"
#include "meshseg/rig_refinement.h"
#include "meshseg/segmentation.h"
#include "meshseg/skeleton.h"

#include <string>
#include <utility>
#include <vector>

namespace meshseg {

/// The user options of the skeleton stages (every other choice is a named constant of its stage).
struct SkeletonPipelineOptions {
  SegmentMergeOptions merge;  ///< rigid_tolerance
  SegmentSplitOptions split;  ///< chain_cuts
  SkeletonOptions skeleton;   ///< root_at_volume_centre (native only)
  RigOptions rig;             ///< blend_width, refine_weights, root_bone
  /// Refine fit_rig's weights and transforms against the frames with the joints kept
  /// (refine_rig, kept when its RMS error is lower; default true; false: fit_rig's rig, one
  /// rigid fit per segment blended across its boundaries, whose bones come apart at the joints).
  bool refine_rig = true;
  RigRefinementOptions refinement;  ///< iterations, max_influences (named constants for users)
  BonePlacementOptions placement;   ///< move_joints (native only)
  BoneNameOptions names;            ///< up_axis (default z, Blender's)
};

struct SkeletonPipelineResult {
  /// The final segmentation: labels 0.. by decreasing area, one bone per segment.
  Labels labels;
  /// The vertex loops of the cuts made by motion (SegmentSplit::loops) and how many cuts.
  std::vector<VertexPath> motion_loops;
  int num_motion_cuts = 0;
  KinematicSkeleton skeleton;
  Rig rig;
  /// The rig is refine_rig's (false: fit_rig's, refine_rig off or no better).
  bool rig_refined = false;
  /// Bone samples outside the rest mesh before and after place_bones_inside.
  BonePlacement bone_placement;
  /// One name per bone in Blender's convention (bone_names.h; mirror pairs .L / .R).
  std::vector<std::string> bone_names;
  /// One name per non-deforming root bone (root_bone_names: "root", "root2", ...).
  std::vector<std::string> root_bone_names;
  /// The root bones' samples outside the rest mesh (add_root_bones; 0 unless a centre is on
  /// the surface).
  int root_bone_samples_outside = 0;
  /// Wall-clock seconds per stage: merge, split (with the second merge), skeleton, rig (fit,
  /// refinement and errors).
  std::vector<std::pair<std::string, double>> seconds;
};

/// \brief Merge, cut by motion, merge again, build the kinematic skeleton and fit the rig.
/// \param reference the mesh of the reference frame.
/// \param frames K by 3#V positions (animation.h), the reference frame among them or not.
/// \param face_labels #F segment per face (Segmentation::labels.face_labels).
/// \param boundary_loops the segmentation's boundary loops (Segmentation::boundary_loops).
/// \throw InvalidInput for labels of the wrong size or negative, a loop with a vertex out of
///   range or a step that is not an edge, frames of the wrong width or with a non-finite
///   position, options out of range.
SkeletonPipelineResult skeleton_pipeline(const Mesh& reference,
                                         const Eigen::Ref<const FrameMatrix>& frames,
                                         const VectorXi& face_labels,
                                         const std::vector<VertexPath>& boundary_loops,
                                         const SkeletonPipelineOptions& options = {});

}  // namespace meshseg
