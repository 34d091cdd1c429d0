#pragma once
/// \file segmentation.h
/// \brief The on-line step of thesis 4.3.2 (SPEC 4): from the boundary-edge function H to
/// closed boundaries and segment labels, in stages that can be called one by one. At each
/// threshold of level_thresholds (level_loops, then label_loops):
///
///   interest_regions -> thin_region -> prune_branches
///   -> per contour: complete_contour (open ones) -> completion_invents_most? drop
///                   -> snake -> is_convex_loop? drop -> is_patch_loop? drop
///   -> sort_by_mean_h -> drop_parallel_loops -> label_faces -> merge_small_segments
///   -> separating_loops -> boundary_evidence
///
/// then the level of most boundary_evidence is kept, and add_strong_loops joins the other
/// levels' loops to it (label_loops again); last, merge_weak_boundaries (segment_merging.h)
/// merges the segments whose boundary a learned score calls weak. `segment` runs it all; with
/// SegmentationOptions::thesis_pipeline it runs the SPEC 4.1 steps alone. H is computed once
/// (boundary_function) and reused when only the threshold or later-stage options change.
/// Calling the stages in this order gives exactly what `segment` gives.

#include "meshseg/mesh.h"
#include "meshseg/progress.h"
#include "meshseg/segmentation_types.h"

#include <string>
#include <vector>

