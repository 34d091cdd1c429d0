/// \file global_curvature.cpp
/// \brief Global curvature (thesis 4.3.1 after Lai et al. 2008): the area-weighted mean of the
/// mean curvature over the geodesic disc of radius R around each vertex, with geodesic
/// distance measured along mesh edges (Dijkstra).
///
/// The exact definition needs one Dijkstra of radius R per vertex; at R = 10% of the diagonal
/// a disc holds ~1500 vertices of a 25k-vertex mesh, which is several seconds on two cores.
/// The disc mean, however, varies slowly with the disc centre: moving the centre by s changes
/// the disc only in a band of width ~s along its rim. So it is computed exactly at a sparse
/// set of centres and interpolated in between:
///
///  1. Centres: a greedy geodesic s-net of the vertices (s = kCentreSpacing * R): scan the
///     vertices in index order; a vertex farther than s from every centre so far becomes a
///     centre and a multi-source Dijkstra of radius s marks what it covers. Centres are then
///     more than s apart and every vertex lies within s of one, in every connected component.
///  2. Exact discs at the centres: one Dijkstra of radius R per centre, in parallel (TBB), with
///     per-thread scratch (distance, stamp, heap) reused across sources, so nothing is
///     allocated per source. Each Dijkstra also records the vertices it reaches within the
///     interpolation radius h = kInterpolationRadius * s, with their distance.
///  3. Interpolation: a vertex's value is a weighted least-squares linear fit through the
///     exact values of the centres within geodesic distance h, in the vertex's tangent plane,
///     with Wendland-like weights (1 - (d/h)^2)^2 of the geodesic distance d, which vanish at h
///     so the result is continuous as centres enter and leave. A linear fit reproduces the
///     smooth variation of the disc mean across the neighbourhood instead of smoothing it
///     (a plain weighted mean would bias values on slopes towards the side with more centres).
///     The fit is clamped to the range of the centre values it used and falls back to the
///     weighted mean where the centres do not span the plane.
///
/// Everything travels along edges only, so discs (and interpolation) never cross a gap into
/// another connected component. The accuracy against the exact per-vertex definition is
/// measured in tests/native/test_global_curvature.cpp.

#include "meshseg/global_curvature.h"

#include "meshseg/errors.h"

#include <Eigen/Dense>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace meshseg {
namespace {

/// Centre spacing as a fraction of the disc radius, the accuracy/time trade-off. Measured on
/// Princeton 284 (25.5k vertices, 2021 centres, ~8% of the vertices) against the exact
/// per-vertex definition, in % of the range of the global curvature (spacing 0.25 / 0.15 /
/// 0.10): median error 0.7 / 0.3 / 0.2, 99th percentile 5.1 / 2.2 / 1.5, maximum 11 / 6.4 / 4.3.
/// The maximum is bounded below by the roughness of the exact definition itself: there, the
/// exact values of two adjacent vertices differ by up to 11% of the range (single vertices of
/// large curvature entering a disc), which no smooth interpolation follows. Time grows with
/// the number of centres, ~1 / spacing^2.
constexpr double kCentreSpacing = 0.15;
/// Interpolation radius in centre spacings. Every vertex has a centre within one spacing; 1.5
/// adds its neighbours for the linear fit while keeping the fit local (2 and 3 measured worse
/// on 284 and on the procedural crease shapes).
constexpr double kInterpolationRadius = 1.5;

/// Vertex adjacency (Mesh's compressed rows) with the length of every directed edge stored
/// next to its target, so relaxing an edge touches one cache line.
struct Arc {
  int target;
  double length;
};
struct EdgeGraph {
  std::vector<int> offsets;
  std::vector<Arc> arcs;
};

/// The graph with vertex u standing for mesh vertex order[u] (Mesh::spatial_vertex_order), so
/// that a disc's vertices, hence its Dijkstra state, are close together in memory whatever the
/// input's numbering (on a subdivided 100k-vertex mesh, 40% faster than input numbering).
EdgeGraph edge_graph(const Mesh& mesh, const std::vector<int>& order,
                     const std::vector<int>& rank) {
  const std::vector<int>& offsets = mesh.adjacency_offsets();
  const std::vector<int>& targets = mesh.adjacency_targets();
  const MatrixX3d& P = mesh.normalized_positions();
  const int nv = mesh.num_vertices();
  EdgeGraph g;
  g.offsets.assign(nv + 1, 0);
  for (int u = 0; u < nv; ++u)
    g.offsets[u + 1] = g.offsets[u] + offsets[order[u] + 1] - offsets[order[u]];
  g.arcs.resize(targets.size());
  for (int u = 0; u < nv; ++u) {
    const int v = order[u];
    for (int a = offsets[v], b = g.offsets[u]; a < offsets[v + 1]; ++a, ++b)
      g.arcs[b] = {rank[targets[a]], (P.row(targets[a]) - P.row(v)).norm()};
  }
  return g;
}

/// A vertex reached by a centre's Dijkstra within the interpolation radius.
struct CentreSample {
  int vertex;  // graph label (see edge_graph)
  int centre;  // index into the centre list
  double distance;
};

/// Reusable Dijkstra state: a tentative distance is valid where its stamp is the current
/// source's, so starting a new source is O(1) instead of clearing #V entries.
struct Tentative {
  double distance;
  int stamp;
};
struct DijkstraScratch {
  std::vector<Tentative> tentative;
  int current = 0;
  std::vector<std::pair<double, int>> heap;
  std::vector<CentreSample> samples;

