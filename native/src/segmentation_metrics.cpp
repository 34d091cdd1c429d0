#include "meshseg/segmentation_metrics.h"

#include "meshseg/errors.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>
#include <limits>
#include <queue>
#include <random>
#include <sstream>
#include <string>
#include <utility>

namespace meshseg {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

void check_labels(const Mesh& mesh, const VectorXi& labels, const std::string& name) {
  if (labels.size() != mesh.num_faces()) {
    std::ostringstream s;
    s << name << " has " << labels.size() << " labels but the mesh has " << mesh.num_faces()
      << " faces (one label per face is needed)";
    throw InvalidInput(s.str());
  }
}

void check_ground_truths(const Mesh& mesh, const std::vector<VectorXi>& ground_truths,
                         const std::string& name) {
  if (ground_truths.empty()) throw InvalidInput(name + " is empty (at least one is needed)");
  for (std::size_t k = 0; k < ground_truths.size(); ++k)
    check_labels(mesh, ground_truths[k], name + "[" + std::to_string(k) + "]");
}

void check_area(const Mesh& mesh, const char* metric) {
  if (!(mesh.total_area() > 0.0))
    throw InvalidInput(std::string(metric) +
                       " measures regions by area, but the mesh has zero total area");
}

/// Labels renamed to 0 .. count-1, so that tables can be indexed by label whatever values
/// the caller used (any int32, negative or sparse).
struct Labelling {
  std::vector<int> label;
  int count = 0;
};

Labelling relabel(const VectorXi& labels) {
  const auto n = static_cast<std::size_t>(labels.size());
  Labelling out;
  out.label.resize(n);
  if (n == 0) return out;
  const std::int64_t lo = labels.minCoeff(), hi = labels.maxCoeff();
  const std::int64_t range = hi - lo + 1;
  if (range <= 2 * static_cast<std::int64_t>(n) + 64) {
    // Dense values (the usual 0..k-1): a lookup table is linear time.
    std::vector<int> map(static_cast<std::size_t>(range), -1);
    for (std::size_t f = 0; f < n; ++f) {
      int& m = map[static_cast<std::size_t>(labels[f] - lo)];
      if (m < 0) m = out.count++;
      out.label[f] = m;
    }
  } else {
    // Sparse values: sort the distinct ones.
    std::vector<std::int32_t> values(labels.data(), labels.data() + n);
    std::sort(values.begin(), values.end());
    values.erase(std::unique(values.begin(), values.end()), values.end());
    out.count = static_cast<int>(values.size());
    for (std::size_t f = 0; f < n; ++f)
      out.label[f] = static_cast<int>(
          std::lower_bound(values.begin(), values.end(), labels[f]) - values.begin());
  }
  return out;
}

/// One non-empty intersection of a segment a of the first labelling with a segment b of the
/// second: its face count, area and sum of squared face areas (for area-weighted pairs).
struct Cell {
  int a = 0, b = 0;
  double count = 0.0, area = 0.0, area_sq = 0.0;
};

/// Sparse contingency table of two labellings plus the marginals, built with two counting
/// sorts (by b, then stably by a) so faces with equal (a, b) are adjacent: O(#F + ka + kb)
/// time and memory, whatever the number of labels (one segment per face included).
struct Contingency {
  int ka = 0, kb = 0;
  std::vector<Cell> cells;
  std::vector<Cell> a_marginal, b_marginal;  // index = label; .a/.b unused
};

Contingency contingency(const Labelling& A, const Labelling& B, const VectorXd& areas) {
  const std::size_t n = A.label.size();
  Contingency t;
  t.ka = A.count;
  t.kb = B.count;

  auto counting_sort = [n](const std::vector<int>& key, int k, const std::vector<int>& in) {
    std::vector<int> start(static_cast<std::size_t>(k) + 1, 0), out(n);
    for (const int f : in) ++start[static_cast<std::size_t>(key[f]) + 1];
    for (int i = 0; i < k; ++i) start[i + 1] += start[i];
    for (const int f : in) out[start[key[f]]++] = f;
    return out;
  };
  std::vector<int> identity(n);
  for (std::size_t f = 0; f < n; ++f) identity[f] = static_cast<int>(f);
  const std::vector<int> order =
      counting_sort(A.label, A.count, counting_sort(B.label, B.count, identity));

  t.a_marginal.assign(static_cast<std::size_t>(A.count), Cell{});
  t.b_marginal.assign(static_cast<std::size_t>(B.count), Cell{});
  t.cells.reserve(
      std::min(n, static_cast<std::size_t>(A.count) * static_cast<std::size_t>(B.count)));
  for (std::size_t i = 0; i < n;) {
    Cell c;
    c.a = A.label[order[i]];
    c.b = B.label[order[i]];
    for (; i < n && A.label[order[i]] == c.a && B.label[order[i]] == c.b; ++i) {
      const double w = areas[order[i]];
      c.count += 1.0;
      c.area += w;
      c.area_sq += w * w;
    }
    for (Cell* m : {&t.a_marginal[c.a], &t.b_marginal[c.b]}) {
      m->count += c.count;
      m->area += c.area;
      m->area_sq += c.area_sq;
    }
    t.cells.push_back(c);
  }
  return t;
}

/// Weight of the unordered pairs within a set whose elements weigh w_i:
/// sum_{i<j} w_i w_j = ((sum w)^2 - sum w^2) / 2; with unit weights, C(n, 2).
double pair_weight(const Cell& c, bool area_weighted) {
  return area_weighted ? 0.5 * (c.area * c.area - c.area_sq)
                       : 0.5 * (c.count * c.count - c.count);
}

/// 1 - RI from the table: pairs together in exactly one labelling, over all pairs.
double rand_error_from(const Contingency& t, bool area_weighted) {
  double together_a = 0.0, together_b = 0.0, together_both = 0.0;
  Cell all;
  for (const Cell& c : t.a_marginal) {
    together_a += pair_weight(c, area_weighted);
    all.count += c.count;
    all.area += c.area;
    all.area_sq += c.area_sq;
  }
  for (const Cell& c : t.b_marginal) together_b += pair_weight(c, area_weighted);
  for (const Cell& c : t.cells) together_both += pair_weight(c, area_weighted);
  const double total = pair_weight(all, area_weighted);
  if (!(total > 0.0)) return 0.0;  // no pair: nothing can disagree
  const double disagree = together_a + together_b - 2.0 * together_both;
  return std::clamp(disagree / total, 0.0, 1.0);  // clamp: rounding only
}

/// Faces sharing an edge, as compressed rows (holes' edges have one face and add nothing).
struct FaceAdjacency {
  std::vector<int> offsets, targets;
};

FaceAdjacency face_adjacency(const Mesh& mesh) {
  const int nf = mesh.num_faces(), ne = mesh.num_edges();
  std::vector<std::pair<int, int>> pairs;
  pairs.reserve(static_cast<std::size_t>(ne));
  for (int e = 0; e < ne; ++e) {
    const auto [f0, f1] = mesh.edge_faces(e);
    if (f0 >= 0 && f1 >= 0) pairs.emplace_back(f0, f1);
  }
  FaceAdjacency adj;
  adj.offsets.assign(static_cast<std::size_t>(nf) + 1, 0);
  for (const auto& [f0, f1] : pairs) {
    ++adj.offsets[f0 + 1];
    ++adj.offsets[f1 + 1];
  }
  for (int f = 0; f < nf; ++f) adj.offsets[f + 1] += adj.offsets[f];
  adj.targets.resize(static_cast<std::size_t>(adj.offsets[nf]));
  std::vector<int> fill(adj.offsets.begin(), adj.offsets.end() - 1);
  for (const auto& [f0, f1] : pairs) {
    adj.targets[fill[f0]++] = f1;
    adj.targets[fill[f1]++] = f0;
  }
  return adj;
}

/// Edge-connected components of the faces: component id per face, and the count.
std::pair<std::vector<int>, int> face_components(const FaceAdjacency& adj, int nf) {
  std::vector<int> comp(static_cast<std::size_t>(nf), -1), stack;
  int count = 0;
  for (int s = 0; s < nf; ++s) {
    if (comp[s] >= 0) continue;
    comp[s] = count;
    stack.push_back(s);
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      for (int i = adj.offsets[f]; i < adj.offsets[f + 1]; ++i)
        if (comp[adj.targets[i]] < 0) {
          comp[adj.targets[i]] = count;
          stack.push_back(adj.targets[i]);
        }
    }
    ++count;
  }
  return {comp, count};
}

