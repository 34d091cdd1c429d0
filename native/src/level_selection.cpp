// The levels segment() tries, and the loops the other levels add to the one kept (not in the
// thesis, which lets the user move the threshold, 4.4.5).
#include <algorithm>
#include <cmath>

#include "meshseg/errors.h"
#include "segmentation_internal.h"

namespace meshseg {
namespace {

/// Step between the thresholds tried (H is in [-1, 1]): 1 - RI 12.38% with steps of 0.1, 11.66%
/// with 0.05 (levels 0 .. 0.2), no better with 0.025 (6-fold CV, bench/run_learning_cv.py).
constexpr double kLevelStep = 0.05;
/// This many levels lie below `threshold`: with convex loops dropped, 1 - RI 10.51% from 0,
/// 10.37% from -0.05 and 10.33% from -0.1 (repeated 6-fold CV, every seed lower than from 0).
constexpr int kLevelsBelow = 2;
/// Loops of the other levels with at least this mean H join the kept level's: 1 - RI 11.40%
/// without added loops, 10.59 / 10.16 / 10.47% at 0.05 / 0.1 / 0.15 (6-fold CV, every fold
/// better at 0.1).
constexpr double kAddedLoopMinMeanH = 0.1;

}  // namespace

namespace detail {

std::vector<VertexPath> add_strong_loops(const Mesh& mesh, const MeshTables& tables,
                                         const VectorXd& H, std::vector<VertexPath> kept,
                                         const std::vector<VertexPath>& other_levels) {
  std::vector<std::pair<double, const VertexPath*>> strong;
  for (const auto& loop : other_levels) {
    const double mean_h = mean_loop_h(mesh, tables, H, loop);
    if (mean_h >= kAddedLoopMinMeanH) strong.emplace_back(mean_h, &loop);
  }
  std::stable_sort(strong.begin(), strong.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  for (const auto& [mean_h, loop] : strong) kept.push_back(*loop);
  return drop_parallel_loops_unchecked(mesh, std::move(kept));
}

}  // namespace detail

std::vector<double> level_thresholds(const SegmentationOptions& options) {
  if (options.levels < 1) throw InvalidInput("levels must be at least 1");
  if (!std::isfinite(options.threshold)) throw InvalidInput("threshold must be finite");
  const int levels = options.thesis_pipeline ? 1 : options.levels;
  std::vector<double> thresholds(static_cast<size_t>(levels));
  for (int k = 0; k < levels; ++k)
    thresholds[static_cast<size_t>(k)] =
        options.threshold + (levels > 1 ? k - kLevelsBelow : 0) * kLevelStep;
  return thresholds;
}

std::vector<VertexPath> add_strong_loops(const Mesh& mesh, const VectorXd& H,
                                         std::vector<VertexPath> kept,
                                         const std::vector<VertexPath>& other_levels) {
  detail::check_edge_function(mesh, H);
  const detail::MeshTables tables(mesh);
  detail::check_loops(mesh, tables, kept);
  detail::check_loops(mesh, tables, other_levels);
  return detail::add_strong_loops(mesh, tables, H, std::move(kept), other_levels);
}

}  // namespace meshseg
