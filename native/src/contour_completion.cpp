// Stage 4 of SPEC 4: contour completion (Lee et al. 2005 with the learned function), closing an
// open contour by the cheapest path between its end points.
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <string>

#include "meshseg/errors.h"
#include "segmentation_internal.h"

namespace meshseg {
namespace {

using detail::MeshTables;

/// Exponents of cost(e) = eta_d^w_d * eta_n^w_n * eta_e^w_e: the thesis' values (4.3.2).
constexpr double kDistanceWeight = 1.0;
constexpr double kNormalWeight = 1.0;
constexpr double kFeatureWeight = 0.4;
/// The closing path keeps more than this many rings away from the contour's interior where it
/// can (not in the thesis): inside the interest region H is high, so the cost is low, and
/// without this the path runs back alongside the contour and closes a sliver instead of going
/// round the part. When no path exists at this distance, only the contour itself is avoided.
constexpr int kAvoidRings = 2;
/// Added to every edge cost, so that zero-cost edges do not make ties arbitrary.
constexpr double kCostFloor = 1e-6;

/// eta_d: sum of inverse distances to the contour, high near it, normalised to [0, 1].
/// Distances are bounded below by half an edge so the contour's own vertices stay finite. One
/// contour vertex at a time over all mesh vertices, so that Eigen vectorises it; each vertex
/// still adds its terms in contour order.
VectorXd contour_nearness(const Mesh& mesh, const MeshTables& tables, const VertexPath& contour) {
  const auto& P = mesh.normalized_positions();
  const double floor_distance = 0.5 * tables.mean_edge_length;
  const auto& X = tables.coordinates;
  VectorXd eta_d = VectorXd::Zero(mesh.num_vertices());
  for (const int c : contour)
    eta_d.array() += 1.0 / ((X[0] - P(c, 0)).square() + (X[1] - P(c, 1)).square() +
                            (X[2] - P(c, 2)).square())
                               .sqrt()
                               .max(floor_distance);
  return detail::normalized01(eta_d);
}

/// eta_n: 1 where the normal agrees with the contour's mean normal within the angle between the
/// end points' normals, smaller towards the opposite side; normalised to [0, 1].
VectorXd normal_agreement(const Mesh& mesh, const VertexPath& contour) {
  const auto& N = mesh.vertex_normals();
  Eigen::RowVector3d contour_normal = Eigen::RowVector3d::Zero();
  for (const int c : contour) contour_normal += N.row(c);
  if (contour_normal.norm() > 0) contour_normal.normalize();
  const double cos_alpha =
      std::clamp(N.row(contour.front()).dot(N.row(contour.back())), -1.0 + 1e-9, 1.0);
  VectorXd eta_n(mesh.num_vertices());
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const double agreement = contour_normal.dot(N.row(v));
    eta_n(v) = agreement >= cos_alpha ? 1.0 : (agreement + 1.0) / (cos_alpha + 1.0);
  }
  return detail::normalized01(eta_n);
}

/// Vertices within `rings` of `sources` (rings = 0: the sources themselves).
std::vector<char> within_rings(const Mesh& mesh, const std::vector<int>& sources, int rings) {
  const std::vector<int> depth = detail::ring_depths(mesh, sources, rings);
  std::vector<char> inside(mesh.num_vertices(), 0);
  for (int v = 0; v < mesh.num_vertices(); ++v) inside[v] = depth[v] >= 0;
  return inside;
}

/// Per-vertex factors and the edges the closing path may not use.
struct CompletionCost {
  VectorXd eta_d, eta_n;
  const std::vector<double>& feature_factor;  // eta_e^w_e per edge
  std::vector<char> contour_edge;
};

/// Dijkstra from target to source over vertices not blocked; previous[] leads back to target.
bool cheapest_path(const Mesh& mesh, const MeshTables& tables, const CompletionCost& cost,
                   int source, int target, const std::vector<char>& blocked,
                   std::vector<int>& previous) {
  const int nv = mesh.num_vertices();
  const auto& off = mesh.adjacency_offsets();
  const auto& targets = mesh.adjacency_targets();
  // pow(x, 1) is x (glibc's pow is within 1 ULP), and the default weights are 1.
  auto weighted = [](double x, double weight) { return weight == 1.0 ? x : std::pow(x, weight); };
  std::vector<double> distance(nv, std::numeric_limits<double>::infinity());
  std::vector<char> settled(nv, 0);
  previous.assign(nv, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  distance[target] = 0.0;
  queue.emplace(0.0, target);
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > distance[v]) continue;
    if (v == source) return true;
    settled[v] = 1;
    for (int i = off[v]; i < off[v + 1]; ++i) {
      const int w = targets[i];
      // A settled vertex gets no closer (costs are positive): its edge's cost is not needed.
      if (blocked[w] || settled[w]) continue;
      const int e = tables.adjacency_edges[i];
      if (cost.contour_edge[e]) continue;
      const double c = kCostFloor +
                       weighted(0.5 * (cost.eta_d(v) + cost.eta_d(w)), kDistanceWeight) *
                           weighted(0.5 * (cost.eta_n(v) + cost.eta_n(w)), kNormalWeight) *
                           cost.feature_factor[e];
      if (d + c < distance[w]) {
        distance[w] = d + c;
        previous[w] = v;
        queue.emplace(distance[w], w);
      }
    }
  }
  return false;
}

}  // namespace

