#pragma once
/// \file segment_merging.h
/// \brief A learned merge of adjacent segments after the pipeline (not in the thesis): every
/// boundary between two segments gets a cut probability: humans cut there and merging its two
/// segments would cost Rand index against them (a logistic regression on the boundary's H,
/// dihedral angle, length and the two sides' sizes and neighbour counts), and the weakest
/// boundary is merged away, its segments' boundaries scored again, while that probability is
/// below a threshold (a higher one for a small segment between others). It targets the parallel
/// bands on thin parts and the patches on bulky ones that the loop stages leave
/// (bench/RESULTS.md, issue 16).

#include "meshseg/mesh.h"
#include "meshseg/segmentation_types.h"

#include <array>
#include <vector>

namespace meshseg {

/// Features of the boundary between two adjacent segments, the smaller one (by area) called
/// A, the other B, in this order: length-weighted mean, minimum and maximum H along its edges;
/// length-weighted mean signed dihedral angle (radians, > 0 convex); log(length / sqrt(area of
/// A)); log(area fraction of A); log(area fraction of B); how many segments A borders (at most
/// 6; a band between two rings has 2, a patch 1); this boundary's share of A's boundary length;
/// how many segments B borders (at most 6).
inline constexpr int kSegmentBoundaryFeatures = 10;
using SegmentBoundaryFeatures = std::array<double, kSegmentBoundaryFeatures>;

/// A logistic regression on the features: p = 1 / (1 + exp(-(bias + sum weight (x - mean) /
/// scale))), the probability that the boundary is a cut to keep (humans cut along it, merging
/// across it costs Rand index).
struct BoundaryCutScore {
  SegmentBoundaryFeatures mean{}, scale{}, weight{};
  double bias = 0.0;
};

/// The score segment() uses (constants fitted in bench/segment_merge_experiment.py).
BoundaryCutScore default_boundary_cut_score();
/// segment() merges the boundaries whose default score is below this.
double default_max_cut_probability();

/// One boundary between segments a < b of a labelling.
struct SegmentBoundary {
  int a = 0, b = 0;
  SegmentBoundaryFeatures features{};
};

/// One merge: the two segments (each named by its lowest original label) and the cut
/// probability of the boundary that was merged away.
struct SegmentMerge {
  int a = 0, b = 0;
  double cut_probability = 0.0;
};

/// \brief Every boundary between two segments of `labels` that share at least one mesh edge,
/// ordered by (a, b).
/// \throw InvalidInput for H of the wrong size or with NaN, or labels that do not match the mesh.
std::vector<SegmentBoundary> segment_boundaries(const Mesh& mesh, const VectorXd& H,
                                                const Labels& labels);

double boundary_cut_probability(const BoundaryCutScore& score,
                                const SegmentBoundaryFeatures& features);

/// A higher bar for the boundaries of a small segment wedged between others (a patch where a
/// leg meets a seat, a band on a plier's jaw): humans rarely keep those, even where H is strong.
struct SmallSegmentBar {
  /// The smaller side's share of the surface area below which the bar applies (0: never).
  double max_area_fraction = 0.0;
  /// The smaller side borders at least this many segments.
  int min_neighbours = 2;
  /// Such a boundary merges below this cut probability (instead of max_cut_probability).
  double max_cut_probability = 0.0;
};

/// The bar segment() uses (constants chosen in bench/RESULTS.md, issue 16).
SmallSegmentBar default_small_segment_bar();

/// \brief The greedy merges: among the boundaries below their bar (`max_cut_probability`, or
/// `small`'s for a small segment's boundary), the one of lowest cut probability is merged away
/// (ties: the lowest pair), the merged segment's boundaries scored again, until none is below.
/// Boundaries along at least half their length on `kept_edges` (per edge, non-zero: e.g. a
/// user's painted boundary; empty: none) are never merged.
/// \throw InvalidInput as segment_boundaries, or kept_edges of the wrong size.
std::vector<SegmentMerge> weak_boundary_merges(const Mesh& mesh, const VectorXd& H,
                                               const Labels& labels, const BoundaryCutScore& score,
                                               double max_cut_probability,
                                               const std::vector<char>& kept_edges = {},
                                               const SmallSegmentBar& small = {});

/// Per edge of a mesh with `num_edges` edges, 1 on the edges of any of `regions` (a user's painted
/// boundaries), as weak_boundary_merges' kept_edges; empty when there are none.
std::vector<char> edges_of_regions(int num_edges, const std::vector<EdgeSet>& regions);

/// \brief `labels` after weak_boundary_merges, renumbered by decreasing area (labels_by_area).
Labels merge_weak_boundaries(const Mesh& mesh, const VectorXd& H, const Labels& labels,
                             const BoundaryCutScore& score, double max_cut_probability,
                             const std::vector<char>& kept_edges = {},
                             const SmallSegmentBar& small = {});

}  // namespace meshseg
