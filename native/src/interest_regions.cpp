// Stage 1 of SPEC 4: interest regions, the connected sets of edges of high H.
#include <algorithm>
#include <cmath>
#include <string>

#include "meshseg/errors.h"
#include "segmentation_internal.h"
#include "union_find.h"

namespace meshseg {
namespace {

/// Threshold regions with fewer edges are noise and dropped (not in the thesis, whose H is
/// smooth enough that it "never encountered" such regions); 1 would keep every region.
constexpr int kMinRegionEdges = 4;

/// Connected sets of the edges with H > threshold (edges sharing a vertex are connected), in
/// order of their first edge.
std::vector<EdgeSet> threshold_regions(const Mesh& mesh, const VectorXd& H, double threshold) {
  UnionFind components(mesh.num_vertices());
  std::vector<int> selected;
  for (int e = 0; e < mesh.num_edges(); ++e)
    if (H(e) > threshold) {
      selected.push_back(e);
      components.unite(mesh.edges()(e, 0), mesh.edges()(e, 1));
    }
  std::vector<int> region_of_root(mesh.num_vertices(), -1);
  std::vector<EdgeSet> regions;
  for (const int e : selected) {
    const int root = components.find(mesh.edges()(e, 0));
    if (region_of_root[root] < 0) {
      region_of_root[root] = static_cast<int>(regions.size());
      regions.emplace_back();
    }
    regions[region_of_root[root]].push_back(e);
  }
  return regions;
}

}  // namespace

namespace detail {

void check_interest_region_input(const Mesh& mesh, const VectorXd& H, double threshold,
                                 const std::vector<EdgeSet>& user_regions) {
  check_edge_function(mesh, H);
  if (!std::isfinite(threshold)) throw InvalidInput("threshold must be finite");
  for (size_t r = 0; r < user_regions.size(); ++r)
    for (const int e : user_regions[r])
      if (e < 0 || e >= mesh.num_edges())
        throw InvalidInput("user region " + std::to_string(r) + " has edge " + std::to_string(e) +
                           " out of range [0, " + std::to_string(mesh.num_edges()) + ")");
}

}  // namespace detail

std::vector<EdgeSet> interest_regions(const Mesh& mesh, const VectorXd& H, double threshold,
                                      const std::vector<EdgeSet>& user_regions,
                                      bool drop_small_regions) {
  detail::check_interest_region_input(mesh, H, threshold, user_regions);
  std::vector<EdgeSet> regions = threshold_regions(mesh, H, threshold);
  const int min_edges = drop_small_regions ? kMinRegionEdges : 1;
  regions.erase(std::remove_if(regions.begin(), regions.end(),
                               [&](const EdgeSet& r) {
                                 return static_cast<int>(r.size()) < min_edges;
                               }),
                regions.end());
  std::stable_sort(regions.begin(), regions.end(),
                   [](const EdgeSet& a, const EdgeSet& b) { return a.size() > b.size(); });
  for (const auto& user : user_regions) {
    EdgeSet region(user.begin(), user.end());
    std::sort(region.begin(), region.end());
    region.erase(std::unique(region.begin(), region.end()), region.end());
    if (!region.empty()) regions.push_back(std::move(region));
  }
  return regions;
}

}  // namespace meshseg