  explicit DijkstraScratch(int num_vertices) : tentative(num_vertices, Tentative{0.0, -1}) {}
};

/// Dijkstra from `source` over edges, calling visit(vertex, distance) once per vertex whose
/// distance is <= radius, in increasing order of distance.
template <class Visit>
void truncated_dijkstra(const EdgeGraph& graph, int source, double radius,
                        DijkstraScratch& scratch, Visit&& visit) {
  const int stamp = ++scratch.current;
  auto& heap = scratch.heap;
  auto& tentative = scratch.tentative;
  const auto later = std::greater<std::pair<double, int>>();
  heap.clear();
  tentative[source] = {0.0, stamp};
  heap.emplace_back(0.0, source);
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end(), later);
    const auto [d, v] = heap.back();
    heap.pop_back();
    if (d > tentative[v].distance) continue;  // stale entry: v was reached shorter since
    visit(v, d);
    for (int a = graph.offsets[v]; a < graph.offsets[v + 1]; ++a) {
      const Arc& arc = graph.arcs[a];
      const double dw = d + arc.length;
      if (dw > radius) continue;
      Tentative& t = tentative[arc.target];
      if (t.stamp != stamp || dw < t.distance) {
        t = {dw, stamp};
        heap.emplace_back(dw, arc.target);
        std::push_heap(heap.begin(), heap.end(), later);
      }
    }
  }
}

/// Greedy geodesic spacing-net in (input) vertex order (step 1 of the file comment); returns
/// the centres as graph labels (rank of the mesh vertex).
std::vector<int> centre_vertices(const EdgeGraph& graph, const std::vector<int>& rank,
                                 double spacing) {
  const int num_vertices = static_cast<int>(rank.size());
  std::vector<double> cover(num_vertices, std::numeric_limits<double>::infinity());
  std::vector<int> centres;
  std::vector<std::pair<double, int>> heap;
  const auto later = std::greater<std::pair<double, int>>();
  for (int input_vertex = 0; input_vertex < num_vertices; ++input_vertex) {
    const int c = rank[input_vertex];
    if (cover[c] <= spacing) continue;
    centres.push_back(c);
    cover[c] = 0.0;
    heap.assign(1, {0.0, c});
    while (!heap.empty()) {
      std::pop_heap(heap.begin(), heap.end(), later);
      const auto [d, v] = heap.back();
      heap.pop_back();
      if (d > cover[v]) continue;
      for (int a = graph.offsets[v]; a < graph.offsets[v + 1]; ++a) {
        const int w = graph.arcs[a].target;
        const double dw = d + graph.arcs[a].length;
        if (dw <= spacing && dw < cover[w]) {
          cover[w] = dw;
          heap.emplace_back(dw, w);
          std::push_heap(heap.begin(), heap.end(), later);
        }
      }
    }
  }
  return centres;
}

