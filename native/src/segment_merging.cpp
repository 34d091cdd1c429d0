// The learned merge of adjacent segments after the pipeline (segment_merging.h).
#include "meshseg/segment_merging.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <utility>

#include "meshseg/edge_features.h"
#include "meshseg/errors.h"
#include "meshseg/segmentation.h"
#include "segmentation_internal.h"
#include "union_find.h"

namespace meshseg {
namespace {

/// The logistic regression of default_boundary_cut_score, fitted on the boundaries of
/// segment()'s result (merge off) on the 95 models outside bench/internal_test_models.txt, H
/// from the fold models of partition seeds 0, 1, 2 pooled (bench/segment_merge_experiment.py,
/// label "both"): the mean of the fraction of the boundary within 2 rings of a human cut
/// (averaged over the humans) and whether merging the two segments alone raises 1 - RI against
/// the humans. Weak H and small segments on big ones merge; so do segments with many neighbours.
constexpr SegmentBoundaryFeatures kFeatureMean = {
    0.23639707, 0.037973387, 0.39289596, -0.24570684, 0.20124014,
    -4.2721013, -2.4299175,  3.0336894,  0.43368253,  4.2417831};
constexpr SegmentBoundaryFeatures kFeatureScale = {
    0.13911131, 0.19327832, 0.11697478, 0.290086,   0.86486953,
    1.1617511,  1.3824336,  1.3911089,  0.27669445, 1.6643355};
constexpr SegmentBoundaryFeatures kFeatureWeight = {
    0.74157895, 0.13634171, 0.039736325, -0.015731343, -0.17279796,
    0.47300702, 0.62113583, -0.078783739, -0.20861626, -0.020146893};
constexpr double kBias = 0.48364263;
/// segment() merges boundaries below this cut probability: the lowest chosen-on 1 - RI over
/// partition seeds 0, 1, 2 among 0.3 .. 0.45 (lower than the humans'-cut label at 0.3 on each
/// seed; RESULTS.md).
constexpr double kMaxCutProbability = 0.45;
/// default_small_segment_bar: a segment under 3% of the area with two or more neighbours merges
/// across a boundary below 0.6: the lowest chosen-on 1 - RI over partition seeds 0, 1, 2 of the
/// bars tried (area 2-4%, 2-3 neighbours, 0.55-0.7; RESULTS.md).
constexpr double kSmallSegmentAreaFraction = 0.03;
constexpr int kSmallSegmentNeighbours = 2;
constexpr double kSmallSegmentCutProbability = 0.6;

/// Neighbour counts are capped here: beyond it a segment is a hub either way.
constexpr int kMaxNeighbourCount = 6;

/// What a boundary's features are made of; sums, so two boundaries of a merged segment with
/// one neighbour add up.
struct PairSums {
  double h_length = 0.0, dihedral_length = 0.0, length = 0.0, kept_length = 0.0;
  double min_h = std::numeric_limits<double>::infinity();
  double max_h = -std::numeric_limits<double>::infinity();

