#pragma once
/// \file segmentation_metrics.h
/// \brief Similarity metrics between face segmentations of one mesh (thesis chapter 3.3,
/// SPEC 5): Rand Index, Cut Discrepancy, Hamming distance (Rm, Rf), consistency errors (GCE,
/// LCE), Overlap index, 3D-PRI and 3D-NPRI, plus the random region-growing segmentations
/// that give 3D-NPRI its baseline (thesis 3.3.4).
///
/// Conventions shared by every function here:
/// - A segmentation is one label per FACE (#F int32 values), as in the Princeton benchmark's
///   `.seg` files (Chen et al. 2009). Labels may be any int32 values (negative, sparse, in any
///   order): they are only compared for equality and relabelled internally, so permuting or
///   renaming labels never changes a score. A segment is the set of faces with one label; it
///   need not be connected.
/// - Where a metric is not symmetric, the first segmentation is the one being evaluated
///   (the automatic one, S1 of thesis 3.3.2) and the second is the reference (the ground
///   truth, S2).
/// - Pair-counting metrics (Rand Index, 3D-PRI, 3D-NPRI) count unordered face pairs, each
///   once, divided by C(#F, 2), as thesis 3.3.2 / 3.3.3 and SPEC 5 ("face pair counting")
///   write them; area weighting is an option. Region metrics (Hamming, GCE/LCE, Overlap)
///   measure regions by face area, as Chen et al. do (||x|| = area of x). Areas are those of
///   Mesh::face_areas(); every score is a ratio, so the mesh's scale does not matter.
/// - Pair-counting metrics are computed from the contingency table of the two labellings
///   (the areas or face counts of every non-empty intersection of a segment of one with a
///   segment of the other), in O(#F + #labels) time, never by visiting the O(#F^2) pairs.
///   All results are exact up to floating-point rounding; nothing is sampled.

#include "meshseg/mesh.h"

#include <cstdint>
#include <string>
#include <vector>

