#pragma once
/// \file skeleton.h
/// \brief Kinematic skeleton of an animated mesh (thesis 4.5, figure 4.21; SPEC 6), from one
/// segmentation valid for all frames:
///
///   merge_segments -> split_nonrigid_segments -> merge_segments -> kinematic_skeleton
///
/// A joint sits at the centroid of each boundary loop (the part of it shared by the two
/// segments that share most of it, thesis figure 4.21), a node at the centroid of each
/// segment; positions are recomputed per frame from the same weighted vertex sets, so the
/// skeleton moves with the mesh. The graph (segments joined by joints) becomes a tree: per
/// connected part of the mesh, the root is the segment of largest area and the tree is the
/// maximum spanning tree under shared boundary length, so where boundaries make a cycle the
/// shortest boundary is dropped. Arrays follow libigl (forward_kinematics.h): points C, bone
/// edges BE into C, parents P per bone (-1 for a root bone).

#include "meshseg/animation.h"
#include "meshseg/mesh.h"
#include "meshseg/segmentation.h"

#include <string>
#include <vector>

namespace meshseg {

struct SegmentMergeOptions {
  /// Segments with less than this fraction of the total area are merged into the neighbour
  /// they share the longest border with (not in the thesis: where contours cross, the
  /// pipeline leaves slivers of a few faces, and each would become a joint). 0 keeps all.
  double min_area_fraction = 0.01;
  /// Two adjacent segments are merged when one rigid motion fits their union over the frames:
  /// when the union's RMS rigid-fit residual is below this fraction of the bounding-box
  /// diagonal (not in the thesis, which
  /// keeps geometric boundaries of parts that never move, figure 4.19's ears: a joint that
  /// never bends is an extra joint for an animator). Greedy, least increase first. 0 = off;
  /// ignored when there is one frame (no motion to judge).
  double rigid_tolerance = 0.004;
};

/// \brief Merge small segments, then segments that move as one (SegmentMergeOptions).
/// \param reference the mesh of the reference frame.
/// \param frames K by 3#V positions (animation.h), the motion the rigidity is judged on.
/// \param face_labels #F segment per face (segmentation.h Labels::face_labels).
/// \return labels renumbered 0.. by decreasing area; vertex labels = segment of the largest
///   area of the vertex's faces.
/// \throw InvalidInput for labels of the wrong size or negative, frames of the wrong width or
///   with a non-finite position, options out of range.
Labels merge_segments(const Mesh& reference, const Eigen::Ref<const FrameMatrix>& frames,
                      const VectorXi& face_labels, const SegmentMergeOptions& options = {});

struct SegmentSplitOptions {
  /// A segment is tested for a cut when one rigid motion does not explain it: when its RMS
  /// rigid-fit residual over the frames is above this fraction of the bounding-box diagonal.
  /// Beyond the thesis, whose segments come from the edge function alone (4.5): where the
  /// geometry has no crease at a joint (a smooth tube that twists or bends), no boundary is
  /// found and the segment spans the joint; the motion-based methods the thesis cites (4.5:
  /// rigid parts of uniform motion) would find it. Must be at least
  /// SegmentMergeOptions::rigid_tolerance so a cut is never merged back. 0 = off; ignored
  /// with one frame. 0.015 measured on the shared animations (bench/run_skeleton_quality.py,
  /// with split_max_ratio 0.6): 0.008 and 0.01 also cut the cow's hind leg (two extra joints,
  /// mean joint distance 4.29% instead of 4.23%) and cut cat and lion poses more (19 segments
  /// each instead of 16 and 17) for the same joints elsewhere.
  double split_tolerance = 0.015;
  /// A segment is also tested for a cut when the RMS rigid-fit residual (over its vertices) of
  /// its worst frame is above this fraction of the diagonal. Not in the thesis. The RMS over
  /// all frames dilutes a joint that bends in a few frames only (by sqrt(K / frames bent)):
  /// a pose set such as cow-gt-rig moves each joint in one to three of its ten poses, and the
  /// cow's left hind leg (hip to hoof, knee bent in 2 poses) has an RMS residual of 1.37% but
  /// 3.66% in its worst pose, so it was never tested and the knee had no joint (true knee
  /// 11.3% of the diagonal from the skeleton). 0.03 measured (bench/run_skeleton_quality.py):
  /// the cow's knee is cut (true knee 5.0% away; cow joints mean 3.99%, max 6.96%, instead of
  /// 3.94% and 11.25%) and nothing else changes; at 0.02 cat and lion poses get one more cut
  /// each; at 0.04 the cow's leg is not tested. A cut joint that bends in very few frames of a
  /// long sequence may still be merged back (SegmentMergeOptions::rigid_tolerance is on the
  /// RMS). Only with split_tolerance > 0 (split_tolerance 0 turns every cut off); 0 = off.
  double split_frame_tolerance = 0.03;
  /// A cut is made only when the two parts' RMS residual (each with its own rigid motion) is at
  /// most this fraction of the segment's: a real joint removes most of the residual, a cut
  /// through a part that deforms everywhere (cloth) only some of it. 0.6 measured: at 0.5
  /// cheburashka's head and torso stay one segment (ratio 0.58; joints mean 5.4%, max 15.5% of
  /// the diagonal instead of 3.7% and 7.2%); at 0.65 and above cat and lion poses get 21-23
  /// segments, cuts through parts that bend smoothly.
  double split_max_ratio = 0.6;
  /// Neither part of a cut may have less than this fraction of the mesh's area.
  double min_area_fraction = 0.01;
  /// At most this many cuts in all (each cut adds one segment and one joint).
  int max_splits = 16;
  /// Cut positions tried per segment and source: quantiles of the geodesic distance.
  int cut_candidates = 48;
};

struct SegmentSplit {
  /// Labels renumbered 0.. by decreasing area (as merge_segments').
  Labels labels;
  /// The vertex loops of the cuts (edges between the two parts of each cut; open paths where a
  /// cut ends on another boundary), to pass to kinematic_skeleton with the segmentation's own.
  std::vector<VertexPath> loops;
  int num_splits = 0;
};

/// \brief Cut segments that do not move rigidly (SegmentSplitOptions) where one rigid motion
/// per part explains them best. Cuts are level sets of the geodesic distance, inside the
/// segment, from its border with one neighbour (or, for a segment with no neighbour, from one
/// end of its geodesic diameter), so each cut is a closed loop across the segment and the
/// joint sits at its centroid; of the cut_candidates distance quantiles per source, the cut of
/// least total residual (sum over the frames of both parts' Kabsch residuals) is taken. Parts
/// are tested again, up to max_splits cuts. A cut that ends on the segment's border with another
/// segment (or on a hole) is an open path.
/// \param face_labels #F segment per face (e.g. merge_segments' output).
/// \throw InvalidInput for labels of the wrong size or negative, frames of the wrong width or
///   with a non-finite position, options out of range.
SegmentSplit split_nonrigid_segments(const Mesh& reference,
                                     const Eigen::Ref<const FrameMatrix>& frames,
                                     const VectorXi& face_labels,
                                     const SegmentSplitOptions& options = {});

struct KinematicSkeleton {
  int num_joints = 0;    ///< J: boundaries in the tree
  int num_segments = 0;  ///< S: segments (= nodes)
  /// J + S points of the reference frame: rows 0..J-1 joints (boundary centroids), rows
  /// J..J+S-1 nodes (segment area centroids, node s = segment s).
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
  /// #J the boundary vertices each joint is the centroid of.
  std::vector<VertexPath> joint_vertices;
  /// #S parent segment of each segment, -1 for a root.
  VectorXi segment_parent;
  /// #S the joint joining each segment to its parent, -1 for a root.
  VectorXi segment_joint;
  /// #S area of each segment (reference frame, input units).
  VectorXd segment_area;
  /// Root segments, one per connected part of the segment graph.
  std::vector<int> roots;
  /// Boundaries not in the tree (closing a cycle, or separating nothing) and why.
  std::vector<std::string> warnings;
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
                                     const std::vector<VertexPath>& boundary_loops);

}  // namespace meshseg
