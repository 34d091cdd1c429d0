#pragma once
/// \file skeleton.h
/// \brief Kinematic skeleton of an animated mesh (thesis 4.5, figure 4.21; SPEC 6), from one
/// segmentation valid for all frames:
///
///   merge_segments -> split_nonrigid_segments -> merge_segments -> kinematic_skeleton
///
/// (then rig.h fit_rig; skeleton_pipeline.h runs the whole chain). Stage sources: skeleton.cpp
/// (merge, skeleton), segment_split.cpp (motion cuts).
///
/// A joint starts at the centroid of each boundary loop (the part of it shared by the two
/// segments that share most of it, thesis figure 4.21) and moves towards the point the two
/// segments' rigid motions near it move apart least over the frames (the centre they turn
/// about; beyond the thesis: a crease is seldom where a part turns), the more the better those
/// motions fit their vertices, kept inside the mesh; in each frame it is the mean of where the
/// two motions take it. A node sits at the centroid of each segment, recomputed per frame from
/// the same weighted vertices, so the skeleton moves with the mesh. The graph (segments joined
/// by joints) becomes a tree: the maximum spanning tree under shared boundary length, so where
/// boundaries make a cycle the shortest boundary is dropped; per tree, the root is the segment
/// whose solid (its faces, its borders capped) holds the tree's volume centre, or the inside
/// point nearest it (SkeletonOptions::root_at_volume_centre: the body that moves the figure, a
/// pelvis or a torso), or, the thesis' rule, the tree's area centre, the segment whose removal
/// leaves the least area in any one piece (a torso among its limbs, the middle of a chain; the
/// larger segment on a tie; a big head outweighs a smaller body). Arrays
/// follow libigl (forward_kinematics.h): points C, bone edges BE into C, parents P per bone (-1
/// for a root bone).

#include "meshseg/animation.h"
#include "meshseg/mesh.h"
#include "meshseg/segmentation.h"

#include <string>
#include <vector>