  void add(const PairSums& o) {
    h_length += o.h_length;
    dihedral_length += o.dihedral_length;
    length += o.length;
    kept_length += o.kept_length;
    min_h = std::min(min_h, o.min_h);
    max_h = std::max(max_h, o.max_h);
  }
};

using PairMap = std::map<std::pair<int, int>, PairSums>;

PairMap pair_sums(const Mesh& mesh, const VectorXd& H, const Labels& labels,
                  const std::vector<char>& kept_edges) {
  PairMap pairs;
  const auto& P = mesh.normalized_positions();
  for (int e = 0; e < mesh.num_edges(); ++e) {
    const auto [f0, f1] = mesh.edge_faces(e);
    if (f0 < 0 || f1 < 0) continue;
    int a = labels.face_labels(f0), b = labels.face_labels(f1);
    if (a == b) continue;
    if (a > b) std::swap(a, b);
    const double length = (P.row(mesh.edges()(e, 0)) - P.row(mesh.edges()(e, 1))).norm();
    PairSums& s = pairs[{a, b}];
    s.h_length += H(e) * length;
    s.dihedral_length += signed_dihedral_angle(mesh, e) * length;
    s.length += length;
    if (!kept_edges.empty() && kept_edges[e]) s.kept_length += length;
    s.min_h = std::min(s.min_h, H(e));
    s.max_h = std::max(s.max_h, H(e));
  }
  return pairs;
}

/// Per live segment: neighbour count and boundary length (over segment boundaries only).
struct SegmentSums {
  std::vector<int> neighbours;
  std::vector<double> perimeter;
};

SegmentSums segment_sums(const PairMap& pairs, int n) {
  SegmentSums s{std::vector<int>(n, 0), std::vector<double>(n, 0.0)};
  for (const auto& [ab, sums] : pairs)
    for (const int x : {ab.first, ab.second}) {
      ++s.neighbours[x];
      s.perimeter[x] += sums.length;
    }
  return s;
}

SegmentBoundaryFeatures features_of(const PairSums& p, int a, int b, const SegmentSums& seg,
                                    const std::vector<double>& area, double total_area) {
  if (area[b] < area[a]) std::swap(a, b);  // a: the smaller side
  const double length = std::max(p.length, 1e-300);
  const auto fraction = [&](int x) { return std::max(area[x] / total_area, 1e-12); };
  return {p.h_length / length,
          p.min_h,
          p.max_h,
          p.dihedral_length / length,
          std::log(length / std::sqrt(std::max(area[a], 1e-300))),
          std::log(fraction(a)),
          std::log(fraction(b)),
          static_cast<double>(std::min(seg.neighbours[a], kMaxNeighbourCount)),
          length / std::max(seg.perimeter[a], length),
          static_cast<double>(std::min(seg.neighbours[b], kMaxNeighbourCount))};
}

std::vector<double> segment_areas(const Mesh& mesh, const Labels& labels) {
  std::vector<double> area(labels.num_segments, 0.0);
  for (int f = 0; f < mesh.num_faces(); ++f) area[labels.face_labels(f)] += mesh.face_areas()(f);
  return area;
}

}  // namespace

double boundary_cut_probability(const BoundaryCutScore& score,
                                const SegmentBoundaryFeatures& features) {
  double z = score.bias;
  for (int j = 0; j < kSegmentBoundaryFeatures; ++j)
    if (score.scale[j] > 0.0) z += score.weight[j] * (features[j] - score.mean[j]) / score.scale[j];
  return 1.0 / (1.0 + std::exp(-z));
}

std::vector<SegmentBoundary> segment_boundaries(const Mesh& mesh, const VectorXd& H,
                                                const Labels& labels) {
  detail::check_edge_function(mesh, H);
  detail::check_labels(mesh, labels);
  const PairMap pairs = pair_sums(mesh, H, labels, {});
  const SegmentSums seg = segment_sums(pairs, labels.num_segments);
  const auto area = segment_areas(mesh, labels);
  std::vector<SegmentBoundary> out;
  for (const auto& [ab, sums] : pairs)
    out.push_back({ab.first, ab.second,
                   features_of(sums, ab.first, ab.second, seg, area, mesh.total_area())});
  return out;
}

std::vector<SegmentMerge> weak_boundary_merges(const Mesh& mesh, const VectorXd& H,
                                               const Labels& labels, const BoundaryCutScore& score,
                                               double max_cut_probability,
                                               const std::vector<char>& kept_edges,
                                               const SmallSegmentBar& small) {
  detail::check_edge_function(mesh, H);
  detail::check_labels(mesh, labels);
  if (!kept_edges.empty() && static_cast<int>(kept_edges.size()) != mesh.num_edges())
    throw InvalidInput("kept edges do not match the mesh's edges");
  PairMap pairs = pair_sums(mesh, H, labels, kept_edges);
  std::vector<double> area = segment_areas(mesh, labels);
  std::vector<SegmentMerge> merges;
  // A few dozen segments and boundaries: every boundary is scored again after each merge
  // (the merged segment's neighbours change their counts and perimeters too).
  while (!pairs.empty()) {
    const SegmentSums seg = segment_sums(pairs, labels.num_segments);
    double weakest = std::numeric_limits<double>::infinity();
    std::pair<int, int> pick{-1, -1};
    for (const auto& [ab, sums] : pairs) {
      if (sums.kept_length >= 0.5 * sums.length) continue;
      const auto f = features_of(sums, ab.first, ab.second, seg, area, mesh.total_area());
      const double p = boundary_cut_probability(score, f);
      // f[5]: log area fraction of the smaller side, f[7]: its neighbour count.
      const bool small_side = small.max_area_fraction > 0.0 &&
                              f[5] < std::log(small.max_area_fraction) &&
                              f[7] >= small.min_neighbours;
      if (!(p < (small_side ? std::max(small.max_cut_probability, max_cut_probability)
                            : max_cut_probability)))
        continue;
      if (p < weakest) {
        weakest = p;
        pick = ab;
      }
    }
    if (pick.first < 0) break;
    const auto [a, b] = pick;  // b goes into a (a < b: the lower label names the union)
    merges.push_back({a, b, weakest});
    area[a] += area[b];
    area[b] = 0.0;
    PairMap next;
    for (auto& [xy, sums] : pairs) {
      int x = xy.first == b ? a : xy.first, y = xy.second == b ? a : xy.second;
      if (x == y) continue;
      if (x > y) std::swap(x, y);
      next[{x, y}].add(sums);
    }
    pairs = std::move(next);
  }
  return merges;
}

Labels merge_weak_boundaries(const Mesh& mesh, const VectorXd& H, const Labels& labels,
                             const BoundaryCutScore& score, double max_cut_probability,
                             const std::vector<char>& kept_edges, const SmallSegmentBar& small) {
  const auto merges =
      weak_boundary_merges(mesh, H, labels, score, max_cut_probability, kept_edges, small);
  if (merges.empty()) return labels;
  UnionFind merged(labels.num_segments);
  for (const auto& m : merges) merged.unite(m.a, m.b);
  std::vector<int> face_segment(mesh.num_faces());
  for (int f = 0; f < mesh.num_faces(); ++f) face_segment[f] = merged.find(labels.face_labels(f));
  return labels_by_area(mesh, face_segment);
}

BoundaryCutScore default_boundary_cut_score() {
  return {kFeatureMean, kFeatureScale, kFeatureWeight, kBias};
}

double default_max_cut_probability() { return kMaxCutProbability; }

SmallSegmentBar default_small_segment_bar() {
  return {kSmallSegmentAreaFraction, kSmallSegmentNeighbours, kSmallSegmentCutProbability};
}

std::vector<char> edges_of_regions(int num_edges, const std::vector<EdgeSet>& regions) {
  std::vector<char> flags;
  for (const auto& region : regions)
    for (const int e : region) {
      if (e < 0 || e >= num_edges)
        throw InvalidInput("painted region edge " + std::to_string(e) + " is not an edge of the " +
                           std::to_string(num_edges) + "-edge mesh");
      if (flags.empty()) flags.assign(num_edges, 0);
      flags[e] = 1;
    }
  return flags;
}

}  // namespace meshseg