/// Uniform integer in [0, n) by rejection, so the stream of draws is the same on every
/// standard library (std::uniform_int_distribution's algorithm is unspecified).
std::uint64_t draw_below(std::mt19937_64& rng, std::uint64_t n) {
  const std::uint64_t threshold = (0 - n) % n;  // 2^64 mod n: the biased low values
  for (;;) {
    const std::uint64_t r = rng();
    if (r >= threshold) return r % n;
  }
}

/// SplitMix64 finaliser: decorrelates seeds derived from one user seed.
std::uint64_t mix_seed(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// Cut vertices of a labelling: both end points of every interior edge whose faces differ.
std::vector<int> cut_vertices(const Mesh& mesh, const VectorXi& labels) {
  std::vector<char> is_cut(static_cast<std::size_t>(mesh.num_vertices()), 0);
  for (int e = 0; e < mesh.num_edges(); ++e) {
    const auto [f0, f1] = mesh.edge_faces(e);
    if (f0 < 0 || f1 < 0 || labels[f0] == labels[f1]) continue;
    is_cut[mesh.edges()(e, 0)] = 1;
    is_cut[mesh.edges()(e, 1)] = 1;
  }
  std::vector<int> out;
  for (int v = 0; v < mesh.num_vertices(); ++v)
    if (is_cut[v]) out.push_back(v);
  return out;
}

/// Shortest edge-path length from every vertex to the nearest source (multi-source
/// Dijkstra over the CSR vertex graph); +infinity where no source is reachable.
std::vector<double> edge_geodesic_distance(const Mesh& mesh, const std::vector<int>& sources) {
  const MatrixX3d& P = mesh.normalized_positions();
  const auto& off = mesh.adjacency_offsets();
  const auto& tgt = mesh.adjacency_targets();
  std::vector<double> dist(static_cast<std::size_t>(mesh.num_vertices()), kInfinity);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  for (const int s : sources) {
    dist[s] = 0.0;
    queue.emplace(0.0, s);
  }
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > dist[v]) continue;  // stale entry
    for (int i = off[v]; i < off[v + 1]; ++i) {
      const int w = tgt[i];
      const double nd = d + (P.row(v) - P.row(w)).norm();
      if (nd < dist[w]) {
        dist[w] = nd;
        queue.emplace(nd, w);
      }
    }
  }
  return dist;
}

