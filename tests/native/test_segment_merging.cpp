// The learned merge of adjacent segments (segment_merging.h): painted boundaries stay, and the
// merge is the greedy order of the score.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "meshseg/errors.h"
#include "meshseg/segment_merging.h"
#include "meshseg/segmentation.h"
#include "procedural_meshes.h"

namespace meshseg {
namespace {

/// A capped tube cut by height into four segments, H low everywhere: three weak boundaries.
struct Banded {
  Mesh mesh;
  Labels labels;
  VectorXd H;
};

Banded banded() {
  const auto m = test::cylinder(0.5, 4.0, 32, 64, true, 4);
  Banded b{Mesh::from_arrays(m.V, m.F), {}, {}};
  std::vector<int> face_segment(b.mesh.num_faces());
  for (int f = 0; f < b.mesh.num_faces(); ++f) {
    const double z = (m.V(m.F(f, 0), 2) + m.V(m.F(f, 1), 2) + m.V(m.F(f, 2), 2)) / 3.0;
    face_segment[f] = z < -1.0 ? 0 : z < 0.0 ? 1 : z < 1.0 ? 2 : 3;
  }
  b.labels = labels_by_area(b.mesh, face_segment);
  b.H = VectorXd::Constant(b.mesh.num_edges(), -0.4);
  return b;
}

TEST(SegmentMerging, WeakBandsMergeButPaintedBoundariesStay) {
  const Banded b = banded();
  ASSERT_EQ(b.labels.num_segments, 4);
  const auto score = default_boundary_cut_score();
  const double t = default_max_cut_probability();
  EXPECT_EQ(merge_weak_boundaries(b.mesh, b.H, b.labels, score, t).num_segments, 1);
  // Paint the edges of the boundary at z = 0: it stays, the two others go.
  std::vector<char> painted(b.mesh.num_edges(), 0);
  int n = 0;
  for (int e = 0; e < b.mesh.num_edges(); ++e) {
    const auto [f0, f1] = b.mesh.edge_faces(e);
    if (f1 < 0 || b.labels.face_labels(f0) == b.labels.face_labels(f1)) continue;
    if (std::abs(b.mesh.positions()(b.mesh.edges()(e, 0), 2)) < 1e-9) {
      painted[e] = 1;
      ++n;
    }
  }
  ASSERT_GT(n, 0);
  const Labels kept = merge_weak_boundaries(b.mesh, b.H, b.labels, score, t, painted);
  EXPECT_EQ(kept.num_segments, 2);
  const auto merges = weak_boundary_merges(b.mesh, b.H, b.labels, score, 1.01, painted);
  ASSERT_EQ(merges.size(), 2u);
  EXPECT_LE(merges[0].cut_probability, merges[1].cut_probability);
}

TEST(SegmentMerging, SmallSegmentBetweenTwoOthersMeetsTheHigherBar) {
  // A tube in three segments, the middle one a ring about 1.4% of the area; a score that gives
  // every boundary p = 0.5.
  const auto m = test::cylinder(0.5, 4.0, 32, 64, true, 4);
  const Mesh mesh = Mesh::from_arrays(m.V, m.F);
  std::vector<int> face_segment(mesh.num_faces());
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const double z = (m.V(m.F(f, 0), 2) + m.V(m.F(f, 1), 2) + m.V(m.F(f, 2), 2)) / 3.0;
    face_segment[f] = z < 0.0 ? 0 : z < 0.07 ? 1 : 2;
  }
  const Labels labels = labels_by_area(mesh, face_segment);
  ASSERT_EQ(labels.num_segments, 3);
  const VectorXd H = VectorXd::Constant(mesh.num_edges(), 0.2);
  BoundaryCutScore half;
  half.scale.fill(1.0);  // zero weights: p = 1 / (1 + exp(0)) = 0.5
  const SmallSegmentBar bar{0.03, 2, 0.6};
  EXPECT_EQ(merge_weak_boundaries(mesh, H, labels, half, 0.45).num_segments, 3);
  EXPECT_EQ(merge_weak_boundaries(mesh, H, labels, half, 0.45, {}, bar).num_segments, 2);
  // Not small enough, not enough neighbours, or a bar below p: it stays.
  EXPECT_EQ(merge_weak_boundaries(mesh, H, labels, half, 0.45, {}, {0.01, 2, 0.6}).num_segments, 3);
  EXPECT_EQ(merge_weak_boundaries(mesh, H, labels, half, 0.45, {}, {0.03, 3, 0.6}).num_segments, 3);
  EXPECT_EQ(merge_weak_boundaries(mesh, H, labels, half, 0.45, {}, {0.03, 2, 0.5}).num_segments, 3);
  // The two big segments' boundary is never under the small bar: one merge only.
  EXPECT_EQ(weak_boundary_merges(mesh, H, labels, half, 0.45, {}, bar).size(), 1u);
  const SmallSegmentBar d = default_small_segment_bar();
  EXPECT_GT(d.max_area_fraction, 0.0);
  EXPECT_GE(d.max_cut_probability, default_max_cut_probability());
}

TEST(SegmentMerging, BadInputThrows) {
  Banded b = banded();
  const auto score = default_boundary_cut_score();
  EXPECT_THROW(weak_boundary_merges(b.mesh, b.H, b.labels, score, 0.3, std::vector<char>(3, 0)),
               InvalidInput);
  b.labels.face_labels(0) = 7;
  EXPECT_THROW(segment_boundaries(b.mesh, b.H, b.labels), InvalidInput);
  b.labels.face_labels(0) = 0;
  b.H(0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(segment_boundaries(b.mesh, b.H, b.labels), InvalidInput);
}

TEST(SegmentMerging, PaintedRegionsBecomeKeptEdges) {
  EXPECT_TRUE(edges_of_regions(5, {}).empty());
  EXPECT_TRUE(edges_of_regions(5, {{}}).empty());
  EXPECT_EQ(edges_of_regions(5, {{1, 3}, {3}}), (std::vector<char>{0, 1, 0, 1, 0}));
  EXPECT_THROW(edges_of_regions(5, {{5}}), InvalidInput);
  EXPECT_THROW(edges_of_regions(5, {{-1}}), InvalidInput);
}

}  // namespace
}  // namespace meshseg