namespace detail {

EdgeFunctionTables::EdgeFunctionTables(const Mesh& mesh, const VectorXd& H)
    : low_h(low_edge_function(mesh, H)), feature_factor(mesh.num_edges()) {
  for (int e = 0; e < mesh.num_edges(); ++e)
    feature_factor[e] =
        std::pow(0.5 * (low_h(mesh.edges()(e, 0)) + low_h(mesh.edges()(e, 1))), kFeatureWeight);
}

VertexPath complete_contour(const Mesh& mesh, const MeshTables& tables,
                            const EdgeFunctionTables& h_tables, const VertexPath& open_contour) {
  const int nv = mesh.num_vertices();
  if (open_contour.size() < 2) return {};
  for (const int v : open_contour)
    if (v < 0 || v >= nv)
      throw InvalidInput("contour vertex " + std::to_string(v) + " out of range");
  const int source = open_contour.front(), target = open_contour.back();
  if (source == target) return {};
  CompletionCost cost{contour_nearness(mesh, tables, open_contour),
                      normal_agreement(mesh, open_contour), h_tables.feature_factor,
                      std::vector<char>(mesh.num_edges(), 0)};
  for (size_t i = 0; i + 1 < open_contour.size(); ++i) {
    const int e = tables.edge_between(mesh, open_contour[i], open_contour[i + 1]);
    if (e >= 0) cost.contour_edge[e] = 1;
  }
  const std::vector<int> interior(open_contour.begin() + 1, open_contour.end() - 1);
  // First keep the path away from the contour's band (except near the end points it must leave
  // from); where that leaves no way, only the contour itself is avoided.
  std::vector<int> previous;
  bool found = false;
  if (kAvoidRings > 0 && !interior.empty()) {
    std::vector<char> blocked = within_rings(mesh, interior, kAvoidRings);
    const std::vector<char> near_ends = within_rings(mesh, {source, target}, kAvoidRings);
    for (int v = 0; v < nv; ++v)
      if (near_ends[v]) blocked[v] = 0;
    for (const int v : interior) blocked[v] = 1;
    found = cheapest_path(mesh, tables, cost, source, target, blocked, previous);
  }
  if (!found)
    found = cheapest_path(mesh, tables, cost, source, target, within_rings(mesh, interior, 0),
                          previous);
  if (!found) return {};
  // Loop: the contour from source to target, then the path back (previous[] leads to target).
  VertexPath loop(open_contour.begin(), open_contour.end());
  std::vector<int> back;
  for (int v = previous[source]; v != target; v = previous[v]) back.push_back(v);
  // back runs from the vertex after source towards target; the loop returns target -> source.
  for (auto it = back.rbegin(); it != back.rend(); ++it) loop.push_back(*it);
  if (loop.size() < 3) return {};
  return loop;
}

}  // namespace detail

VertexPath complete_contour(const Mesh& mesh, const VectorXd& H, const VertexPath& open_contour) {
  detail::check_edge_function(mesh, H);
  return detail::complete_contour(mesh, detail::MeshTables(mesh),
                                  detail::EdgeFunctionTables(mesh, H), open_contour);
}

}  // namespace meshseg
