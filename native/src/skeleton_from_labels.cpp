#include "meshseg/skeleton_from_labels.h"

#include "meshseg/errors.h"
#include "meshseg/winding_number.h"
#include "segment_labels.h"
#include "stopwatch.h"

#include <algorithm>
#include <map>
#include <memory>
#include <utility>

namespace meshseg {
namespace {

using detail::Clock;
using detail::seconds_since;

/// RigRefinementOptions::release_gap of the second refinement, when holding every joint was
/// worse than fit_rig's rig (fraction of the diagonal; 1% would release joints of sequences
/// whose held refinement is kept, bench/RESULTS.md).
constexpr double kFallbackReleaseGap = 0.015;

/// Vertex paths of one connected run of edges (vertex adjacency `adjacent`, from `start`).
VertexPath walk_run(const std::map<int, std::vector<int>>& adjacent, int start,
                    std::map<int, bool>& seen) {
  std::vector<int> run;  // the run's vertices, depth first
  std::vector<int> stack{start};
  seen[start] = true;
  bool branches = false;
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    run.push_back(v);
    const auto& next = adjacent.at(v);
    branches |= next.size() > 2;
    for (const int w : next)
      if (!seen[w]) seen[w] = true, stack.push_back(w);
  }
  if (!branches) {
    // A simple cycle or path: follow it from an end (any vertex of a cycle).
    int first = start;
    for (const int v : run)
      if (adjacent.at(v).size() == 1) { first = v; break; }
    VertexPath path{first};
    int prev = -1, cur = first;
    while (true) {
      int step = -1;
      for (const int w : adjacent.at(cur))
        if (w != prev && w != first) { step = w; break; }
      if (step < 0 || std::find(path.begin(), path.end(), step) != path.end()) break;
      path.push_back(step);
      prev = cur, cur = step;
    }
    return path;
  }
  // Branching: an Euler tour of the doubled edges (every edge out and back), closed.
  VertexPath tour;
  std::map<int, std::size_t> next_index;
  std::vector<int> path{start};
  std::map<std::pair<int, int>, bool> used;  // undirected edge walked (out and back)
  while (!path.empty()) {
    const int v = path.back();
    tour.push_back(v);
    const auto& next = adjacent.at(v);
    std::size_t& i = next_index[v];
    while (i < next.size() && used[{std::min(v, next[i]), std::max(v, next[i])}]) ++i;
    if (i < next.size()) {
      const int w = next[i];
      used[{std::min(v, w), std::max(v, w)}] = true;
      path.push_back(w);
    } else {
      path.pop_back();
    }
  }
  tour.pop_back();  // back at start: the loop closes on its own
  return tour;
}

}  // namespace

std::vector<VertexPath> label_boundary_paths(const Mesh& mesh, const VectorXi& face_labels) {
  detail::check_face_labels(mesh, face_labels);
  std::map<std::pair<int, int>, std::map<int, std::vector<int>>> pair_adjacent;
  const MatrixX2i& E = mesh.edges();
  for (int e = 0; e < mesh.num_edges(); ++e) {
    const auto [f0, f1] = mesh.edge_faces(e);
    if (f0 < 0 || f1 < 0 || face_labels(f0) == face_labels(f1)) continue;
    const auto key = std::minmax(face_labels(f0), face_labels(f1));
    auto& adjacent = pair_adjacent[{key.first, key.second}];
    adjacent[E(e, 0)].push_back(E(e, 1));
    adjacent[E(e, 1)].push_back(E(e, 0));
  }
  std::vector<VertexPath> out;
  for (const auto& [pair, adjacent] : pair_adjacent) {
    std::map<int, bool> seen;
    for (const auto& [v, next] : adjacent)
      if (!seen[v]) out.push_back(walk_run(adjacent, v, seen));
  }
  return out;
}

namespace {

Rig fitted_and_refined_rig(const Mesh& reference, const Eigen::Ref<const FrameMatrix>& frames,
                           const KinematicSkeleton& skeleton, const Labels& labels,
                           const SkeletonPipelineOptions& options, bool& refined) {
  refined = false;
  const Rig fitted = fit_rig(reference, frames, skeleton, labels, options.rig);
  if (!options.refine_rig) return fitted;
  // Kept only when it reproduces the frames better: with joints far from where the parts turn
  // (a poor segmentation), keeping the chain can cost more than blending gains.
  Rig candidate = fitted;
  refine_rig(reference, frames, labels, candidate, options.refinement);
  measure_rig(reference, frames, labels, options.rig, candidate);
  if (candidate.error_percent <= fitted.error_percent) {
    refined = true;
    return candidate;
  }
  if (options.refinement.release_gap > 0.0) return fitted;
  // Holding every joint cost more than it gained: some parts do not turn about a common point.
  // Released there, the other joints still hold; fit_rig's rig holds none. (A held chain that
  // is kept but far from the frames is handled inside refine_rig, chain_error, joints held.)
  RigRefinementOptions release = options.refinement;
  release.release_gap = kFallbackReleaseGap;
  candidate = fitted;
  refine_rig(reference, frames, labels, candidate, release);
  measure_rig(reference, frames, labels, options.rig, candidate);
  if (candidate.error_percent <= fitted.error_percent) {
    refined = true;
    return candidate;
  }
  return fitted;
}

}  // namespace

void fit_pipeline_rig(const Mesh& reference, const Eigen::Ref<const FrameMatrix>& frames,
                      const SkeletonPipelineOptions& options, SkeletonPipelineResult& out) {
  const auto start = Clock::now();
  out.rig = fitted_and_refined_rig(reference, frames, out.skeleton, out.labels, options,
                                   out.rig_refined);
  // Bone points outside the rest mesh moved in (rest frames only: the error does not change).
  out.bone_placement = place_bones_inside(reference, out.rig, options.placement);
  // The non-deforming root bones last: they start from the placed root bones' heads.
  if (options.rig.root_bone) out.root_bone_samples_outside = add_root_bones(reference, out.skeleton, out.rig);
  out.bone_names = bone_names(reference, out.rig, options.names);
  out.root_bone_names = root_bone_names(out.rig);
  out.seconds.emplace_back("rig", seconds_since(start));
}

LabelSkeletonResult skeleton_from_labels(const Mesh& reference,
                                         const Eigen::Ref<const FrameMatrix>& frames,
                                         const VectorXi& face_labels,
                                         const SkeletonPipelineOptions& options) {
  detail::check_face_labels(reference, face_labels);
  validate_frames(frames, reference.num_vertices());
  LabelSkeletonResult out;
  // One tree of the rest mesh for every inside test of the stages below.
  const std::shared_ptr<const WindingNumberTree> solid = shared_winding_number_tree(reference);
  auto start = Clock::now();
  out.labels = detail::renumbered(
      reference, std::vector<int>(face_labels.data(), face_labels.data() + face_labels.size()));
  out.boundary_paths = label_boundary_paths(reference, out.labels.face_labels);
  out.skeleton = kinematic_skeleton(reference, frames, out.labels.face_labels,
                                    out.boundary_paths, options.skeleton);
  out.seconds.emplace_back("skeleton", seconds_since(start));
  fit_pipeline_rig(reference, frames, options, out);
  return out;
}

}  // namespace meshseg
