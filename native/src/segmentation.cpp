// The on-line pipeline (segmentation.h): each level's closed loops and labels, the level of
// most evidence kept, the other levels' strong loops added. The stages are in their own files.
#include "meshseg/segmentation.h"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <string>

#include <tbb/parallel_for.h>

#include "meshseg/errors.h"
#include "loop_score.h"
#include "meshseg/segment_merging.h"
#include "segmentation_internal.h"

namespace meshseg {
namespace {

using detail::Clock;
using detail::EdgeFunctionTables;
using detail::MeshTables;
using detail::seconds_since;

/// What every level reads: built once per segment() call, shared read-only.
struct Tables {
  MeshTables mesh;
  EdgeFunctionTables h;
};

/// Progress units of one level of segment(): kRegionUnits spread over its regions by their
/// edge counts (a proxy of their cost), the rest for its labelling.
constexpr std::int64_t kRegionUnits = 900, kLevelUnits = 1000;

/// Seconds of the stages inside one level's loop over its regions.
struct StageSeconds {
  double thinning = 0, completion = 0, snake = 0;
};

/// The closed loop of one contour, or an empty path when it is dropped (with a warning when it
/// cannot be closed): completion, the contour-fraction filter, the snake and, but for a user
/// region's loop, the convex filter; then the compactness filter.
VertexPath loop_of_contour(const Mesh& mesh, const Tables& tables, const Contour& contour,
                           const SegmentationOptions& options, bool user_region, size_t r,
                           detail::CompletionScratch& scratch, StageSeconds& seconds,
                           Segmentation& out) {
  const bool filter = !options.thesis_pipeline;
  VertexPath loop = contour.vertices;
  if (!contour.closed) {
    const auto start = Clock::now();
    // With the filter, no closing path is looked for beyond the length it keeps.
    const double bound = filter ? detail::max_kept_completion_length(
                                      detail::path_length(mesh, contour.vertices, false))
                                : std::numeric_limits<double>::infinity();
    bool too_long = false;
    loop = detail::complete_contour(mesh, tables.mesh, tables.h, contour.vertices, scratch, bound,
                                    &too_long);
    seconds.completion += seconds_since(start);
    if (too_long) return {};  // as completion_invents_most would
    if (loop.empty()) {
      out.warnings.push_back("region " + std::to_string(r) +
                             ": the open contour could not be closed; dropped");
      return {};
    }
    if (filter && completion_invents_most(mesh, contour.vertices, loop)) return {};
  }
  if (options.use_snake) {
    const auto start = Clock::now();
    loop = detail::snake(mesh, tables.mesh, tables.h.low_h, loop, options.snake, scratch);
    seconds.snake += seconds_since(start);
  }
  // A boundary the user painted stays wherever it is. (This one pass over the loop goes before
  // the compactness test, which grows the loop's smaller side.)
  if (filter && !user_region && !options.keep_convex_loops &&
      detail::is_convex_loop(mesh, tables.mesh, loop))
    return {};
  if (filter && detail::is_patch_loop(mesh, tables.mesh, loop, scratch)) return {};
  return loop;
}

Segmentation level_loops(const Mesh& mesh, const Tables& tables, const VectorXd& H,
                         double threshold, const SegmentationOptions& options,
                         const std::vector<EdgeSet>& user_regions, Progress* progress = nullptr) {
  Segmentation out;
  out.threshold = threshold;
  auto start = Clock::now();
  const auto regions =
      interest_regions(mesh, H, threshold, user_regions, !options.thesis_pipeline);
  out.num_regions = static_cast<int>(regions.size());
  out.seconds.emplace_back("regions", seconds_since(start));
  // interest_regions puts the non-empty user regions last.
  const size_t first_user_region =
      regions.size() - static_cast<size_t>(std::count_if(
                           user_regions.begin(), user_regions.end(),
                           [](const EdgeSet& region) { return !region.empty(); }));
  StageSeconds seconds;
  detail::CompletionScratch scratch(mesh);
  detail::RegionScratch region_scratch(mesh);
  std::int64_t edges_total = 0, edges_done = 0, units_done = 0;
  for (const auto& region : regions) edges_total += static_cast<std::int64_t>(region.size());
  for (size_t r = 0; r < regions.size(); ++r) {
    check_cancelled(progress);
    start = Clock::now();
    const auto contours = detail::prune_branches(
        mesh, tables.mesh, H,
        detail::thin_region(mesh, tables.mesh, H, regions[r], region_scratch), region_scratch);
    seconds.thinning += seconds_since(start);
    if (contours.empty())
      out.warnings.push_back("region " + std::to_string(r) + " (" +
                             std::to_string(regions[r].size()) +
                             " edges) thinned to no contour; dropped");
    for (const auto& contour : contours) {
      check_cancelled(progress);
      VertexPath loop = loop_of_contour(mesh, tables, contour, options, r >= first_user_region,
                                        r, scratch, seconds, out);
      if (!loop.empty()) out.boundary_loops.push_back(std::move(loop));
    }
    edges_done += static_cast<std::int64_t>(regions[r].size());
    const std::int64_t units = kRegionUnits * edges_done / std::max<std::int64_t>(edges_total, 1);
    advance_stage(progress, units - units_done);
    units_done = units;
  }
  advance_stage(progress, kRegionUnits - units_done);
  out.seconds.emplace_back("thinning", seconds.thinning);
  out.seconds.emplace_back("completion", seconds.completion);
  out.seconds.emplace_back("snake", seconds.snake);
  return out;
}

void label_loops(const Mesh& mesh, const MeshTables& tables, const VectorXd& H,
                 const SegmentationOptions& options, Segmentation& s) {
  if (options.thesis_pipeline) {
    s.labels = detail::label_faces(mesh, tables, s.boundary_loops);
  } else {
    auto loops = detail::drop_parallel_loops_unchecked(mesh, std::move(s.boundary_loops));
    s.labels = merge_small_segments(mesh, detail::label_faces(mesh, tables, loops));
    s.boundary_loops = detail::separating_loops(mesh, tables, s.labels, std::move(loops));
    detail::drop_band_loops(mesh, tables, H, options.max_band_height, s.labels,
                            s.boundary_loops);
  }
  s.boundary_evidence = detail::boundary_evidence(mesh, tables, H, s.boundary_loops);
}

/// One level's segmentation, and its closed loops before labelling, which other levels borrow.
struct Level {
  Segmentation segmentation;
  std::vector<VertexPath> closed_loops;
};

Level segment_level(const Mesh& mesh, const Tables& tables, const VectorXd& H, double threshold,
                    const SegmentationOptions& options, const std::vector<EdgeSet>& user_regions,
                    Progress* progress) {
  Level level{level_loops(mesh, tables, H, threshold, options, user_regions, progress), {}};
  Segmentation& s = level.segmentation;
  const auto start = Clock::now();
  level.closed_loops = s.boundary_loops;
  s.boundary_loops = detail::sort_by_mean_h(mesh, tables.mesh, H, std::move(s.boundary_loops));
  label_loops(mesh, tables.mesh, H, options, s);
  s.seconds.emplace_back("labels", seconds_since(start));
  advance_stage(progress, kLevelUnits - kRegionUnits);
  return level;
}

/// The first level of most boundary evidence.
size_t most_evidence(const std::vector<Level>& levels) {
  size_t best = 0;
  for (size_t k = 1; k < levels.size(); ++k)
    if (levels[k].segmentation.boundary_evidence > levels[best].segmentation.boundary_evidence)
      best = k;
  return best;
}

/// The kept level's segmentation again, with the strong loops of the other levels added.
void add_other_levels(const Mesh& mesh, const MeshTables& tables, const VectorXd& H,
                      const SegmentationOptions& options, const std::vector<Level>& levels,
                      size_t best, Segmentation& out) {
  const auto start = Clock::now();
  std::vector<VertexPath> other_levels;
  for (size_t k = 0; k < levels.size(); ++k)
    if (k != best)
      other_levels.insert(other_levels.end(), levels[k].closed_loops.begin(),
                          levels[k].closed_loops.end());
  const std::vector<VertexPath> kept_loops = out.boundary_loops;
  const auto is_added = [&](const VertexPath& loop) {
    return std::find(kept_loops.begin(), kept_loops.end(), loop) == kept_loops.end();
  };
  out.boundary_loops = detail::add_strong_loops(mesh, tables, H, kept_loops, other_levels);
  label_loops(mesh, tables, H, options, out);
  if (options.score_added_loops) {
    // The score judges an added loop among the others that survive labelling (it was trained
    // so); the loops it drops leave room for others, so the rest are labelled again.
    std::vector<VertexPath> hurting;
    for (const auto& loop : out.boundary_loops)
      if (is_added(loop) && detail::added_loop_hurts(mesh, tables, H, loop))
        hurting.push_back(loop);
    if (!hurting.empty()) {
      other_levels.erase(
          std::remove_if(other_levels.begin(), other_levels.end(),
                         [&](const VertexPath& loop) {
                           return std::find(hurting.begin(), hurting.end(), loop) !=
                                  hurting.end();
                         }),
          other_levels.end());
      out.boundary_loops = detail::add_strong_loops(mesh, tables, H, kept_loops, other_levels);
      label_loops(mesh, tables, H, options, out);
    }
  }
  out.added_loops = static_cast<int>(
      std::count_if(out.boundary_loops.begin(), out.boundary_loops.end(), is_added));
  out.seconds.back().second += seconds_since(start);  // part of "labels"
}

/// The learned merge of weak boundaries (segment_merging.h) on the final labels; the loops
/// that no longer separate two segments go. Boundaries along painted edges stay.
void merge_weak(const Mesh& mesh, const MeshTables& tables, const VectorXd& H,
                const std::vector<EdgeSet>& user_regions, Segmentation& out) {
  const auto start = Clock::now();
  const std::vector<char> painted = edges_of_regions(mesh.num_edges(), user_regions);
  Labels merged = merge_weak_boundaries(mesh, H, out.labels, default_boundary_cut_score(),
                                        default_max_cut_probability(), painted,
                                        default_small_segment_bar());
  if (merged.num_segments != out.labels.num_segments) {
    out.labels = std::move(merged);
    out.boundary_loops =
        detail::separating_loops(mesh, tables, out.labels, std::move(out.boundary_loops));
  }
  if (!out.seconds.empty()) out.seconds.back().second += seconds_since(start);  // "labels"
}

}  // namespace

Segmentation level_loops(const Mesh& mesh, const VectorXd& H, double threshold,
                         const SegmentationOptions& options,
                         const std::vector<EdgeSet>& user_regions) {
  detail::check_interest_region_input(mesh, H, threshold, user_regions);
  const Tables tables{MeshTables(mesh), EdgeFunctionTables(mesh, H)};
  return level_loops(mesh, tables, H, threshold, options, user_regions);
}

void label_loops(const Mesh& mesh, const VectorXd& H, const SegmentationOptions& options,
                 Segmentation& s) {
  detail::check_edge_function(mesh, H);
  const MeshTables tables(mesh);
  detail::check_loops(mesh, tables, s.boundary_loops);
  label_loops(mesh, tables, H, options, s);
}

Segmentation segment(const Mesh& mesh, const VectorXd& H, const SegmentationOptions& options,
                     const std::vector<EdgeSet>& user_regions, Progress* progress) {
  const std::vector<double> thresholds = level_thresholds(options);
  // Validate H and the user regions once, before the levels run in parallel (an exception
  // inside a parallel task would still reach the caller, but later).
  detail::check_interest_region_input(mesh, H, options.threshold, user_regions);
  // kLevelUnits per level, and with several levels as many for adding the others' loops.
  const auto num_levels = static_cast<std::int64_t>(thresholds.size());
  begin_stage(progress, "segmentation", kLevelUnits * (num_levels > 1 ? num_levels + 1 : 1));
  check_cancelled(progress);
  const Tables tables{MeshTables(mesh), EdgeFunctionTables(mesh, H)};
  std::vector<Level> levels(thresholds.size());
  tbb::parallel_for(size_t{0}, thresholds.size(), [&](size_t k) {
    levels[k] = segment_level(mesh, tables, H, thresholds[k], options, user_regions, progress);
  });
  check_cancelled(progress);
  const size_t best = most_evidence(levels);
  Segmentation out = std::move(levels[best].segmentation);
  if (levels.size() > 1) {
    add_other_levels(mesh, tables.mesh, H, options, levels, best, out);
    advance_stage(progress, kLevelUnits);
    // Stage times summed over the levels: the work done, whichever level was kept.
    for (size_t k = 0; k < levels.size(); ++k)
      if (k != best)
        for (size_t s = 0; s < out.seconds.size() && s < levels[k].segmentation.seconds.size(); ++s)
          out.seconds[s].second += levels[k].segmentation.seconds[s].second;
  }
  if (options.merge_weak_boundaries && !options.thesis_pipeline)
    merge_weak(mesh, tables.mesh, H, user_regions, out);
  return out;
}

}  // namespace meshseg