namespace meshseg {

// ---------------------------------------------------------------------------------------
// Rand Index (thesis 3.3.2, "Non-parametric tests metrics"; Chen et al. 2009)
// ---------------------------------------------------------------------------------------

struct RandIndexOptions {
  /// Weight face pair (i, j) by area_i * area_j instead of 1. Off by default: the thesis'
  /// RI and 3D-PRI (3.3.2, eq. 3.1) divide a plain pair count by C(N, 2), and SPEC 5 asks
  /// for face-pair counting as in the Princeton benchmark. On, the score no longer depends
  /// on how finely each region is tessellated.
  bool area_weighted = false;
};

/// \brief Rand Index RI(S1, S2): the fraction of unordered face pairs on whose relation
/// (same segment / different segments) the two segmentations agree (thesis 3.3.2).
/// 1 for identical segmentations (up to label renaming), towards 0 otherwise. A mesh with a
/// single face has no pair and gets RI = 1 (nothing disagrees); likewise when area weighting
/// leaves no pair of non-zero weight.
/// \param mesh the mesh both segmentations label.
/// \param segmentation #F face labels (S1).
/// \param ground_truth #F face labels (S2); RI is symmetric.
/// \param options pair weighting.
/// \throw InvalidInput if a labelling does not have one entry per face.
double rand_index(const Mesh& mesh, const VectorXi& segmentation, const VectorXi& ground_truth,
                  const RandIndexOptions& options = {});

/// \brief Rand Index error 1 - RI(S1, S2), the figure the Princeton benchmark and SPEC 5
/// report (humans about 10.3%). See rand_index().
/// \throw InvalidInput if a labelling does not have one entry per face.
double rand_index_error(const Mesh& mesh, const VectorXi& segmentation,
                        const VectorXi& ground_truth, const RandIndexOptions& options = {});

// ---------------------------------------------------------------------------------------
// Cut Discrepancy (thesis 3.3.2, "Boundary matching metrics"; Chen et al. 2009)
// ---------------------------------------------------------------------------------------

/// \brief Cut Discrepancy CD(S1, S2) = (DCD(S1 => S2) + DCD(S2 => S1)) / avgRadius.
///
/// - Cut points C of a segmentation: the vertices of its cut edges, i.e. of the interior
///   edges whose two faces carry different labels. Edges on a hole of an open mesh are not
///   cuts.
/// - DCD(S1 => S2) = mean over the cut vertices p of S1 of the geodesic distance from p to
///   the nearest cut vertex of S2, geodesic = shortest path along mesh edges (one
///   multi-source Dijkstra from S2's cut vertices, edge length = Euclidean length). Each cut
///   vertex counts once (unweighted mean).
/// - avgRadius: average Euclidean distance from a point of the surface to the area-weighted
///   surface centroid, i.e. the surface integral of |x - c| over the area, evaluated per
///   face with the 3-point (degree 2) interior quadrature rule.
///
/// Degenerate cases, which Chen et al. call "undefined": if neither segmentation has a cut
/// (e.g. both one segment) CD = 0 (they agree). If exactly one has cuts, its cut points have
/// no cut to go to; with the convention that the distance to an empty set is +infinity,
/// CD = +infinity. Likewise a cut vertex on a connected component where the other
/// segmentation has no cut is at infinite geodesic distance, so CD = +infinity; callers that
/// average over a corpus should test std::isinf. Symmetric, >= 0, not bounded above,
/// invariant to scale (both distances and avgRadius scale alike).
/// \param mesh the mesh both segmentations label.
/// \param segmentation #F face labels (S1).
/// \param ground_truth #F face labels (S2).
/// \throw InvalidInput if a labelling does not have one entry per face, or if the mesh has
///   zero total area (avgRadius undefined).
double cut_discrepancy(const Mesh& mesh, const VectorXi& segmentation,
                       const VectorXi& ground_truth);

// ---------------------------------------------------------------------------------------
// Hamming distance (thesis 3.3.2; Chen et al. 2009 after Huang & Dom 1995)
// ---------------------------------------------------------------------------------------

struct HammingDistance {
  double distance = 0.0;          ///< HD = (Rm + Rf) / 2, in [0, 1)
  double missing_rate = 0.0;      ///< Rm = D_H(S1 => S2) / ||S||
  double false_alarm_rate = 0.0;  ///< Rf = D_H(S2 => S1) / ||S||
};

/// \brief Hamming distance between S1 (evaluated) and S2 (reference), face-area weighted.
///
/// Directional Hamming distance, exactly as the thesis (3.3.2) quotes Chen et al.:
/// D_H(S1 => S2) = sum over the segments R2 of S2 of ||R2 \ R1*||, where R1* is the segment
/// of S1 of largest overlap area with R2 (ties: the first found; the value does not depend
/// on the choice). ||.|| is area and ||S|| the mesh's total area. Rm = D_H(S1 => S2) / ||S||,
/// Rf = D_H(S2 => S1) / ||S||, HD = (Rm + Rf) / 2.
/// With these formulas one segment for the whole mesh gets Rm = 0 and Rf = 1 - (largest
/// reference segment's area share); one segment per face gets Rf = 0 and Rm close to 1.
/// \param mesh the mesh both segmentations label.
/// \param segmentation #F face labels (S1).
/// \param ground_truth #F face labels (S2).
/// \throw InvalidInput if a labelling does not have one entry per face, or if the mesh has
///   zero total area.
HammingDistance hamming_distance(const Mesh& mesh, const VectorXi& segmentation,
                                 const VectorXi& ground_truth);

// ---------------------------------------------------------------------------------------
// Consistency errors (thesis 3.3.2; Martin et al. 2001, Chen et al. 2009)
// ---------------------------------------------------------------------------------------

struct ConsistencyError {
  double gce = 0.0;  ///< Global Consistency Error, in [0, 1)
  double lce = 0.0;  ///< Local Consistency Error, in [0, 1), lce <= gce
};

/// \brief GCE and LCE between two segmentations, face-area weighted.
///
/// Local refinement error of face f: E(S1, S2, f) = ||R(S1, f) \ R(S2, f)|| / ||R(S1, f)||,
/// R(S, f) the segment of S containing f, ||.|| = area. Then, with a_f the area of f and
/// A = sum a_f (the area-weighted form of the thesis' 1/N sums):
/// GCE = min(sum_f a_f E(S1,S2,f), sum_f a_f E(S2,S1,f)) / A,
/// LCE = sum_f a_f min(E(S1,S2,f), E(S2,S1,f)) / A.
/// Both are 0 whenever one segmentation refines the other, hence for one segment for the
/// whole mesh and for one segment per face (the degenerate cases of thesis 3.3.2 / 3.4.1).
/// A segment of zero area has E = 0 (it carries no weight anyway). Symmetric.
/// \throw InvalidInput if a labelling does not have one entry per face, or if the mesh has
///   zero total area.
ConsistencyError consistency_error(const Mesh& mesh, const VectorXi& segmentation,
                                   const VectorXi& ground_truth);

// ---------------------------------------------------------------------------------------
// Overlap index (thesis 3.3.2, "Region differencing metrics"; Berretti et al. 2009)
// ---------------------------------------------------------------------------------------

/// \brief Overlap index of S1 (evaluated) against S2 (reference), a similarity in (0, 1].
///
/// Per segment R1 of S1: O(R1) = max over segments R2 of S2 of A(R1 ∩ R2) / A(R1), A = area;
/// the score is the plain (unweighted) mean of O over the segments of S1, as the thesis
/// defines it ("the average of the Overlap index over all regions of S1"). 1 for identical
/// segmentations, and also for one segment per face whatever S2 is (the degeneracy the
/// thesis points out). Segments of zero area are left out of the mean (they have no surface
/// to overlap). Not symmetric.
/// \throw InvalidInput if a labelling does not have one entry per face, or if the mesh has
///   zero total area.
double overlap_index(const Mesh& mesh, const VectorXi& segmentation,
                     const VectorXi& ground_truth);

// ---------------------------------------------------------------------------------------
// 3D-PRI and 3D-NPRI (thesis 3.3.3, 3.3.4)
// ---------------------------------------------------------------------------------------

/// \brief 3D Probabilistic Rand Index of S against ground truths {S_1 .. S_K} (eq. 3.1):
/// mean over unordered face pairs (i, j) of c_ij p_ij + (1 - c_ij)(1 - p_ij), c_ij = 1 when
/// i, j share a segment of S, p_ij = fraction of the ground truths in which they do.
/// Computed exactly: the summand is linear in p_ij, so 3D-PRI = (1/K) sum_k RI(S, S_k) (as
/// the thesis notes), each RI from a contingency table; O(K #F) in total.
/// In [0, 1], 1 = perfect agreement with every ground truth.
/// \param mesh the mesh all segmentations label.
/// \param segmentation #F face labels (S, the evaluated one).
/// \param ground_truths K >= 1 labellings of #F faces each.
/// \param options pair weighting (unweighted by default, as eq. 3.1).
/// \throw InvalidInput if ground_truths is empty or a labelling does not have one entry per
///   face.
double probabilistic_rand_index(const Mesh& mesh, const VectorXi& segmentation,
                                const std::vector<VectorXi>& ground_truths,
                                const RandIndexOptions& options = {});

/// \brief 3D Normalized Probabilistic Rand Index (eq. 3.5):
/// (3D-PRI - E[3D-PRI]) / (1 - E[3D-PRI]), the maximum index fixed at 1 as the thesis does
/// after Unnikrishnan et al. E[3D-PRI] is one constant for a whole corpus (eq. 3.4), see
/// expected_probabilistic_rand_index(). 1 = perfect, 0 = as good as a random segmentation,
/// negative = worse; the lower bound is -E/(1-E). The thesis argues E <= 0.5 and hence a
/// bound of -1, but with face-pair counting E is usually higher (about 0.9 on Princeton
/// model 1 with random segmentations of the humans' mean segment count), so values below -1
/// are possible and the useful range is compressed towards [0, 1].
/// \param expected_pri E[3D-PRI] of the corpus, in [0, 1).
/// \throw InvalidInput if expected_pri is not a finite number in [0, 1), or as
///   probabilistic_rand_index().
double normalized_probabilistic_rand_index(const Mesh& mesh, const VectorXi& segmentation,
                                           const std::vector<VectorXi>& ground_truths,
                                           double expected_pri,
                                           const RandIndexOptions& options = {});

/// \brief A random segmentation by simultaneous region growing (thesis 3.3.4, figure 3.7):
/// num_segments distinct seed faces drawn at random, then all regions grow at once,
/// breadth first over face adjacency (faces sharing an edge), each face joining the first
/// region that reaches it. The result has exactly num_segments segments, labelled
/// 0 .. num_segments-1, each one connected, covering every face.
///
/// The thesis seeds vertices; we seed faces because every metric here labels faces. On a
/// mesh with several edge-connected components, every component first receives one seed at
/// random (otherwise it would stay unlabelled), the remaining seeds are drawn among all
/// other faces. Deterministic for a given seed on every platform (std::mt19937_64 with our
/// own bounded draw, not std::uniform_int_distribution, whose output is
/// implementation-defined). Also useful as a baseline segmentation anywhere else.
/// \param mesh the mesh to segment.
/// \param num_segments number of segments, 1 <= num_segments <= #F, and at least the number
///   of edge-connected components of the mesh.
/// \param seed random seed.
/// \throw InvalidInput if num_segments is out of that range.
VectorXi random_region_growing_segmentation(const Mesh& mesh, int num_segments,
                                            std::uint64_t seed);

struct RandomBaselineOptions {
  /// Segments per random segmentation; 0 = the rounded mean number of segments of the
  /// model's ground truths (the thesis' "middle segmentation", 3.4.1), raised to the number
  /// of connected components and capped at #F. Thesis 3.3.4 lets it range from 2 to the
  /// number of vertices and finds E[3D-PRI] almost invariant to the choice (figure 3.8). With
  /// face-pair counting that holds only from about the ground truths' count upwards: on
  /// Princeton model 1 (16 humans, 16 segments on average) E is 0.49 / 0.76 / 0.87 / 0.90 /
  /// 0.89 for 2 / 5 / 10 / 50 / 1000 segments. Hence the default ties it to the ground truths.
  int num_segments = 0;
  /// Random segmentations per model; eq. 3.4 uses one. More only lower the variance.
  int samples_per_model = 1;
  /// Seed of the first sample; sample s uses a seed derived from (seed, s). Give each model
  /// of a corpus its own seed if their random segmentations should be independent.
  std::uint64_t seed = 0;
};

/// \brief The random segmentations S_r of one model for E[3D-PRI] (thesis 3.3.4):
/// options.samples_per_model region-growing segmentations of options.num_segments segments
/// (or, by default, as many segments as the ground truths have on average).
/// \param mesh the model.
/// \param ground_truths its K >= 1 ground truths (only used for the default segment count).
/// \throw InvalidInput if ground_truths is empty or a labelling does not have one entry per
///   face, samples_per_model < 1, or num_segments is negative or invalid for
///   random_region_growing_segmentation().
std::vector<VectorXi> random_baseline_segmentations(const Mesh& mesh,
                                                    const std::vector<VectorXi>& ground_truths,
                                                    const RandomBaselineOptions& options = {});

/// One model of a corpus for E[3D-PRI]: the mesh, its ground truths and its random
/// segmentations (random_baseline_segmentations()). The mesh is not owned.
struct BaselineModel {
  const Mesh* mesh = nullptr;
  std::vector<VectorXi> ground_truths;
  std::vector<VectorXi> random_segmentations;
};

/// \brief E[3D-PRI] of a corpus (thesis eq. 3.4): (1/N) sum over the N models r of
/// 3D-PRI(S_r, {ground truths of r}), S_r a random segmentation of model r. A model with
/// several random segmentations contributes the mean of their 3D-PRI, so every model weighs
/// the same. One constant for the whole corpus, to pass to
/// normalized_probabilistic_rand_index(). Models are evaluated in parallel; the result does
/// not depend on the thread count.
/// \throw InvalidInput if the corpus is empty, or a model has a null mesh, no ground truth,
///   no random segmentation, or a labelling without one entry per face (the message names
///   the model's index).
double expected_probabilistic_rand_index(const std::vector<BaselineModel>& corpus,
                                         const RandIndexOptions& options = {});

// ---------------------------------------------------------------------------------------
// Every metric of a segmentation against a model's humans (SPEC 5, "averaged over a model's
// humans"). A new metric: its function above, one entry in segmentation_metrics(), one test.
// ---------------------------------------------------------------------------------------

/// One metric of the evaluation table.
struct SegmentationMetric {
  const char* name;     ///< key of its score, e.g. "rand_index_error"
  const char* heading;  ///< column heading of evaluation tables, e.g. "1-RI"
  /// Score of S against one human, averaged over the humans; nullptr for all_humans.
  double (*per_human)(const Mesh& mesh, const VectorXi& segmentation,
                      const VectorXi& ground_truth) = nullptr;
  /// Score of S against all the humans at once (3D-PRI, 3D-NPRI); nullptr for per_human.
  /// expected_pri is evaluate_segmentation()'s argument (negative = not given).
  double (*all_humans)(const Mesh& mesh, const VectorXi& segmentation,
                       const std::vector<VectorXi>& ground_truths,
                       double expected_pri) = nullptr;
  /// Non-finite per-human scores are left out of the mean and counted in
  /// "<name>_infinite_pairs" (CD against a human with cuts when S has none); +inf if all are.
  bool mean_of_finite = false;
};

/// The metrics of evaluate_segmentation(), in report order: 1-RI, CD, HD, Rm, Rf, GCE, LCE,
/// OI, PRI, NPRI (NaN unless an expected_pri is given).
const std::vector<SegmentationMetric>& segmentation_metrics();

/// One named score of evaluate_segmentation().
struct NamedScore {
  std::string name;
  double value = 0.0;
};

/// \brief Every metric of segmentation_metrics() for S against a model's humans: a per-human
/// metric is the plain mean over the humans (each human weighs the same), in table order; a
/// mean_of_finite metric is followed by its "<name>_infinite_pairs" count.
/// \param mesh the model.
/// \param segmentation #F face labels (S, the evaluated one).
/// \param ground_truths the model's K >= 1 human segmentations.
/// \param expected_pri E[3D-PRI] of the corpus for 3D-NPRI, in [0, 1); negative = NPRI is NaN.
/// \throw InvalidInput if ground_truths is empty, a labelling does not have one entry per
///   face, the mesh has zero area, or expected_pri is given and out of range.
std::vector<NamedScore> evaluate_segmentation(const Mesh& mesh, const VectorXi& segmentation,
                                              const std::vector<VectorXi>& ground_truths,
                                              double expected_pri = -1.0);

}  // namespace meshseg