/// Mean over `from` of the distance field (the directional DCD).
double mean_distance(const std::vector<int>& from, const std::vector<double>& dist) {
  double sum = 0.0;
  for (const int v : from) sum += dist[v];
  return sum / static_cast<double>(from.size());
}

/// Average distance from a surface point to the area-weighted surface centroid
/// (normalised positions). Per face, the degree-2 rule with points at barycentric
/// (2/3, 1/6, 1/6) and permutations, weights 1/3 each.
double average_radius(const Mesh& mesh) {
  const MatrixX3d& P = mesh.normalized_positions();
  const MatrixX3i& F = mesh.faces();
  const VectorXd& area = mesh.face_areas();
  Eigen::RowVector3d centroid = Eigen::RowVector3d::Zero();
  for (int f = 0; f < mesh.num_faces(); ++f)
    centroid += area[f] * (P.row(F(f, 0)) + P.row(F(f, 1)) + P.row(F(f, 2))) / 3.0;
  centroid /= mesh.total_area();
  double sum = 0.0;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    double face_sum = 0.0;
    for (int k = 0; k < 3; ++k) {
      const Eigen::RowVector3d q = (2.0 / 3.0) * P.row(F(f, k)) +
                                   (1.0 / 6.0) * P.row(F(f, (k + 1) % 3)) +
                                   (1.0 / 6.0) * P.row(F(f, (k + 2) % 3));
      face_sum += (q - centroid).norm();
    }
    sum += area[f] * face_sum / 3.0;
  }
  return sum / mesh.total_area();
}