namespace meshseg {

// ---- stages, in pipeline order -------------------------------------------------------------

/// \brief Connected sets of interest edges (H > threshold; edges sharing a vertex are
/// connected), largest first; user edges (the thesis' paintbrush, 4.4.5) form extra regions of
/// their own, last. With drop_small_regions, regions of fewer than 4 edges are dropped as noise
/// (not in the thesis, whose H "never" gave such regions); user regions always stay.
/// \throw InvalidInput if H does not have one value per edge, H has a NaN, the threshold is not
///   finite or a user edge is out of range.
std::vector<EdgeSet> interest_regions(const Mesh& mesh, const VectorXd& H, double threshold = 0.0,
                                      const std::vector<EdgeSet>& user_regions = {},
                                      bool drop_small_regions = true);

/// \brief Thinning of one interest region (Hubeli & Gross 2001, thesis algorithm 5): border
/// edges are peeled, lowest H first, as long as the region stays connected, until it is one
/// edge wide. Small holes in the region (a few faces enclosed by it) are filled first so that
/// they do not turn into spurious loops. The result is a connected graph of mesh edges: a loop
/// where the region surrounds a part, a (possibly branching) path where it is elongated.
EdgeSet thin_region(const Mesh& mesh, const VectorXd& H, const EdgeSet& region);

/// \brief Branch pruning (thesis 4.3.2, figure 4.7). A thinned region with cycles gives one
/// closed contour around each part it surrounds: its spurs are stripped, its cycles cut the
/// surface into pieces, and the rim of every piece but the largest is a loop (a band around an
/// arm gives one loop; a region covering the underside of an octopus gives one per leg). A
/// tree gives one open path, its leaf-to-leaf path of largest H sum, which is the thesis' "two
/// external branches of largest H plus the internal branches joining them" when spurs are short.
std::vector<Contour> prune_branches(const Mesh& mesh, const VectorXd& H, const EdgeSet& thinned);

/// \brief Contour completion (Lee et al. 2005 with the learned function, thesis 4.3.2): closes
/// an open contour by the cheapest path between its end points, cost(e) = eta_d * eta_n *
/// eta_e^0.4, that avoids the contour and, where it can, its band. eta_d (inverse distances to
/// the contour) makes the path go round the other side, eta_n (normal agreement with the
/// contour's mean normal) lets it go over the back of the part, eta_e (low where H is high)
/// draws it along learned boundaries; each normalised to [0, 1], edge values the mean of their
/// two vertices.
/// \return the closed loop, or an empty path when the end points cannot be joined (e.g. on
///   different sides of a hole); the caller drops that contour with a warning.
VertexPath complete_contour(const Mesh& mesh, const VectorXd& H, const VertexPath& open_contour);

/// \brief Loop filter: whether completion invented most of `completed_loop` (the open contour is
/// under a quarter of its length), which makes it noise of a small blob of H > 0 (not in the
/// thesis).
bool completion_invents_most(const Mesh& mesh, const VertexPath& open_contour,
                             const VertexPath& completed_loop);

/// \brief Snake movement (Jung & Kim 2004 with the learned function, thesis algorithm 6): each
/// vertex of the closed loop moves to the neighbour of least E_int + E_ext (E_ext the mean of -H
/// over its edges, normalised to [0, 1]) while the loop stays a simple closed edge path on the
/// mesh, within 4 rings of where it started; stops when no vertex moves.
VertexPath snake(const Mesh& mesh, const VectorXd& H, const VertexPath& loop,
                 const SnakeOptions& options = {});

/// \brief Loop filter: whether a loop runs along convex surface (length-weighted mean signed
/// dihedral angle above 0), such as a cup's rim: by the minima rule the thesis builds on
/// (section 4.3, after Hoffman & Richards 1984) part boundaries lie in concave regions. Not in
/// the thesis' pipeline; segment() keeps user regions' loops and, with keep_convex_loops, all.
bool is_convex_loop(const Mesh& mesh, const VertexPath& loop);

/// \brief Loop filter: whether a loop's smaller side has less area than 1.1 discs of the loop's
/// length, a patch on a surface rather than a cut around a part (not in the thesis).
bool is_patch_loop(const Mesh& mesh, const VertexPath& loop);

/// \brief Loops by decreasing mean H (weighted by edge length), ties in the given order.
std::vector<VertexPath> sort_by_mean_h(const Mesh& mesh, const VectorXd& H,
                                       std::vector<VertexPath> loops);

/// \brief Loop filter on loops in decreasing priority (sort_by_mean_h): one running alongside a
/// loop kept before it, each along the other (80% of each one's vertices within half its own
/// radius, length / 2 pi, of the other), is dropped. Not in the thesis: two interest regions on
/// either side of one crease would otherwise cut a sliver segment between them. A small loop
/// that touches a large one lies along it, but not the large one along it: both stay.
/// \throw InvalidInput for a loop that is not a closed edge path of the mesh.
std::vector<VertexPath> drop_parallel_loops(const Mesh& mesh, std::vector<VertexPath> loops);

/// \brief Faces connected without crossing a boundary edge form one segment (SPEC 4.6).
/// Segments are numbered by decreasing area.
Labels label_faces(const Mesh& mesh, const std::vector<VertexPath>& boundary_loops);

/// \brief Segments smaller than 0.3% of the surface join the neighbour they share the longest
/// boundary with (smallest first). Not in the thesis: a noisy H leaves a few tiny segments that
/// no human would make.
Labels merge_small_segments(const Mesh& mesh, const Labels& labels);

/// \brief The loops that still separate two segments of `labels` along at least half their
/// edges (after merge_small_segments, some run inside one segment), in the given order.
/// \throw InvalidInput for labels that do not match the mesh or a loop that is not a closed
///   edge path of the mesh.
std::vector<VertexPath> separating_loops(const Mesh& mesh, const Labels& labels,
                                         std::vector<VertexPath> loops);

/// \brief Drops the weakest loop (mean H) round each band, a segment thinner than
/// `max_band_height` (SegmentationOptions), then label_faces, merge_small_segments and
/// separating_loops again (a few passes). Not in the thesis: rings close together cut thin
/// parts in bands no human makes.
/// `loops` are separating_loops of `labels`; both are updated.
/// \throw InvalidInput for labels that do not match the mesh, H of the wrong size or a loop
///   that is not a closed edge path of the mesh.
void drop_band_loops(const Mesh& mesh, const VectorXd& H, const SegmentationOptions& options,
                     Labels& labels, std::vector<VertexPath>& loops);

/// \brief Sum of H(e) |e| over the edges of the loops: the boundary evidence that the level
/// selection maximises.
double boundary_evidence(const Mesh& mesh, const VectorXd& H, const std::vector<VertexPath>& loops);

// ---- levels --------------------------------------------------------------------------------

/// \brief The thresholds segment() tries: threshold + (k - 2) 0.05 for k = 0 .. levels - 1, or
/// `threshold` alone for levels = 1 or the thesis pipeline. Automatic choice of the level is not
/// in the thesis (which lets the user move the threshold, 4.4.5): with the balanced classes of
/// SPEC 3, H > 0 covers bands far wider than the human cuts, and the best level differs from
/// model to model.
/// \throw InvalidInput if levels < 1 or the threshold is not finite.
std::vector<double> level_thresholds(const SegmentationOptions& options);

/// \brief One level's closed loops, in region order: interest_regions at `threshold`, then
/// thin_region, prune_branches, complete_contour, snake and the loop filters of one contour at
/// a time. Sets boundary_loops, warnings, num_regions, threshold and seconds (regions,
/// thinning, completion, snake); labels stay empty.
Segmentation level_loops(const Mesh& mesh, const VectorXd& H, double threshold,
                         const SegmentationOptions& options = {},
                         const std::vector<EdgeSet>& user_regions = {});

/// \brief Labels of `s.boundary_loops` (closed, in decreasing priority): drop_parallel_loops,
/// label_faces, merge_small_segments, separating_loops (the thesis pipeline: label_faces
/// alone). Sets s.labels, s.boundary_loops (the loops kept) and s.boundary_evidence.
void label_loops(const Mesh& mesh, const VectorXd& H, const SegmentationOptions& options,
                 Segmentation& s);

/// \brief The kept level's loops (`kept` first, as they are), then the loops of `other_levels`
/// whose mean H (weighted by edge length) is at least 0.1, strongest first, each unless it runs
/// alongside a loop before it (drop_parallel_loops). One level is rarely right for every part:
/// a plier's arms are ringed at one threshold, its jaws at another.
/// \throw InvalidInput for H of the wrong size or with NaN, or a loop that is not a closed edge
///   path of the mesh.
std::vector<VertexPath> add_strong_loops(const Mesh& mesh, const VectorXd& H,
                                         std::vector<VertexPath> kept,
                                         const std::vector<VertexPath>& other_levels);

/// \brief The learned score of a loop added from another level: the probability that it makes
/// the segmentation worse (segment() drops the added loops that survive labelling with 0.6 or
/// more, and labels again), from the loop's mean, minimum and maximum H, its length and its mean
/// dihedral angle. `features` (optional) receives those five, as the score reads them.
/// \throw InvalidInput for H of the wrong size or with NaN, or a loop that is not a closed edge
///   path of the mesh.
double added_loop_hurt_probability(const Mesh& mesh, const VectorXd& H, const VertexPath& loop,
                                   std::vector<double>* features = nullptr);

// ---- the pipeline --------------------------------------------------------------------------

/// \brief The whole on-line pipeline from H (one value per edge, Mesh::edges() order): every
/// level of level_thresholds (in parallel), the one of most boundary evidence kept (the lowest
/// on a tie), and with more than one level the strong loops of the others added (but those
/// that added_loop_hurt_probability drops, with SegmentationOptions::score_added_loops), then
/// with SegmentationOptions::merge_weak_boundaries the weak boundaries merged away (those along
/// painted edges stay) and the loops that no longer separate two segments dropped.
/// A contour that cannot be closed is dropped with a warning; it never costs the others.
/// With a progress: stage segmentation, checked per region and per contour of every level.
/// \throw InvalidInput for H of the wrong size or with NaN, levels < 1, or a user edge out of
///   range.
/// \throw Cancelled when the progress is cancelled.
Segmentation segment(const Mesh& mesh, const VectorXd& H, const SegmentationOptions& options = {},
                     const std::vector<EdgeSet>& user_regions = {}, Progress* progress = nullptr);

// ---- labels of face segments (also used by the skeleton) -----------------------------------

/// \brief Face segments (any non-negative ids) renumbered 0 .. n-1 by decreasing area (ties: the
/// smaller id first; ids that no face has are left out); vertex labels as vertex_labels_of_faces.
/// \throw InvalidInput if face_segment does not have one non-negative id per face.
Labels labels_by_area(const Mesh& mesh, const std::vector<int>& face_segment);

/// \brief Per vertex, the label of the largest area among its faces (ties: the lower label);
/// -1 for a vertex that no face uses.
/// \throw InvalidInput if face_labels does not have one label per face.
VectorXi vertex_labels_of_faces(const Mesh& mesh, const VectorXi& face_labels);

}  // namespace meshseg
