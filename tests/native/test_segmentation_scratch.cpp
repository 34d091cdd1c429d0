// The work tables segment() shares between the regions and contours of a level
// (segmentation_internal.h): each stage leaves them as it found them, reusing them changes no
// result, and the tables derived once per call hold what they stand for. Also branch
// pruning's rims, grown from the cut until only the largest piece is left, against every
// piece measured (face_pieces).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "../../native/src/segmentation_internal.h"
#include "meshseg/edge_features.h"
#include "procedural_meshes.h"

namespace {

using namespace meshseg;

/// The pinched tube with a noisy concavity H of the bounded-completion test: many regions,
/// contours open and closed.
struct NoisyTube {
  Mesh mesh;
  VectorXd H;
};

NoisyTube noisy_tube() {
  auto m = test::cylinder(0.5, 4.0, 32, 64, true, 4);
  for (int v = 0; v < m.V.rows(); ++v)
    m.V.row(v).head<2>() *= 1.0 - 0.3 * std::max(0.0, 1.0 - std::abs(m.V(v, 2)) / 0.4);
  NoisyTube t{Mesh::from_arrays(m.V, m.F), {}};
  t.H.resize(t.mesh.num_edges());
  unsigned state = 12345u;
  for (int e = 0; e < t.H.size(); ++e) {
    state = state * 1664525u + 1013904223u;
    t.H(e) = std::tanh(-8.0 * signed_dihedral_angle(t.mesh, e)) - 0.2 +
             0.9 * (static_cast<double>(state >> 8) / 16777216.0 - 0.5);
  }
  return t;
}

template <class T>
bool all_equal(const std::vector<T>& v, T value) {
  return std::all_of(v.begin(), v.end(), [&](const T& x) { return x == value; });
}

void expect_region_scratch_clean(const detail::RegionScratch& s) {
  EXPECT_TRUE(all_equal(s.in_region, char{0}));
  EXPECT_TRUE(all_equal(s.is_vertex, char{0}));
  EXPECT_TRUE(all_equal(s.near_depth, -1));
  EXPECT_TRUE(all_equal(s.depth, -1));
  EXPECT_TRUE(all_equal(s.border_depth, -1));
  EXPECT_TRUE(all_equal(s.component, -1));
  EXPECT_TRUE(std::all_of(s.adjacency.begin(), s.adjacency.end(),
                          [](const auto& a) { return a.empty(); }));
  EXPECT_TRUE(all_equal(s.cut, char{0}));
  EXPECT_TRUE(all_equal(s.growth, -1));
  EXPECT_TRUE(all_equal(s.piece, -1));
  EXPECT_TRUE(all_equal(s.vertex_index, -1));
}

void expect_completion_scratch_clean(const detail::CompletionScratch& s) {
  for (const auto& v : s.vertex) {
    ASSERT_EQ(v.blocked, 0);
    ASSERT_EQ(v.on_contour, 0);
  }
  EXPECT_TRUE(all_equal(s.contour_edge, char{0}));
  EXPECT_TRUE(all_equal(s.depth, -1));
  EXPECT_TRUE(s.depth_list.empty());
  EXPECT_TRUE(s.blocked_list.empty());
  EXPECT_TRUE(all_equal(s.on_loop, char{0}));
  EXPECT_TRUE(all_equal(s.cut, char{0}));
  EXPECT_TRUE(all_equal(s.side, -1));
  EXPECT_TRUE(all_equal(s.piece, -1));
}

TEST(SegmentationScratch, SlotFeatureFactorIsTheFactorOfEachSlotsEdge) {
  const auto t = noisy_tube();
  const detail::MeshTables tables(t.mesh);
  const detail::EdgeFunctionTables h(t.mesh, t.H);
  ASSERT_EQ(h.slot_feature_factor.size(), tables.adjacency_edges.size());
  for (size_t i = 0; i < tables.adjacency_edges.size(); ++i)
    ASSERT_EQ(h.slot_feature_factor[i], h.feature_factor[tables.adjacency_edges[i]]) << i;
}

TEST(SegmentationScratch, StagesLeaveTheTablesAsTheyFoundThemAndReuseChangesNothing) {
  const auto t = noisy_tube();
  const Mesh& mesh = t.mesh;
  const detail::MeshTables tables(mesh);
  const detail::EdgeFunctionTables h(mesh, t.H);
  detail::RegionScratch regions(mesh);
  detail::CompletionScratch contours(mesh);
  const auto thresholds = {0.0, 0.1, 0.2};
  int open = 0, closed = 0, loops = 0;
  for (const double threshold : thresholds) {
    for (const auto& region : interest_regions(mesh, t.H, threshold, {}, true)) {
      const EdgeSet thinned = detail::thin_region(mesh, tables, t.H, region, regions);
      ASSERT_EQ(thinned, thin_region(mesh, t.H, region));  // a scratch of its own
      const auto pruned = detail::prune_branches(mesh, tables, t.H, thinned, regions);
      const auto fresh = prune_branches(mesh, t.H, thinned);
      ASSERT_EQ(pruned.size(), fresh.size());
      for (size_t c = 0; c < pruned.size(); ++c) {
        ASSERT_EQ(pruned[c].vertices, fresh[c].vertices);
        ASSERT_EQ(pruned[c].closed, fresh[c].closed);
        VertexPath loop = pruned[c].vertices;
        if (!pruned[c].closed) {
          ++open;
          loop = detail::complete_contour(mesh, tables, h, pruned[c].vertices, contours);
          ASSERT_EQ(loop, complete_contour(mesh, t.H, pruned[c].vertices));
          if (loop.empty()) continue;
        } else {
          ++closed;
        }
        const SnakeOptions options;
        const VertexPath moved = detail::snake(mesh, tables, h.low_h, loop, options, contours);
        ASSERT_EQ(moved, snake(mesh, t.H, loop, options));
        ASSERT_EQ(detail::is_patch_loop(mesh, tables, moved, contours), is_patch_loop(mesh, moved));
        ++loops;
      }
    }
  }
  EXPECT_GT(open, 10);
  EXPECT_GT(closed, 0);
  EXPECT_GT(loops, 10);
  expect_region_scratch_clean(regions);
  expect_completion_scratch_clean(contours);
}

/// Cuts a capped cylinder along whole rings of its side (at the given ring rows) and compares
/// prune_branches' loops with the rims of every piece but the largest, measured by face_pieces.
void expect_rims_of_all_but_largest(const test::TriangleMesh& m, const std::vector<double>& cut_z) {
  const Mesh mesh = Mesh::from_arrays(m.V, m.F);
  const detail::MeshTables tables(mesh);
  EdgeSet thinned;
  std::vector<char> cut(mesh.num_edges(), 0);
  for (int e = 0; e < mesh.num_edges(); ++e) {
    const int a = mesh.edges()(e, 0), b = mesh.edges()(e, 1);
    const double za = mesh.positions()(a, 2), zb = mesh.positions()(b, 2);
    const double ra = mesh.positions().row(a).head<2>().norm();
    if (std::abs(za - zb) > 1e-9 || std::abs(ra - 0.5) > 1e-6) continue;  // side rings only
    for (const double z : cut_z)
      if (std::abs(za - z) < 1e-9) {
        thinned.push_back(e);
        cut[e] = 1;
      }
  }
  std::sort(thinned.begin(), thinned.end());
  ASSERT_FALSE(thinned.empty());
  const auto pieces = detail::face_pieces(mesh, tables, cut);
  const int largest = static_cast<int>(
      std::max_element(pieces.area.begin(), pieces.area.end()) - pieces.area.begin());
  std::set<int> expected;
  for (const int e : thinned) {
    const auto [f0, f1] = tables.edge_faces[e];
    const int p0 = pieces.piece[f0], p1 = pieces.piece[f1];
    if (p0 != p1 && (p0 != largest || p1 != largest)) expected.insert(e);
  }
  // An edge between two pieces neither of which is the largest is on both rims: twice.
  std::multiset<int> expected_twice;
  for (const int e : thinned) {
    const auto [f0, f1] = tables.edge_faces[e];
    const int p0 = pieces.piece[f0], p1 = pieces.piece[f1];
    if (p0 == p1) continue;
    if (p0 != largest) expected_twice.insert(e);
    if (p1 != largest) expected_twice.insert(e);
  }
  std::multiset<int> got;
  for (const auto& contour : prune_branches(mesh, VectorXd::Zero(mesh.num_edges()), thinned)) {
    ASSERT_TRUE(contour.closed);
    for (size_t i = 0; i < contour.vertices.size(); ++i)
      got.insert(tables.loop_edge(mesh, contour.vertices, i));
  }
  EXPECT_EQ(got, expected_twice);
  EXPECT_FALSE(expected.empty());
}

TEST(BranchPruning, RimsAreThoseOfEveryPieceButTheLargest) {
  // 40 rows from z = -2 to 2; the caps are in the end pieces.
  const auto m = test::cylinder(0.5, 4.0, 16, 40, true, 2);
  auto row = [](int k) { return -2.0 + 4.0 * k / 40; };
  // One small end cut off; two cuts with the largest piece in the middle; three cuts with the
  // largest piece at an end; pieces of 40%, 35%, 25% (no piece over half).
  expect_rims_of_all_but_largest(m, {row(4)});
  expect_rims_of_all_but_largest(m, {row(6), row(30)});
  expect_rims_of_all_but_largest(m, {row(3), row(8), row(14)});
  expect_rims_of_all_but_largest(m, {row(16), row(30)});
  // Two equal halves (a tie within rounding: every piece is measured).
  expect_rims_of_all_but_largest(m, {row(20)});
  // Two components, both cut.
  const auto two = test::merged(m, test::translated(m, Eigen::Vector3d(3.0, 0.0, 0.0)));
  expect_rims_of_all_but_largest(two, {row(5), row(12)});
  // A larger component not cut: the largest piece, though the cut one has a piece left growing.
  const auto big = test::translated(test::cylinder(1.0, 8.0, 16, 40, true, 2),
                                    Eigen::Vector3d(4.0, 0.0, 0.0));
  expect_rims_of_all_but_largest(test::merged(m, big), {row(5), row(12)});
  expect_rims_of_all_but_largest(test::merged(big, m), {row(30)});
}

}  // namespace
