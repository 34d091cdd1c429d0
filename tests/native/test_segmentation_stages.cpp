// segment() is its public stages called in order (segmentation.h): the pipeline rebuilt here
// from the stages alone gives exactly segment()'s result, on a procedural mesh and on a
// Princeton model of ../shared/data.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "meshseg/edge_features.h"
#include "meshseg/mesh_io.h"
#include "meshseg/segment_merging.h"
#include "meshseg/segmentation.h"
#include "procedural_meshes.h"

namespace {

using namespace meshseg;

/// One level by the stages: level_loops's steps, then label_loops's; `closed` gets the loops
/// before labelling (what other levels borrow).
Segmentation level_by_stages(const Mesh& mesh, const VectorXd& H, double threshold,
                             const SegmentationOptions& options,
                             const std::vector<EdgeSet>& user_regions,
                             std::vector<VertexPath>& closed) {
  const bool filter = !options.thesis_pipeline;
  Segmentation s;
  s.threshold = threshold;
  const auto regions = interest_regions(mesh, H, threshold, user_regions, filter);
  s.num_regions = static_cast<int>(regions.size());
  const size_t first_user = regions.size() - user_regions.size();  // none empty here
  std::vector<VertexPath> loops;
  for (size_t r = 0; r < regions.size(); ++r) {
    const auto contours = prune_branches(mesh, H, thin_region(mesh, H, regions[r]));
    if (contours.empty())
      s.warnings.push_back("region " + std::to_string(r) + " (" +
                           std::to_string(regions[r].size()) +
                           " edges) thinned to no contour; dropped");
    for (const auto& contour : contours) {
      VertexPath loop = contour.vertices;
      if (!contour.closed) {
        loop = complete_contour(mesh, H, contour.vertices);
        if (loop.empty()) {
          s.warnings.push_back("region " + std::to_string(r) +
                               ": the open contour could not be closed; dropped");
          continue;
        }
        if (filter && completion_invents_most(mesh, contour.vertices, loop)) continue;
      }
      if (options.use_snake) loop = snake(mesh, H, loop, options.snake);
      if (filter && r < first_user && !options.keep_convex_loops && is_convex_loop(mesh, loop))
        continue;
      if (filter && is_patch_loop(mesh, loop)) continue;
      loops.push_back(std::move(loop));
    }
  }
  closed = loops;
  loops = sort_by_mean_h(mesh, H, std::move(loops));
  if (filter) {
    loops = drop_parallel_loops(mesh, std::move(loops));
    s.labels = merge_small_segments(mesh, label_faces(mesh, loops));
    s.boundary_loops = separating_loops(mesh, s.labels, std::move(loops));
    drop_band_loops(mesh, H, options, s.labels, s.boundary_loops);
  } else {
    s.labels = label_faces(mesh, loops);
    s.boundary_loops = std::move(loops);
  }
  s.boundary_evidence = boundary_evidence(mesh, H, s.boundary_loops);
  return s;
}

/// segment() by the stages: every level, the one of most evidence, the others' strong loops.
Segmentation segment_by_stages(const Mesh& mesh, const VectorXd& H,
                               const SegmentationOptions& options,
                               const std::vector<EdgeSet>& user_regions = {}) {
  const auto thresholds = level_thresholds(options);
  std::vector<Segmentation> levels;
  std::vector<std::vector<VertexPath>> closed(thresholds.size());
  for (size_t k = 0; k < thresholds.size(); ++k)
    levels.push_back(level_by_stages(mesh, H, thresholds[k], options, user_regions, closed[k]));
  size_t best = 0;
  for (size_t k = 1; k < levels.size(); ++k)
    if (levels[k].boundary_evidence > levels[best].boundary_evidence) best = k;
  Segmentation out = levels[best];
  if (levels.size() > 1) {
    std::vector<VertexPath> others;
    for (size_t k = 0; k < levels.size(); ++k)
      if (k != best) others.insert(others.end(), closed[k].begin(), closed[k].end());
    const auto kept = out.boundary_loops;
    out.boundary_loops = add_strong_loops(mesh, H, kept, others);
    label_loops(mesh, H, options, out);
    if (options.score_added_loops) {
      // The added loops that survived and score 0.6 or more go, and the rest is labelled again.
      std::vector<VertexPath> hurting;
      for (const auto& l : out.boundary_loops)
        if (std::find(kept.begin(), kept.end(), l) == kept.end() &&
            added_loop_hurt_probability(mesh, H, l) >= 0.6)
          hurting.push_back(l);
      if (!hurting.empty()) {
        others.erase(std::remove_if(others.begin(), others.end(),
                                    [&](const VertexPath& l) {
                                      return std::find(hurting.begin(), hurting.end(), l) !=
                                             hurting.end();
                                    }),
                     others.end());
        out.boundary_loops = add_strong_loops(mesh, H, kept, others);
        label_loops(mesh, H, options, out);
      }
    }
    out.added_loops = static_cast<int>(
        std::count_if(out.boundary_loops.begin(), out.boundary_loops.end(),
                      [&](const VertexPath& l) {
                        return std::find(kept.begin(), kept.end(), l) == kept.end();
                      }));
  }
  if (options.merge_weak_boundaries && !options.thesis_pipeline) {
    // The learned merge of weak boundaries; painted boundaries stay.
    const std::vector<char> painted = edges_of_regions(mesh.num_edges(), user_regions);
    Labels merged = merge_weak_boundaries(mesh, H, out.labels, default_boundary_cut_score(),
                                          default_max_cut_probability(), painted,
                                          default_small_segment_bar());
    if (merged.num_segments != out.labels.num_segments) {
      out.labels = std::move(merged);
      out.boundary_loops = separating_loops(mesh, out.labels, std::move(out.boundary_loops));
    }
  }
  return out;
}

void expect_same(const Segmentation& a, const Segmentation& b) {
  EXPECT_EQ(a.labels.num_segments, b.labels.num_segments);
  EXPECT_EQ(a.labels.face_labels, b.labels.face_labels);
  EXPECT_EQ(a.labels.vertex_labels, b.labels.vertex_labels);
  EXPECT_EQ(a.boundary_loops, b.boundary_loops);
  EXPECT_EQ(a.warnings, b.warnings);
  EXPECT_EQ(a.num_regions, b.num_regions);
  EXPECT_EQ(a.threshold, b.threshold);
  EXPECT_EQ(a.boundary_evidence, b.boundary_evidence);
  EXPECT_EQ(a.added_loops, b.added_loops);
}

/// H high on concave edges, low on flat and convex ones: a stand-in for the learned function
/// with its boundaries where the minima rule puts them.
VectorXd concavity(const Mesh& mesh, double scale, double offset) {
  VectorXd H(mesh.num_edges());
  for (int e = 0; e < mesh.num_edges(); ++e)
    H(e) = std::tanh(-scale * signed_dihedral_angle(mesh, e)) - offset;
  return H;
}

std::vector<SegmentationOptions> option_sets() {
  std::vector<SegmentationOptions> sets(7);
  sets[1].levels = 1;
  sets[5].score_added_loops = false;
  sets[6].merge_weak_boundaries = false;
  sets[2].thesis_pipeline = true;
  sets[3].keep_convex_loops = true;
  sets[3].levels = 3;
  sets[4].use_snake = false;
  sets[4].threshold = 0.1;
  sets[4].max_band_height = 0;  // the band rule off
  return sets;
}

TEST(SegmentationStages, InOrderTheyGiveWhatSegmentGivesOnAProceduralMesh) {
  // A tube pinched at two heights: two concave waists, one sharper than the other.
  auto m = test::cylinder(0.5, 4.0, 32, 64, true, 4);
  for (int v = 0; v < m.V.rows(); ++v)
    for (const auto& [z, depth] : {std::pair{-0.8, 0.3}, std::pair{0.9, 0.15}})
      m.V.row(v).head<2>() *= 1.0 - depth * std::max(0.0, 1.0 - std::abs(m.V(v, 2) - z) / 0.4);
  const Mesh mesh = Mesh::from_arrays(m.V, m.F);
  const VectorXd H = concavity(mesh, 8.0, 0.2);
  EdgeSet painted;  // a user region: the edges of one ring near the top
  for (int e = 0; e < mesh.num_edges(); ++e)
    if (std::abs(mesh.positions()(mesh.edges()(e, 0), 2) - 1.5) < 1e-6 &&
        std::abs(mesh.positions()(mesh.edges()(e, 1), 2) - 1.5) < 1e-6)
      painted.push_back(e);
  ASSERT_FALSE(painted.empty());
  for (const auto& options : option_sets()) {
    SCOPED_TRACE(testing::Message() << "levels " << options.levels << " thesis "
                                    << options.thesis_pipeline << " score "
                                    << options.score_added_loops << " merge "
                                    << options.merge_weak_boundaries);
    const auto s = segment(mesh, H, options);
    EXPECT_GE(s.labels.num_segments, 2);
    expect_same(segment_by_stages(mesh, H, options), s);
    expect_same(segment_by_stages(mesh, H, options, {painted}),
                segment(mesh, H, options, {painted}));
  }
  // The two composite stages are the same steps.
  SegmentationOptions options;
  Segmentation level = level_loops(mesh, H, 0.05, options);
  label_loops(mesh, H, options, level);
  std::vector<VertexPath> closed;
  const auto by_stages = level_by_stages(mesh, H, 0.05, options, {}, closed);
  EXPECT_EQ(level.boundary_loops, by_stages.boundary_loops);
  EXPECT_EQ(level.labels.face_labels, by_stages.labels.face_labels);
}

// One test per option set, so that GoogleTest's shards (scripts/test_sanitize.sh runs one per
// core under ASan, where this model's seven sets take most of the run) share them out.
class SegmentationStagesOnAPrincetonModel : public testing::TestWithParam<int> {};

TEST_P(SegmentationStagesOnAPrincetonModel, InOrderTheyGiveWhatSegmentGives) {
  const auto off = std::filesystem::path(MESHSEG_SHARED_DATA) / "princeton-seg" / "off" / "1.off";
  if (!std::filesystem::exists(off)) GTEST_SKIP() << "no shared data at " << off;
  const auto loaded = load_mesh_file(off.string());
  const Mesh mesh = Mesh::from_arrays(loaded.V, loaded.F);
  const VectorXd H = concavity(mesh, 4.0, 0.3);
  const auto options = option_sets().at(GetParam());
  SCOPED_TRACE(testing::Message() << "levels " << options.levels << " thesis "
                                  << options.thesis_pipeline << " score "
                                  << options.score_added_loops << " merge "
                                  << options.merge_weak_boundaries);
  const auto s = segment(mesh, H, options);
  EXPECT_GE(s.boundary_loops.size(), 1u);
  expect_same(segment_by_stages(mesh, H, options), s);
}

INSTANTIATE_TEST_SUITE_P(EveryOptionSet, SegmentationStagesOnAPrincetonModel,
                         testing::Range(0, static_cast<int>(option_sets().size())));

TEST(SegmentationStages, BoundedCompletionGivesTheUnboundedResultUnderNoise) {
  // Noise in H makes many short open contours: their bounded completion searches are cut at
  // the ellipse, certified, dropped as too long or widened, and every outcome must be the
  // unbounded search's (segment_by_stages completes with the public, unbounded function).
  auto m = test::cylinder(0.5, 4.0, 32, 64, true, 4);
  for (int v = 0; v < m.V.rows(); ++v)
    m.V.row(v).head<2>() *= 1.0 - 0.3 * std::max(0.0, 1.0 - std::abs(m.V(v, 2)) / 0.4);
  const Mesh mesh = Mesh::from_arrays(m.V, m.F);
  VectorXd H = concavity(mesh, 8.0, 0.2);
  unsigned state = 12345u;
  for (int e = 0; e < H.size(); ++e) {
    state = state * 1664525u + 1013904223u;  // a fixed pseudo-random sequence
    H(e) += 0.9 * (static_cast<double>(state >> 8) / 16777216.0 - 0.5);
  }
  // One level each (the stages' unbounded completion is slow on this many contours); the
  // thesis pipeline has no filter, so no bounded search.
  std::vector<SegmentationOptions> sets(2);
  sets[0].levels = sets[1].levels = 1;
  sets[1].use_snake = false;
  sets[1].threshold = 0.1;
  for (const auto& options : sets) {
    SCOPED_TRACE(testing::Message() << "snake " << options.use_snake);
    expect_same(segment_by_stages(mesh, H, options), segment(mesh, H, options));
  }
}

}  // namespace
