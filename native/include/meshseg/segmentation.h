#pragma once
/// \file segmentation.h
/// \brief The on-line step of thesis 4.3.2 (SPEC 4): from the boundary-edge function H to
/// closed boundaries and segment labels, in stages that can be called one by one:
///
///   interest_regions -> thin_region -> prune_branches -> complete_contour -> snake
///   -> drop_parallel_loops -> label_faces -> merge_small_segments
///
/// and, across the levels of LevelSelectionOptions, add_strong_loops
///
/// plus `segment`, the one-shot pipeline. H is computed once (boundary_function) and reused when
/// only the threshold or later-stage options change.

#include "meshseg/mesh.h"

#include <string>
#include <vector>

namespace meshseg {

/// A set of mesh edges (indices into Mesh::edges()).
using EdgeSet = std::vector<int>;
/// A path or loop of mesh vertices, consecutive ones joined by mesh edges. A closed loop does
/// not repeat its first vertex at the end.
using VertexPath = std::vector<int>;

struct InterestRegionOptions {
  /// Edges with H > threshold are interest edges (thesis 4.3.2: H(x) > 0; lower = more
  /// segments, thesis 4.4.5).
  double threshold = 0.0;
  /// Regions with fewer edges than this are noise and dropped. Not in the thesis (its H is
  /// smooth enough that it "never encountered" such regions); 1 keeps every region.
  int min_region_edges = 4;
};

/// \brief Connected sets of interest edges (edges sharing a vertex are connected), largest
/// first; user edges (the thesis' paintbrush, 4.4.5) form extra regions of their own.
/// \throw InvalidInput if H does not have one value per edge, H has a NaN, or a user edge is
///   out of range.
std::vector<EdgeSet> interest_regions(const Mesh& mesh, const VectorXd& H,
                                      const InterestRegionOptions& options = {},
                                      const std::vector<EdgeSet>& user_regions = {});

/// \brief Thinning of one interest region (Hubeli & Gross 2001, thesis algorithm 5): border
/// edges are peeled, lowest H first, as long as the region stays connected, until it is one
/// edge wide. Small holes in the region (a few faces enclosed by it) are filled first so that
/// they do not turn into spurious loops. The result is a connected graph of mesh edges: a loop
/// where the region surrounds a part, a (possibly branching) path where it is elongated.
EdgeSet thin_region(const Mesh& mesh, const VectorXd& H, const EdgeSet& region);

/// One thinned region, as contours.
struct Contour {
  VertexPath vertices;
  bool closed = false;
};

/// \brief Branch pruning (thesis 4.3.2, figure 4.7). A thinned region with cycles gives one
/// closed contour around each part it surrounds: its spurs are stripped, its cycles cut the
/// surface into pieces, and the rim of every piece but the largest is a loop (a band around an
/// arm gives one loop; a region covering the underside of an octopus gives one per leg). A
/// tree gives one open path, its leaf-to-leaf path of largest H sum, which is the thesis' "two
/// external branches of largest H plus the internal branches joining them" when spurs are short.
std::vector<Contour> prune_branches(const Mesh& mesh, const VectorXd& H, const EdgeSet& thinned);

struct ContourCompletionOptions {
  /// Exponents of cost(e) = eta_d^w_d * eta_n^w_n * eta_e^w_e (thesis 4.3.2: w_d = w_n = 1,
  /// w_e = 0.4).
  double distance_weight = 1.0;
  double normal_weight = 1.0;
  double feature_weight = 0.4;
  /// The closing path keeps more than this many rings away from the contour's interior (not in
  /// the thesis): inside the interest region H is high, so the cost is low, and without this the
  /// path would run back alongside the contour and close a sliver instead of going round the
  /// part. 0 avoids only the contour itself; when no path exists at this distance, that is tried.
  int avoid_rings = 2;
};

/// \brief Contour completion (Lee et al. 2005 with the learned function, thesis 4.3.2): closes
/// an open contour by the cheapest path between its end points that avoids the contour itself.
/// eta_d (inverse distances to the contour, high near it) makes the path go round the other
/// side, eta_n (normal agreement with the contour's mean normal) lets it go over the back of the
/// part, eta_e (low where H is high) draws it along learned boundaries; each normalised to
/// [0, 1], edge values the mean of their two vertices.
/// \return the closed loop, or an empty path when the end points cannot be joined (e.g. on
///   different sides of a hole); the caller drops that contour with a warning.
VertexPath complete_contour(const Mesh& mesh, const VectorXd& H, const VertexPath& open_contour,
                            const ContourCompletionOptions& options = {});

struct SnakeOptions {
  /// E_int = alpha |v_i - v_{i-1}| + beta |v_{i+1} - 2 v_i + v_{i-1}| (thesis 4.3.2 after Jung &
  /// Kim 2004: alpha = 0.2, beta = 0.8), lengths on the normalised mesh (unit Mesh::scale()),
  /// where they are small against E_ext in [0, 1]: the snake follows H and the internal
  /// energy decides between moves of similar E_ext.
  double alpha = 0.2;
  double beta = 0.8;
  /// Weight of E_ext, the mean of -H over a vertex's edges normalised to [0, 1] (thesis 4.3.2).
  double external_weight = 1.0;
  /// Unit of the lengths in E_int, in mean edge lengths (0: the normalised mesh's unit). Not in
  /// the thesis, whose lengths are in each model's own units. Measured (bench/run_learning_cv.py,
  /// fold 1): 1 - RI 16.2% with lengths on the unit-scale mesh, where E_int is negligible and
  /// the snake chases noise in H, 13.4-13.8% for any unit from 2 to 16 edges.
  double length_unit_edges = 4.0;
  /// Iterations at most; the snake usually stops earlier, when no vertex moves.
  int max_iterations = 200;
  /// Rings of vertices the snake may move away from its starting loop: it refines a boundary
  /// locally and must not slide off a part (not in the thesis, which runs few iterations).
  int max_drift_rings = 4;
};

/// \brief Snake movement (Jung & Kim 2004 with the learned function, thesis algorithm 6): each
/// vertex of the closed loop moves to the neighbour of least energy while the loop stays a
/// simple closed edge path on the mesh (prev and next re-join the moved vertex directly or
/// through one free vertex each); stops when no vertex moves or after max_iterations.
VertexPath snake(const Mesh& mesh, const VectorXd& H, const VertexPath& loop,
                 const SnakeOptions& options = {});

struct Labels {
  VectorXi face_labels;    ///< #F segment of each face, 0 .. num_segments-1, largest first
  VectorXi vertex_labels;  ///< #V segment of the largest area of each vertex's faces
  int num_segments = 0;
};

/// \brief Faces connected without crossing a boundary edge form one segment (SPEC 4.6).
/// Segments are numbered by decreasing area.
Labels label_faces(const Mesh& mesh, const std::vector<VertexPath>& boundary_loops);

/// \brief Face segments (any non-negative ids) renumbered 0 .. n-1 by decreasing area (ties: the
/// smaller id first; ids that no face has are left out); vertex labels as vertex_labels_of_faces.
/// \throw InvalidInput if face_segment does not have one non-negative id per face.
Labels labels_by_area(const Mesh& mesh, const std::vector<int>& face_segment);

/// \brief Per vertex, the label of the largest area among its faces (ties: the lower label);
/// -1 for a vertex that no face uses.
/// \throw InvalidInput if face_labels does not have one label per face.
VectorXi vertex_labels_of_faces(const Mesh& mesh, const VectorXi& face_labels);

/// \brief Of loops that run alongside each other (at least 80% of each one's vertices within
/// `distance` times its own radius, length / 2 pi, of the other), keep the one of higher mean H.
/// Not in the thesis: two interest regions on either side of one crease would otherwise cut a
/// sliver segment between them. A small loop that touches a large one is no sliver: it lies
/// along the large one, but not the large one along it, and both stay.
std::vector<VertexPath> drop_parallel_loops(const Mesh& mesh, const VectorXd& H,
                                            std::vector<VertexPath> loops, double distance);

/// \brief The loops of other levels that join the kept level's boundaries
/// (LevelSelectionOptions): `kept` first, as they are, then the loops of `other_levels` whose
/// mean H (weighted by edge length) is at least min_mean_h, strongest first, each unless it runs
/// alongside a loop before it (drop_parallel_loops's test at `distance`).
/// \throw InvalidInput for H of the wrong size or with NaN, or a loop that is not a closed edge
///   path of the mesh.
std::vector<VertexPath> add_strong_loops(const Mesh& mesh, const VectorXd& H,
                                         std::vector<VertexPath> kept,
                                         const std::vector<VertexPath>& other_levels,
                                         double min_mean_h, double distance);

/// \brief Segments smaller than min_area_fraction of the surface join the neighbour they share
/// the longest boundary with (smallest first). Not in the thesis: a noisy H leaves a few tiny
/// segments that no human would make.
Labels merge_small_segments(const Mesh& mesh, const Labels& labels, double min_area_fraction);

/// Automatic choice of the segmentation level (thesis 4.4.5 lets the user lower or raise the
/// threshold, coarse to fine; this picks a level without the user). The pipeline runs with the
/// thresholds t, t + step, ..., t + (levels - 1) step (t = InterestRegionOptions::threshold) and
/// keeps the segmentation whose boundaries carry the most learned boundary evidence: the largest
/// sum of H(e) |e| over its boundary edges (the lowest level on a tie). A boundary through H < 0
/// lowers the sum, so spurious loops and cuts through the middle of parts lose, while every
/// well-supported cut adds to it. Not in the thesis, whose H gives thin interest regions at 0;
/// with the balanced classes of SPEC 3 H > 0 covers bands far wider than the human cuts, and the
/// best level differs from model to model. 6-fold cross-validation (bench/run_learning_cv.py,
/// T = 50): mean 1 - Rand Index 14.70% at the fixed threshold 0 (levels = 1, SPEC 4.1), 12.38%
/// with levels 0, 0.1, 0.2, 11.66% with 0, 0.05, ..., 0.2 and 11.40% with 0, 0.05, ..., 0.25;
/// finer steps (0.025) or a level below 0 did no better (11.45%, 12.25%), and neither did
/// scoring sum (H(e) - c) |e| for c from -0.05 to 0.05. Dropping, at every level, the loops whose
/// own evidence is negative gave 11.35%, a gain within noise, and it would drop a half ring
/// completed round the back through H < 0 and a paintbrush loop, so it is not done.
///
/// One level is rarely right for every part: a plier's arms are ringed at one threshold, its
/// jaws at another. So the loops that the other levels closed are added to the kept level's
/// boundaries when their mean H (weighted by length) is at least added_loop_min_mean_h,
/// strongest first, each unless it runs alongside a loop already there (parallel_loop_distance).
/// Cross-validation as above: mean 1 - Rand Index 11.40% without added loops, 10.59 / 10.16 /
/// 10.47 / 11.00% with added_loop_min_mean_h 0.05 / 0.1 / 0.15 / 0.2 (every fold better at 0.1),
/// 10.27% pooling the loops of all levels without the kept level first, 10.76% asking a loop
/// for 0.05 above its own level; with added loops and 6 levels, a fixed kept level instead of
/// the one of most evidence gives 11.81% (0), 10.69% (0.1), 10.69% (0.2) and 10.59% (0.25), and
/// dropping the kept level's loops of mean H below 0 10.13%.
///
/// The held-out mean moves by a few tenths with small changes of H (other fold models), so the
/// number of levels was chosen on a steadier figure too, every fold model on every shared model
/// (bench/run_learning_cv.py --every-model, 684 segmentations): 4 / 6 / 7 / 8 / 10 levels give
/// 11.26 / 10.16 / 10.16 / 10.15 / 10.15% held out and - / 10.77 / 10.69 / 10.61 / 10.62% on
/// every model (11.94% with 6 levels and no added loops). 8 levels: 0, 0.05, ..., 0.35.
///
/// Once convex loops were dropped (SegmentationOptions::max_loop_dihedral_angle), levels below
/// the threshold paid: repeated 6-fold cross-validation (partition seeds 0 .. 5, 684 held-out
/// segmentations) gives 10.51% from 0 to 0.35, 10.37% from -0.05 and 10.33% from -0.1 (every
/// seed lower than from 0). Default: 10 levels, -0.1, -0.05, ..., 0.35.
struct LevelSelectionOptions {
  /// Number of thresholds tried; 1 is the plain SPEC 4.1 pipeline at `threshold`.
  int levels = 10;
  /// Step between the thresholds tried (H is in [-1, 1]).
  double step = 0.05;
  /// With levels > 1, this many of them lie below `threshold`: the levels are threshold +
  /// (k - levels_below) step for k = 0 .. levels - 1.
  int levels_below = 2;
  /// Loops of the other levels with at least this mean H are added to the kept level's; above 1
  /// (H <= 1) adds none.
  double added_loop_min_mean_h = 0.1;
};

struct SegmentationOptions {
  InterestRegionOptions regions;
  LevelSelectionOptions level_selection;
  ContourCompletionOptions completion;
  SnakeOptions snake;
  /// Run the snake (thesis 4.3.2); off shows the contours as completed.
  bool use_snake = true;
  /// An open contour shorter than this fraction of its completed loop is dropped: completion
  /// would invent most of that boundary. Not in the thesis (its regions "never" were blobs).
  double min_contour_fraction = 0.25;
  /// A loop whose smaller side has less area than this many discs of the loop's length is a
  /// patch on a surface rather than a cut around a part, and is dropped; 0 keeps all. Not in
  /// the thesis. 6-fold cross-validation (bench/run_learning_cv.py, T = 50): mean 1 - Rand
  /// Index 15.28% with 0, 14.83% with 1.0, 14.70% with 1.1, 15.14% with 1.25, 16.85% (fold 1)
  /// with 1.5 at the fixed threshold 0; with the default level selection (added loops too)
  /// 10.18% with 1.0, 10.16% with 1.1, 10.30% with 1.25.
  double min_part_compactness = 1.1;
  /// A loop whose length-weighted mean signed dihedral angle (radians, negative where concave) is
  /// above this runs along convex surface, such as the rim of a cup, and is dropped: by the
  /// minima rule the thesis builds on (section 4.3, after Hoffman & Richards 1984), part
  /// boundaries lie in concave regions. Loops of user regions are kept. Pi or more keeps all.
  /// Not in the thesis' pipeline.
  /// Repeated 6-fold cross-validation (bench/run_learning_cv.py, partition seeds 0 .. 5, 684
  /// held-out segmentations): mean 1 - Rand Index 10.87% keeping all, 10.49% with -0.03,
  /// 10.51% with 0, 10.58% with 0.03, 10.67% with -0.06, 11.83% with -0.1. Of the 1242 loops
  /// of the held-out segmentations (seed 0) 15 had a mean above 0; the humans cut 2.9% of their
  /// edges on average, against 16.1% of the other loops' edges.
  double max_loop_dihedral_angle = 0.0;
  /// A loop within this many radii alongside a stronger one, each along the other, is dropped
  /// (drop_parallel_loops); 0 keeps all. Not in the thesis. Cross-validation with the default
  /// level selection (one partition, before the convex rule; one-way test, each loop's own
  /// radius): 10.12% with 0.5, 10.16% with 0.6, 10.52% with 0.8. With the convex rule and the
  /// levels from -0.1, repeated 6-fold cross-validation (partition seeds 0 .. 5, 684 held-out
  /// segmentations), one-way: 10.27% keeping all (0), 10.17% with 0.2, 10.13% with 0.3 and 0.4,
  /// 10.17% with 0.45, 10.27% with 0.5, 10.33% with 0.6; but at 0.4 the waisted tube of the
  /// tests keeps three rings round its waist, with two slivers between them. Each along the
  /// other: 10.21% with 0.6, 10.13% with 0.5 (every seed lower than one-way 0.6), and the
  /// waisted tube gets one ring.
  double parallel_loop_distance = 0.5;
  /// Segments below this fraction of the area are merged into a neighbour
  /// (merge_small_segments); 0 keeps all. Not in the thesis.
  double min_segment_area = 0.003;
};

struct Segmentation {
  Labels labels;
  std::vector<VertexPath> boundary_loops;  ///< closed loops (vertex indices)
  std::vector<std::string> warnings;       ///< contours that could not be closed, etc.
  /// Wall-clock seconds per stage: regions, thinning, completion, snake, labels.
  std::vector<std::pair<std::string, double>> seconds;
  int num_regions = 0;
  /// The interest threshold of the level kept (LevelSelectionOptions), and the sum of H(e) |e|
  /// over its boundary edges that chose it.
  double threshold = 0.0;
  double boundary_evidence = 0.0;
  /// How many of boundary_loops were added from other levels (LevelSelectionOptions).
  int added_loops = 0;
};

/// \brief Sum of H(e) |e| over the edges of the loops: the boundary evidence that
/// LevelSelectionOptions maximises.
double boundary_evidence(const Mesh& mesh, const VectorXd& H, const std::vector<VertexPath>& loops);

/// \brief The whole on-line pipeline from H (one value per edge, Mesh::edges() order), at the
/// level chosen by options.level_selection (the levels run in parallel).
/// A contour that cannot be closed is dropped with a warning; it never costs the others.
/// \throw InvalidInput for H of the wrong size or with NaN, or a user edge out of range.
Segmentation segment(const Mesh& mesh, const VectorXd& H, const SegmentationOptions& options = {},
                     const std::vector<EdgeSet>& user_regions = {});

}  // namespace meshseg
