#include "meshseg/skeleton_pipeline.h"
#include "meshseg/errors.h"
#include "meshseg/skeleton_from_labels.h"
#include "meshseg/winding_number.h"
#include "stopwatch.h"

#include <tbb/task_group.h>

#include <chrono>
#include <memory>
#include <vector>

namespace meshseg {
namespace {

using detail::Clock;
using detail::seconds_since;

}  // namespace

SkeletonPipelineResult skeleton_pipeline(const Mesh& reference,
                                         const Eigen::Ref<const FrameMatrix>& frames,
                                         const VectorXi& face_labels,
                                         const std::vector<VertexPath>& boundary_loops,
                                         const SkeletonPipelineOptions& options) {
  if (options.names.up_axis < 0 || options.names.up_axis > 2)
    throw InvalidInput("up_axis must be 0, 1 or 2");
  SkeletonPipelineResult out;
  // One tree of the rest mesh for every inside test of the stages below (the skeleton's joint
  // bisections, refine_rig's joints, the bone placement), built while the merge runs.
  std::shared_ptr<const WindingNumberTree> solid;
  tbb::task_group build;
  build.run([&] { solid = shared_winding_number_tree(reference); });
  auto start = Clock::now();
  out.labels = merge_segments(reference, frames, face_labels, options.merge);
  out.seconds.emplace_back("merge", seconds_since(start));

  start = Clock::now();
  std::vector<VertexPath> loops = boundary_loops;
  SegmentSplit split = split_nonrigid_segments(reference, frames, out.labels.face_labels,
                                               options.merge, options.split);
  if (split.num_splits > 0) {
    // The new parts may move with a neighbour across an old boundary, or be slivers.
    out.labels = merge_segments(reference, frames, split.labels.face_labels, options.merge,
                                options.split.keep_chain_cuts ? split.chain_cut_edges
                                                              : std::vector<int>{});
    loops.insert(loops.end(), split.loops.begin(), split.loops.end());
  }
  out.num_motion_cuts = split.num_splits;
  out.motion_loops = std::move(split.loops);
  out.seconds.emplace_back("split", seconds_since(start));

  build.wait();
  start = Clock::now();
  out.skeleton = kinematic_skeleton(reference, frames, out.labels.face_labels, loops,
                                    options.skeleton);
  out.seconds.emplace_back("skeleton", seconds_since(start));

  fit_pipeline_rig(reference, frames, options, out);
  return out;
}

}  // namespace meshseg