/// Directional Hamming distance D_H(X => Y) where the table's first labelling is X: for
/// every segment of Y, its area outside its best-overlapping segment of X.
double directional_hamming(const Contingency& t, bool y_is_b) {
  const std::vector<Cell>& y_marginal = y_is_b ? t.b_marginal : t.a_marginal;
  std::vector<double> best(y_marginal.size(), 0.0);
  for (const Cell& c : t.cells) {
    double& m = best[y_is_b ? c.b : c.a];
    m = std::max(m, c.area);
  }
  double sum = 0.0;
  for (std::size_t y = 0; y < y_marginal.size(); ++y)
    sum += std::max(0.0, y_marginal[y].area - best[y]);
  return sum;
}

}  // namespace

double rand_index_error(const Mesh& mesh, const VectorXi& segmentation,
                        const VectorXi& ground_truth, const RandIndexOptions& options) {
  check_labels(mesh, segmentation, "segmentation");
  check_labels(mesh, ground_truth, "ground_truth");
  return rand_error_from(contingency(relabel(segmentation), relabel(ground_truth),
                                     mesh.face_areas()),
                         options.area_weighted);
}

double rand_index(const Mesh& mesh, const VectorXi& segmentation, const VectorXi& ground_truth,
                  const RandIndexOptions& options) {
  return 1.0 - rand_index_error(mesh, segmentation, ground_truth, options);
}

double cut_discrepancy(const Mesh& mesh, const VectorXi& segmentation,
                       const VectorXi& ground_truth) {
  check_labels(mesh, segmentation, "segmentation");
  check_labels(mesh, ground_truth, "ground_truth");
  check_area(mesh, "cut_discrepancy (avgRadius)");
  const std::vector<int> cuts1 = cut_vertices(mesh, segmentation);
  const std::vector<int> cuts2 = cut_vertices(mesh, ground_truth);
  if (cuts1.empty() && cuts2.empty()) return 0.0;
  if (cuts1.empty() || cuts2.empty()) return kInfinity;  // distance to no cut at all
  // The two Dijkstra runs are independent and dominate the cost: one per core.
  double d12 = 0.0, d21 = 0.0, radius = 0.0;
  tbb::parallel_invoke(
      [&] { d12 = mean_distance(cuts1, edge_geodesic_distance(mesh, cuts2)); },
      [&] { d21 = mean_distance(cuts2, edge_geodesic_distance(mesh, cuts1)); },
      [&] { radius = average_radius(mesh); });
  return (d12 + d21) / radius;
}

namespace {

/// The face-area contingency table of two validated labelings, for the area-weighted metrics
/// (a = the segmentation S1, b = the ground truth S2).
Contingency area_contingency(const Mesh& mesh, const VectorXi& segmentation,
                             const VectorXi& ground_truth, const char* metric) {
  check_labels(mesh, segmentation, "segmentation");
  check_labels(mesh, ground_truth, "ground_truth");
  check_area(mesh, metric);
  return contingency(relabel(segmentation), relabel(ground_truth), mesh.face_areas());
}

}  // namespace

HammingDistance hamming_distance(const Mesh& mesh, const VectorXi& segmentation,
                                 const VectorXi& ground_truth) {
  // Table's a = S1 (segmentation), b = S2 (ground truth).
  const Contingency t = area_contingency(mesh, segmentation, ground_truth, "hamming_distance");
  HammingDistance h;
  h.missing_rate = directional_hamming(t, /*y_is_b=*/true) / mesh.total_area();
  h.false_alarm_rate = directional_hamming(t, /*y_is_b=*/false) / mesh.total_area();
  h.distance = 0.5 * (h.missing_rate + h.false_alarm_rate);
  return h;
}