/// Step 3 of the file comment for one vertex.
double interpolate(const Mesh& mesh, int vertex, const CentreSample* begin,
                   const CentreSample* end, const std::vector<int>& centres,
                   const std::vector<double>& centre_value, double h) {
  const MatrixX3d& P = mesh.normalized_positions();
  const Eigen::Vector3d normal = mesh.vertex_normals().row(vertex).transpose();
  const bool has_plane = normal.squaredNorm() > 0.5;
  const Eigen::Vector3d t1 = has_plane ? normal.unitOrthogonal() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d t2 = normal.cross(t1);
  Eigen::Matrix3d normal_matrix = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  double weight_sum = 0.0, weighted_value = 0.0;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const CentreSample* s = begin; s != end; ++s) {
    const double q = s->distance / h;
    const double weight = (1.0 - q * q) * (1.0 - q * q);
    const double value = centre_value[s->centre];
    const Eigen::Vector3d offset =
        (P.row(centres[s->centre]) - P.row(vertex)).transpose() / h;  // h-scaled: well-conditioned
    const Eigen::Vector3d basis(1.0, offset.dot(t1), offset.dot(t2));
    normal_matrix += weight * basis * basis.transpose();
    rhs += weight * value * basis;
    weight_sum += weight;
    weighted_value += weight * value;
    lo = std::min(lo, value);
    hi = std::max(hi, value);
  }
  if (!(weight_sum > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  const double mean = weighted_value / weight_sum;
  if (!has_plane) return mean;
  // The centres span the tangent plane when the weighted second moments of their offsets are
  // not degenerate; the smallest eigenvalue of the centred 2x2 moment matrix measures that.
  const Eigen::Matrix2d moments = normal_matrix.bottomRightCorner<2, 2>() / weight_sum -
                                  normal_matrix.block<2, 1>(1, 0) *
                                      normal_matrix.block<1, 2>(0, 1) / (weight_sum * weight_sum);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> spread(moments, Eigen::EigenvaluesOnly);
  if (!(spread.eigenvalues()(0) > 1e-2)) return mean;
  const Eigen::Vector3d fit = normal_matrix.ldlt().solve(rhs);
  if (!std::isfinite(fit(0))) return mean;
  return std::clamp(fit(0), lo, hi);
}

}  // namespace