namespace meshseg {

struct SegmentMergeOptions {
  /// Neighbours whose union one rigid motion fits within this RMS residual are merged (fraction
  /// of the bounding-box diagonal; default 0.004; 0 = off; ignored with one frame).
  double rigid_tolerance = 0.004;
};

/// \brief Merge slivers (segments under 1% of the area, where contours cross) into the
/// neighbour they share the longest border with, then, greedily, neighbours that move as one
/// (SegmentMergeOptions; not in the thesis, which keeps the boundaries of parts that never
/// move, figure 4.19's ears: a joint that never bends is an extra joint for an animator).
/// \param reference the mesh of the reference frame.
/// \param frames K by 3#V positions (animation.h), the motion the rigidity is judged on.
/// \param face_labels #F segment per face (segmentation.h Labels::face_labels).
/// \return labels renumbered 0.. by decreasing area; vertex labels = segment of the largest
///   area of the vertex's faces.
/// \throw InvalidInput for labels of the wrong size or negative, frames of the wrong width or
///   with a non-finite position, options out of range.
Labels merge_segments(const Mesh& reference, const Eigen::Ref<const FrameMatrix>& frames,
                      const VectorXi& face_labels, const SegmentMergeOptions& options = {});

/// \brief merge_segments that never merges, by rigidity, two segments on either side of one of
/// `kept_edges` (mesh edge indices; SegmentSplit::chain_cut_edges: a chain's joint, judged by
/// its blended bones' turn, which the parts' rigid fits understate). Slivers are merged as
/// before. \throw InvalidInput as merge_segments, or for an edge index out of range.
Labels merge_segments(const Mesh& reference, const Eigen::Ref<const FrameMatrix>& frames,
                      const VectorXi& face_labels, const SegmentMergeOptions& options,
                      const std::vector<int>& kept_edges);

struct SegmentSplit {
  /// Labels renumbered 0.. by decreasing area (as merge_segments').
  Labels labels;
  /// The vertex loops of the cuts (edges between the two parts of each cut; open paths where a
  /// cut ends on another boundary), to pass to kinematic_skeleton with the segmentation's own.
  std::vector<VertexPath> loops;
  int num_splits = 0;
  /// The mesh edges of the chain cuts (between the parts of each chain), for the merge that
  /// follows to keep (merge_segments' kept_edges).
  std::vector<int> chain_cut_edges;
};

struct SegmentSplitOptions {
  /// Cut a limb's end that no rigid cut separates at the joint of a two-bone chain fitted to
  /// its motion (default true; false: rigid cuts only).
  bool chain_cuts = true;
  /// Most bones in one limb's end's chain: a chain that bends but leaves too much residual
  /// has its far part fitted again as a chain, up to this many bones (default 4; 2: two-bone
  /// chains only; at most 8).
  int max_chain_bones = 4;
  /// For a segment well off rigid (above the residual test) that no rigid cut separates: look
  /// for its chain in a limb's middle too (between two neighbours whose borders do not touch, an
  /// upper arm between the body and the forearm; hung from the one on the larger side), and
  /// keep the joints its chain bends at when no longer chain reaches the residual limit
  /// (default true; false: limb ends only, and a chain that leaves too much residual cuts nothing).
  bool nonrigid_chains = true;
  /// A bend's cut that crosses a neighbouring segment's border (a torso's bend level set across
  /// a leg's top) goes round that neighbour instead, one ring of faces in, so the neighbour
  /// borders one part (the side holding most of its border); default true; false: such a cut
  /// ends on the border and is refused.
  bool bend_cuts_round_neighbours = true;
  /// The merge that follows the split (skeleton_pipeline) keeps the chain cuts: a nearly rigid
  /// part whose chain's bones turn by 20 degrees is not merged back because its parts' rigid
  /// fits turn less (default true; false: the rigid merge may undo a chain cut).
  bool keep_chain_cuts = true;
};

/// \brief Cut segments that do not move rigidly where one rigid motion per part explains them
/// best (beyond the thesis, whose segments come from the edge function alone: where the geometry
/// has no crease at a joint, a smooth tube that bends or twists, no boundary is found; the
/// motion-based methods the thesis cites, 4.5, would find it). A segment is tested when its RMS
/// rigid-fit residual over the frames, or in its worst frame, is above a fixed fraction of the
/// diagonal (segment_split.cpp). Cuts are level sets of the geodesic distance, inside the
/// segment, from its border with one neighbour or with all of them (or, for a segment with no
/// neighbour, from one end of its geodesic diameter), so each cut is a loop across the segment and the joint sits at
/// its centroid; the cut of least total residual (both parts' Kabsch residuals over the frames)
/// is taken when it removes most of the residual. Parts are tested again, up to 16 cuts. A cut
/// that ends on the segment's border with another segment (or on a hole) is an open path; a
/// bend's cut (a 20-degree turn in one frame) that crosses a neighbour's border goes round that
/// neighbour (SegmentSplitOptions::bend_cuts_round_neighbours), and one still open is not made. A
/// limb's end that no such cut separates (its motion a smooth blend of two bones, a foot about
/// its ankle), or a limb's middle between two segments (SegmentSplitOptions::nonrigid_chains),
/// is cut at the joint of a two-bone chain fitted to it, when the chain's bones turn
/// by 20 degrees or more in some frame and explain those frames clearly better than one bone
/// (SegmentSplitOptions::chain_cuts); one that bends in several places (a leg at its elbow and
/// wrist), at the joints of a longer chain, each added joint judged as the first
/// (SegmentSplitOptions::max_chain_bones).
/// \param face_labels #F segment per face (e.g. merge_segments' output).
/// \param merge the merge that follows: a segment whose RMS residual is within its
///   rigid_tolerance is cut only at a bend (a rigid cut whose parts turn by 20 degrees, or a
///   chain, whose edges SegmentSplit::chain_cut_edges gives for that merge to keep).
/// \throw InvalidInput for labels of the wrong size or negative, frames of the wrong width or
///   with a non-finite position, a negative rigid_tolerance.
SegmentSplit split_nonrigid_segments(const Mesh& reference,
                                     const Eigen::Ref<const FrameMatrix>& frames,
                                     const VectorXi& face_labels,
                                     const SegmentMergeOptions& merge = {},
                                     const SegmentSplitOptions& options = {});

struct SkeletonOptions {
  /// Root each tree at the segment holding its volume centre and start its root bone there
  /// (false, the default: the thesis' area centre of the tree, its root bone from its node;
  /// true moves a bone end off a true joint on cheburashka, bench/RESULTS.md).
  bool root_at_volume_centre = false;
};

struct KinematicSkeleton {
  int num_joints = 0;    ///< J: boundaries in the tree
  int num_segments = 0;  ///< S: segments (= nodes)
  /// J + S points of the reference frame: rows 0..J-1 joints (near the boundaries, where the
  /// segments turn), rows J..J+S-1 nodes (segment area centroids, node s = segment s).
  MatrixX3d C;
  /// K by 3(J+S): the points in every frame (FrameMatrix layout).
  FrameMatrix C_frames;
  /// Bone edges into C: for a joint j between parent segment p and child segment c, the bones
  /// (node p -> joint j) and (joint j -> node c), parents before children.
  MatrixX2i BE;
  /// #BE parent bone of each bone, -1 for the bones leaving a root node (libigl convention).
  VectorXi P;
  /// #J (parent segment, child segment) of each joint.
  MatrixX2i joint_segments;
  /// #J the boundary vertices each joint started from (their centroid).
  std::vector<VertexPath> joint_vertices;
  /// #S parent segment of each segment, -1 for a root.
  VectorXi segment_parent;
  /// #S the joint joining each segment to its parent, -1 for a root.
  VectorXi segment_joint;
  /// #S area of each segment (reference frame, input units).
  VectorXd segment_area;
  /// Root segments, one per connected part of the segment graph.
  std::vector<int> roots;
  /// #roots by 3 (reference frame): each tree's volume centre (its faces with the holes capped,
  /// signed tetrahedra) when it is inside the mesh, else the point of the tree's surface nearest
  /// it; a tree enclosing no volume gets its root's node. Where RigOptions::root_bone puts the
  /// tree's non-deforming root bone.
  MatrixX3d volume_centres;
  /// With root_at_volume_centre: volume_centres, where each root segment's bone starts; empty
  /// otherwise (the root segment's bone starts at its node).
  MatrixX3d root_heads;
  /// Boundaries that got no joint, and why: one closing a cycle of segments (the skeleton is a
  /// tree), or one whose two sides were merged into one segment. Normal; nothing to fix.
  std::vector<std::string> unjointed_loops;
};

/// \brief The kinematic skeleton of a segmented animated mesh (thesis 4.5).
/// \param reference the mesh of the reference frame.
/// \param frames K by 3#V positions.
/// \param face_labels #F segment per face, 0..S-1 (e.g. merge_segments' output).
/// \param boundary_loops closed vertex loops of the segmentation (Segmentation::boundary_loops);
///   a loop whose edges no longer separate two segments (after merging) gives no joint. A loop
///   whose last and first vertices are not neighbours is an open path (SegmentSplit::loops).
/// \throw InvalidInput for labels of the wrong size, negative or with an unused label below the
///   largest, a loop with a vertex out of range or two consecutive vertices (other than the
///   last and the first) that are not an edge, frames of the wrong width or with a non-finite position.
KinematicSkeleton kinematic_skeleton(const Mesh& reference,
                                     const Eigen::Ref<const FrameMatrix>& frames,
                                     const VectorXi& face_labels,
                                     const std::vector<VertexPath>& boundary_loops,
                                     const SkeletonOptions& options = {});

}  // namespace meshseg