ConsistencyError consistency_error(const Mesh& mesh, const VectorXi& segmentation,
                                   const VectorXi& ground_truth) {
  const Contingency t = area_contingency(mesh, segmentation, ground_truth, "consistency_error");
  // All faces of one cell share R(S1, f) and R(S2, f), hence both refinement errors:
  // E(S1,S2,f) = 1 - |cell| / |R1|, E(S2,S1,f) = 1 - |cell| / |R2|.
  double sum12 = 0.0, sum21 = 0.0, sum_min = 0.0;
  for (const Cell& c : t.cells) {
    const double r1 = t.a_marginal[c.a].area, r2 = t.b_marginal[c.b].area;
    const double e12 = r1 > 0.0 ? (r1 - c.area) / r1 : 0.0;
    const double e21 = r2 > 0.0 ? (r2 - c.area) / r2 : 0.0;
    sum12 += c.area * e12;
    sum21 += c.area * e21;
    sum_min += c.area * std::min(e12, e21);
  }
  ConsistencyError out;
  out.gce = std::min(sum12, sum21) / mesh.total_area();
  out.lce = sum_min / mesh.total_area();
  return out;
}

double overlap_index(const Mesh& mesh, const VectorXi& segmentation,
                     const VectorXi& ground_truth) {
  const Contingency t = area_contingency(mesh, segmentation, ground_truth, "overlap_index");
  std::vector<double> best(static_cast<std::size_t>(t.ka), 0.0);
  for (const Cell& c : t.cells) best[c.a] = std::max(best[c.a], c.area);
  double sum = 0.0;
  int regions = 0;
  for (int a = 0; a < t.ka; ++a) {
    if (!(t.a_marginal[a].area > 0.0)) continue;
    sum += best[a] / t.a_marginal[a].area;
    ++regions;
  }
  return sum / regions;  // regions >= 1: the total area is > 0
}

double probabilistic_rand_index(const Mesh& mesh, const VectorXi& segmentation,
                                const std::vector<VectorXi>& ground_truths,
                                const RandIndexOptions& options) {
  check_labels(mesh, segmentation, "segmentation");
  check_ground_truths(mesh, ground_truths, "ground_truths");
  const Labelling s = relabel(segmentation);
  std::vector<double> errors(ground_truths.size(), 0.0);
  // Independent tables per ground truth; summed in order below, so the result does not
  // depend on the schedule.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, ground_truths.size()),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t k = r.begin(); k < r.end(); ++k)
                        errors[k] = rand_error_from(
                            contingency(s, relabel(ground_truths[k]), mesh.face_areas()),
                            options.area_weighted);
                    });
  double sum = 0.0;
  for (const double e : errors) sum += e;
  return 1.0 - sum / static_cast<double>(errors.size());
}

double normalized_probabilistic_rand_index(const Mesh& mesh, const VectorXi& segmentation,
                                           const std::vector<VectorXi>& ground_truths,
                                           double expected_pri,
                                           const RandIndexOptions& options) {
  if (!std::isfinite(expected_pri) || expected_pri < 0.0 || expected_pri >= 1.0) {
    std::ostringstream s;
    s << "expected_pri is " << expected_pri << "; E[3D-PRI] must be a number in [0, 1)";
    throw InvalidInput(s.str());
  }
  const double pri = probabilistic_rand_index(mesh, segmentation, ground_truths, options);
  return (pri - expected_pri) / (1.0 - expected_pri);
}

