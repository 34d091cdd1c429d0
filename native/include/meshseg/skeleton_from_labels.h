#pragma once
/// \file skeleton_from_labels.h
/// \brief The skeleton and rig of an animated mesh from a given segmentation: a result fixed by
/// hand (segments merged, or one split at a painted loop) refitted without the boundary
/// function, the merge or the cuts by motion (skeleton_pipeline.h runs those):
///
///   labels_by_area -> label_boundary_paths -> kinematic_skeleton -> fit_pipeline_rig
///
/// Boundaries come from the labels themselves: the edges between two segments, one path per
/// connected run, so every pair of touching segments can get a joint.

#include "meshseg/animation.h"
#include "meshseg/mesh.h"
#include "meshseg/segmentation.h"
#include "meshseg/skeleton_pipeline.h"

#include <vector>

namespace meshseg {

/// \brief The borders between segments as vertex paths for kinematic_skeleton: per pair of
/// segments, one path per connected run of the edges between them (edges with a face of each;
/// mesh borders are no joint). A run that closes is a closed loop, one with two ends an open
/// path; one that branches (a run touching itself) is walked along every edge twice, which
/// leaves its centroid as it is.
/// \param face_labels #F non-negative segment per face.
/// \throw InvalidInput for labels of the wrong size or negative.
std::vector<VertexPath> label_boundary_paths(const Mesh& mesh, const VectorXi& face_labels);

/// \brief The rig stage of skeleton_pipeline and skeleton_from_labels, on out.skeleton and
/// out.labels: fit_rig, then refine_rig kept when its RMS error is lower (options.refine_rig;
/// when holding every joint is worse, refine_rig again with the joints the motion does not
/// support released, release_gap 1.5% of the diagonal, kept when that is lower); then bone
/// points outside the rest mesh moved in (place_bones_inside) and the bones named
/// (bone_names). Sets out.rig, rig_refined, bone_placement, bone_names and the "rig" seconds.
/// \throw InvalidInput as fit_rig and refine_rig.
void fit_pipeline_rig(const Mesh& reference, const Eigen::Ref<const FrameMatrix>& frames,
                      const SkeletonPipelineOptions& options, SkeletonPipelineResult& out);

struct LabelSkeletonResult : SkeletonPipelineResult {
  /// label_boundary_paths of the renumbered labels, the joints' candidates.
  std::vector<VertexPath> boundary_paths;
};

/// \brief The kinematic skeleton and rig of the segmentation `face_labels` as it is: labels
/// renumbered 0.. by decreasing area (ids no face has are dropped), no segment merged or cut.
/// options.merge is not used; motion_loops is empty and num_motion_cuts 0; seconds: skeleton
/// (with the boundary paths), rig.
/// \param reference the mesh of the reference frame (the rest pose).
/// \param frames K by 3#V positions (animation.h).
/// \param face_labels #F segment per face, any non-negative ids.
/// \throw InvalidInput for labels of the wrong size or negative, frames of the wrong width or
///   with a non-finite position, options out of range.
LabelSkeletonResult skeleton_from_labels(const Mesh& reference,
                                         const Eigen::Ref<const FrameMatrix>& frames,
                                         const VectorXi& face_labels,
                                         const SkeletonPipelineOptions& options = {});

}  // namespace meshseg