VectorXd global_curvature(const Mesh& mesh, const VectorXd& mean_curvature,
                          const GlobalCurvatureOptions& options, Progress* progress) {
  const int nv = mesh.num_vertices();
  if (mean_curvature.size() != nv)
    throw InvalidInput("global_curvature: mean_curvature has " +
                       std::to_string(mean_curvature.size()) + " values for " +
                       std::to_string(nv) + " vertices");
  if (!mean_curvature.allFinite())
    throw InvalidInput("global_curvature: mean_curvature has a non-finite value");
  if (!(options.radius_fraction >= 0.0) || !std::isfinite(options.radius_fraction))
    throw InvalidInput("global_curvature: radius_fraction must be finite and >= 0, got " +
                       std::to_string(options.radius_fraction));
  // The normalised mesh has unit diagonal, so the radius is the fraction itself.
  const double radius = options.radius_fraction;
  if (radius == 0.0) return mean_curvature;  // the disc is the vertex itself

  // Graph labels: u is mesh vertex order[u]; rank is the inverse.
  const std::vector<int>& order = mesh.spatial_vertex_order();
  std::vector<int> rank(nv);
  for (int u = 0; u < nv; ++u) rank[order[u]] = u;
  const EdgeGraph graph = edge_graph(mesh, order, rank);
  const double spacing = kCentreSpacing * radius;
  const double h = kInterpolationRadius * spacing;
  const std::vector<int> centre_labels = centre_vertices(graph, rank, spacing);
  const int nc = static_cast<int>(centre_labels.size());
  std::vector<int> centres(nc);  // as mesh vertices
  for (int ci = 0; ci < nc; ++ci) centres[ci] = order[centre_labels[ci]];

  // 2. Exact disc means at the centres, over area and curvature in graph labels.
  VectorXd area(nv), curvature(nv);
  for (int u = 0; u < nv; ++u) {
    area(u) = mesh.vertex_areas()(order[u]);
    curvature(u) = mean_curvature(order[u]);
  }
  begin_stage(progress, "global_curvature", nc);
  std::vector<double> centre_value(nc, 0.0);
  tbb::enumerable_thread_specific<DijkstraScratch> scratch_per_thread(
      [nv] { return DijkstraScratch(nv); });
  tbb::parallel_for(tbb::blocked_range<int>(0, nc, 16), [&](const tbb::blocked_range<int>& r) {
    DijkstraScratch& scratch = scratch_per_thread.local();
    for (int ci = r.begin(); ci != r.end(); ++ci) {
      double weighted_sum = 0.0, area_sum = 0.0, plain_sum = 0.0;
      int count = 0;
      truncated_dijkstra(graph, centre_labels[ci], radius, scratch, [&](int v, double d) {
        weighted_sum += area(v) * curvature(v);
        area_sum += area(v);
        plain_sum += curvature(v);
        ++count;
        if (d < h) scratch.samples.push_back({v, ci, d});
      });
      // A disc of zero area (isolated vertex, degenerate faces only) has no area weights;
      // its plain mean is the only defined value.
      centre_value[ci] = area_sum > 0.0 ? weighted_sum / area_sum : plain_sum / count;
    }
    advance_stage(progress, r.size());
  }, tbb::simple_partitioner());  // chunks of at most 16 discs: a cancel is seen within ms

  // Group the samples by vertex (counting sort over the per-thread lists).
  std::vector<int> sample_offsets(nv + 1, 0);
  for (const DijkstraScratch& scratch : scratch_per_thread)
    for (const CentreSample& s : scratch.samples) ++sample_offsets[s.vertex + 1];
  for (int v = 0; v < nv; ++v) sample_offsets[v + 1] += sample_offsets[v];
  std::vector<CentreSample> samples(sample_offsets[nv]);  // sorted per vertex below
  {
    std::vector<int> fill(sample_offsets.begin(), sample_offsets.end() - 1);
    for (const DijkstraScratch& scratch : scratch_per_thread)
      for (const CentreSample& s : scratch.samples) samples[fill[s.vertex]++] = s;
  }

  // 3. Interpolation to every vertex (samples are grouped by graph label u).
  VectorXd out(nv);
  tbb::parallel_for(tbb::blocked_range<int>(0, nv, 512), [&](const tbb::blocked_range<int>& r) {
    check_cancelled(progress);
    for (int u = r.begin(); u != r.end(); ++u) {
      const int v = order[u];
      CentreSample* begin = samples.data() + sample_offsets[u];
      CentreSample* end = samples.data() + sample_offsets[u + 1];
      // Which thread ran which centre is not deterministic; sorting by centre makes the sums,
      // hence the result, independent of the schedule.
      std::sort(begin, end, [](const CentreSample& a, const CentreSample& b) {
        return a.centre < b.centre;
      });
      const double value = interpolate(mesh, v, begin, end, centres, centre_value, h);
      // Every vertex is within `spacing` < h of a centre, so this is only a guard.
      out(v) = std::isfinite(value) ? value : mean_curvature(v);
    }
  });
  return out;
}

}  // namespace meshseg