VectorXi random_region_growing_segmentation(const Mesh& mesh, int num_segments,
                                            std::uint64_t seed) {
  const int nf = mesh.num_faces();
  if (num_segments < 1 || num_segments > nf) {
    std::ostringstream s;
    s << "num_segments is " << num_segments << "; it must be in [1, " << nf
      << "] (the number of faces)";
    throw InvalidInput(s.str());
  }
  const FaceAdjacency adj = face_adjacency(mesh);
  const auto [comp, num_components] = face_components(adj, nf);
  if (num_segments < num_components) {
    std::ostringstream s;
    s << "num_segments is " << num_segments << " but the mesh has " << num_components
      << " edge-connected components; each needs a segment of its own";
    throw InvalidInput(s.str());
  }

  std::mt19937_64 rng(seed);
  // One seed per component, uniform within it: faces grouped by component.
  std::vector<int> by_comp(static_cast<std::size_t>(nf)), start(num_components + 1, 0);
  for (int f = 0; f < nf; ++f) ++start[comp[f] + 1];
  for (int c = 0; c < num_components; ++c) start[c + 1] += start[c];
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (int f = 0; f < nf; ++f) by_comp[fill[comp[f]]++] = f;
  }
  std::vector<int> seeds;
  seeds.reserve(static_cast<std::size_t>(num_segments));
  std::vector<char> is_seed(static_cast<std::size_t>(nf), 0);
  for (int c = 0; c < num_components; ++c) {
    const auto size = static_cast<std::uint64_t>(start[c + 1] - start[c]);
    const int f = by_comp[start[c] + static_cast<int>(draw_below(rng, size))];
    seeds.push_back(f);
    is_seed[f] = 1;
  }
  // The other seeds: a partial Fisher-Yates shuffle of the faces not yet chosen.
  std::vector<int> pool;
  pool.reserve(static_cast<std::size_t>(nf - num_components));
  for (int f = 0; f < nf; ++f)
    if (!is_seed[f]) pool.push_back(f);
  for (int i = 0; static_cast<int>(seeds.size()) < num_segments; ++i) {
    const auto remaining = static_cast<std::uint64_t>(pool.size() - i);
    const int j = i + static_cast<int>(draw_below(rng, remaining));
    std::swap(pool[i], pool[j]);
    seeds.push_back(pool[i]);
  }

  // Simultaneous growth: one FIFO for all regions, so they advance ring by ring together.
  VectorXi labels = VectorXi::Constant(nf, -1);
  std::queue<int> front;
  for (int r = 0; r < num_segments; ++r) {
    labels[seeds[r]] = r;
    front.push(seeds[r]);
  }
  while (!front.empty()) {
    const int f = front.front();
    front.pop();
    for (int i = adj.offsets[f]; i < adj.offsets[f + 1]; ++i) {
      const int g = adj.targets[i];
      if (labels[g] < 0) {
        labels[g] = labels[f];
        front.push(g);
      }
    }
  }
  return labels;
}

std::vector<VectorXi> random_baseline_segmentations(const Mesh& mesh,
                                                    const std::vector<VectorXi>& ground_truths,
                                                    const RandomBaselineOptions& options) {
  check_ground_truths(mesh, ground_truths, "ground_truths");
  if (options.samples_per_model < 1)
    throw InvalidInput("samples_per_model is " + std::to_string(options.samples_per_model) +
                       "; it must be at least 1");
  if (options.num_segments < 0)
    throw InvalidInput("num_segments is " + std::to_string(options.num_segments) +
                       "; it must be >= 1, or 0 for the ground truths' mean");
  int segments = options.num_segments;
  if (segments == 0) {
    double mean = 0.0;
    for (const VectorXi& g : ground_truths) mean += relabel(g).count;
    mean /= static_cast<double>(ground_truths.size());
    const FaceAdjacency adj = face_adjacency(mesh);
    const int components = face_components(adj, mesh.num_faces()).second;
    segments = std::clamp(static_cast<int>(std::lround(mean)), std::max(1, components),
                          mesh.num_faces());
  }
  std::vector<VectorXi> out;
  out.reserve(static_cast<std::size_t>(options.samples_per_model));
  for (int s = 0; s < options.samples_per_model; ++s)
    out.push_back(random_region_growing_segmentation(
        mesh, segments, mix_seed(options.seed + static_cast<std::uint64_t>(s))));
  return out;
}

double expected_probabilistic_rand_index(const std::vector<BaselineModel>& corpus,
                                         const RandIndexOptions& options) {
  if (corpus.empty()) throw InvalidInput("corpus is empty (at least one model is needed)");
  for (std::size_t m = 0; m < corpus.size(); ++m) {
    const std::string name = "corpus[" + std::to_string(m) + "]";
    const BaselineModel& model = corpus[m];
    if (model.mesh == nullptr) throw InvalidInput(name + ".mesh is null");
    check_ground_truths(*model.mesh, model.ground_truths, name + ".ground_truths");
    check_ground_truths(*model.mesh, model.random_segmentations,
                        name + ".random_segmentations");
  }
  std::vector<double> per_model(corpus.size(), 0.0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, corpus.size()),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t m = r.begin(); m < r.end(); ++m) {
                        const BaselineModel& model = corpus[m];
                        double sum = 0.0;
                        for (const VectorXi& s : model.random_segmentations)
                          sum += probabilistic_rand_index(*model.mesh, s, model.ground_truths,
                                                          options);
                        per_model[m] =
                            sum / static_cast<double>(model.random_segmentations.size());
                      }
                    });
  double sum = 0.0;
  for (const double p : per_model) sum += p;
  return sum / static_cast<double>(per_model.size());
}

const std::vector<SegmentationMetric>& segmentation_metrics() {
  using Truths = std::vector<VectorXi>;
  // Captureless lambdas where a metric is one field of a result or takes options.
  static const std::vector<SegmentationMetric> table = {
      {"rand_index_error", "1-RI",
       [](const Mesh& m, const VectorXi& s, const VectorXi& t) {
         return rand_index_error(m, s, t);
       }},
      {"cut_discrepancy", "CD", &cut_discrepancy, nullptr, true},
      {"hamming_distance", "HD",
       [](const Mesh& m, const VectorXi& s, const VectorXi& t) {
         return hamming_distance(m, s, t).distance;
       }},
      {"hamming_missing_rate", "Rm",
       [](const Mesh& m, const VectorXi& s, const VectorXi& t) {
         return hamming_distance(m, s, t).missing_rate;
       }},
      {"hamming_false_alarm_rate", "Rf",
       [](const Mesh& m, const VectorXi& s, const VectorXi& t) {
         return hamming_distance(m, s, t).false_alarm_rate;
       }},
      {"gce", "GCE",
       [](const Mesh& m, const VectorXi& s, const VectorXi& t) {
         return consistency_error(m, s, t).gce;
       }},
      {"lce", "LCE",
       [](const Mesh& m, const VectorXi& s, const VectorXi& t) {
         return consistency_error(m, s, t).lce;
       }},
      {"overlap_index", "OI", &overlap_index},
      {"pri", "PRI", nullptr,
       [](const Mesh& m, const VectorXi& s, const Truths& t, double) {
         return probabilistic_rand_index(m, s, t);
       }},
      {"npri", "NPRI", nullptr,
       [](const Mesh& m, const VectorXi& s, const Truths& t, double expected_pri) {
         return expected_pri < 0 ? std::numeric_limits<double>::quiet_NaN()
                                 : normalized_probabilistic_rand_index(m, s, t, expected_pri);
       }},
  };
  return table;
}

std::vector<NamedScore> evaluate_segmentation(const Mesh& mesh, const VectorXi& segmentation,
                                              const std::vector<VectorXi>& ground_truths,
                                              double expected_pri) {
  check_labels(mesh, segmentation, "segmentation");
  check_ground_truths(mesh, ground_truths, "ground_truths");
  std::vector<NamedScore> out;
  for (const SegmentationMetric& metric : segmentation_metrics()) {
    if (metric.all_humans) {
      out.push_back({metric.name, metric.all_humans(mesh, segmentation, ground_truths,
                                                    expected_pri)});
      continue;
    }
    double sum = 0.0;
    int summed = 0;
    for (const VectorXi& truth : ground_truths) {
      const double score = metric.per_human(mesh, segmentation, truth);
      if (metric.mean_of_finite && !std::isfinite(score)) continue;
      sum += score;
      ++summed;
    }
    out.push_back({metric.name, summed ? sum / summed : kInfinity});
    if (metric.mean_of_finite)
      out.push_back({std::string(metric.name) + "_infinite_pairs",
                     static_cast<double>(ground_truths.size() - summed)});
  }
  return out;
}

}  // namespace meshseg
